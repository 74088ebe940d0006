#include <fmt/format.h>

#include <camploc/daemon/can_fault_log.h>

namespace camploc::daemon {

void CanFaultLog::update(const hal::CanBusStatus& now, MonotonicNs steadyNs, const Logger& log) {
    const hal::CanBusStatus before = seen_ ? last_ : hal::CanBusStatus{};
    if (!seen_) {
        droppedLogged_ = now.txDropped;
    }
    seen_ = true;
    last_ = now;

    if (now.linkDownCount > before.linkDownCount || (before.linkUp && !now.linkUp)) {
        downSinceNs_ = steadyNs;
        failedAtDown_ = before.txFailed;
        log.warning(
            "CAN {}: link down (down {} times since start); frames are not sent until "
            "it is back",
            interface_, now.linkDownCount);
    }
    if (!before.linkUp && now.linkUp) {
        log.notice("CAN {}: link up again after {:.1f} s, {} frames not sent meanwhile", interface_,
                   nsToSeconds(steadyNs - downSinceNs_), now.txFailed - failedAtDown_);
    }

    if (now.state != before.state) {
        const auto counters = [&] {
            return now.errorCountersKnown ? fmt::format(" (TX errors {}, RX errors {})",
                                                        now.txErrorCounter, now.rxErrorCounter)
                                          : std::string();
        };
        if (now.state == hal::CanBusState::kErrorActive) {
            log.notice("CAN {}: controller back to error-active{}", interface_, counters());
        } else {
            log.warning("CAN {}: controller {} (error-passive {}x, bus-off {}x since start){}",
                        interface_, hal::toString(now.state), now.errorPassiveCount,
                        now.busOffCount, counters());
        }
    }
    if (now.restartedCount > before.restartedCount) {
        log.notice("CAN {}: controller restarted after bus-off ({} restarts since start)",
                   interface_, now.restartedCount);
    }

    if (now.txDropped > droppedLogged_ &&
        (droppedLoggedNs_ == 0 || steadyNs - droppedLoggedNs_ >= repeatNs_)) {
        log.warning("CAN {}: transmit queue full, {} frames dropped (newest wins; {} since start)",
                    interface_, now.txDropped - droppedLogged_, now.txDropped);
        droppedLogged_ = now.txDropped;
        droppedLoggedNs_ = steadyNs;
    }
}

std::string CanFaultLog::summary() const {
    const hal::CanBusStatus& s = last_;
    if (!seen_ || (s.txDropped == 0 && s.txFailed == 0 && s.linkDownCount == 0 &&
                   s.errorPassiveCount == 0 && s.busOffCount == 0)) {
        return {};
    }
    std::string out =
        fmt::format("CAN {}: {}, {} dropped, {} failed", interface_,
                    s.linkUp ? hal::toString(s.state) : "link down", s.txDropped, s.txFailed);
    if (s.linkDownCount != 0) {
        out += fmt::format(", link down {}x", s.linkDownCount);
    }
    if (s.errorPassiveCount != 0 || s.busOffCount != 0) {
        out += fmt::format(", error-passive {}x, bus-off {}x", s.errorPassiveCount, s.busOffCount);
    }
    return out;
}

}  // namespace camploc::daemon
