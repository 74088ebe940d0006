// The localization pipeline of one loop tick: the daemon's wiring of the
// Localizer to the camera's frames and the CAN bus.
//
// Each tick reads the controller's commands (CommandDispatcher), hands the
// newest frame to the Localizer (stage 1, and stage 2 on the place it picks),
// publishes the pose it gives on CAN, guidance when a goal is set, and the
// 1 Hz health frames (HealthReporter). What is localized is the Localizer's
// decision; the pipeline only decides when: stage 2 runs inline or on a
// worker thread (LocalizerConfig::stage2Worker, Stage2Scheduler) so that the
// loop never waits for it: a result that arrives in a later tick is published
// with its frame's capture time, so its age on CAN is true, never fresh. In
// lock-step replay stage 2 runs without a time budget, so the output depends
// only on the recording, not on the machine's speed: inline, or
// (lockStepWorkers) on worker threads overlapped with the next frame: while
// frame N's stage 2 runs, the tick of frame N+1 runs stage 1 on a copy of the
// localizer and starts that frame's stage 2 too; then frame N is published,
// and frame N+1's work is kept only if N+1's commands and map swap left the
// belief as it was (else redone). The CAN output is byte-identical to the
// inline path's (tested), one tick later in wall time.
// A tick without a new frame republishes the last estimate with its growing
// age. All published times come from the injected clock (the recording's
// clock in lock-step); latencies are measured on CLOCK_MONOTONIC.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <camploc/can/can_protocol.h>
#include <camploc/can/can_publisher.h>
#include <camploc/can/odometry_monitor.h>
#include <camploc/core/frame.h>
#include <camploc/core/log.h>
#include <camploc/core/result.h>
#include <camploc/daemon/can_fault_log.h>
#include <camploc/daemon/command_dispatcher.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/guidance_publisher.h>
#include <camploc/daemon/health_reporter.h>
#include <camploc/daemon/latency.h>
#include <camploc/daemon/mode_machine.h>
#include <camploc/daemon/stage2_scheduler.h>
#include <camploc/hal/can_bus.h>
#include <camploc/hal/clock.h>
#include <camploc/localizer/localizer.h>
#include <camploc/localizer/site_map.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/site.h>

namespace camploc::daemon {

using localize::loadSiteMap;
using localize::makeSiteMap;
using localize::SiteMap;

struct PipelineOptions {
    LocalizerConfig localizer;
    can::ProtocolConfig protocol;
    /// The drive system's odometry, read from the bus each tick.
    can::OdometryConfig odometry;
    /// Lock-step replay on this clock (the recording's): stage 2 without a
    /// time budget, inline ...
    hal::SimulatedClock* lockStepClock = nullptr;
    /// ... or, with this, on worker threads overlapped with the next tick
    /// (same CAN output; each tick's frames go out during the next tick() or
    /// flush(), so lastOutcome() and statusLine() lag by one tick; while a
    /// deferred tick publishes, lockStepClock is set back to its frame's time).
    bool lockStepWorkers = false;
    /// Intrinsics of the query images; when absent those of the place's
    /// geometric model, scaled to the image width.
    std::optional<localize::CameraIntrinsics> queryIntrinsics;
    /// The guidance goal from the configuration, in force from the first
    /// tick until a set-goal / clear-goal command replaces it.
    std::optional<localize::RouteGoal> goal;
    LogConfig log;
};

/// What a reload (SIGHUP) changes besides the map: the settings that apply
/// while running (DaemonRunner reports the others as taking effect at the
/// next start).
struct Reconfiguration {
    /// All but stage2Worker, which stays as started (the worker thread is
    /// started once).
    LocalizerConfig localizer;
    LogConfig log;
    /// The file's guidance section changed: `goal` replaces the running goal
    /// (a commanded one too). Otherwise the running goal stays.
    bool replaceGoal = false;
    std::optional<localize::RouteGoal> goal;
};

struct PipelineStats {
    LatencyHistogram stage1;            ///< stage 1 per frame
    LatencyHistogram stage2;            ///< stage 2 per run (inline or on the worker)
    LatencyHistogram tickToPublish;     ///< tick start to the pose frames sent
    LatencyHistogram captureToPublish;  ///< frame capture to its pose frames sent
    std::uint64_t ticks = 0;
    std::uint64_t frames = 0;             ///< frames localized
    std::uint64_t ticksWithoutFrame = 0;  ///< status republished with a growing age
    std::uint64_t stage1Errors = 0;
    std::uint64_t stage2Runs = 0;
    std::uint64_t stage2Fixes = 0;
    std::uint64_t stage2Refusals = 0;  ///< no geometric fix (too few matches, timeout)
    std::uint64_t stage2Late = 0;      ///< fixes published in a later tick than their frame
    std::uint64_t stage2Busy = 0;      ///< frames not given to stage 2: the worker was busy
    std::uint64_t stage2Stale = 0;     ///< worker results dropped (belief moved, map swapped)
    std::uint64_t sendFailures = 0;    ///< frames the bus did not take
    std::uint64_t commandsAccepted = 0;
    std::uint64_t commandsRejected = 0;
    std::uint64_t resets = 0;           ///< reset-belief commands acted on
    std::uint64_t mapSwaps = 0;         ///< maps swapped in by a reload
    std::uint64_t cameraDrops = 0;      ///< last total reported by the camera
    std::uint64_t deadlineMisses = 0;   ///< last total reported by the loop
    can::OdometryCounts odometry;       ///< the drive system's odometry messages
    std::uint64_t odometrySamples = 0;  ///< readings given to the tracker
};

/// What the loop hands to one tick besides the frame.
struct TickInput {
    std::optional<Frame> frame;  ///< the newest frame, if a new one came
    can::CameraState camera = can::CameraState::kOk;
    std::uint64_t cameraDropsTotal = 0;     ///< from FrameSourceStatus
    std::uint64_t deadlineMissesTotal = 0;  ///< from the loop
    MonotonicNs tickStartSteadyNs = 0;      ///< steadyNowNs() when the tick began; 0 = now
};

/// What the last tick decided (for tests, logs and the status line).
struct TickOutcome {
    LocalizerMode mode = LocalizerMode::kStarting;
    std::optional<int> placeId;
    double confidence = 0.0;
    bool beliefLost = false;
    std::optional<SitePose> pose;  ///< metric pose published this tick
    MonotonicNs poseCaptureNs = 0;
    bool poseLate = false;  ///< from a frame of an earlier tick
};

class Pipeline {
public:
    /// `bus` and `clock` are borrowed and must outlive the pipeline.
    Pipeline(PipelineOptions options, std::shared_ptr<const SiteMap> map, hal::CanBus& bus,
             hal::Clock& clock);
    ~Pipeline();
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;

    /// One tick: commands, stages, pose frames, and the health frames when a
    /// second has passed on the clock since the last ones.
    void tick(TickInput input);
    /// The last status and health frames with DaemonState stopping (shutdown).
    /// Stops the worker first, and publishes a lock-step tick still waiting
    /// for its stage 2.
    void finish();
    /// Lock-step with stage-2 workers: completes and publishes the tick still
    /// waiting for its stage 2 (tick() does it at the start of the next one).
    /// No-op otherwise.
    void flush();

    /// Swaps in a new map at the next tick boundary (the belief restarts),
    /// and with `settings` the reloaded configuration's running settings.
    void swapMap(std::shared_ptr<const SiteMap> map,
                 std::optional<Reconfiguration> settings = std::nullopt);
    /// A reload problem to report (heartbeat state degraded) until cleared.
    void setReloadError(std::optional<std::string> message);
    std::shared_ptr<const SiteMap> map() const { return map_; }

    const PipelineStats& stats() const { return stats_; }
    const TickOutcome& lastOutcome() const { return outcome_; }
    LocalizerMode mode() const { return modes_.mode(); }
    bool paused() const { return paused_; }
    /// "tracking place 24 snow-patio 0.97, 10.0 frames/s, latency p99 12.3 ms, ...".
    std::string statusLine() const;
    /// The CAN transport's status now (counters, the CAN log's state).
    hal::CanBusStatus busStatus() const { return bus_.status(); }

private:
    struct TickState;
    struct Pending;

    /// Sends `frames`; false when the transmit queue had no room for one.
    bool publish(const std::vector<hal::CanFrame>& frames);
    void publishHealth(MonotonicNs nowNs, can::DaemonState state, bool final);
    /// Logs (rate-limited) a failing CAN log and send failures, and their end.
    void checkBus(MonotonicNs nowNs);
    CommandHandlers commandHandlers();
    void applyPendingMap();
    void completeTick(TickState& state, std::optional<Stage2Scheduler::Done> done);
    void flushAt(Pending& pending);
    void rebuildLocalizer();
    /// The odometry's state this tick; logs it when it changes.
    void checkOdometry(MonotonicNs nowNs);
    void rebuildGuidance(std::optional<localize::RouteGoal> goal);

    PipelineOptions options_;
    std::shared_ptr<const SiteMap> map_;
    std::shared_ptr<const SiteMap> pendingMap_;
    std::optional<Reconfiguration> pendingSettings_;
    hal::CanBus& bus_;
    hal::Clock& clock_;
    Logger log_;
    std::unique_ptr<localize::Localizer> localizer_;
    /// The pose between fixes (off unless the settings turn it on).
    localize::TrackedPose tracked_{localize::TrackedPose::Options{}};
    /// The drive system's odometry from the bus, checked, for the tracker.
    can::OdometryMonitor odometry_;
    can::OdometryState odometryState_ = can::OdometryState::kNotConfigured;
    /// The worst state a sample left since the last tick: a single wild or
    /// refused value lasts one sample (20 ms), shorter than a tick, and is
    /// still reported on CAN and in the log.
    can::OdometryState odometryWorst_ = can::OdometryState::kNotConfigured;
    ModeMachine modes_;
    can::CanPublisher publisher_;
    CommandDispatcher commands_;
    HealthReporter health_;
    /// Logs the transport's faults as they start and end (link, controller
    /// state, full transmit queue); its summary goes on the status line.
    CanFaultLog canFaults_;
    /// Return-to-camp guidance for the current map; its frames go out while a
    /// goal is set (set-goal / clear-goal commands).
    std::unique_ptr<GuidancePublisher> guidance_;
    PipelineStats stats_;
    TickOutcome outcome_;
    can::PoseReport lastReport_;
    std::optional<localize::GeodeticFix> lastFix_;
    std::optional<std::string> reloadError_;
    bool paused_ = false;
    can::CameraState cameraState_ = can::CameraState::kStarting;
    /// Per-tick warnings, rate-limited on the pipeline's clock: sends the bus
    /// refused (queue full, link down) and lines the CAN log could not take.
    RepeatLimiter sendErrors_{"CAN send", "frames not sent", 60 * kNsPerSecond};
    RepeatLimiter logErrors_{"CAN log", "lines lost", 60 * kNsPerSecond};
    bool sendFailedThisTick_ = false;
    bool logFailing_ = false;
    std::string logError_;
    std::uint64_t logLinesLostSeen_ = 0;
    Stage2Scheduler stage2_;
    /// Lock-step with stage-2 workers: the tick waiting for its stage 2.
    std::unique_ptr<Pending> pending_;
};

}  // namespace camploc::daemon
