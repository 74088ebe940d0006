#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <camploc/daemon/systemd_notifier.h>

namespace camploc::daemon {
namespace {

// A datagram socket standing in for systemd's notification socket.
class NotifySocket {
public:
    NotifySocket() {
        path_ = std::filesystem::temp_directory_path() /
                ("camploc-notify-" + std::to_string(::getpid()));
        std::filesystem::remove(path_);
        fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        sockaddr_un addr{};
        addr.sun_family = AF_UNIX;
        std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path_.c_str());
        if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
            ADD_FAILURE() << "cannot bind " << path_;
        }
    }
    ~NotifySocket() {
        ::close(fd_);
        std::filesystem::remove(path_);
    }
    std::string path() const { return path_.string(); }
    std::vector<std::string> messages() {
        std::vector<std::string> out;
        char buf[4096];
        ssize_t n;
        while ((n = ::recv(fd_, buf, sizeof(buf), 0)) > 0) {
            out.emplace_back(buf, static_cast<std::size_t>(n));
        }
        return out;
    }

private:
    std::filesystem::path path_;
    int fd_ = -1;
};

TEST(SystemdNotifier, NoSocketMeansNoOp) {
    ::unsetenv("NOTIFY_SOCKET");
    SystemdNotifier n;
    EXPECT_FALSE(n.enabled());
    EXPECT_TRUE(n.ready("x").ok());
    EXPECT_FALSE(n.feedWatchdog(0));
}

TEST(SystemdNotifier, SendsReadyStatusAndRateLimitedWatchdog) {
    NotifySocket socket;
    ::setenv("NOTIFY_SOCKET", socket.path().c_str(), 1);
    ::setenv("WATCHDOG_USEC", "2000000", 1);
    ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
    SystemdNotifier n;
    ASSERT_TRUE(n.enabled());
    EXPECT_EQ(n.watchdogIntervalNs(), 2'000'000'000);
    ASSERT_TRUE(n.ready("tracking fuel-station 10.0 Hz").ok());
    ASSERT_TRUE(n.status("lost").ok());
    EXPECT_TRUE(n.feedWatchdog(10'000'000'000));
    EXPECT_FALSE(n.feedWatchdog(10'500'000'000)) << "pings are at most every half interval";
    EXPECT_TRUE(n.feedWatchdog(11'000'000'000));
    ASSERT_TRUE(n.stopping().ok());
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    const std::vector<std::string> got = socket.messages();
    const std::vector<std::string> want = {"READY=1\nSTATUS=tracking fuel-station 10.0 Hz",
                                           "STATUS=lost", "WATCHDOG=1", "WATCHDOG=1", "STOPPING=1"};
    EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace camploc::daemon
