// The libcamera driver's loss handling without a camera: the LibcameraCameras
// seam (hal/src/camera/libcamera_source.h) hands the source fake captures
// that deliver frames, are unplugged, block in their open or fail, on the
// test's command. The release of a disconnected capture and the reopen
// attempts run on the source's reopener thread, so next() must come back
// while they are blocked. The assertions are on order and state, never on
// elapsed time. Built only with libcamera (CAMPLOC_HAVE_LIBCAMERA).
#include <atomic>
#include <chrono>
#include <functional>
#include <latch>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <camploc/core/log.h>
#include <camploc/hal/camera.h>

#include "libcamera_source.h"
#include "reopen_test_support.h"

namespace camploc::hal {
namespace {

using reopen_test::attemptRunning;
using reopen_test::logged;
using reopen_test::nextWhile;
using ::testing::HasSubstr;

constexpr int kWidthPx = 8;
constexpr int kHeightPx = 4;
const std::string kCameraId = "fake-cam-1";

class FakeCapture;

/// The fake camera and manager the test drives. Frames and disconnects reach
/// the source on whichever thread calls deliver() or unplug(), as libcamera's
/// come on its own.
struct FakeLibcamera {
    std::atomic<bool> present{true};  ///< an open finds the camera
    std::atomic<int> opens{0};        ///< open() calls
    std::atomic<int> live{0};         ///< captures not yet destroyed
    std::atomic<int> liveAtLastOpen{-1};
    std::atomic<bool> stoppedWithALiveCapture{false};
    std::atomic<bool> managerRunning{false};
    std::atomic<bool> firstFrameOnOpen{true};  ///< the first request completes within open()
    /// The fate of open number n (1-based) once the camera is found; may block.
    std::function<Status(int n)> onOpen;
    /// Runs in the destructor of the capture of open number n.
    std::function<void(int n)> onClose;

    std::mutex mutex;
    FakeCapture* current = nullptr;                       ///< under mutex
    std::function<void(const std::string&)> cameraAdded;  ///< under mutex

    /// One completed request of the current capture, if there is one.
    void deliver();
    /// The camera goes away: the current capture reports the disconnect and
    /// later opens do not find it.
    void unplug();
    /// The camera is back; with `notify` the manager announces it
    /// (cameraAdded) from a thread of its own.
    void plug(bool notify, const std::string& id = kCameraId) {
        present = true;
        if (!notify) {
            return;
        }
        std::thread manager([&] {
            std::function<void(const std::string&)> added;
            {
                std::lock_guard lock(mutex);
                added = cameraAdded;
            }
            if (added) {
                added(id);
            }
        });
        manager.join();
    }
};

/// A started fake camera. Its frames are 8x4 BGR, filled with the number n of
/// the open that made it, so a frame tells which capture sent it; their
/// sequence numbers start at 100 n (a new capture numbers anew).
class FakeCapture final : public detail::LibcameraCapture {
public:
    FakeCapture(FakeLibcamera& device, detail::LibcameraSink& sink, int openNumber)
        : device_(device),
          sink_(sink),
          openNumber_(openNumber),
          sequence_(100 * static_cast<std::uint64_t>(openNumber)) {
        ++device_.live;
        std::lock_guard lock(device_.mutex);
        device_.current = this;
    }
    ~FakeCapture() override {
        if (device_.onClose) {
            device_.onClose(openNumber_);
        }
        {
            std::lock_guard lock(device_.mutex);
            if (device_.current == this) {
                device_.current = nullptr;
            }
        }
        --device_.live;
    }
    FakeCapture(const FakeCapture&) = delete;
    FakeCapture& operator=(const FakeCapture&) = delete;

    /// Caller holds device_.mutex.
    void deliver() {
        Frame f;
        f.image = cv::Mat(kHeightPx, kWidthPx, CV_8UC3, cv::Scalar::all(openNumber_));
        f.sequence = sequence_++;
        f.captureNs = static_cast<MonotonicNs>(f.sequence) * 33'000'000;
        f.source = "libcamera:" + kCameraId;
        sink_.frame(std::move(f));
    }
    void unplug() { sink_.disconnected("fake: the camera was disconnected"); }

private:
    FakeLibcamera& device_;
    detail::LibcameraSink& sink_;
    const int openNumber_;
    std::uint64_t sequence_;
};

void FakeLibcamera::deliver() {
    std::lock_guard lock(mutex);
    if (current != nullptr) {
        current->deliver();
    }
}

void FakeLibcamera::unplug() {
    present = false;
    std::lock_guard lock(mutex);
    if (current != nullptr) {
        current->unplug();
    }
}

/// The seam's fake: finds the camera while it is present and starts a
/// FakeCapture, whose first request completes before open() returns unless
/// firstFrameOnOpen is cleared.
class FakeCameras final : public detail::LibcameraCameras {
public:
    explicit FakeCameras(FakeLibcamera& device) : device_(device) {}

    Status start(std::function<void(const std::string&)> cameraAdded) override {
        std::lock_guard lock(device_.mutex);
        device_.cameraAdded = std::move(cameraAdded);
        device_.managerRunning = true;
        return {};
    }
    Result<detail::LibcameraOpened> open(const CameraConfig& config,
                                         detail::LibcameraSink& sink) override {
        const int n = ++device_.opens;
        device_.liveAtLastOpen = device_.live.load();
        if (!device_.present) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("fake: camera '{}' not found; libcamera found 0 cameras",
                                    config.libcamera.camera));
        }
        if (device_.onOpen) {
            if (Status s = device_.onOpen(n); !s) {
                return s.error();
            }
        }
        detail::LibcameraOpened o;
        auto capture = std::make_unique<FakeCapture>(device_, sink, n);
        o.cameraId = kCameraId;
        o.widthPx = kWidthPx;
        o.heightPx = kHeightPx;
        o.deviceFormat = "RGB888 8x4 (4 buffers)";
        o.capture = std::move(capture);
        if (device_.firstFrameOnOpen) {
            device_.deliver();
        }
        return o;
    }
    void stop() override {
        if (device_.live != 0) {
            device_.stoppedWithALiveCapture = true;
        }
        std::lock_guard lock(device_.mutex);
        device_.cameraAdded = nullptr;
        device_.managerRunning = false;
    }

private:
    FakeLibcamera& device_;
};

CameraConfig fakeConfig(std::int64_t initialMs = 100, std::int64_t maxMs = 400,
                        const std::string& camera = "0") {
    CameraConfig c;
    c.driver = "libcamera";
    c.widthPx = kWidthPx;
    c.heightPx = kHeightPx;
    c.libcamera.camera = camera;
    c.libcamera.reopenInitialMs = initialMs;
    c.libcamera.reopenMaxMs = maxMs;
    return c;
}

/// The value every pixel of a fake frame has: the open that made its capture.
int openOf(const Frame& f) {
    return f.image.at<cv::Vec3b>(0, 0)[0];
}

class LibcameraReopener : public reopen_test::ReopenTest {
protected:
    std::unique_ptr<FrameSource> makeSource(const CameraConfig& config, Clock& clock) {
        return detail::makeLibcameraSource(config, clock, std::make_unique<FakeCameras>(device_));
    }

    /// Starts a source on the fake and takes its first frame.
    std::unique_ptr<FrameSource> startStreaming(const CameraConfig& config) {
        std::unique_ptr<FrameSource> src = makeSource(config, clock_);
        Status s = src->start();
        EXPECT_TRUE(s.ok()) << s.error().message;
        Result<Frame> f = src->next(0);
        EXPECT_TRUE(f.ok()) << "a started fake has its first frame: " << f.error().message;
        return src;
    }

    /// Unplugs the camera and checks that next() reports the loss.
    void loseCamera(FrameSource& src) {
        device_.unplug();
        Result<Frame> f = src.next(0);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message,
                    HasSubstr("libcamera:0: camera lost: fake: the camera was disconnected"));
        EXPECT_EQ(src.status().state, SourceState::kLost);
    }

    FakeLibcamera device_;
};

TEST_F(LibcameraReopener, ADisconnectIsRetriedWithDoublingBackoffUntilTheCameraIsBack) {
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(100, 300));
    device_.deliver();
    ASSERT_TRUE(src->next(0).ok()) << "frames flow before the loss";
    loseCamera(*src);

    Result<Frame> early = src->next(0);
    ASSERT_FALSE(early.ok());
    EXPECT_THAT(early.error().message,
                HasSubstr("camera lost (fake: the camera was disconnected); next reopen in 100 ms"))
        << "no attempt before the first backoff has passed";
    EXPECT_EQ(device_.opens, 1);

    // The camera is still away: two attempts fail, the delay doubles to the cap.
    const std::vector<std::pair<MonotonicNs, std::string>> failures = {
        {100,
         "reopen attempt 1 failed (fake: camera '0' not found; libcamera found 0 cameras); "
         "next in 200 ms"},
        {200,
         "reopen attempt 2 failed (fake: camera '0' not found; libcamera found 0 cameras); "
         "next in 300 ms"}};
    for (const auto& [waitMs, expected] : failures) {
        clock_.advance(waitMs * kNsPerMillisecond);
        Result<Frame> f = nextWhile(*src, attemptRunning);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message, HasSubstr(expected));
        const FrameSourceStatus st = src->status();
        EXPECT_EQ(st.state, SourceState::kLost);
        EXPECT_THAT(st.lastError, HasSubstr("fake: camera '0' not found"));
        EXPECT_EQ(st.reopenCount, 0u);
    }
    EXPECT_EQ(device_.liveAtLastOpen, 0)
        << "the disconnected capture is released before the camera is looked up again";
    clock_.advance(299 * kNsPerMillisecond);
    Result<Frame> notYet = src->next(0);
    ASSERT_FALSE(notYet.ok());
    EXPECT_THAT(notYet.error().message, HasSubstr("next reopen in 1 ms"))
        << "the backoff is capped at reopen_max_ms";

    device_.plug(false);  // back, without a hot-plug notice: the backoff finds it
    clock_.advance(1 * kNsPerMillisecond);
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << "the stream comes back once the camera is found: "
                           << back.error().message;
    EXPECT_EQ(openOf(*back), 4) << "the first frame after the reopen is the new capture's";
    EXPECT_EQ(back->image.cols, kWidthPx);
    EXPECT_TRUE(logged(*sink_, "libcamera:0: camera back after 3 reopen attempt(s)"));
    for (int i = 0; i < 3; ++i) {
        device_.deliver();
        Result<Frame> f = src->next(0);
        ASSERT_TRUE(f.ok()) << "frames flow after the reopen: " << f.error().message;
        EXPECT_EQ(openOf(*f), 4);
    }
    FrameSourceStatus st = src->status();
    EXPECT_EQ(st.state, SourceState::kStreaming);
    EXPECT_EQ(st.reopenCount, 1u);
    EXPECT_EQ(st.framesDelivered, 6u);
    EXPECT_EQ(st.framesDropped, 0u)
        << "a reopened camera numbers its frames anew: no drops across the reopen";
    EXPECT_EQ(src->streamInfo().source, "libcamera:" + kCameraId);
    EXPECT_EQ(device_.live, 1) << "only the new capture is open";

    // A second loss starts over at reopen_initial_ms and counts a second reopen.
    loseCamera(*src);
    device_.plug(false);
    clock_.advance(99 * kNsPerMillisecond);
    Result<Frame> waiting = src->next(0);
    ASSERT_FALSE(waiting.ok());
    EXPECT_THAT(waiting.error().message, HasSubstr("next reopen in 1 ms"));
    clock_.advance(1 * kNsPerMillisecond);
    Result<Frame> again = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(again.ok()) << again.error().message;
    EXPECT_TRUE(logged(*sink_, "libcamera:0: camera back after 1 reopen attempt(s)"));
    st = src->status();
    EXPECT_EQ(st.reopenCount, 2u);
    EXPECT_EQ(st.framesDelivered, 7u);
    EXPECT_EQ(device_.opens, 5);
    src->stop();
    EXPECT_EQ(device_.live, 0) << "stop() releases the camera";
    EXPECT_FALSE(device_.stoppedWithALiveCapture)
        << "the manager is stopped only after its captures are released";
    EXPECT_FALSE(device_.managerRunning);
}

TEST_F(LibcameraReopener, NextReturnsDeviceLostWhileTheOpenIsBlocked) {
    std::latch entered(1);
    std::latch release(1);
    std::atomic<bool> openReturned{false};
    std::atomic<std::thread::id> openThread{};
    device_.onOpen = [&](int n) -> Status {
        if (n == 2) {
            openThread = std::this_thread::get_id();
            entered.count_down();
            release.wait();  // libcamera's acquire/configure/start taking long
            openReturned = true;
        }
        return {};
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    loseCamera(*src);
    device_.plug(false);
    clock_.advance(100 * kNsPerMillisecond);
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
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(src->status().reopenCount, 1u);
    EXPECT_EQ(src->status().state, SourceState::kStreaming);
}

TEST_F(LibcameraReopener, TheDisconnectedCaptureIsReleasedOffTheCallersThread) {
    std::latch closing(1);
    std::latch releaseClose(1);
    std::atomic<std::thread::id> closeThread{};
    device_.onClose = [&](int n) {
        if (n == 1) {
            // Camera::stop() and release() of a pipeline that takes long.
            closeThread = std::this_thread::get_id();
            closing.count_down();
            releaseClose.wait();
        }
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    loseCamera(*src);
    closing.wait();  // the release hangs on the reopener thread
    EXPECT_EQ(device_.live, 1) << "the disconnected capture is still being released";
    EXPECT_NE(closeThread.load(), std::this_thread::get_id())
        << "the capture is released on the reopener thread, not the caller's";
    device_.plug(false);
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> kicked = src->next(0);
    ASSERT_FALSE(kicked.ok());
    EXPECT_THAT(kicked.error().message, HasSubstr("reopen attempt 1 started"));
    Result<Frame> waiting = src->next(0);
    ASSERT_FALSE(waiting.ok());
    EXPECT_THAT(waiting.error().message, HasSubstr("reopen attempt 1 in progress"));
    EXPECT_EQ(device_.opens, 1) << "the camera is looked up again only after the release";

    releaseClose.count_down();
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(device_.opens, 2);
    EXPECT_EQ(device_.liveAtLastOpen, 0);
    EXPECT_EQ(device_.live, 1);
}

TEST_F(LibcameraReopener, FramesTheLostCaptureSendsAfterTheDisconnectAreDropped) {
    // A request that still completes while the old capture is being
    // released (Camera::stop() running on the reopener thread).
    device_.onClose = [&](int n) {
        if (n == 1) {
            device_.deliver();
        }
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    // The disconnect, then a request that completes after it.
    {
        std::lock_guard lock(device_.mutex);
        ASSERT_NE(device_.current, nullptr);
        device_.current->unplug();
        device_.current->deliver();
    }
    device_.present = false;
    Result<Frame> f = src->next(0);
    ASSERT_FALSE(f.ok()) << "the disconnect wins over a frame that came after it";
    EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
    device_.plug(false);
    device_.firstFrameOnOpen = false;  // the new camera's first request takes a while
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_FALSE(back.ok()) << "a frame the old capture sent is not handed out after the reopen "
                               "(frame of open "
                            << openOf(*back) << ")";
    EXPECT_EQ(back.error().code, ErrorCode::kUnavailable);
    EXPECT_EQ(src->status().state, SourceState::kStreaming);
    EXPECT_EQ(src->status().reopenCount, 1u);
    device_.deliver();
    Result<Frame> first = src->next(0);
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_EQ(openOf(*first), 2) << "the first frame after the reopen is the new capture's";
    EXPECT_EQ(first->sequence, 200u);
    EXPECT_EQ(src->status().framesDelivered, 2u);
    EXPECT_EQ(src->status().framesDropped, 0u);
}

TEST_F(LibcameraReopener, StopDuringABlockedOpenReturnsOnceTheOpenIsReleased) {
    std::latch entered(1);
    std::latch release(1);
    std::atomic<bool> openReturned{false};
    device_.onOpen = [&](int n) -> Status {
        if (n == 2) {
            entered.count_down();
            release.wait();
            openReturned = true;
        }
        return {};
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    loseCamera(*src);
    device_.plug(false);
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
    EXPECT_EQ(device_.live, 0) << "the capture opened during stop() is released, not leaked";
    EXPECT_FALSE(device_.stoppedWithALiveCapture);
    Result<Frame> f = src->next(0);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kUnavailable) << "a stopped source is not reopened";
    EXPECT_EQ(device_.opens, 2);
}

TEST_F(LibcameraReopener, StopAndDestructionWhileBackingOffDoNotWaitOutTheBackoff) {
    // A real clock and a ten-minute backoff: waiting it out would hang the test.
    SystemClock clock;
    for (bool destroy : {false, true}) {
        SCOPED_TRACE(destroy ? "destructor" : "stop()");
        device_.present = true;
        std::unique_ptr<FrameSource> src = makeSource(fakeConfig(600'000, 600'000), clock);
        ASSERT_TRUE(src->start().ok());
        ASSERT_TRUE(src->next(0).ok());
        device_.unplug();
        Result<Frame> f = src->next(0);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(src->status().state, SourceState::kLost);
        if (destroy) {
            src.reset();
        } else {
            src->stop();
            EXPECT_EQ(src->status().state, SourceState::kStopped);
        }
        EXPECT_EQ(device_.live, 0) << "the lost capture is released by the time stop() returns";
        EXPECT_FALSE(device_.managerRunning);
    }
    EXPECT_EQ(device_.opens, 2) << "one open per start(), no reopen attempt during the backoff";
}

TEST_F(LibcameraReopener, AHotPluggedCameraWakesTheBackoff) {
    // A ten-minute backoff on a clock that does not move: only the notice
    // can start an attempt.
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig(600'000, 600'000, kCameraId));
    device_.unplug();
    ASSERT_FALSE(src->next(0).ok());
    device_.plug(true, "some-other-camera");
    Result<Frame> other = src->next(0);
    ASSERT_FALSE(other.ok());
    EXPECT_THAT(other.error().message, HasSubstr("next reopen in 600000 ms"))
        << "another camera's arrival does not wake the backoff";
    device_.plug(true, kCameraId);
    Result<Frame> kicked = src->next(0);
    ASSERT_FALSE(kicked.ok());
    EXPECT_THAT(kicked.error().message, HasSubstr("reopen attempt 1 started"))
        << "cameraAdded for the configured camera starts an attempt at once";
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(src->status().reopenCount, 1u);
    EXPECT_TRUE(logged(*sink_, "libcamera:fake-cam-1: camera back after 1 reopen attempt(s)"));
}

TEST_F(LibcameraReopener, AMissingCameraAtStartIsRetried) {
    device_.present = false;
    std::unique_ptr<FrameSource> src = makeSource(fakeConfig(), clock_);
    Status s = src->start();
    ASSERT_FALSE(s.ok()) << "start() reports the first failure";
    EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
    EXPECT_EQ(src->status().state, SourceState::kLost);
    EXPECT_THAT(src->status().lastError, HasSubstr("fake: camera '0' not found"));
    Result<Frame> f = src->next(0);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
    EXPECT_THAT(f.error().message, HasSubstr("next reopen in 100 ms"));
    device_.plug(false);
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> back = nextWhile(*src, attemptRunning);
    ASSERT_TRUE(back.ok()) << "retried in the background: " << back.error().message;
    EXPECT_EQ(src->status().state, SourceState::kStreaming);
    EXPECT_EQ(src->status().reopenCount, 1u);
}

TEST_F(LibcameraReopener, AConfigurationErrorIsNotRetried) {
    // At start(): the camera offers no format camploc converts.
    device_.onOpen = [&](int) -> Status {
        return fail(ErrorCode::kUnsupported,
                    "fake: camera fake-cam-1 offers NV12; camploc converts RGB888, YUYV, MJPEG "
                    "or R8");
    };
    {
        std::unique_ptr<FrameSource> bad = makeSource(fakeConfig(), clock_);
        Status s = bad->start();
        ASSERT_FALSE(s.ok());
        EXPECT_EQ(s.error().code, ErrorCode::kUnsupported);
        EXPECT_EQ(bad->status().state, SourceState::kFailed);
        clock_.advance(10 * kNsPerSecond);
        for (int i = 0; i < 3; ++i) {
            Result<Frame> g = bad->next(0);
            ASSERT_FALSE(g.ok());
            EXPECT_EQ(g.error().code, ErrorCode::kUnavailable) << "a configuration error is final";
        }
        EXPECT_EQ(device_.opens, 1) << "kUnsupported at start() is not retried";
    }

    // After a loss: the camera comes back no longer offering the format.
    device_.opens = 0;
    device_.onOpen = [&](int n) -> Status {
        if (n == 1) {
            return {};
        }
        return fail(ErrorCode::kUnsupported, "fake: camera fake-cam-1 offers NV12");
    };
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    loseCamera(*src);
    device_.plug(false);
    clock_.advance(100 * kNsPerMillisecond);
    Result<Frame> f = nextWhile(*src, attemptRunning);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kUnavailable);
    EXPECT_THAT(f.error().message,
                HasSubstr("reopen attempt 1 failed (fake: camera fake-cam-1 offers NV12); not "
                          "retried"));
    EXPECT_EQ(src->status().state, SourceState::kFailed);
    EXPECT_EQ(src->status().lastError, "fake: camera fake-cam-1 offers NV12");
    clock_.advance(600 * kNsPerSecond);
    for (int i = 0; i < 3; ++i) {
        Result<Frame> g = src->next(0);
        ASSERT_FALSE(g.ok());
        EXPECT_EQ(g.error().code, ErrorCode::kUnavailable);
    }
    EXPECT_EQ(device_.opens, 2) << "kUnsupported on a reopen is not retried";
    EXPECT_EQ(device_.live, 0);
}

TEST_F(LibcameraReopener, StatusIsReadableFromAnotherThreadWhileFramesAndLossesCome) {
    std::unique_ptr<FrameSource> src = startStreaming(fakeConfig());
    reopen_test::StatusReader reader(*src, kWidthPx);
    for (int round = 0; round < 3; ++round) {
        for (int i = 0; i < 20; ++i) {
            std::thread camera([&] { device_.deliver(); });  // libcamera's thread
            camera.join();
            ASSERT_TRUE(src->next(0).ok());
        }
        std::thread camera([&] { device_.unplug(); });
        camera.join();
        ASSERT_FALSE(src->next(0).ok());
        device_.plug(false);
        clock_.advance(100 * kNsPerMillisecond);
        ASSERT_TRUE(nextWhile(*src, attemptRunning).ok());
    }
    EXPECT_TRUE(reader.finish()) << "status() read from another thread: counters only grow";
    EXPECT_EQ(src->status().reopenCount, 3u);
    EXPECT_EQ(src->status().framesDelivered, 1u + 3u * 21u);
}

}  // namespace
}  // namespace camploc::hal
