// A fixed set of long-lived threads that run submitted jobs in submission
// order, each job's result delivered through a std::future.
//
// Written here rather than taken from a library: std::async starts a new
// thread per call, and lock-step replay with stage-2 workers started one per
// frame; camplocd's resident memory grew by about 60 MB over 100,000 such
// frames (docs/soak.md, 20 December) while the same jobs inline or on one
// long-lived thread stayed flat. TBB (already linked through OpenCV) has
// arenas, but OpenCV runs its own parallel loops on TBB inside these jobs,
// and a second scheduler layer over them is more than two queued jobs need.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace camploc::daemon {

class JobThreads {
public:
    explicit JobThreads(std::size_t threads) {
        for (std::size_t i = 0; i < threads; ++i) {
            threads_.emplace_back([this] { loop(); });
        }
    }
    /// Runs the jobs still queued, then joins the threads.
    ~JobThreads() {
        {
            std::lock_guard lock(mutex_);
            closing_ = true;
        }
        wake_.notify_all();
        threads_.clear();  // joins
    }
    JobThreads(const JobThreads&) = delete;
    JobThreads& operator=(const JobThreads&) = delete;

    template <typename F>
    std::future<std::invoke_result_t<F>> submit(F f) {
        // std::function needs a copyable callable; the task is move-only.
        auto task = std::make_shared<std::packaged_task<std::invoke_result_t<F>()>>(std::move(f));
        std::future<std::invoke_result_t<F>> out = task->get_future();
        {
            std::lock_guard lock(mutex_);
            queue_.emplace_back([task] { (*task)(); });
        }
        wake_.notify_one();
        return out;
    }

private:
    void loop() {
        for (;;) {
            std::function<void()> job;
            {
                std::unique_lock lock(mutex_);
                wake_.wait(lock, [this] { return closing_ || !queue_.empty(); });
                if (queue_.empty()) {
                    return;  // closing, nothing left
                }
                job = std::move(queue_.front());
                queue_.pop_front();
            }
            job();
        }
    }

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<std::function<void()>> queue_;  ///< guarded by mutex_
    bool closing_ = false;                     ///< guarded by mutex_
    std::vector<std::jthread> threads_;        ///< last: joined before the rest goes
};

}  // namespace camploc::daemon
