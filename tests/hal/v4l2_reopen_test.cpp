// The V4L2 driver's loss handling without a device: the opener seam
// (hal/src/camera/v4l2_source.h) hands the source fake captures that go away,
// block in their open or teardown, or fail, on the test's command. The
// teardown of a lost capture and the reopen attempts run on the source's
// reopener thread, so next() must come back while they are blocked. The
// assertions are on order and state, never on elapsed time.
#include <atomic>
#include <chrono>
#include <functional>
#include <latch>
#include <memory>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/core/log.h>
#include <camploc/hal/camera.h>

#include "reopen_test_support.h"
#include "v4l2_source.h"

namespace camploc::hal {
namespace {

using reopen_test::attemptRunning;
using reopen_test::logged;
using reopen_test::nextWhile;
using ::testing::HasSubstr;

constexpr int kWidthPx = 8;
constexpr int kHeightPx = 4;

/// What the fake captures share with the test.
struct FakeDevice {
    std::atomic<bool> gone{false};  ///< every capture reports the device lost
    std::atomic<int> live{0};       ///< captures not yet destroyed
    std::atomic<int> opens{0};      ///< opener calls
};

/// A streaming capture of 8x4 YUYV mid-grey frames, one new frame per
/// dequeue. `onClose` runs in its destructor (the STREAMOFF/close of a real
/// device), on whichever thread destroys it.
class FakeCapture final : public detail::V4l2Capture {
public:
    FakeCapture(FakeDevice& device, std::function<void()> onClose = {})
        : device_(device), onClose_(std::move(onClose)), data_(kWidthPx * kHeightPx * 2, 128) {
        ++device_.live;
    }
    ~FakeCapture() override {
        if (onClose_) {
            onClose_();
        }
        --device_.live;
    }
    Result<bool> waitReadable(int /*timeoutMs*/) override {
        if (device_.gone) {
            return fail(ErrorCode::kDeviceLost, "fake: VIDIOC_DQBUF: No such device");
        }
        return true;
    }
    Result<std::optional<detail::DequeuedBuffer>> dequeueNewest() override {
        detail::DequeuedBuffer b;
        b.index = 0;
        b.data = data_;
        b.sequence = sequence_++;
        return std::optional<detail::DequeuedBuffer>(b);
    }
    Status requeue(std::uint32_t /*index*/) override { return {}; }

private:
    FakeDevice& device_;
    std::function<void()> onClose_;
    std::vector<std::uint8_t> data_;
    std::uint32_t sequence_ = 0;
};

detail::V4l2Opened opened(std::unique_ptr<detail::V4l2Capture> capture) {
    detail::V4l2Opened o;
    o.capture = std::move(capture);
    o.format.fourcc = V4L2_PIX_FMT_YUYV;
    o.format.widthPx = kWidthPx;
    o.format.heightPx = kHeightPx;
    o.format.bytesPerLine = kWidthPx * 2;
    o.format.sizeImage = kWidthPx * kHeightPx * 2;
    o.format.frameRateHz = 30.0;
    o.path = "/dev/video-fake";
    o.deviceFormat = "YUYV 8x4 @ 30 Hz, 1 buffers (fake, fake)";
    return o;
}

CameraConfig fakeConfig(std::int64_t initialMs = 100, std::int64_t maxMs = 400) {
    CameraConfig c;
    c.driver = "v4l2";
    c.widthPx = kWidthPx;
    c.heightPx = kHeightPx;
    c.v4l2.device = "/dev/video-fake";
    c.v4l2.reopenInitialMs = initialMs;
    c.v4l2.reopenMaxMs = maxMs;
    return c;
}

class V4l2Reopener : public reopen_test::ReopenTest {
protected:
    /// Starts a source on `opener` and takes one frame from it.
    std::unique_ptr<FrameSource> startStreaming(const CameraConfig& config,
                                                detail::V4l2Opener opener) {
        std::unique_ptr<FrameSource> src =
            detail::makeV4l2Source(config, clock_, std::move(opener));
        Status s = src->start();
        EXPECT_TRUE(s.ok()) << s.error().message;
        Result<Frame> f = src->next(0);
        EXPECT_TRUE(f.ok()) << "a streaming fake gives a frame: " << f.error().message;
        return src;
    }

    /// Makes the device go away and checks that next() reports the loss.
    void loseCamera(FrameSource& src) {
        device_.gone = true;
        Result<Frame> f = src.next(0);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message, HasSubstr("camera lost: fake: VIDIOC_DQBUF"));
        EXPECT_EQ(src.status().state, SourceState::kLost);
    }

    FakeDevice device_;
};

TEST_F(V4l2Reopener, NextReturnsDeviceLostWhileTheOpenIsBlocked) {
    std::latch entered(1);
    std::latch release(1);
    std::atomic<bool> openReturned{false};
    std::atomic<std::thread::id> openThread{};
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        if (++device_.opens == 1) {
            return opened(std::make_unique<FakeCapture>(device_));
        }
        openThread = std::this_thread::get_id();
        entered.count_down();
        release.wait();  // a device whose open hangs
        openReturned = true;
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(), opener);
    loseCamera(*src);

    Result<Frame> early = src->next(0);
    ASSERT_FALSE(early.ok());
    EXPECT_THAT(early.error().message, HasSubstr("next reopen in 100 ms"))
        << "no attempt before the first backoff has passed";
    EXPECT_EQ(device_.opens, 1) << "no attempt before the backoff";

    clock_.advance(100 * kNsPerMillisecond);
    device_.gone = false;
    Result<Frame> kicked = src->next(0);
    ASSERT_FALSE(kicked.ok());
    EXPECT_EQ(kicked.error().code, ErrorCode::kDeviceLost);
    EXPECT_THAT(kicked.error().message, HasSubstr("reopen attempt 1 started"));
    entered.wait();  // the open now hangs on the reopener thread
    for (int i = 0; i < 5; ++i) {
        Result<Frame> f = src->next(0);
        ASSERT_FALSE(f.ok()) << "no frame while the open hangs";
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message, HasSubstr("reopen attempt 1 in progress"));
        EXPECT_EQ(src->status().state, SourceState::kReopening);
    }
    EXPECT_FALSE(openReturned) << "next() came back while the open was still blocked";
    EXPECT_NE(openThread.load(), std::this_thread::get_id())
        << "the reopen attempt runs on the reopener thread, not the caller's";

    release.count_down();
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << "the stream comes back once the open succeeds: "
                           << back.error().message;
    EXPECT_EQ(back->image.cols, kWidthPx);
    EXPECT_EQ(back->image.rows, kHeightPx);
    const FrameSourceStatus st = src->status();
    EXPECT_EQ(st.state, SourceState::kStreaming);
    EXPECT_EQ(st.reopenCount, 1u);
    EXPECT_EQ(st.framesDelivered, 2u);
    EXPECT_EQ(device_.opens, 2);
    EXPECT_TRUE(logged(*sink_, "v4l2:/dev/video-fake: camera back after 1 reopen attempt(s)"));
    src->stop();
    EXPECT_EQ(device_.live, 0) << "stop() closes the capture";
}

TEST_F(V4l2Reopener, TheLostCaptureIsClosedOffTheCallersThread) {
    std::latch closing(1);
    std::latch releaseClose(1);
    std::atomic<std::thread::id> closeThread{};
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        if (++device_.opens == 1) {
            // A driver whose stop-streaming waits on its kernel thread.
            return opened(std::make_unique<FakeCapture>(device_, [&] {
                closeThread = std::this_thread::get_id();
                closing.count_down();
                releaseClose.wait();
            }));
        }
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(), opener);
    loseCamera(*src);
    closing.wait();  // the teardown hangs on the reopener thread
    EXPECT_EQ(device_.live, 1) << "the lost capture is still being closed";
    EXPECT_NE(closeThread.load(), std::this_thread::get_id())
        << "the lost capture is closed on the reopener thread, not the caller's";

    clock_.advance(100 * kNsPerMillisecond);
    device_.gone = false;
    Result<Frame> kicked = src->next(0);
    ASSERT_FALSE(kicked.ok());
    EXPECT_THAT(kicked.error().message, HasSubstr("reopen attempt 1 started"));
    Result<Frame> waiting = src->next(0);
    ASSERT_FALSE(waiting.ok()) << "no frame before the old capture is closed";
    EXPECT_THAT(waiting.error().message, HasSubstr("reopen attempt 1 in progress"));
    EXPECT_EQ(device_.opens, 1) << "the reopen waits until the lost capture is closed";

    releaseClose.count_down();
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(src->status().reopenCount, 1u);
    EXPECT_EQ(device_.opens, 2);
    EXPECT_EQ(device_.live, 1) << "only the new capture is open";
}

TEST_F(V4l2Reopener, StopDuringABlockedOpenReturnsOnceTheOpenIsReleased) {
    std::latch entered(1);
    std::latch release(1);
    std::atomic<bool> openReturned{false};
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        if (++device_.opens == 1) {
            return opened(std::make_unique<FakeCapture>(device_));
        }
        entered.count_down();
        release.wait();
        openReturned = true;
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(), opener);
    loseCamera(*src);
    clock_.advance(100 * kNsPerMillisecond);
    ASSERT_TRUE(attemptRunning(src->next(0)));
    entered.wait();

    std::atomic<bool> openReturnedWhenStopped{false};
    std::thread stopper([&] {
        src->stop();
        openReturnedWhenStopped = openReturned.load();
    });
    release.count_down();
    stopper.join();
    EXPECT_TRUE(openReturnedWhenStopped) << "stop() joins the reopener after its open returns";
    EXPECT_EQ(src->status().state, SourceState::kStopped);
    EXPECT_EQ(device_.live, 0) << "the capture opened during stop() is closed, not leaked";
    Result<Frame> f = src->next(0);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kUnavailable) << "a stopped source is not reopened";
    EXPECT_EQ(device_.opens, 2);
}

TEST_F(V4l2Reopener, StopAndDestructionWhileBackingOffDoNotWaitOutTheBackoff) {
    // A real clock and a ten-minute backoff: waiting it out would hang the test.
    SystemClock clock;
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        ++device_.opens;
        return opened(std::make_unique<FakeCapture>(device_));
    };
    for (bool destroy : {false, true}) {
        SCOPED_TRACE(destroy ? "destructor" : "stop()");
        std::unique_ptr<FrameSource> src =
            detail::makeV4l2Source(fakeConfig(600'000, 600'000), clock, opener);
        ASSERT_TRUE(src->start().ok());
        ASSERT_TRUE(src->next(0).ok());
        device_.gone = true;
        Result<Frame> f = src->next(0);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(src->status().state, SourceState::kLost);
        if (destroy) {
            src.reset();
        } else {
            src->stop();
            EXPECT_EQ(src->status().state, SourceState::kStopped);
        }
        EXPECT_EQ(device_.live, 0) << "the lost capture is closed by the time stop() returns";
        device_.gone = false;
    }
    EXPECT_EQ(device_.opens, 2) << "one open per start(), no reopen attempt during the backoff";
}

TEST_F(V4l2Reopener, FailedAttemptsDoubleTheBackoffAndTheStatusCountsReopens) {
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        const int n = ++device_.opens;
        if (n == 2 || n == 3) {
            return fail(ErrorCode::kNotFound, "fake: no such node");
        }
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(100, 300), opener);
    loseCamera(*src);
    device_.gone = false;  // back, but the next two opens fail
    const std::vector<std::pair<MonotonicNs, std::string>> failures = {
        {100, "reopen attempt 1 failed (fake: no such node); next in 200 ms"},
        {200, "reopen attempt 2 failed (fake: no such node); next in 300 ms"}};
    for (const auto& [waitMs, expected] : failures) {
        clock_.advance(waitMs * kNsPerMillisecond);
        Result<Frame> f = nextWhile(*src, attemptRunning);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message, HasSubstr(expected));
        const FrameSourceStatus st = src->status();
        EXPECT_EQ(st.state, SourceState::kLost);
        EXPECT_EQ(st.lastError, "fake: no such node");
        EXPECT_EQ(st.reopenCount, 0u);
        Result<Frame> waiting = src->next(0);
        ASSERT_FALSE(waiting.ok());
        EXPECT_THAT(waiting.error().message,
                    HasSubstr("camera lost (fake: no such node); next reopen in"));
    }
    clock_.advance(299 * kNsPerMillisecond);
    Result<Frame> notYet = src->next(0);
    ASSERT_FALSE(notYet.ok());
    EXPECT_THAT(notYet.error().message, HasSubstr("next reopen in 1 ms"))
        << "the backoff is capped at reopen_max_ms";
    clock_.advance(1 * kNsPerMillisecond);
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_TRUE(logged(*sink_, "camera back after 3 reopen attempt(s)"));
    EXPECT_EQ(src->status().reopenCount, 1u);

    // A second loss starts over at reopen_initial_ms and counts a second reopen.
    loseCamera(*src);
    device_.gone = false;
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> again = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_TRUE(logged(*sink_, "camera back after 1 reopen attempt(s)"));
    const FrameSourceStatus st = src->status();
    EXPECT_EQ(st.reopenCount, 2u);
    EXPECT_EQ(st.framesDelivered, 3u);
    EXPECT_EQ(st.framesDropped, 0u) << "a reopened stream starts its sequence over";
    EXPECT_EQ(device_.opens, 5);
}

TEST_F(V4l2Reopener, AFirstOpenFailureIsRetriedAndAConfigurationErrorIsNot) {
    auto missingFirst = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        if (++device_.opens == 1) {
            return fail(ErrorCode::kNotFound, "fake: camera device not found");
        }
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = detail::makeV4l2Source(fakeConfig(), clock_, missingFirst);
    Status s = src->start();
    ASSERT_FALSE(s.ok()) << "start() reports the first failure";
    EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
    EXPECT_EQ(src->status().state, SourceState::kLost);
    EXPECT_EQ(src->status().lastError, "fake: camera device not found");
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> f = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(f.ok()) << "retried in the background: " << f.error().message;
    EXPECT_EQ(src->status().reopenCount, 1u);
    EXPECT_EQ(src->status().state, SourceState::kStreaming);

    int unsupportedOpens = 0;
    auto notACamera = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        ++unsupportedOpens;
        return fail(ErrorCode::kUnsupported, "fake: not a video capture device");
    };
    std::unique_ptr<FrameSource> bad = detail::makeV4l2Source(fakeConfig(), clock_, notACamera);
    ASSERT_FALSE(bad->start().ok());
    EXPECT_EQ(bad->status().state, SourceState::kFailed);
    clock_.advance(10 * kNsPerSecond);
    for (int i = 0; i < 3; ++i) {
        Result<Frame> g = bad->next(0);
        ASSERT_FALSE(g.ok());
        EXPECT_EQ(g.error().code, ErrorCode::kUnavailable) << "a configuration error is final";
    }
    EXPECT_EQ(unsupportedOpens, 1) << "kUnsupported is not retried";
}

TEST_F(V4l2Reopener, StatusIsReadableFromAnotherThreadWhileTheLoopRuns) {
    auto opener = [&](const CameraConfig&) -> Result<detail::V4l2Opened> {
        ++device_.opens;
        return opened(std::make_unique<FakeCapture>(device_));
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(), opener);
    reopen_test::StatusReader reader(*src, kWidthPx);
    for (int round = 0; round < 3; ++round) {
        for (int i = 0; i < 20; ++i) {
            ASSERT_TRUE(src->next(0).ok());
        }
        loseCamera(*src);
        device_.gone = false;
        clock_.advance(100 * kNsPerMillisecond);
        ASSERT_TRUE(nextWhile(*src, attemptRunning).ok());
    }
    EXPECT_TRUE(reader.finish()) << "status() read from another thread: counters only grow";
    EXPECT_EQ(src->status().reopenCount, 3u);
    EXPECT_EQ(src->status().framesDelivered, 1u + 3u * 21u);
}

}  // namespace
}  // namespace camploc::hal
