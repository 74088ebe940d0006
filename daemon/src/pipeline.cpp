#include <algorithm>
#include <cmath>
#include <exception>

#include <fmt/format.h>
#include <time.h>

#include <camploc/can/command_receiver.h>
#include <camploc/daemon/pipeline.h>

#include "job_threads.h"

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

}  // namespace

MonotonicNs steadyNowNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<MonotonicNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

// ------------------------------------------------------------------ stage 2

struct Pipeline::Stage2Job {
    std::shared_ptr<const SiteMap> map;  ///< keeps the model alive while the worker runs
    std::size_t placeIndex = 0;
    Frame frame;
    std::uint64_t generation = 0;
    std::uint64_t tick = 0;
    /// The settings when the job was made: a reload may change the
    /// pipeline's while a worker runs the job.
    localize::FeatureOptions features;
    double budgetMs = 0.0;
};

struct Pipeline::Stage2Result {
    std::size_t placeIndex = 0;
    MonotonicNs captureNs = 0;
    std::uint64_t generation = 0;
    std::uint64_t tick = 0;
    std::int64_t durationNs = 0;
    Result<localize::GeometricFix> fix = fail(ErrorCode::kUnavailable, "not run");
};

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
    std::future<std::optional<Stage2Result>> stage2;
};

/// The next frame's stage 1, run on a copy of the localizer while the pending
/// tick's stage 2 runs, and the stage 2 it called for (already started).
struct Pipeline::Speculation {
    std::unique_ptr<localize::TopoLocalizer> localizer;
    std::optional<Result<PlaceBelief>> belief;
    std::int64_t stage1Ns = 0;
    std::uint64_t generation = 0;
    std::shared_ptr<const SiteMap> map;
    std::optional<std::size_t> stage2Place;
    std::future<std::optional<Stage2Result>> stage2;
};

Pipeline::Pipeline(PipelineOptions options, std::shared_ptr<const SiteMap> map, hal::CanBus& bus,
                   hal::Clock& clock)
    : options_(std::move(options)),
      map_(std::move(map)),
      bus_(bus),
      clock_(clock),
      log_("daemon.pipeline", options_.log),
      modes_(options_.localizer.mode),
      publisher_(options_.protocol),
      commands_(options_.protocol, options_.log.levelFor("can.commands")) {
    startNs_ = clock_.nowNs();
    rebuildLocalizer();
    rebuildGuidance(options_.goal);  // the configured goal, from the first tick
    commands_.setCommandCheck([this](const can::Command& c) { return guidance_->check(c); });
    // Started even with stage 2 off: a reload may switch it on.
    if (options_.localizer.stage2Worker && !options_.lockStep) {
        worker_ = std::jthread([this](std::stop_token stop) { workerLoop(stop); });
    }
    // A deferred tick is published on its own frame's time, so the lock-step
    // clock (the recording's, simulated) is set back for it; on another clock
    // stage 2 stays inline.
    simulatedClock_ = dynamic_cast<hal::SimulatedClock*>(&clock_);
    overlapLockStep_ = options_.localizer.stage2 && options_.lockStepWorkers && options_.lockStep &&
                       simulatedClock_ != nullptr;
    if (overlapLockStep_) {
        lockStepJobs_ = std::make_unique<JobThreads>(2);
    }
}

Pipeline::~Pipeline() {
    if (pending_ && pending_->stage2.valid()) {
        pending_->stage2.wait();  // the job borrows this pipeline's options
    }
    lockStepJobs_.reset();  // joins its threads
    if (worker_.joinable()) {
        worker_.request_stop();
        wake_.notify_all();
        worker_.join();
    }
}

void Pipeline::rebuildLocalizer() {
    localize::LocalizerOptions o;
    o.classifier = options_.localizer.classifier;
    o.detectOutliers = options_.localizer.detectOutliers;
    localizer_ = std::make_unique<localize::TopoLocalizer>(*map_->topo, map_->graph, o);
}

void Pipeline::rebuildGuidance(std::optional<localize::RouteGoal> goal) {
    // The goal survives a map swap; when the new site has no such place or
    // tag, guidance reports "no safe route" for it until a new goal comes.
    guidance_ = std::make_unique<GuidancePublisher>(*map_->site, options_.protocol);
    if (goal) {
        guidance_->setGoal(std::move(goal));
    }
}

localize::CameraIntrinsics Pipeline::intrinsicsFor(const localize::GeometricModel& model,
                                                   const cv::Mat& image) const {
    if (options_.queryIntrinsics && options_.queryIntrinsics->valid()) {
        return *options_.queryIntrinsics;
    }
    // The survey's camera, scaled when the query image is of another width.
    return model.intrinsics().forWidth(image.cols);
}

std::optional<Pipeline::Stage2Result> Pipeline::runStage2(const Stage2Job& job) const {
    const localize::GeometricModel* model = job.map->geometric[job.placeIndex].get();
    if (model == nullptr) {
        return std::nullopt;
    }
    Stage2Result r;
    r.placeIndex = job.placeIndex;
    r.captureNs = job.frame.captureNs;
    r.generation = job.generation;
    r.tick = job.tick;
    localize::LocalizeOptions lo;
    lo.minAgreeingViews = options_.localizer.stage2MinAgreeingViews;
    lo.positionSolve = options_.localizer.stage2Resection
                           ? localize::LocalizeOptions::PositionSolve::kResectionOnly
                           : localize::LocalizeOptions::PositionSolve::kBearings;
    const MonotonicNs t0 = steadyNowNs();
    if (!options_.lockStep) {
        lo.deadlineNs = t0 + static_cast<MonotonicNs>(job.budgetMs * kNsPerMillisecond);
        lo.now = [] { return steadyNowNs(); };
    }
    r.fix = localize::localizeGeometricImage(*model, job.frame.image, job.features,
                                             intrinsicsFor(*model, job.frame.image), lo);
    r.durationNs = steadyNowNs() - t0;
    return r;
}

void Pipeline::workerLoop(std::stop_token stop) {
    std::unique_lock lock(mutex_);
    while (!stop.stop_requested()) {
        wake_.wait(lock, stop, [this] { return job_ != nullptr; });
        if (stop.stop_requested()) {
            break;
        }
        std::unique_ptr<Stage2Job> job = std::move(job_);
        lock.unlock();
        std::optional<Stage2Result> r = runStage2(*job);
        job.reset();  // drops the map reference outside the lock
        lock.lock();
        if (r) {
            result_ = std::make_unique<Stage2Result>(std::move(*r));
        }
        workerBusy_ = false;
    }
}

std::optional<std::size_t> Pipeline::stage2Place(const std::optional<PlaceBelief>& belief) const {
    if (belief && !belief->lost && belief->bestIndex >= 0 &&
        belief->confidence >= options_.localizer.mode.confidentAbove && options_.localizer.stage2 &&
        map_->geometric[static_cast<std::size_t>(belief->bestIndex)] != nullptr) {
        return static_cast<std::size_t>(belief->bestIndex);
    }
    return std::nullopt;
}

Pipeline::Stage2Job Pipeline::makeStage2Job(std::size_t placeIndex, const Frame& frame,
                                            std::uint64_t tick) const {
    Stage2Job job{
        map_, placeIndex, frame, generation_, tick, {}, options_.localizer.stage2BudgetMs};
    job.features.maxFeatures = options_.localizer.stage2MaxFeatures;
    job.features.downscale = options_.localizer.stage2FeatureDownscale;
    return job;
}

std::future<std::optional<Pipeline::Stage2Result>> Pipeline::launchStage2(Stage2Job job) const {
    // Lock-step keeps at most two jobs in flight: two long-lived threads.
    return lockStepJobs_->submit([this, job = std::move(job)]() { return runStage2(job); });
}

std::unique_ptr<Pipeline::Speculation> Pipeline::speculate(const Frame& frame) const {
    auto spec = std::make_unique<Speculation>();
    spec->localizer = std::make_unique<localize::TopoLocalizer>(*localizer_);
    spec->generation = generation_;
    spec->map = map_;
    const MonotonicNs t0 = steadyNowNs();
    spec->belief = spec->localizer->localize(frame.image);
    spec->stage1Ns = steadyNowNs() - t0;
    if (*spec->belief) {
        spec->stage2Place = stage2Place(spec->belief->value());
    }
    if (spec->stage2Place) {
        spec->stage2 = launchStage2(makeStage2Job(*spec->stage2Place, frame, stats_.ticks + 1));
    }
    return spec;
}

void Pipeline::flush() {
    if (!pending_) {
        return;
    }
    std::unique_ptr<Pending> p = std::move(pending_);
    std::optional<Stage2Result> done = p->stage2.get();
    if (done) {
        done->tick = stats_.ticks;  // lock-step: published in its own tick's order
    }
    // The next frame moved the clock; the bus stamps what it sends with the
    // clock, so it goes back to this tick's time while the tick publishes.
    const MonotonicNs next = simulatedClock_->nowNs();
    simulatedClock_->set(*p->state.nowNs);
    completeTick(p->state, std::move(done));
    simulatedClock_->set(next);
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

void Pipeline::publish(const std::vector<hal::CanFrame>& frames) {
    for (const hal::CanFrame& f : frames) {
        if (Status s = bus_.send(f); !s) {
            ++stats_.sendFailures;
            log_.debug("CAN send failed: {}", s.error().message);
        }
    }
}

void Pipeline::handleCommands() {
    // Bounded, so a flooded bus cannot hold the tick.
    for (int i = 0; i < 64; ++i) {
        Result<std::optional<hal::CanFrame>> rx = bus_.receive();
        if (!rx) {
            log_.debug("CAN receive: {}", rx.error().message);
            continue;  // a malformed log line is counted by the bus; go on
        }
        if (!*rx) {
            return;
        }
        std::optional<can::CommandOutcome> outcome = commands_.handle(**rx);
        if (!outcome) {
            continue;
        }
        publish({outcome->ackFrame});
        if (!outcome->command) {
            ++stats_.commandsRejected;
            continue;
        }
        ++stats_.commandsAccepted;
        switch (static_cast<can::CommandCode>(outcome->command->code)) {
            case can::CommandCode::kResetBelief:
                localizer_->reset();
                modes_.reset();
                ++generation_;
                ++stats_.resets;
                log_.notice("reset-belief command: global relocalization");
                break;
            case can::CommandCode::kPause:
                paused_ = true;
                log_.notice("pause command: localization paused");
                break;
            case can::CommandCode::kResume:
                paused_ = false;
                log_.notice("resume command: localization resumed");
                break;
            case can::CommandCode::kSetPriorPlace:
            case can::CommandCode::kSelectSiteMap:
                // Accepted by the protocol; this daemon holds one map and a
                // uniform prior, so the command changes nothing.
                log_.warning("command {} is not supported by this daemon; ignored",
                             can::toString(static_cast<can::CommandCode>(outcome->command->code)));
                break;
            case can::CommandCode::kSetGoal:
            case can::CommandCode::kClearGoal:
                guidance_->apply(*outcome->command);
                log_.notice("command {}: guidance goal {}",
                            can::toString(static_cast<can::CommandCode>(outcome->command->code)),
                            guidance_->goal() ? "set" : "cleared");
                break;
        }
    }
}

void Pipeline::tick(TickInput in) {
    // Lock-step with workers: the previous frame's stage 2 may still run.
    // This frame's stage 1 (and the stage 2 it calls for) starts now on a
    // copy of the localizer, then the previous tick is published, then this
    // tick goes on as usual and keeps that work when nothing changed the
    // belief in between.
    std::unique_ptr<Speculation> spec;
    if (pending_) {
        if (in.frame && !paused_ && !pendingMap_) {
            spec = speculate(*in.frame);
        }
        flush();
    }
    TickState st;
    st.tickStartSteadyNs = in.tickStartSteadyNs != 0 ? in.tickStartSteadyNs : steadyNowNs();
    ++stats_.ticks;
    stats_.cameraDrops = in.cameraDropsTotal;
    stats_.deadlineMisses = in.deadlineMissesTotal;
    if (pendingMap_) {
        std::optional<localize::RouteGoal> goal = guidance_->goal();
        if (pendingSettings_) {
            // No stage-2 job reads options_ (each carries its settings), and
            // the worker thread stays as started.
            const bool worker = options_.localizer.stage2Worker;
            options_.localizer = pendingSettings_->localizer;
            options_.localizer.stage2Worker = worker;
            options_.log = pendingSettings_->log;
            log_ = Logger("daemon.pipeline", options_.log);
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
        ++generation_;
        ++stats_.mapSwaps;
        lastReport_ = {};
        lastFix_.reset();
    }
    handleCommands();
    const bool specValid = spec && spec->generation == generation_ && spec->map == map_;

    // Stage 2 results that came back from the worker since the last tick.
    std::optional<Stage2Result> done;
    bool workerIdle = true;
    if (worker_.joinable()) {
        std::lock_guard lock(mutex_);
        if (result_) {
            done = std::move(*result_);
            result_.reset();
        }
        workerIdle = !workerBusy_;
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
            b = std::move(*spec->belief);
            stats_.stage1.record(spec->stage1Ns);
        } else {
            b = localizer_->localize(in.frame->image);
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

    // Stage 2 on the best place when stage 1 is confident.
    std::optional<Stage2Result> fresh;
    if (const std::optional<std::size_t> place = stage2Place(st.belief)) {
        Stage2Job job = makeStage2Job(*place, *in.frame, stats_.ticks);
        if (worker_.joinable()) {
            if (workerIdle) {
                std::lock_guard lock(mutex_);
                job_ = std::make_unique<Stage2Job>(std::move(job));
                workerBusy_ = true;
                wake_.notify_one();
            } else {
                ++stats_.stage2Busy;
            }
        } else if (overlapLockStep_) {
            // Published by the next tick (or flush()), after it started its
            // own frame.
            auto p = std::make_unique<Pending>();
            p->stage2 = specValid && spec->stage2Place == place ? std::move(spec->stage2)
                                                                : launchStage2(std::move(job));
            st.nowNs = clock_.nowNs();
            p->state = std::move(st);
            pending_ = std::move(p);
            return;
        } else {
            fresh = runStage2(job);
        }
    }
    if (fresh) {
        done = std::move(fresh);
    }
    completeTick(st, std::move(done));
}

void Pipeline::completeTick(TickState& st, std::optional<Stage2Result> done) {
    const localize::SiteDescription& site = *map_->site;
    const std::optional<PlaceBelief>& belief = st.belief;
    ModeInputs& mi = st.mi;
    std::optional<SitePose> pose;
    can::PoseSource poseSource = can::PoseSource::kCell;
    MonotonicNs poseCaptureNs = 0;
    std::optional<int> inliers;
    bool late = false;
    if (done) {
        ++stats_.stage2Runs;
        stats_.stage2.record(done->durationNs);
        const bool current = done->generation == generation_ &&
                             (!belief || belief->bestIndex == static_cast<int>(done->placeIndex));
        if (!done->fix) {
            ++stats_.stage2Refusals;
            log_.debug("stage 2: {}", done->fix.error().message);
        } else if (!current) {
            ++stats_.stage2Stale;
        } else {
            ++stats_.stage2Fixes;
            const localize::GeometricFix& f = *done->fix;
            pose = f.pose ? *f.pose : f.binPose;
            poseSource = f.pose ? can::PoseSource::kContinuous : can::PoseSource::kCell;
            poseCaptureNs = done->captureNs;
            int best = 0;
            for (const localize::VerifiedView& v : f.verified) {
                best = std::max(best, v.inliers);
            }
            inliers = best;
            late = done->tick != stats_.ticks;
            if (late) {
                ++stats_.stage2Late;
            }
        }
    }
    if (belief) {
        mi.haveBelief = true;
        mi.confidence = belief->confidence;
        mi.beliefLost = belief->lost;
    }
    mi.geometricFix = pose.has_value();
    const LocalizerMode mode = modes_.update(mi);

    const MonotonicNs nowNs = st.nowNs ? *st.nowNs : clock_.nowNs();
    can::PoseReport report;
    if (belief) {
        report.captureNs = st.frameCaptureNs;
        if (belief->bestIndex >= 0 && !belief->lost) {
            const auto index = static_cast<std::size_t>(belief->bestIndex);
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
        report.pose = pose;
        report.poseSource = poseSource;
        report.captureNs = poseCaptureNs;  // the pose's true age, never fresh
        report.inlierCount = inliers;
        Result<localize::GeodeticFix> g = map_->geodesy->toGeodetic(*pose);
        if (g) {
            report.fix = *g;
            lastFix_ = *g;
        }
    }
    report.mode = toCan(mode);
    publish(publisher_.poseFrames(report, nowNs));
    if (guidance_->goal()) {
        localize::GuidanceInput gi;
        gi.lost = !belief || belief->lost || belief->bestIndex < 0 ||
                  mode == LocalizerMode::kLost || mode == LocalizerMode::kDegraded;
        if (!gi.lost) {
            gi.placeIndex = static_cast<std::size_t>(belief->bestIndex);
            gi.confidence = belief->confidence;
            gi.pose = pose;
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
    outcome_.pose = pose;
    outcome_.poseCaptureNs = poseCaptureNs;
    outcome_.poseLate = late;

    cameraState_ = st.camera;
    const bool cameraChanged = healthSent_ && cameraState_ != healthCamera_;
    if (!healthSent_ || cameraChanged || nowNs - lastHealthNs_ >= kNsPerSecond) {
        const double windowS = healthSent_ ? nsToSeconds(nowNs - lastHealthNs_) : 0.0;
        frameRateHz_ = windowS > 0.0 ? (stats_.frames - framesAtLastHealth_) / windowS : 0.0;
        can::DaemonState state = can::DaemonState::kRunning;
        if (paused_) {
            state = can::DaemonState::kPaused;
        } else if (!mi.cameraHealthy || st.reloadFailed) {
            state = can::DaemonState::kDegraded;
        }
        publishHealth(nowNs, state);
        lastHealthNs_ = nowNs;
        healthSent_ = true;
        framesAtLastHealth_ = stats_.frames;
    }
}

void Pipeline::publishHealth(MonotonicNs nowNs, can::DaemonState state) {
    can::HealthReport h;
    h.state = state;
    h.startNs = startNs_;
    h.camera = cameraState_;
    healthCamera_ = cameraState_;
    h.frameRateHz = std::min(frameRateHz_, 50.0);
    h.deadlineMisses =
        static_cast<int>(std::min<std::uint64_t>(stats_.deadlineMisses - missesAtLastHealth_, 250));
    missesAtLastHealth_ = stats_.deadlineMisses;
    h.bus = bus_.status();
    h.lastFix = lastFix_;
    publish(publisher_.healthFrames(h, nowNs));
}

void Pipeline::finish() {
    flush();
    if (worker_.joinable()) {
        worker_.request_stop();
        wake_.notify_all();
        worker_.join();
    }
    const MonotonicNs nowNs = clock_.nowNs();
    can::PoseReport report = lastReport_;
    report.pose.reset();
    report.fix.reset();
    report.mode = toCan(modes_.mode());
    publish(publisher_.poseFrames(report, nowNs));
    publishHealth(nowNs, can::DaemonState::kStopping);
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
        "deadline misses {}, frame drops {}{}",
        paused_ ? "paused, " : "", toString(modes_.mode()), place, frameRateHz_,
        stats_.tickToPublish.quantileNs(0.99) / 1e6, stats_.captureToPublish.quantileNs(0.99) / 1e6,
        stats_.deadlineMisses, stats_.cameraDrops,
        reloadError_ ? ", reload failed: " + *reloadError_ : std::string());
}

}  // namespace camploc::daemon
