// Runs independent work items on a few threads, for the offline builders
// (descriptors and mixtures of the topological model, SIFT of the geometric
// model, rendering a survey).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <camploc/core/result.h>

namespace camploc {

/// Called after each finished item with the items done so far and in total;
/// calls are serialised (never two at once), in no particular thread.
using ItemDoneFn = std::function<void(std::size_t done, std::size_t total)>;

/// Runs fn(i) for i in [0, count) on `threads` threads (the calling thread is
/// one of them; at most `count`). Each index is handled by exactly one call,
/// so writing results to slot i is deterministic whatever the thread count.
/// The first failing item stops the others from taking new items and its
/// error is returned. Hand-written rather than cv::parallel_for_ or
/// std::for_each(std::execution::par) because neither stops early on an
/// error nor reports progress from one place; the loop must not throw
/// (exceptions from fn are the caller's to turn into a Status).
template <typename Fn>
Status parallelFor(std::size_t count, int threads, Fn fn, const ItemDoneFn& onDone = {}) {
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> done{0};
    std::atomic<bool> failed{false};
    std::mutex mutex;
    Status firstError;
    const auto worker = [&] {
        while (!failed.load()) {
            const std::size_t i = next.fetch_add(1);
            if (i >= count) {
                return;
            }
            Status s = fn(i);
            if (!s) {
                std::lock_guard lock(mutex);
                if (!failed.exchange(true)) {
                    firstError = s;
                }
                return;
            }
            const std::size_t d = done.fetch_add(1) + 1;
            if (onDone) {
                std::lock_guard lock(mutex);
                onDone(d, count);
            }
        }
    };
    const int n =
        std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(count, 1))));
    std::vector<std::thread> pool;
    for (int t = 1; t < n; ++t) {
        pool.emplace_back(worker);
    }
    worker();
    for (std::thread& t : pool) {
        t.join();
    }
    return firstError;
}

}  // namespace camploc
