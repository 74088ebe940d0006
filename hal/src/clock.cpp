#include <camploc/hal/clock.h>

#include <cerrno>
#include <ctime>

namespace camploc::hal {

MonotonicNs SystemClock::nowNs() const {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<MonotonicNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void SystemClock::sleepUntil(MonotonicNs deadlineNs) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadlineNs / kNsPerSecond);
    ts.tv_nsec = static_cast<long>(deadlineNs % kNsPerSecond);
    // Absolute deadline: a signal that interrupts the sleep just resumes it.
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
}

void SimulatedClock::sleepUntil(MonotonicNs deadlineNs) {
    MonotonicNs now = nowNs_.load();
    while (now < deadlineNs && !nowNs_.compare_exchange_weak(now, deadlineNs)) {
    }
}

}  // namespace camploc::hal
