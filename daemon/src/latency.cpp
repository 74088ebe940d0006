#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <camploc/daemon/latency.h>

namespace camploc::daemon {

namespace {
constexpr double kFirstUpperNs = 10'000.0;   // 10 us
constexpr double kStep = 1.333521432163324;  // 10^(1/8)
}  // namespace

std::int64_t LatencyHistogram::bucketUpperNs(int bucket) {
    return static_cast<std::int64_t>(std::llround(kFirstUpperNs * std::pow(kStep, bucket)));
}

void LatencyHistogram::record(std::int64_t durationNs) {
    durationNs = std::max<std::int64_t>(durationNs, 0);
    int b = 0;
    if (durationNs > kFirstUpperNs) {
        b = static_cast<int>(std::ceil(std::log(durationNs / kFirstUpperNs) / std::log(kStep)));
        // Guard the rounding at exact bucket edges.
        while (b > 0 && bucketUpperNs(b - 1) >= durationNs) {
            --b;
        }
        b = std::min(b, kBuckets - 1);
    }
    ++buckets_[static_cast<std::size_t>(b)];
    ++count_;
    sumNs_ += durationNs;
    maxNs_ = std::max(maxNs_, durationNs);
}

std::int64_t LatencyHistogram::quantileNs(double q) const {
    if (count_ == 0) {
        return 0;
    }
    q = std::clamp(q, 0.0, 1.0);
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
        seen += buckets_[static_cast<std::size_t>(b)];
        if (seen >= std::max<std::uint64_t>(rank, 1)) {
            // The last bucket is open-ended: its only honest bound is the maximum.
            return b == kBuckets - 1 ? maxNs_ : std::min(bucketUpperNs(b), maxNs_);
        }
    }
    return maxNs_;
}

std::string LatencyHistogram::summary() const {
    return fmt::format("p50 {:.1f} ms p99 {:.1f} ms max {:.1f} ms (n {})", quantileNs(0.5) * 1e-6,
                       quantileNs(0.99) * 1e-6, maxNs_ * 1e-6, count_);
}

}  // namespace camploc::daemon
