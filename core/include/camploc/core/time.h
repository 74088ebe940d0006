// Time conventions shared by every module.
//
// All capture and loop times are nanoseconds on CLOCK_MONOTONIC, held in a
// signed 64-bit integer whose name ends in "Ns". Wall-clock time appears only
// in logs and file headers. The clock itself is owned by hal/ and injected;
// localize/ only ever receives times as values.
#pragma once

#include <cstdint>

namespace camploc {

/// Nanoseconds on CLOCK_MONOTONIC (or on a simulated clock in lock-step replay).
using MonotonicNs = std::int64_t;

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;
inline constexpr std::int64_t kNsPerMillisecond = 1'000'000;

constexpr double nsToSeconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
constexpr std::int64_t secondsToNs(double s) { return static_cast<std::int64_t>(s * 1e9); }

}  // namespace camploc
