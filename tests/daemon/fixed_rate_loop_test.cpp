#include <vector>

#include <gtest/gtest.h>

#include <camploc/daemon/fixed_rate_loop.h>

namespace camploc::daemon {
namespace {

TEST(FixedRateLoop, TicksAtAbsoluteDeadlines) {
    hal::SimulatedClock clock(1'000);
    FixedRateLoop loop(clock, 10.0);
    std::vector<MonotonicNs> deadlines;
    std::vector<MonotonicNs> nows;
    loop.run(
        [&](MonotonicNs d) {
            deadlines.push_back(d);
            nows.push_back(clock.nowNs());
            clock.advance(30 * kNsPerMillisecond);  // work takes 30 ms of the 100 ms period
        },
        5);
    ASSERT_EQ(deadlines.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(deadlines[i], 1'000 + static_cast<MonotonicNs>(i) * 100 * kNsPerMillisecond)
            << "tick " << i << " must be due exactly start + i * period (no drift)";
        EXPECT_EQ(nows[i], deadlines[i]) << "the loop wakes at the deadline";
    }
    EXPECT_EQ(loop.stats().deadlineMisses, 0u);
}

TEST(FixedRateLoop, OverrunsAreCountedAndSkippedNotBurst) {
    hal::SimulatedClock clock(0);
    FixedRateLoop loop(clock, 10.0);
    std::vector<MonotonicNs> deadlines;
    loop.run(
        [&](MonotonicNs d) {
            deadlines.push_back(d);
            // Tick 1 takes 250 ms: deadlines 200 and 300 ms pass while it runs.
            clock.advance((deadlines.size() == 2 ? 250 : 10) * kNsPerMillisecond);
        },
        4);
    ASSERT_EQ(deadlines.size(), 4u);
    EXPECT_EQ(deadlines[0], 0);
    EXPECT_EQ(deadlines[1], 100 * kNsPerMillisecond);
    EXPECT_EQ(deadlines[2], 400 * kNsPerMillisecond)
        << "after an overrun the next tick is the first deadline still ahead, in phase";
    EXPECT_EQ(deadlines[3], 500 * kNsPerMillisecond);
    EXPECT_EQ(loop.stats().deadlineMisses, 1u);
    EXPECT_EQ(loop.stats().skippedTicks, 2u);
}

TEST(FixedRateLoop, StopEndsTheLoopFromATick) {
    hal::SimulatedClock clock(0);
    FixedRateLoop loop(clock, 30.0);
    int ticks = 0;
    loop.run([&](MonotonicNs) {
        if (++ticks == 3) {
            loop.stop();
        }
    });
    EXPECT_EQ(ticks, 3);
    EXPECT_THROW(FixedRateLoop(clock, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace camploc::daemon
