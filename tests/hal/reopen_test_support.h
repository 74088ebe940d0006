// What the V4L2 and libcamera reopen tests share: a fixture that collects
// the log and owns the simulated clock, and the helpers that drive next()
// while the reopener thread works.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <latch>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include <camploc/core/log.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/clock.h>

namespace camploc::hal::reopen_test {

/// Whether next() said a reopen attempt has started or is still running.
inline bool attemptRunning(const Result<Frame>& f) {
    return !f.ok() && (f.error().message.find("in progress") != std::string::npos ||
                       f.error().message.find("started") != std::string::npos);
}

/// Calls next(0) while `keepGoing` says so, giving the reopener time between
/// calls; bounded, so a reopener that never answers fails the test instead of
/// hanging it.
inline Result<Frame> nextWhile(FrameSource& src,
                               const std::function<bool(const Result<Frame>&)>& keepGoing) {
    for (int i = 0; i < 20'000; ++i) {
        Result<Frame> f = src.next(0);
        if (!keepGoing(f)) {
            return f;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "the reopener did not finish its attempt after 20000 calls of next()";
    return fail(ErrorCode::kUnavailable, "gave up");
}

/// Whether a log line containing `text` was written.
inline bool logged(const MemoryLogSink& sink, const std::string& text) {
    for (const MemoryLogSink::Entry& e : sink.entries()) {
        if (e.message.find(text) != std::string::npos) {
            return true;
        }
    }
    return false;
}

/// Reads status() and streamInfo() in a loop on a thread of its own (as a
/// daemon's status reporter does) until finish(), checking that the counters
/// never go backwards as it sees them and that the stream stays `widthPx`
/// wide. The constructor returns once the first read is done.
class StatusReader {
public:
    StatusReader(const FrameSource& src, int widthPx)
        : thread_([this, &src, widthPx] { run(src, widthPx); }) {
        firstRead_.wait();
    }
    ~StatusReader() { (void)finish(); }
    StatusReader(const StatusReader&) = delete;
    StatusReader& operator=(const StatusReader&) = delete;

    /// Stops the reader; whether every read was consistent.
    bool finish() {
        done_ = true;
        if (thread_.joinable()) {
            thread_.join();
        }
        return consistent_;
    }

private:
    void run(const FrameSource& src, int widthPx) {
        FrameSourceStatus last;
        bool first = true;
        while (!done_) {
            const FrameSourceStatus st = src.status();
            const StreamInfo info = src.streamInfo();
            consistent_ = consistent_ && st.framesDelivered >= last.framesDelivered &&
                          st.reopenCount >= last.reopenCount && info.widthPx == widthPx;
            last = st;
            if (first) {
                firstRead_.count_down();
                first = false;
            }
        }
    }

    std::atomic<bool> done_{false};
    std::latch firstRead_{1};
    bool consistent_ = true;  ///< the reader's until it is joined
    // Last: started once everything it uses is constructed.
    std::thread thread_;
};

/// Collects the log in sink_ for the test's duration; clock_ paces the
/// sources' backoff.
class ReopenTest : public ::testing::Test {
protected:
    void SetUp() override { previous_ = setLogSink(sink_); }
    void TearDown() override { setLogSink(previous_); }

    std::shared_ptr<MemoryLogSink> sink_ = std::make_shared<MemoryLogSink>();
    std::shared_ptr<LogSink> previous_;
    SimulatedClock clock_;
};

}  // namespace camploc::hal::reopen_test
