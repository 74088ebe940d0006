#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>
#include <systemd/sd-daemon.h>

#include <camploc/daemon/systemd_notifier.h>

namespace camploc::daemon {

SystemdNotifier::SystemdNotifier() {
    const char* socket = std::getenv("NOTIFY_SOCKET");
    enabled_ = socket != nullptr && socket[0] != '\0';
    std::uint64_t usec = 0;
    if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) {
        watchdogNs_ = static_cast<MonotonicNs>(usec) * 1000;
    }
}

Status SystemdNotifier::send(const std::string& message) {
    if (!enabled_) {
        return {};
    }
    const int r = sd_notify(0, message.c_str());
    if (r < 0) {
        return fail(ErrorCode::kIo, fmt::format("sd_notify(\"{}\") failed: {}",
                                                message.substr(0, 40), std::strerror(-r)));
    }
    return {};
}

Status SystemdNotifier::ready(std::string_view status) {
    return send(fmt::format("READY=1\nSTATUS={}", status));
}

Status SystemdNotifier::status(std::string_view text) {
    return send(fmt::format("STATUS={}", text));
}

bool SystemdNotifier::feedWatchdog(MonotonicNs nowNs) {
    if (!enabled_ || watchdogNs_ == 0) {
        return false;
    }
    if (pings_ > 0 && nowNs - lastPingNs_ < watchdogNs_ / 2) {
        return false;
    }
    if (!send("WATCHDOG=1").ok()) {
        return false;
    }
    lastPingNs_ = nowNs;
    ++pings_;
    return true;
}

Status SystemdNotifier::reloading() {
    return send("RELOADING=1");
}

Status SystemdNotifier::stopping() {
    return send("STOPPING=1");
}

}  // namespace camploc::daemon
