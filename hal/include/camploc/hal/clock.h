// The clock, injected into everything that waits or stamps time.
//
// SystemClock reads CLOCK_MONOTONIC and sleeps with clock_nanosleep(
// TIMER_ABSTIME), so a fixed-rate loop keeps absolute deadlines. SimulatedClock
// jumps to each deadline at once, which makes lock-step replay deterministic.
#pragma once

#include <atomic>

#include <camploc/core/time.h>

namespace camploc::hal {

class Clock {
public:
    virtual ~Clock() = default;
    /// Current time, nanoseconds on this clock's monotonic timeline.
    virtual MonotonicNs nowNs() const = 0;
    /// Blocks until nowNs() >= deadlineNs (returns at once if already past).
    virtual void sleepUntil(MonotonicNs deadlineNs) = 0;
};

class SystemClock final : public Clock {
public:
    MonotonicNs nowNs() const override;
    void sleepUntil(MonotonicNs deadlineNs) override;
};

/// A clock that only moves when told to, or when someone sleeps on it.
class SimulatedClock final : public Clock {
public:
    explicit SimulatedClock(MonotonicNs startNs = 0) : nowNs_(startNs) {}
    MonotonicNs nowNs() const override { return nowNs_.load(); }
    void sleepUntil(MonotonicNs deadlineNs) override;
    void advance(MonotonicNs deltaNs) { nowNs_.fetch_add(deltaNs); }
    void set(MonotonicNs ns) { nowNs_.store(ns); }

private:
    std::atomic<MonotonicNs> nowNs_;
};

}  // namespace camploc::hal
