// Watches the CAN transport's status from tick to tick and logs its faults
// as they start and end: the link going down and coming back (with the
// frames that could not be sent meanwhile), the controller's state
// (error-warning, error-passive, bus-off, and the return to error-active or a
// restart), and a full transmit queue (frames dropped, newest wins). The
// counts themselves go out on CAN (Heartbeat BusState, CanDiagnostics); this
// is the journal's side. A saturated bus drops frames every tick, so that
// warning is repeated at most once per interval, with the count meanwhile.
#pragma once

#include <cstdint>
#include <string>

#include <camploc/core/log.h>
#include <camploc/core/time.h>
#include <camploc/hal/can_bus.h>

namespace camploc::daemon {

class CanFaultLog {
public:
    /// `repeatNs`: the least time between two transmit-queue warnings.
    explicit CanFaultLog(std::string interface, MonotonicNs repeatNs = 10 * kNsPerSecond)
        : interface_(std::move(interface)), repeatNs_(repeatNs) {}

    /// Compares `now` with the status of the last call and logs what changed.
    /// `steadyNs` is CLOCK_MONOTONIC (the outage's length is measured on it).
    void update(const hal::CanBusStatus& now, MonotonicNs steadyNs, const Logger& log);
    /// "" when the transport never had a fault; else a short summary for the
    /// status line, e.g. "CAN can0: 12 dropped, 30 failed, link down 1x".
    std::string summary() const;

private:
    std::string interface_;
    MonotonicNs repeatNs_;
    hal::CanBusStatus last_;
    bool seen_ = false;
    MonotonicNs downSinceNs_ = 0;
    std::uint64_t failedAtDown_ = 0;
    std::uint64_t droppedLogged_ = 0;
    MonotonicNs droppedLoggedNs_ = 0;
};

}  // namespace camploc::daemon
