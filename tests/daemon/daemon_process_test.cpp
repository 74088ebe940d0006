// camplocd as a process, and the run loop's systemd behaviour: sd_notify
// messages on a test NOTIFY_SOCKET, SIGTERM (final status frame, exit 0),
// SIGHUP with a good and with a corrupt map, and the watchdog that stops
// being fed while the loop stalls. Timeouts here are generous upper bounds
// for "it happened", never timing figures.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <camploc/can/can_protocol.h>
#include <camploc/daemon/daemon_runner.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/memory_bus.h>

#include "daemon_fixture.h"

namespace camploc::daemon {
namespace {

using namespace std::chrono_literals;
using testing::fixture;

/// An AF_UNIX datagram socket standing in for systemd's notification socket.
/// A thread receives continuously, as systemd does: a full socket queue
/// would block the daemon's sd_notify.
class NotifySocket {
public:
    explicit NotifySocket(const std::string& name)
        : path_("/tmp/camploc-" + name + "-" + std::to_string(::getpid()) + ".sock") {
        ::unlink(path_.c_str());
        fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strncpy(a.sun_path, path_.c_str(), sizeof(a.sun_path) - 1);
        if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
            throw std::runtime_error("cannot bind " + path_);
        }
        reader_ = std::jthread([this](std::stop_token stop) {
            char buf[4096];
            while (!stop.stop_requested()) {
                const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
                if (n <= 0) {
                    std::this_thread::sleep_for(2ms);
                    continue;
                }
                std::lock_guard lock(mutex_);
                all_.emplace_back(buf, static_cast<std::size_t>(n));
            }
        });
    }
    ~NotifySocket() {
        reader_.request_stop();
        reader_.join();
        ::close(fd_);
        ::unlink(path_.c_str());
    }
    const std::string& path() const { return path_; }
    /// Messages received since the last drain().
    std::vector<std::string> drain() {
        std::lock_guard lock(mutex_);
        std::vector<std::string> out(all_.begin() + static_cast<long>(seen_), all_.end());
        seen_ = all_.size();
        return out;
    }
    /// Waits until a message containing `text` arrives (after the ones seen)
    /// and marks the messages up to it seen; later ones stay for the next
    /// wait (a failed reload's READY=1 can come in the same poll as its
    /// RELOADING=1).
    bool waitFor(const std::string& text, std::chrono::seconds timeout) {
        const auto end = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < end) {
            {
                std::lock_guard lock(mutex_);
                for (; seen_ < all_.size(); ++seen_) {
                    if (all_[seen_].find(text) != std::string::npos) {
                        ++seen_;
                        return true;
                    }
                }
            }
            std::this_thread::sleep_for(10ms);
        }
        return false;
    }
    std::vector<std::string> all() {
        std::lock_guard lock(mutex_);
        return all_;
    }

private:
    std::string path_;
    int fd_ = -1;
    std::mutex mutex_;
    std::vector<std::string> all_;  ///< guarded by mutex_
    std::size_t seen_ = 0;          ///< guarded by mutex_
    std::jthread reader_;
};

int countContaining(const std::vector<std::string>& messages, const std::string& text) {
    int n = 0;
    for (const std::string& m : messages) {
        n += m.find(text) != std::string::npos ? 1 : 0;
    }
    return n;
}

std::string readAll(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The messages of one PGN in a candump log, decoded; lines that are not
/// frames of that PGN, or do not decode, are skipped.
template <typename Message, typename Decode>
std::vector<Message> decodeFrames(const std::string& log, std::uint32_t pgn, Decode decode) {
    std::vector<Message> out;
    std::istringstream in(log);
    std::string line;
    while (std::getline(in, line)) {
        Result<hal::CandumpRecord> r = hal::parseCandumpLine(line);
        if (r && can::parseJ1939Id(r->frame.id).pgn == pgn) {
            if (Result<Message> m = decode(r->frame)) {
                out.push_back(*m);
            }
        }
    }
    return out;
}

std::vector<can::Heartbeat> heartbeats(const std::string& log) {
    return decodeFrames<can::Heartbeat>(log, can::kPgnHeartbeat, can::decodeHeartbeat);
}

std::vector<can::LocalizationStatus> statuses(const std::string& log) {
    return decodeFrames<can::LocalizationStatus>(log, can::kPgnLocalizationStatus,
                                                 can::decodeLocalizationStatus);
}

/// Place ids of the LocalizationStatus frames in a log.
std::vector<std::optional<int>> statusPlaces(const std::string& log) {
    std::vector<std::optional<int>> out;
    for (const can::LocalizationStatus& s : statuses(log)) {
        out.push_back(s.placeId);
    }
    return out;
}

/// LocalizationStatus frames of a log that carry an inlier count (stage 2 fixes).
int statusesWithInliers(const std::string& log) {
    const std::vector<can::LocalizationStatus> all = statuses(log);
    return static_cast<int>(std::count_if(all.begin(), all.end(),
                                          [](const auto& s) { return s.inlierCount.has_value(); }));
}

/// A camplocd child process replaying the fixture drive in real time, looped.
class Camplocd {
public:
    Camplocd(const std::string& name, const NotifySocket& notify)
        : dir_(fixture().dir / ("proc-" + name)) {
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
        std::filesystem::copy_file(fixture().map, dir_ / "site.map");
        std::ofstream(dir_ / "camplocd.yaml") << "loop: {rate_hz: 10}\n"
                                                 "map: site.map\n"
                                                 "camera:\n"
                                                 "  driver: recording\n"
                                                 "  recording: {path: '"
                                              << fixture().drive.string()
                                              << "', mode: realtime, loop: true}\n"
                                                 "can:\n"
                                                 "  transport: candump\n"
                                                 "  log: {output: can.log}\n"
                                                 "localizer: {stage2: false}\n";
        const std::string config = (dir_ / "camplocd.yaml").string();
        pid_ = ::fork();
        if (pid_ == 0) {
            ::setenv("NOTIFY_SOCKET", notify.path().c_str(), 1);
            ::setenv("WATCHDOG_USEC", "400000", 1);
            ::unsetenv("WATCHDOG_PID");
            const std::string err = (dir_ / "stderr.txt").string();
            const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            ::dup2(fd, 2);
            ::execl(CAMPLOCD_PATH, CAMPLOCD_PATH, "-c", config.c_str(), nullptr);
            ::_exit(127);
        }
    }
    ~Camplocd() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    void signal(int sig) { ::kill(pid_, sig); }
    /// Exit status after waiting at most `timeout`; -1 when still running.
    int waitExit(std::chrono::seconds timeout) {
        const auto end = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < end) {
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            }
            std::this_thread::sleep_for(10ms);
        }
        return -1;
    }
    std::string canLog() const { return readAll(dir_ / "can.log"); }
    std::string stderrText() const { return readAll(dir_ / "stderr.txt"); }
    const std::filesystem::path& dir() const { return dir_; }

private:
    std::filesystem::path dir_;
    pid_t pid_ = -1;
};

/// Polls every 250 ms: most predicates decode the whole CAN log, which under
/// ASan costs a good share of a core and would starve the daemon under test
/// if polled faster.
template <typename Pred>
bool eventually(Pred pred, std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) {
            return true;
        }
        std::this_thread::sleep_for(250ms);
    }
    return pred();
}

TEST(Camplocd, NotifiesSystemdAndStopsCleanlyOnSigterm) {
    fixture();
    NotifySocket notify("notify");
    Camplocd d("sigterm", notify);
    ASSERT_TRUE(notify.waitFor("READY=1", 60s)) << d.stderrText();
    ASSERT_TRUE(notify.waitFor("WATCHDOG=1", 30s)) << "the loop feeds the watchdog";
    ASSERT_TRUE(notify.waitFor("STATUS=", 30s));
    ASSERT_TRUE(eventually([&] { return heartbeats(d.canLog()).size() >= 2; }, 30s))
        << "heartbeats at 1 Hz";
    d.signal(SIGTERM);
    EXPECT_EQ(d.waitExit(10s), 0) << "SIGTERM: exit 0 (the bound is a generous timeout)\n"
                                  << d.stderrText();
    // The daemon has exited, so STOPPING=1 is sent: wait for the reader to
    // receive it, however loaded the machine.
    EXPECT_TRUE(notify.waitFor("STOPPING=1", 30s)) << "STOPPING=1 at shutdown";
    const std::vector<can::Heartbeat> hb = heartbeats(d.canLog());
    ASSERT_FALSE(hb.empty());
    EXPECT_EQ(hb.back().state, can::DaemonState::kStopping)
        << "the last status frame says the daemon stopped";
    bool statusLine = false;
    for (const std::string& m : notify.all()) {
        statusLine = statusLine || (m.find("STATUS=") != std::string::npos &&
                                    m.find("frames/s") != std::string::npos &&
                                    m.find("p99") != std::string::npos);
    }
    EXPECT_TRUE(statusLine) << "STATUS= carries state, place, rate and latency p99";
}

TEST(Camplocd, SighupSwapsAGoodMapAndKeepsTheOldOneOnACorruptMapOrABadGoal) {
    fixture();
    NotifySocket notify("sighup");
    Camplocd d("sighup", notify);
    ASSERT_TRUE(notify.waitFor("READY=1", 60s)) << d.stderrText();
    ASSERT_TRUE(eventually([&] { return heartbeats(d.canLog()).size() >= 2; }, 30s));

    // A good map: reloaded and swapped.
    d.signal(SIGHUP);
    ASSERT_TRUE(notify.waitFor("RELOADING=1", 30s));
    ASSERT_TRUE(notify.waitFor("READY=1", 60s));
    ASSERT_TRUE(
        eventually([&] { return d.stderrText().find("swapped in") != std::string::npos; }, 30s))
        << d.stderrText();
    const std::size_t goodHeartbeats = heartbeats(d.canLog()).size();
    ASSERT_TRUE(
        eventually([&] { return heartbeats(d.canLog()).size() >= goodHeartbeats + 2; }, 30s));
    EXPECT_EQ(heartbeats(d.canLog()).back().state, can::DaemonState::kRunning);

    // A corrupt map: the old one stays, the error is on CAN and in the log.
    {
        std::ofstream corrupt(d.dir() / "site.map", std::ios::binary | std::ios::trunc);
        corrupt << "CAMPLMAP but not really a map";
    }
    d.signal(SIGHUP);
    ASSERT_TRUE(notify.waitFor("RELOADING=1", 30s));
    ASSERT_TRUE(notify.waitFor("READY=1", 60s));
    ASSERT_TRUE(eventually(
        [&] {
            const std::vector<can::Heartbeat> hb = heartbeats(d.canLog());
            return !hb.empty() && hb.back().state == can::DaemonState::kDegraded;
        },
        30s))
        << "the failed reload is reported on CAN (heartbeat state degraded)";
    EXPECT_NE(d.stderrText().find("reload failed, keeping the current map"), std::string::npos)
        << d.stderrText();
    const std::size_t before = statusPlaces(d.canLog()).size();
    ASSERT_TRUE(eventually([&] { return statusPlaces(d.canLog()).size() >= before + 20; }, 30s));
    const std::vector<std::optional<int>> places = statusPlaces(d.canLog());
    int withPlace = 0;
    for (std::size_t i = before; i < places.size(); ++i) {
        withPlace += places[i].has_value() ? 1 : 0;
    }
    EXPECT_GT(withPlace, 0) << "the old map keeps localizing after the failed reload";

    // A good map again, but the file now names a guidance goal that map's
    // site lacks: the next start would fail, so the reload is refused too.
    std::filesystem::copy_file(fixture().map, d.dir() / "site.map",
                               std::filesystem::copy_options::overwrite_existing);
    std::ofstream(d.dir() / "camplocd.yaml", std::ios::app) << "guidance: {goal: bakery}\n";
    d.signal(SIGHUP);
    ASSERT_TRUE(notify.waitFor("RELOADING=1", 30s));
    ASSERT_TRUE(notify.waitFor("READY=1", 60s));
    ASSERT_TRUE(eventually(
        [&] {
            return d.stderrText().find(
                       "guidance.goal: site sample-camp has no place tagged "
                       "'bakery'") != std::string::npos;
        },
        30s))
        << "the reload names the bad goal: " << d.stderrText();
    d.signal(SIGTERM);
    EXPECT_EQ(d.waitExit(10s), 0) << d.stderrText();
}

TEST(Camplocd, SighupAppliesTheLocalizerSettingsAndNamesTheSectionsNeedingARestart) {
    fixture();
    NotifySocket notify("sighup-settings");
    Camplocd d("sighup-settings", notify);
    ASSERT_TRUE(notify.waitFor("READY=1", 60s)) << d.stderrText();
    ASSERT_TRUE(eventually([&] { return heartbeats(d.canLog()).size() >= 2; }, 30s));

    // The snow-patio map (stage 1 is sure of its one place, and the place has
    // a geometric model), stage 2 switched on, and a new loop rate.
    std::filesystem::copy_file(fixture().patioMap, d.dir() / "patio.map");
    std::string text = readAll(d.dir() / "camplocd.yaml");
    const auto replace = [&text](const std::string& from, const std::string& to) {
        const std::size_t at = text.find(from);
        ASSERT_NE(at, std::string::npos) << "the test's configuration has '" << from << "'";
        text.replace(at, from.size(), to);
    };
    replace("map: site.map", "map: patio.map");
    replace("localizer: {stage2: false}", "localizer: {stage2: true}");
    replace("loop: {rate_hz: 10}", "loop: {rate_hz: 5}");
    std::ofstream(d.dir() / "camplocd.yaml", std::ios::trunc) << text;
    d.signal(SIGHUP);
    ASSERT_TRUE(notify.waitFor("RELOADING=1", 30s));
    ASSERT_TRUE(notify.waitFor("READY=1", 60s));
    ASSERT_TRUE(eventually(
        [&] { return d.stderrText().find("with the file's localizer") != std::string::npos; }, 30s))
        << d.stderrText();
    EXPECT_NE(d.stderrText().find("reload: loop changed in"), std::string::npos)
        << "expected the loop section named as taking effect at the next start:\n"
        << d.stderrText();
    EXPECT_EQ(countContaining({d.stderrText()}, "reload: localizer changed"), 0)
        << "the localizer section applies while running";
    // Stage 2 was off at start; only the reloaded setting can make it run:
    // a LocalizationStatus with an inlier count (a geometric fix) comes once
    // the looped drive passes the patio.
    ASSERT_TRUE(eventually([&] { return statusesWithInliers(d.canLog()) > 0; }, 180s))
        << "expected geometric fixes after the reload switched stage 2 on; camplocd said:\n"
        << d.stderrText();
    d.signal(SIGTERM);
    EXPECT_EQ(d.waitExit(10s), 0) << d.stderrText();
    const std::string err = d.stderrText();
    const std::size_t at = err.find(", stage 2 p50");
    ASSERT_NE(at, std::string::npos) << err;
    const std::size_t n = err.find("(n ", at);
    ASSERT_NE(n, std::string::npos) << err;
    EXPECT_GT(std::stoi(err.substr(n + 3)), 0)
        << "expected stage 2 runs after the reload switched it on: " << err.substr(at, 80);
}

TEST(Camplocd, ACanLogOnAFullDiskKeepsItLocalizingAndExits74WithTheCount) {
    const std::filesystem::path dir = fixture().dir / "proc-disk-full";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    // /dev/full: every write of the log fails with ENOSPC.
    std::ofstream(dir / "camplocd.yaml") << "map: '" << fixture().map.string()
                                         << "'\n"
                                            "camera:\n"
                                            "  driver: recording\n"
                                            "  recording: {path: '"
                                         << fixture().drive.string()
                                         << "', mode: lockstep}\n"
                                            "can:\n"
                                            "  transport: candump\n"
                                            "  log: {output: /dev/full}\n"
                                            "localizer: {stage2: false}\n";
    const std::string command =
        fmt::format("'{}' -c '{}' --max-ticks 40 2>'{}'", CAMPLOCD_PATH,
                    (dir / "camplocd.yaml").string(), (dir / "stderr.txt").string());
    const int rc = std::system(command.c_str());
    const std::string err = readAll(dir / "stderr.txt");
    ASSERT_TRUE(WIFEXITED(rc)) << err;
    EXPECT_EQ(WEXITSTATUS(rc), 74) << "expected exit 74 (CAN log lines lost); camplocd said:\n"
                                   << err;
    EXPECT_NE(err.find("stopped after 40 ticks (tick limit)"), std::string::npos)
        << "expected all 40 ticks to run with the log failing:\n"
        << err;
    std::size_t failures = 0;
    for (std::size_t at = err.find("CAN log: /dev/full: write failed: No space left on device");
         at != std::string::npos;
         at = err.find("CAN log: /dev/full: write failed: No space left on device", at + 1)) {
        ++failures;
    }
    EXPECT_EQ(failures, 1u) << "expected the failure logged once in 8 s of recording:\n" << err;
    EXPECT_NE(err.find("lines were not written in this run"), std::string::npos) << err;
}

/// A frame source (test-only) that hands out synthetic frames until told to
/// stall, then blocks in next() until released: a stuck camera driver.
class StallingSource final : public hal::FrameSource {
public:
    explicit StallingSource(hal::Clock& clock) : clock_(clock) {}
    std::string_view driver() const override { return "stalling"; }
    Status start() override { return {}; }
    Result<Frame> next(MonotonicNs) override {
        std::unique_lock lock(mutex_);
        if (stall_) {
            blocked_ = true;
            cv_.notify_all();
            cv_.wait(lock, [this] { return !stall_; });
            blocked_ = false;
        }
        Frame f;
        f.image = cv::Mat(240, 640, CV_8UC3, cv::Scalar(200, 200, 200 - (seq_ % 50)));
        f.captureNs = clock_.nowNs();
        f.sequence = seq_++;
        return f;
    }
    void stop() override {}
    hal::FrameSourceStatus status() const override {
        hal::FrameSourceStatus s;
        s.state = hal::SourceState::kStreaming;
        return s;
    }
    hal::StreamInfo streamInfo() const override { return {}; }

    void setStall(bool on) {
        std::lock_guard lock(mutex_);
        stall_ = on;
        cv_.notify_all();
    }
    bool waitBlocked(std::chrono::seconds timeout) {
        std::unique_lock lock(mutex_);
        return cv_.wait_for(lock, timeout, [this] { return blocked_; });
    }

private:
    hal::Clock& clock_;
    std::mutex mutex_;
    std::condition_variable cv_;
    bool stall_ = false;
    bool blocked_ = false;
    std::uint64_t seq_ = 0;
};

TEST(DaemonRunner, WatchdogIsNotFedWhileTheLoopStalls) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    NotifySocket notify("watchdog");
    ::setenv("NOTIFY_SOCKET", notify.path().c_str(), 1);
    ::setenv("WATCHDOG_USEC", "200000", 1);  // pings at most every 100 ms
    ::unsetenv("WATCHDOG_PID");
    SystemdNotifier notifier;  // sd_notify reads NOTIFY_SOCKET at every call
    ASSERT_TRUE(notifier.enabled());
    ASSERT_EQ(notifier.watchdogIntervalNs(), 200 * kNsPerMillisecond);

    hal::SystemClock clock;
    StallingSource camera(clock);
    hal::MemoryBus bus("mem0", 1 << 16);
    DaemonConfig config;
    config.loop.rateHz = 30;
    config.localizer.stage2 = false;
    DaemonRunner runner(config, *map, camera, bus, clock, notifier, nullptr, RunOptions{});
    std::thread loop([&] { (void)runner.run(); });

    EXPECT_TRUE(notify.waitFor("READY=1", 30s));
    EXPECT_TRUE(notify.waitFor("WATCHDOG=1", 30s)) << "a running loop feeds the watchdog";
    camera.setStall(true);
    ASSERT_TRUE(camera.waitBlocked(30s));
    // Counted where they are sent, not where they are received: a ping sent
    // just before the loop blocked may still be on its way through the
    // socket. The loop thread sends every ping and is now blocked in the
    // camera (waitBlocked synchronises with it), so the count cannot change
    // until the stall ends.
    const std::uint64_t beforeStall = notifier.watchdogPings();
    // Several watchdog intervals (200 ms) with the loop stuck in the camera;
    // on a slow machine fewer, which changes nothing above.
    std::this_thread::sleep_for(1s);
    EXPECT_EQ(notifier.watchdogPings(), beforeStall)
        << "no watchdog ping while the loop is stalled";
    camera.setStall(false);
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (notifier.watchdogPings() == beforeStall && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(10ms);
    }
    EXPECT_GT(notifier.watchdogPings(), beforeStall) << "pings resume with the loop";
    runner.requestStop();
    loop.join();
    EXPECT_GE(notifier.watchdogPings(), 2u);
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
}

/// A lock-step frame source (test-only) that moves the clock 100 ms per
/// frame, fails with the device lost for frames [lostFrom, lostTo) as a
/// reopening driver does (kLost, a message that changes every time), and
/// ends after `total` frames.
class FlakyLockStepSource final : public hal::FrameSource {
public:
    FlakyLockStepSource(hal::SimulatedClock& clock, int total, int lostFrom, int lostTo)
        : clock_(clock), total_(total), lostFrom_(lostFrom), lostTo_(lostTo) {}
    std::string_view driver() const override { return "flaky"; }
    Status start() override { return {}; }
    Result<Frame> next(MonotonicNs) override {
        if (i_ >= total_) {
            state_ = hal::SourceState::kEnded;
            return fail(ErrorCode::kUnavailable, "end of the frames");
        }
        clock_.advance(100 * kNsPerMillisecond);
        const int i = i_++;
        if (i >= lostFrom_ && i < lostTo_) {
            state_ = hal::SourceState::kLost;
            return fail(ErrorCode::kDeviceLost,
                        fmt::format("/dev/video9 is gone; next reopen in {} ms", 700 - i % 7));
        }
        state_ = hal::SourceState::kStreaming;
        Frame f;
        f.image = cv::Mat(240, 640, CV_8UC3, cv::Scalar(200, 200, 200 - (i % 50)));
        f.captureNs = clock_.nowNs();
        f.sequence = static_cast<std::uint64_t>(i);
        return f;
    }
    void stop() override {}
    hal::FrameSourceStatus status() const override {
        hal::FrameSourceStatus s;
        s.state = state_;
        return s;
    }
    hal::StreamInfo streamInfo() const override { return {}; }

private:
    hal::SimulatedClock& clock_;
    int total_;
    int lostFrom_;
    int lostTo_;
    int i_ = 0;
    hal::SourceState state_ = hal::SourceState::kStreaming;
};

TEST(DaemonRunner, ALostCameraLogsTheFirstFailureACountPerMinuteAndTheRecovery) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    // 10 frames, then the camera lost for 1300 ticks (130 s at 10 Hz on the
    // lock-step clock), then 10 frames again.
    hal::SimulatedClock clock(kNsPerSecond);
    FlakyLockStepSource camera(clock, 1320, 10, 1310);
    hal::MemoryBus bus("mem0", 1 << 20);
    SystemdNotifier notifier;
    DaemonConfig config;
    config.localizer.stage2 = false;
    RunOptions options;
    options.lockStepClock = &clock;
    auto sink = std::make_shared<MemoryLogSink>();
    const std::shared_ptr<LogSink> previous = setLogSink(sink);
    {
        DaemonRunner runner(config, *map, camera, bus, clock, notifier, nullptr, options);
        const RunSummary summary = runner.run();
        EXPECT_TRUE(summary.endOfRecording);
    }
    setLogSink(previous);
    std::vector<std::string> lines;
    for (const MemoryLogSink::Entry& e : sink->entries()) {
        if (e.message.rfind("camera: ", 0) == 0) {
            lines.push_back(e.message);
        }
    }
    std::string all;
    for (const std::string& l : lines) {
        all += "  " + l + "\n";
    }
    // The first failure at once, a count at 60 s and 120 s, the recovery.
    ASSERT_EQ(lines.size(), 4u) << "expected 4 camera lines for 1300 failed ticks, got:\n" << all;
    EXPECT_EQ(lines[0], "camera: /dev/video9 is gone; next reopen in 697 ms") << all;
    EXPECT_NE(lines[1].find("camera: 600 more frames missed in the last 60 s (latest: "),
              std::string::npos)
        << all;
    EXPECT_NE(lines[2].find("camera: 600 more frames missed in the last 60 s"), std::string::npos)
        << all;
    EXPECT_EQ(lines[3], "camera: back after 130 s, 1300 frames missed") << all;
}

}  // namespace
}  // namespace camploc::daemon
