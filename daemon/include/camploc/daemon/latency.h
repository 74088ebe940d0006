// Latency statistics for the loop's stages: a fixed-size histogram with
// log-spaced buckets, so recording a sample never allocates (real-time path)
// and percentiles cost a scan of 64 buckets.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace camploc::daemon {

/// Histogram of durations from 10 us to ~100 s, 8 buckets per decade.
class LatencyHistogram {
public:
    static constexpr int kBuckets = 64;

    void record(std::int64_t durationNs);
    std::uint64_t count() const { return count_; }
    std::int64_t maxNs() const { return maxNs_; }
    double meanNs() const { return count_ ? static_cast<double>(sumNs_) / count_ : 0.0; }
    /// Upper edge of the bucket holding the q-quantile (q in [0, 1]), so the
    /// true quantile is at most this (and at least the bucket's lower edge,
    /// 1/1.33 of it). 0 when empty.
    std::int64_t quantileNs(double q) const;
    void reset() { *this = LatencyHistogram(); }
    /// "p50 3.2 ms p99 7.5 ms max 9.1 ms (n 1200)".
    std::string summary() const;

    static std::int64_t bucketUpperNs(int bucket);

private:
    std::array<std::uint64_t, kBuckets> buckets_{};
    std::uint64_t count_ = 0;
    std::int64_t sumNs_ = 0;
    std::int64_t maxNs_ = 0;
};

}  // namespace camploc::daemon
