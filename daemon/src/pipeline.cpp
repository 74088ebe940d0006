#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <camploc/can/command_receiver.h>
#include <camploc/daemon/pipeline.h>

namespace camploc::daemon {

namespace {

can::LocalizationMode toCan(LocalizerMode m) {
    switch (m) {
        case LocalizerMode::kStarting:
            return can::LocalizationMode::kInitializing;
        case LocalizerMode::kLocalizing:
            return can::LocalizationMode::kLocalizing;
        case LocalizerMode::kTracking:
            return can::LocalizationMode::kTracking;
        case LocalizerMode::kTopologicalOnly:
            return can::LocalizationMode::kTopologicalOnly;
        case LocalizerMode::kLost:
            return can::LocalizationMode::kLost;
        case LocalizerMode::kDegraded:
            return can::LocalizationMode::kDegraded;
    }
    return can::LocalizationMode::kDegraded;
}

Stage2Scheduler::Mode stage2Mode(const PipelineOptions& o) {
    if (o.lockStepClock != nullptr) {
        // A deferred tick is published on its own frame's time, so the
        // lock-step clock is set back for it.
        return o.localizer.stage2 && o.lockStepWorkers ? Stage2Scheduler::Mode::kLockStepOverlap
                                                       : Stage2Scheduler::Mode::kInline;
    }
    // Started even with stage 2 off: a reload may switch it on.
    return o.localizer.stage2Worker ? Stage2Scheduler::Mode::kWorker
                                    : Stage2Scheduler::Mode::kInline;
}

can::PoseSource toCan(localize::PoseOrigin o) {
    // A tracked pose is metric (predicted from continuous poses, its sigma
    // grown since): a continuous pose on the bus.
    return o == localize::PoseOrigin::kCell ? can::PoseSource::kCell : can::PoseSource::kContinuous;
}

can::TrackEnd toCan(localize::TrackedPose::End e) {
    switch (e) {
        case localize::TrackedPose::End::kNone:
            return can::TrackEnd::kNone;
        case localize::TrackedPose::End::kSigmaBound:
            return can::TrackEnd::kSigmaBound;
        case localize::TrackedPose::End::kStage1Elsewhere:
            return can::TrackEnd::kStage1Elsewhere;
        case localize::TrackedPose::End::kGateRestart:
            return can::TrackEnd::kGateRestart;
        case localize::TrackedPose::End::kReset:
            return can::TrackEnd::kReset;
    }
    return can::TrackEnd::kNone;
}

/// The tracker's state after this tick's step, `pose` the pose it published.
can::TrackerReport trackerReport(const localize::TrackedPose& tracked,
                                 const std::optional<localize::PoseEstimate>& pose,
                                 can::OdometryState odometry) {
    can::TrackerReport r;
    r.odometry = odometry;
    r.lastEnd = toCan(tracked.lastEnd());
    if (!tracked.on()) {
        r.state = can::TrackState::kOff;
    } else if (!tracked.tracking()) {
        r.state = can::TrackState::kNoTrack;
    } else {
        r.state = tracked.challenged() ? can::TrackState::kRelocalizing
                  : pose && pose->origin == localize::PoseOrigin::kTracked
                      ? can::TrackState::kDeadReckoning
                      : can::TrackState::kTracking;
        r.lastFixCaptureNs = tracked.lastFixNs();
        r.rejectedFixes = tracked.rejectedInTrack();
    }
    return r;
}

}  // namespace

/// What a tick's first half (commands, stage 1, the stage-2 decision) hands
/// to its second half (mode, pose, publishing).
struct Pipeline::TickState {
    MonotonicNs tickStartSteadyNs = 0;
    bool haveFrame = false;
    MonotonicNs frameCaptureNs = 0;
    MonotonicNs frameSteadyNs = 0;
    std::optional<PlaceBelief> belief;
    ModeInputs mi;
    can::CameraState camera = can::CameraState::kOk;
    bool reloadFailed = false;
    /// The clock when the tick ran; set when the second half is deferred past
    /// the next frame (lock-step moves the clock to each frame).
    std::optional<MonotonicNs> nowNs;
};

/// A lock-step tick whose stage 2 runs on a worker thread.
struct Pipeline::Pending {
    TickState state;
    std::future<Stage2Scheduler::Done> stage2;
};

Pipeline::Pipeline(PipelineOptions options, std::shared_ptr<const SiteMap> map, hal::CanBus& bus,
                   hal::Clock& clock)
    : options_(std::move(options)),
      map_(std::move(map)),
      bus_(bus),
      clock_(clock),
      log_("daemon.pipeline", options_.log),
      odometry_(options_.odometry),
      // Until the first messages come, stale (not worth a warning at start).
      odometryState_(odometry_.configured() ? can::OdometryState::kStale
                                            : can::OdometryState::kNotConfigured),
      modes_(options_.localizer.mode),
      publisher_(options_.protocol),
      commands_(options_.protocol, options_.log),
      health_(publisher_, clock_.nowNs()),
      canFaults_(bus_.name()),
      stage2_(stage2Mode(options_), options_.lockStepClock == nullptr) {
    rebuildLocalizer();
    rebuildGuidance(options_.goal);  // the configured goal, from the first tick
    commands_.setCommandCheck([this](const can::Command& c) { return guidance_->check(c); });
}

Pipeline::~Pipeline() {
    if (pending_ && pending_->stage2.valid()) {
        pending_->stage2.wait();
    }
}

void Pipeline::rebuildLocalizer() {
    localizer_ = std::make_unique<localize::Localizer>(
        map_, localizerOptions(options_.localizer, options_.queryIntrinsics));
    // A new track: place indices are the map's.
    tracked_ = localize::TrackedPose(trackedPoseOptions(options_.localizer));
}

void Pipeline::rebuildGuidance(std::optional<localize::RouteGoal> goal) {
    // The goal survives a map swap; when the new site has no such place or
    // tag, guidance reports "no safe route" for it until a new goal comes.
    guidance_ = std::make_unique<GuidancePublisher>(*map_->site, options_.protocol);
    if (goal) {
        guidance_->setGoal(std::move(goal));
    }
}

void Pipeline::flush() {
    if (!pending_) {
        return;
    }
    std::unique_ptr<Pending> p = std::move(pending_);
    flushAt(*p);
}

void Pipeline::flushAt(Pending& p) {
    std::optional<Stage2Scheduler::Done> done = p.stage2.get();
    done->tick = stats_.ticks;  // lock-step: published in its own tick's order
    // The next frame moved the clock; the bus stamps what it sends with the
    // clock, so it goes back to this tick's time while the tick publishes.
    hal::SimulatedClock& clock = *options_.lockStepClock;
    const MonotonicNs next = clock.nowNs();
    clock.set(*p.state.nowNs);
    completeTick(p.state, std::move(done));
    clock.set(next);
}

// --------------------------------------------------------------------- tick

void Pipeline::swapMap(std::shared_ptr<const SiteMap> map,
                       std::optional<Reconfiguration> settings) {
    pendingMap_ = std::move(map);
    pendingSettings_ = std::move(settings);
}

void Pipeline::setReloadError(std::optional<std::string> message) {
    reloadError_ = std::move(message);
}

bool Pipeline::publish(const std::vector<hal::CanFrame>& frames) {
    bool queued = true;
    for (const hal::CanFrame& f : frames) {
        if (Status s = bus_.send(f); !s) {
            ++stats_.sendFailures;
            queued = queued && s.error().code != ErrorCode::kBusy;
            // kIo is the candump log's write: checkBus() reports it with the
            // bus status's log fields.
            if (s.error().code != ErrorCode::kIo) {
                sendFailedThisTick_ = true;
                if (std::string line = sendErrors_.filter(std::string(toString(s.error().code)),
                                                          s.error().message, clock_.nowNs());
                    !line.empty()) {
                    log_.warning("{}", line);
                }
            }
        }
    }
    return queued;
}

CommandHandlers Pipeline::commandHandlers() {
    CommandHandlers h;
    h.resetBelief = [this] {
        localizer_->reset();
        tracked_.reset();
        modes_.reset();
        stage2_.invalidate();
        ++stats_.resets;
    };
    h.other = [this](const hal::CanFrame& f) {
        if (std::optional<can::OdometryReading> r = odometry_.receive(f, clock_.nowNs())) {
            ++stats_.odometrySamples;
            tracked_.addOdometry({r->tNs, r->speedMps, r->yawRateRadS});
            odometryWorst_ = can::worse(odometryWorst_, odometry_.state(r->tNs));
        }
    };
    h.pause = [this] { paused_ = true; };
    h.resume = [this] { paused_ = false; };
    h.guidance = [this](const can::Command& command) {
        guidance_->apply(command);
        log_.notice("command {}: guidance goal {}",
                    can::toString(static_cast<can::CommandCode>(command.code)),
                    guidance_->goal() ? "set" : "cleared");
    };
    return h;
}

void Pipeline::applyPendingMap() {
    std::optional<localize::RouteGoal> goal = guidance_->goal();
    if (pendingSettings_) {
        // No stage-2 run reads options_ (each request carries its settings),
        // and the worker thread stays as started.
        const bool worker = options_.localizer.stage2Worker;
        options_.localizer = pendingSettings_->localizer;
        options_.localizer.stage2Worker = worker;
        options_.log = pendingSettings_->log;
        log_ = Logger("daemon.pipeline", options_.log);
        commands_.setLog(options_.log);
        modes_.setThresholds(options_.localizer.mode);
        if (pendingSettings_->replaceGoal) {
            goal = pendingSettings_->goal;
        }
        pendingSettings_.reset();
    }
    guidance_.reset();  // it borrows the old map's site
    map_ = std::move(pendingMap_);
    pendingMap_.reset();
    rebuildLocalizer();
    rebuildGuidance(std::move(goal));
    modes_.reset();
    stage2_.invalidate();
    ++stats_.mapSwaps;
    lastReport_ = {};
    lastFix_.reset();
}

void Pipeline::tick(TickInput in) {
    // Lock-step with workers: the previous frame's stage 2 may still run.
    // This frame's stage 1 (and the stage 2 it calls for) starts now on a
    // copy of the localizer, then the previous tick is published, then this
    // tick goes on as usual and keeps that work when nothing changed the
    // belief in between.
    std::unique_ptr<Stage2Scheduler::Speculation> spec;
    if (pending_) {
        if (in.frame && !paused_ && !pendingMap_) {
            spec =
                stage2_.speculate(*localizer_, *in.frame, stats_.ticks + 1, tracked_.stage2Place());
        }
        flush();
    }
    TickState st;
    st.tickStartSteadyNs = in.tickStartSteadyNs != 0 ? in.tickStartSteadyNs : steadyNowNs();
    ++stats_.ticks;
    stats_.cameraDrops = in.cameraDropsTotal;
    stats_.deadlineMisses = in.deadlineMissesTotal;
    if (pendingMap_) {
        applyPendingMap();
    }
    commands_.poll(
        bus_, [this](const hal::CanFrame& f) { publish({f}); }, commandHandlers());
    stats_.commandsAccepted = commands_.counts().accepted;
    stats_.commandsRejected = commands_.counts().rejected;
    checkOdometry(clock_.nowNs());
    const bool specValid = spec && spec->generation == stage2_.generation() &&
                           spec->localizer->map() == localizer_->map();

    // Stage 2 results that came back from the worker since the last tick.
    std::optional<Stage2Scheduler::Done> done;
    bool workerIdle = true;
    if (stage2_.mode() == Stage2Scheduler::Mode::kWorker) {
        done = stage2_.takeFinished();
        workerIdle = stage2_.idle();
    }

    st.mi.cameraHealthy =
        in.camera == can::CameraState::kOk || in.camera == can::CameraState::kStarting;
    st.camera = in.camera;
    st.reloadFailed = reloadError_.has_value();
    st.haveFrame = in.frame.has_value() && !paused_;
    if (st.haveFrame) {
        st.frameCaptureNs = in.frame->captureNs;
        st.frameSteadyNs = steadyNowNs();
        Result<PlaceBelief> b = fail(ErrorCode::kInternal, "stage 1 did not run");
        if (specValid) {
            localizer_ = std::move(spec->localizer);
            b = std::move(spec->belief);
            stats_.stage1.record(spec->stage1Ns);
        } else {
            b = localizer_->observe(in.frame->image);
            stats_.stage1.record(steadyNowNs() - st.frameSteadyNs);
        }
        ++stats_.frames;
        if (b) {
            st.belief = std::move(b).value();
        } else {
            ++stats_.stage1Errors;
            log_.warning("stage 1 failed on frame {}: {}", in.frame->sequence, b.error().message);
        }
    } else {
        ++stats_.ticksWithoutFrame;
    }

    // Stage 2 on the place the Localizer picks for this belief.
    std::optional<Stage2Scheduler::Done> fresh;
    if (const std::optional<std::size_t> place =
            localizer_->stage2Place(st.belief, tracked_.stage2Place())) {
        localize::Stage2Request request = localizer_->stage2Request(*place, *in.frame);
        switch (stage2_.mode()) {
            case Stage2Scheduler::Mode::kWorker:
                if (workerIdle) {
                    stage2_.startOnWorker(std::move(request), stats_.ticks);
                } else {
                    ++stats_.stage2Busy;
                }
                break;
            case Stage2Scheduler::Mode::kLockStepOverlap: {
                // Published by the next tick (or flush()), after it started
                // its own frame.
                auto p = std::make_unique<Pending>();
                p->stage2 = specValid && spec->stage2Place == place
                                ? std::move(spec->stage2)
                                : stage2_.launch(std::move(request), stats_.ticks);
                st.nowNs = clock_.nowNs();
                p->state = std::move(st);
                pending_ = std::move(p);
                return;
            }
            case Stage2Scheduler::Mode::kInline:
                fresh = stage2_.run(request, stats_.ticks);
                break;
        }
    }
    if (fresh) {
        done = std::move(fresh);
    }
    completeTick(st, std::move(done));
}

void Pipeline::completeTick(TickState& st, std::optional<Stage2Scheduler::Done> done) {
    const localize::SiteDescription& site = *map_->site;
    const std::optional<PlaceBelief>& belief = st.belief;
    ModeInputs& mi = st.mi;
    std::optional<localize::PoseEstimate> pose;
    bool late = false;
    if (done) {
        ++stats_.stage2Runs;
        stats_.stage2.record(done->outcome.durationNs);
        localize::Stage2Verdict verdict =
            localizer_->judge(belief, done->outcome, &pose, tracked_.tracking());
        if (verdict == localize::Stage2Verdict::kFix && done->generation != stage2_.generation()) {
            verdict = localize::Stage2Verdict::kStale;  // started before a reset or map swap
            pose.reset();
        }
        switch (verdict) {
            case localize::Stage2Verdict::kRefused:
                ++stats_.stage2Refusals;
                log_.debug("stage 2: {}", done->outcome.fix.error().message);
                break;
            case localize::Stage2Verdict::kStale:
                ++stats_.stage2Stale;
                break;
            case localize::Stage2Verdict::kFix:
                ++stats_.stage2Fixes;
                late = done->tick != stats_.ticks;
                if (late) {
                    ++stats_.stage2Late;
                }
                break;
        }
    }
    if (belief) {
        mi.haveBelief = true;
        mi.confidence = belief->confidence;
        mi.beliefLost = belief->lost;
    }
    const MonotonicNs nowNs = st.nowNs ? *st.nowNs : clock_.nowNs();
    if (st.haveFrame) {
        pose = tracked_.step(*map_, st.frameCaptureNs, belief, pose);
    } else if (tracked_.tracking()) {
        // A dropped frame (or none yet): the track goes on to this tick.
        pose = tracked_.step(*map_, nowNs, std::nullopt, pose);
    }
    mi.geometricFix = pose.has_value();
    const LocalizerMode mode = modes_.update(mi);

    // The place published, and the one guidance plans from: the tracked
    // position's while there is a track, else stage 1's.
    std::optional<std::size_t> place;
    if (belief) {
        place = tracked_.place();
        if (!place && belief->bestIndex >= 0 && !belief->lost) {
            place = static_cast<std::size_t>(belief->bestIndex);
        }
    }
    can::PoseReport report;
    if (belief) {
        report.captureNs = st.frameCaptureNs;
        if (place) {
            const std::size_t index = *place;
            report.placeId = site.places()[index].id;
            // The route planner already knows, per place, whether it or a
            // neighbour is restricted.
            const localize::RoutePlanner& planner = guidance_->planner();
            report.nearRestricted = planner.restricted(index) || planner.nextToRestricted(index);
        }
        report.confidence = std::clamp(belief->confidence, 0.0, 1.0);
    } else {
        report = lastReport_;  // no new evidence: the last estimate, ageing
        report.pose.reset();
        report.fix.reset();
        report.inlierCount.reset();
    }
    if (pose) {
        report.pose = pose->pose;
        report.poseSource = toCan(pose->origin);
        report.captureNs = pose->captureNs;  // the pose's true age, never fresh
        report.inlierCount = pose->inliers;
        if (pose->geodetic) {
            report.fix = *pose->geodetic;
            lastFix_ = *pose->geodetic;
        }
    }
    report.mode = toCan(mode);
    if (mode == LocalizerMode::kTracking && pose &&
        pose->origin == localize::PoseOrigin::kTracked) {
        // Tracking on a pose the tracker predicted: the controller learns
        // that this tick's pose rests on no fix of its own.
        report.mode = can::LocalizationMode::kDeadReckoning;
    }
    publish(publisher_.poseFrames(report, nowNs));
    publish(publisher_.trackerFrames(trackerReport(tracked_, pose, odometryState_), nowNs));
    if (guidance_->goal()) {
        localize::GuidanceInput gi;
        gi.lost = !place || belief->lost || mode == LocalizerMode::kLost ||
                  mode == LocalizerMode::kDegraded;
        if (!gi.lost) {
            gi.placeIndex = *place;
            gi.confidence = belief->confidence;
            if (pose) {
                gi.pose = pose->pose;
            }
        }
        publish(guidance_->tick(gi, nowNs));
    }
    const MonotonicNs publishedSteady = steadyNowNs();
    stats_.tickToPublish.record(publishedSteady - st.tickStartSteadyNs);
    if (st.haveFrame) {
        // Age of the frame when the tick received it, plus the time since.
        const MonotonicNs ageAtReceipt = std::max<MonotonicNs>(0, nowNs - st.frameCaptureNs);
        stats_.captureToPublish.record(ageAtReceipt + (publishedSteady - st.frameSteadyNs));
    }
    lastReport_ = report;

    outcome_ = TickOutcome{};
    outcome_.mode = mode;
    outcome_.placeId = report.placeId;
    outcome_.confidence = report.confidence.value_or(0.0);
    outcome_.beliefLost = belief ? belief->lost : outcome_.beliefLost;
    if (pose) {
        outcome_.pose = pose->pose;
        outcome_.poseCaptureNs = pose->captureNs;
    }
    outcome_.poseLate = late;

    checkBus(nowNs);
    cameraState_ = st.camera;
    if (health_.due(nowNs, cameraState_)) {
        can::DaemonState state = can::DaemonState::kRunning;
        if (paused_) {
            state = can::DaemonState::kPaused;
        } else if (!mi.cameraHealthy || st.reloadFailed || logFailing_) {
            state = can::DaemonState::kDegraded;
        }
        publishHealth(nowNs, state, false);
    }
    canFaults_.update(bus_.status(), steadyNowNs(), log_);
}

void Pipeline::checkOdometry(MonotonicNs nowNs) {
    const can::OdometryState now = odometry_.state(nowNs);
    const can::OdometryState between = odometryWorst_;
    const can::OdometryState state = can::worse(now, between);
    odometryWorst_ = can::OdometryState::kNotConfigured;
    stats_.odometry = odometry_.counts();
    if (state == odometryState_) {
        return;
    }
    if (state == can::OdometryState::kOk) {
        log_.notice("odometry: {} (was {}): the tracker uses it again", can::toString(state),
                    can::toString(odometryState_));
    } else if (state != can::OdometryState::kNotConfigured && now == state) {
        log_.warning(
            "odometry: speed {}, yaw rate {}: the tracker runs on what is left (camera "
            "only when neither is ok)",
            can::toString(odometry_.speedState(nowNs)),
            can::toString(odometry_.yawRateState(nowNs)));
    } else if (state != can::OdometryState::kNotConfigured) {
        // Over already: a single wild or refused sample between two ticks.
        log_.warning("odometry: {} since the last tick, {} now: those samples were refused",
                     can::toString(between), can::toString(now));
    }
    odometryState_ = state;
}

void Pipeline::checkBus(MonotonicNs nowNs) {
    if (!sendFailedThisTick_) {
        if (std::string line = sendErrors_.cleared(nowNs); !line.empty()) {
            log_.notice("{}", line);
        }
    }
    sendFailedThisTick_ = false;
    const hal::CanBusStatus bus = bus_.status();
    logFailing_ = bus.logFailing;
    logError_ = bus.logError;
    if (bus.logLinesLost > logLinesLostSeen_) {
        const std::uint64_t lost = bus.logLinesLost - logLinesLostSeen_;
        logLinesLostSeen_ = bus.logLinesLost;
        if (std::string line = logErrors_.filter("write", bus.logError, nowNs, lost);
            !line.empty()) {
            log_.error("{}", line);
        }
    } else if (!bus.logFailing) {
        if (std::string line = logErrors_.cleared(nowNs); !line.empty()) {
            log_.notice("{}", line);
        }
    }
}

void Pipeline::publishHealth(MonotonicNs nowNs, can::DaemonState state, bool final) {
    HealthInputs h;
    h.state = state;
    h.camera = cameraState_;
    h.framesTotal = stats_.frames;
    h.deadlineMissesTotal = stats_.deadlineMisses;
    h.bus = bus_.status();
    h.lastFix = lastFix_;
    h.fault = logFailing_    ? can::DaemonFault::kCanLogWrite
              : reloadError_ ? can::DaemonFault::kReloadFailed
                             : can::DaemonFault::kNone;
    if (final) {
        publish(health_.finalReport(nowNs, h));
    } else if (!publish(health_.report(nowNs, h))) {
        // A full queue (a flooded bus): the 10 Hz frames are superseded next
        // tick anyway, the 1 Hz ones would be missing for a second.
        health_.dropped();
    }
}

void Pipeline::finish() {
    flush();
    stage2_.stopWorker();
    const MonotonicNs nowNs = clock_.nowNs();
    can::PoseReport report = lastReport_;
    report.pose.reset();
    report.fix.reset();
    report.mode = toCan(modes_.mode());
    publish(publisher_.poseFrames(report, nowNs));
    publishHealth(nowNs, can::DaemonState::kStopping, true);
}

std::string Pipeline::statusLine() const {
    std::string place = "no place";
    if (outcome_.placeId) {
        const std::optional<std::size_t> i = map_->site->indexOfId(*outcome_.placeId);
        place =
            fmt::format("place {} {} {:.2f}", *outcome_.placeId,
                        i ? map_->site->places()[*i].name : std::string("?"), outcome_.confidence);
    }
    return fmt::format(
        "{}{} {}, {:.1f} frames/s, tick p99 {:.1f} ms, capture-to-publish p99 {:.1f} ms, "
        "deadline misses {}, frame drops {}{}{}{}",
        paused_ ? "paused, " : "", toString(modes_.mode()), place, health_.frameRateHz(),
        stats_.tickToPublish.quantileNs(0.99) / 1e6, stats_.captureToPublish.quantileNs(0.99) / 1e6,
        stats_.deadlineMisses, stats_.cameraDrops,
        reloadError_ ? ", reload failed: " + *reloadError_ : std::string(),
        canFaults_.summary().empty() ? std::string() : ", " + canFaults_.summary(),
        logFailing_ ? ", CAN log failing: " + logError_ : std::string());
}

}  // namespace camploc::daemon
