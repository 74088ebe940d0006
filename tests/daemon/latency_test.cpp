#include <gtest/gtest.h>

#include <camploc/daemon/latency.h>

namespace camploc::daemon {
namespace {

TEST(LatencyHistogram, QuantilesFallInTheRightBucket) {
    LatencyHistogram h;
    for (int i = 1; i <= 100; ++i) {
        h.record(static_cast<std::int64_t>(i) * 1'000'000);  // 1..100 ms
    }
    EXPECT_EQ(h.count(), 100u);
    EXPECT_EQ(h.maxNs(), 100'000'000);
    EXPECT_NEAR(h.meanNs(), 50.5e6, 1.0);
    // Buckets are 10^(1/8) wide: the reported quantile is the bucket's upper
    // edge, at most 1.34x the true value and never below it.
    const double p50 = static_cast<double>(h.quantileNs(0.5));
    EXPECT_GE(p50, 50e6) << "p50 of 1..100 ms is 50 ms";
    EXPECT_LE(p50, 50e6 * 1.34);
    const double p99 = static_cast<double>(h.quantileNs(0.99));
    EXPECT_GE(p99, 99e6);
    EXPECT_LE(p99, 100e6) << "a quantile is capped at the maximum seen";
}

TEST(LatencyHistogram, EmptyAndExtremeValues) {
    LatencyHistogram h;
    EXPECT_EQ(h.quantileNs(0.99), 0);
    h.record(-5);                 // clock went backwards: counted as 0
    h.record(1);                  // below the first bucket
    h.record(1'000'000'000'000);  // 1000 s: beyond the last bucket
    EXPECT_EQ(h.count(), 3u);
    EXPECT_LE(h.quantileNs(0.0), 10'000) << "the smallest samples are in the 10 us bucket";
    EXPECT_EQ(h.quantileNs(1.0), 1'000'000'000'000);
}

}  // namespace
}  // namespace camploc::daemon
