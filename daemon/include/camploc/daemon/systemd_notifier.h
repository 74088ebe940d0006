// systemd integration: readiness, watchdog and status through sd_notify(3).
//
// Outside systemd (no NOTIFY_SOCKET) every call is a cheap no-op. The
// watchdog is fed only by the loop, and only while ticks make progress: a
// stalled loop stops feeding it and systemd restarts the service.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

#include <camploc/core/result.h>
#include <camploc/core/time.h>

namespace camploc::daemon {

class SystemdNotifier {
public:
    /// Reads NOTIFY_SOCKET and WATCHDOG_USEC (sd_watchdog_enabled) once.
    SystemdNotifier();

    bool enabled() const { return enabled_; }
    /// The watchdog interval systemd asked for, 0 when there is none.
    MonotonicNs watchdogIntervalNs() const { return watchdogNs_; }

    /// READY=1 with a STATUS line: call once the map is loaded, the camera
    /// streams and CAN is up.
    Status ready(std::string_view status);
    /// STATUS=<text>.
    Status status(std::string_view text);
    /// WATCHDOG=1, rate-limited to half the watchdog interval; `nowNs` is the
    /// caller's monotonic time. Returns true when a ping was sent.
    bool feedWatchdog(MonotonicNs nowNs);
    /// RELOADING=1 / READY=1 around a reload, STOPPING=1 at shutdown.
    Status reloading();
    Status stopping();

    /// Pings sent so far; safe to read from another thread (tests watch it).
    std::uint64_t watchdogPings() const { return pings_.load(); }

private:
    Status send(const std::string& message);

    bool enabled_ = false;
    MonotonicNs watchdogNs_ = 0;
    MonotonicNs lastPingNs_ = 0;
    std::atomic<std::uint64_t> pings_{0};
};

}  // namespace camploc::daemon
