#include <cmath>
#include <stdexcept>

#include <camploc/daemon/fixed_rate_loop.h>

namespace camploc::daemon {

FixedRateLoop::FixedRateLoop(hal::Clock& clock, double rateHz) : clock_(clock) {
    if (!(rateHz > 0.0 && rateHz <= 1000.0)) {
        throw std::invalid_argument("loop rate must be in (0, 1000] Hz");
    }
    periodNs_ = static_cast<MonotonicNs>(std::llround(1e9 / rateHz));
}

void FixedRateLoop::run(const Tick& tick, std::uint64_t maxTicks) {
    MonotonicNs deadline = clock_.nowNs();
    std::uint64_t ran = 0;
    while (!stop_.load() && (maxTicks == 0 || ran < maxTicks)) {
        clock_.sleepUntil(deadline);
        if (stop_.load()) {
            break;
        }
        tick(deadline);
        ++ran;
        ticks_.fetch_add(1);
        deadline += periodNs_;
        const MonotonicNs now = clock_.nowNs();
        if (now > deadline) {
            // Overran: skip the periods that are already over, keep the phase.
            const MonotonicNs late = now - deadline;
            const auto skip = static_cast<std::uint64_t>(late / periodNs_) + 1;
            misses_.fetch_add(1);
            skipped_.fetch_add(skip);
            deadline += static_cast<MonotonicNs>(skip) * periodNs_;
        }
    }
}

LoopStats FixedRateLoop::stats() const {
    return LoopStats{ticks_.load(), misses_.load(), skipped_.load()};
}

}  // namespace camploc::daemon
