#include <time.h>

#include <camploc/daemon/stage2_scheduler.h>

#include "job_threads.h"

namespace camploc::daemon {

MonotonicNs steadyNowNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<MonotonicNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

Stage2Scheduler::Stage2Scheduler(Mode mode, bool budgeted) : mode_(mode), budgeted_(budgeted) {
    if (mode_ == Mode::kWorker) {
        worker_ = std::jthread([this](std::stop_token stop) { workerLoop(stop); });
    }
    if (mode_ == Mode::kLockStepOverlap) {
        // Lock-step keeps at most two jobs in flight: two long-lived threads.
        lockStepJobs_ = std::make_unique<JobThreads>(2);
    }
}

Stage2Scheduler::~Stage2Scheduler() {
    lockStepJobs_.reset();  // runs what is queued, joins its threads
    stopWorker();
}

Stage2Scheduler::Done Stage2Scheduler::execute(const localize::Stage2Request& request,
                                               std::uint64_t generation, std::uint64_t tick) const {
    Done d;
    d.generation = generation;
    d.tick = tick;
    d.outcome = localize::runStage2(
        request,
        budgeted_ ? std::function<MonotonicNs()>(steadyNowNs) : std::function<MonotonicNs()>(),
        steadyNowNs);
    return d;
}

Stage2Scheduler::Done Stage2Scheduler::run(const localize::Stage2Request& request,
                                           std::uint64_t tick) const {
    return execute(request, generation_, tick);
}

std::optional<Stage2Scheduler::Done> Stage2Scheduler::takeFinished() {
    if (!worker_.joinable()) {
        return std::nullopt;
    }
    std::lock_guard lock(mutex_);
    if (!result_) {
        return std::nullopt;
    }
    std::optional<Done> out = std::move(*result_);
    result_.reset();
    return out;
}

bool Stage2Scheduler::idle() {
    if (!worker_.joinable()) {
        return false;
    }
    std::lock_guard lock(mutex_);
    return !workerBusy_;
}

void Stage2Scheduler::startOnWorker(localize::Stage2Request request, std::uint64_t tick) {
    std::lock_guard lock(mutex_);
    job_ = std::make_unique<Job>(Job{std::move(request), generation_, tick});
    workerBusy_ = true;
    wake_.notify_one();
}

void Stage2Scheduler::stopWorker() {
    if (worker_.joinable()) {
        worker_.request_stop();
        wake_.notify_all();
        worker_.join();
    }
}

void Stage2Scheduler::workerLoop(std::stop_token stop) {
    std::unique_lock lock(mutex_);
    while (!stop.stop_requested()) {
        wake_.wait(lock, stop, [this] { return job_ != nullptr; });
        if (stop.stop_requested()) {
            break;
        }
        std::unique_ptr<Job> job = std::move(job_);
        lock.unlock();
        Done d = execute(job->request, job->generation, job->tick);
        job.reset();  // drops the map reference outside the lock
        lock.lock();
        result_ = std::make_unique<Done>(std::move(d));
        workerBusy_ = false;
    }
}

std::future<Stage2Scheduler::Done> Stage2Scheduler::launch(localize::Stage2Request request,
                                                           std::uint64_t tick) const {
    return lockStepJobs_->submit([this, request = std::move(request), generation = generation_,
                                  tick]() { return execute(request, generation, tick); });
}

std::unique_ptr<Stage2Scheduler::Speculation> Stage2Scheduler::speculate(
    const localize::Localizer& localizer, const Frame& frame, std::uint64_t tick,
    std::optional<std::size_t> trackedPlace) const {
    auto spec = std::make_unique<Speculation>();
    spec->localizer = std::make_unique<localize::Localizer>(localizer);
    spec->generation = generation_;
    const MonotonicNs t0 = steadyNowNs();
    spec->belief = spec->localizer->observe(frame.image);
    spec->stage1Ns = steadyNowNs() - t0;
    if (spec->belief) {
        spec->stage2Place = spec->localizer->stage2Place(spec->belief.value(), trackedPlace);
    }
    if (spec->stage2Place) {
        spec->stage2 = launch(spec->localizer->stage2Request(*spec->stage2Place, frame), tick);
    }
    return spec;
}

}  // namespace camploc::daemon
