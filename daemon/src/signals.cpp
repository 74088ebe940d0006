#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include <pthread.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <camploc/daemon/signals.h>

namespace camploc::daemon {

SignalEvents::SignalEvents() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) {
        throw std::runtime_error("cannot block SIGTERM/SIGINT/SIGHUP");
    }
    fd_ = ::signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
    if (fd_ < 0) {
        throw std::runtime_error(std::string("signalfd failed: ") + std::strerror(errno));
    }
}

SignalEvents::~SignalEvents() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

SignalEvents::SignalEvents(SignalEvents&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

std::optional<SignalEvent> SignalEvents::poll() {
    signalfd_siginfo info{};
    while (true) {
        const ssize_t n = ::read(fd_, &info, sizeof(info));
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n != static_cast<ssize_t>(sizeof(info))) {
            return std::nullopt;
        }
        break;
    }
    return info.ssi_signo == SIGHUP ? SignalEvent::kReload : SignalEvent::kTerminate;
}

}  // namespace camploc::daemon
