// JobThreads (daemon/src/job_threads.h): lock-step replay's stage-2 threads.
#include "job_threads.h"

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace camploc::daemon {
namespace {

TEST(JobThreads, RunsEveryJobOnAFixedSetOfThreadsAndDeliversItsResult) {
    JobThreads threads(2);
    std::mutex m;
    std::set<std::thread::id> seen;
    std::vector<std::future<int>> results;
    for (int i = 0; i < 200; ++i) {
        results.push_back(threads.submit([i, &m, &seen] {
            std::lock_guard lock(m);
            seen.insert(std::this_thread::get_id());
            return i * i;
        }));
    }
    for (int i = 0; i < 200; ++i) {
        EXPECT_EQ(results[i].get(), i * i) << "job " << i << "'s own result";
    }
    EXPECT_LE(seen.size(), 2u) << "200 jobs on at most the 2 threads, never a thread per job";
    EXPECT_EQ(seen.count(std::this_thread::get_id()), 0u) << "never on the caller's thread";
}

TEST(JobThreads, OneThreadRunsJobsInSubmissionOrder) {
    JobThreads threads(1);
    std::vector<int> order;  // only the one job thread writes it
    std::vector<std::future<void>> done;
    for (int i = 0; i < 50; ++i) {
        done.push_back(threads.submit([i, &order] { order.push_back(i); }));
    }
    for (auto& d : done) {
        d.get();
    }
    ASSERT_EQ(order.size(), 50u);
    for (int i = 0; i < 50; ++i) {
        EXPECT_EQ(order[i], i) << "expected submission order";
    }
}

TEST(JobThreads, DestructionRunsTheJobsStillQueued) {
    std::atomic<int> ran = 0;
    {
        JobThreads threads(1);
        threads.submit([] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); });
        for (int i = 0; i < 10; ++i) {
            threads.submit([&ran] { ++ran; });
        }
    }
    EXPECT_EQ(ran.load(), 10) << "queued jobs run before the threads are joined";
}

TEST(JobThreads, AJobsExceptionReachesItsFuture) {
    JobThreads threads(1);
    std::future<int> f =
        threads.submit([]() -> int { throw std::runtime_error("stage 2 failed"); });
    EXPECT_THROW(f.get(), std::runtime_error);
    EXPECT_EQ(threads.submit([] { return 7; }).get(), 7) << "the thread survives a throwing job";
}

}  // namespace
}  // namespace camploc::daemon
