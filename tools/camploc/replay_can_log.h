// camplocd's CAN output read back from a candump log, for `camploc replay
// report`: its estimates (LocalizationStatus with the SitePosition and
// SiteHeading of the same publication) and heartbeats.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

#include <camploc/replay/report.h>

namespace camploc::tools {

struct ReplayCanLog {
    std::vector<replay::Estimate> estimates;
    std::vector<replay::HeartbeatSample> heartbeats;
    std::size_t lines = 0;
    std::size_t badLines = 0;  ///< not candump lines (the first is reported on stderr)
    std::size_t badCrc = 0;    ///< camploc frames that failed to decode
};

/// Reads a candump log written by camplocd. The publisher sends SitePosition,
/// SiteHeading and LocalizationStatus of one estimate in that order with the
/// same counter: a LocalizationStatus takes the SitePosition and SiteHeading
/// sent just before it (at most kPublicationGapNs earlier) whose counter
/// equals its own. A lock-step log stamps all three with one time; a real-
/// time log (SocketCAN, or the candump transport on a real clock) stamps
/// each frame as it is sent, microseconds apart. Throws std::runtime_error
/// when the file cannot be opened.
ReplayCanLog decodeReplayCanLog(const std::filesystem::path& path);

/// Longest time between the first and the last frame of one publication.
inline constexpr MonotonicNs kPublicationGapNs = 20'000'000;

}  // namespace camploc::tools
