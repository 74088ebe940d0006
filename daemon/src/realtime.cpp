#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <camploc/daemon/realtime.h>

namespace camploc::daemon {

RealtimeReport applySchedulingSettings(const RealtimeConfig& config) {
    RealtimeReport r;
    if (config.fifoPriority > 0) {
        sched_param p{};
        p.sched_priority = config.fifoPriority;
        const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
        if (e == 0) {
            r.applied.push_back(fmt::format("SCHED_FIFO priority {}", config.fifoPriority));
        } else {
            r.refused.push_back(
                fmt::format("SCHED_FIFO priority {}: {}", config.fifoPriority, std::strerror(e)));
        }
    }
    if (!config.cpus.empty()) {
        cpu_set_t set;
        CPU_ZERO(&set);
        std::string list;
        for (int c : config.cpus) {
            CPU_SET(c, &set);
            list += (list.empty() ? "" : ",") + std::to_string(c);
        }
        const int e = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
        if (e == 0) {
            r.applied.push_back("CPU affinity " + list);
        } else {
            r.refused.push_back(fmt::format("CPU affinity {}: {}", list, std::strerror(e)));
        }
    }
    return r;
}

RealtimeReport applyMemoryLock(const RealtimeConfig& config) {
    RealtimeReport r;
    if (config.lockMemory) {
        if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
            r.applied.push_back("mlockall");
        } else {
            r.refused.push_back(
                fmt::format("mlockall: {} (raise LimitMEMLOCK)", std::strerror(errno)));
        }
    }
    return r;
}

}  // namespace camploc::daemon
