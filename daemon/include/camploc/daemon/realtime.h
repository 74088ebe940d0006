// Optional real-time settings: SCHED_FIFO priority, CPU affinity and
// mlockall. Each is attempted when configured; when the kernel refuses (EPERM
// under a service without the right limits) the refusal is reported and the
// daemon carries on.
#pragma once

#include <string>
#include <vector>

namespace camploc::daemon {

struct RealtimeConfig {
    int fifoPriority = 0;     ///< 1..99 for SCHED_FIFO, 0 = leave the scheduler alone
    std::vector<int> cpus;    ///< CPU affinity, empty = leave it alone
    bool lockMemory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) after the map is loaded
};

/// What was applied and what was refused, one line each, for the log.
struct RealtimeReport {
    std::vector<std::string> applied;
    std::vector<std::string> refused;
};

/// Applies the scheduler and affinity settings to the calling thread.
RealtimeReport applySchedulingSettings(const RealtimeConfig& config);
/// Applies mlockall when configured (call after the map is loaded).
RealtimeReport applyMemoryLock(const RealtimeConfig& config);

}  // namespace camploc::daemon
