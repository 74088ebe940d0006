// SIGTERM, SIGINT and SIGHUP as readable events (signalfd), so the loop sees
// them at a tick boundary instead of in an async handler.
#pragma once

#include <csignal>
#include <optional>

namespace camploc::daemon {

enum class SignalEvent { kTerminate, kReload };

/// Blocks SIGTERM, SIGINT and SIGHUP in the calling thread (call before
/// starting other threads so they inherit the mask) and owns a non-blocking
/// signalfd for them. Move-only; restores nothing on destruction (the process
/// is ending).
class SignalEvents {
public:
    SignalEvents();
    ~SignalEvents();
    SignalEvents(SignalEvents&& other) noexcept;
    SignalEvents& operator=(SignalEvents&&) = delete;
    SignalEvents(const SignalEvents&) = delete;
    SignalEvents& operator=(const SignalEvents&) = delete;

    /// The next pending event, if any; never blocks.
    std::optional<SignalEvent> poll();
    int fd() const { return fd_; }

private:
    int fd_ = -1;
};

}  // namespace camploc::daemon
