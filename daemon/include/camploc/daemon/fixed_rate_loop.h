// The daemon's heartbeat: a loop at a fixed rate with absolute deadlines.
//
// Tick k is due at start + k * period on the injected clock. The loop sleeps
// until each deadline (SystemClock: clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC), so jitter does not accumulate. A tick that ends after the
// next deadline is a deadline miss; the missed ticks are skipped (never run in
// a burst to catch up) and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>

#include <camploc/core/time.h>
#include <camploc/hal/clock.h>

namespace camploc::daemon {

struct LoopStats {
    std::uint64_t ticks = 0;
    std::uint64_t deadlineMisses = 0;  ///< ticks that overran into the next period
    std::uint64_t skippedTicks = 0;    ///< periods skipped because of overruns
};

class FixedRateLoop {
public:
    /// Tick callback: receives the tick's deadline (its scheduled time).
    using Tick = std::function<void(MonotonicNs deadlineNs)>;

    /// The clock is borrowed and must outlive the loop. rateHz in (0, 1000].
    FixedRateLoop(hal::Clock& clock, double rateHz);

    /// Runs ticks until stop() is called (from a tick or another thread) or
    /// maxTicks have run (0 = no limit).
    void run(const Tick& tick, std::uint64_t maxTicks = 0);
    void stop() { stop_.store(true); }
    bool stopping() const { return stop_.load(); }

    MonotonicNs periodNs() const { return periodNs_; }
    LoopStats stats() const;

private:
    hal::Clock& clock_;
    MonotonicNs periodNs_;
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> ticks_{0};
    std::atomic<std::uint64_t> misses_{0};
    std::atomic<std::uint64_t> skipped_{0};
};

}  // namespace camploc::daemon
