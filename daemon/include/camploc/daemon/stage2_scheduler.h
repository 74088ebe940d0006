// Where and when stage 2 runs, so that the loop never waits for it more than
// its mode allows:
// - inline: on the loop's thread, within the tick;
// - worker: on one long-lived worker thread, one run at a time; a frame that
//   finds the worker busy is not given to stage 2, and a result comes back
//   in a later tick (published with its own frame's capture time);
// - lock-step overlap: in lock-step replay, on two long-lived threads, while
//   the loop goes on with the next frame's stage 1 on a copy of the
//   localizer (a speculation, kept only if nothing changed the belief in
//   between), with the same output as inline.
// A generation counter, bumped by every reset and map swap, marks results of
// runs started before as stale. Stage 2 is budgeted (stops at its deadline)
// except in lock-step replay, where the output must depend on the recording
// alone. What stage 2 decides is the Localizer's; this only schedules it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <camploc/core/frame.h>
#include <camploc/core/place_belief.h>
#include <camploc/core/result.h>
#include <camploc/localizer/localizer.h>

namespace camploc::daemon {

class JobThreads;

/// CLOCK_MONOTONIC now, for latency measurements and stage 2's budget
/// (independent of the injected clock, which stands still during a
/// lock-step tick).
MonotonicNs steadyNowNs();

class Stage2Scheduler {
public:
    enum class Mode { kInline, kWorker, kLockStepOverlap };

    /// A finished run, tagged with when it was asked for.
    struct Done {
        localize::Stage2Outcome outcome;
        std::uint64_t generation = 0;
        std::uint64_t tick = 0;  ///< the tick whose frame it ran on
    };

    /// The next frame's stage 1, run on a copy of the localizer while the
    /// previous tick's stage 2 runs (lock-step overlap), and the stage 2 it
    /// called for, already started.
    struct Speculation {
        std::unique_ptr<localize::Localizer> localizer;
        Result<PlaceBelief> belief = fail(ErrorCode::kInternal, "stage 1 did not run");
        std::int64_t stage1Ns = 0;
        std::uint64_t generation = 0;
        std::optional<std::size_t> stage2Place;
        std::future<Done> stage2;
    };

    /// `budgeted`: stage 2 stops at its time budget (real time; not in
    /// lock-step replay).
    Stage2Scheduler(Mode mode, bool budgeted);
    ~Stage2Scheduler();  ///< waits for running jobs, joins the threads
    Stage2Scheduler(const Stage2Scheduler&) = delete;
    Stage2Scheduler& operator=(const Stage2Scheduler&) = delete;

    Mode mode() const { return mode_; }
    std::uint64_t generation() const { return generation_; }
    /// Results of runs started before now are stale (reset, map swap).
    void invalidate() { ++generation_; }

    /// Inline: runs the request now.
    Done run(const localize::Stage2Request& request, std::uint64_t tick) const;

    /// Worker: a run that finished since the last call, if any.
    std::optional<Done> takeFinished();
    /// Worker: true when the worker can take a run.
    bool idle();
    /// Worker: hands the request to the worker (call only when idle()).
    void startOnWorker(localize::Stage2Request request, std::uint64_t tick);
    /// Stops the worker thread (shutdown); a run in progress finishes first.
    void stopWorker();

    /// Lock-step overlap: starts the request on the job threads.
    std::future<Done> launch(localize::Stage2Request request, std::uint64_t tick) const;
    /// Lock-step overlap: stage 1 of `frame` on a copy of `localizer`, and the
    /// stage 2 it calls for (in `trackedPlace` when given, see
    /// Localizer::stage2Place), started for tick `tick`.
    std::unique_ptr<Speculation> speculate(const localize::Localizer& localizer, const Frame& frame,
                                           std::uint64_t tick,
                                           std::optional<std::size_t> trackedPlace) const;

private:
    Done execute(const localize::Stage2Request& request, std::uint64_t generation,
                 std::uint64_t tick) const;
    void workerLoop(std::stop_token stop);

    Mode mode_;
    bool budgeted_;
    std::uint64_t generation_ = 0;

    // The worker: one job at a time; the loop never blocks on it.
    struct Job {
        localize::Stage2Request request;
        std::uint64_t generation = 0;
        std::uint64_t tick = 0;
    };
    std::mutex mutex_;
    std::condition_variable_any wake_;
    std::unique_ptr<Job> job_;      ///< guarded by mutex_
    std::unique_ptr<Done> result_;  ///< guarded by mutex_
    bool workerBusy_ = false;       ///< guarded by mutex_
    std::jthread worker_;

    /// Lock-step overlap: the two threads that run stage 2.
    std::unique_ptr<JobThreads> lockStepJobs_;
};

}  // namespace camploc::daemon
