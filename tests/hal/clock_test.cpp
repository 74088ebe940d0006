#include <gtest/gtest.h>

#include <camploc/hal/clock.h>

namespace camploc::hal {
namespace {

TEST(Clock, SystemClockIsMonotonicAndSleepsToAnAbsoluteDeadline) {
    SystemClock clock;
    const MonotonicNs t0 = clock.nowNs();
    clock.sleepUntil(t0 + 2 * kNsPerMillisecond);
    const MonotonicNs t1 = clock.nowNs();
    EXPECT_GE(t1, t0 + 2 * kNsPerMillisecond) << "sleepUntil must not return before the deadline";
    clock.sleepUntil(t0);  // in the past: returns at once
    EXPECT_GE(clock.nowNs(), t1);
}

TEST(Clock, SimulatedClockJumpsToDeadlinesAndNeverGoesBack) {
    SimulatedClock clock(1000);
    EXPECT_EQ(clock.nowNs(), 1000);
    clock.sleepUntil(5000);
    EXPECT_EQ(clock.nowNs(), 5000);
    clock.sleepUntil(3000);
    EXPECT_EQ(clock.nowNs(), 5000) << "sleeping to a past deadline must not move time back";
    clock.advance(250);
    EXPECT_EQ(clock.nowNs(), 5250);
}

}  // namespace
}  // namespace camploc::hal
