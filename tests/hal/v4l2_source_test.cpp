// The V4L2 driver. Error paths run everywhere; streaming runs against the
// kernel's vivid virtual camera when one is present (the qemu bench loads
// it) and skips otherwise.
#include <chrono>
#include <optional>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <camploc/hal/camera.h>
#include <camploc/hal/v4l2.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

std::optional<V4l2DeviceInfo> findVivid() {
    for (const V4l2DeviceInfo& d : listV4l2Devices(false)) {
        if (d.driver == "vivid" && d.canCapture) {
            return d;
        }
    }
    return std::nullopt;
}

std::unique_ptr<FrameSource> makeV4l2(const std::string& device, Clock& clock,
                                      V4l2PixelFormat format = V4l2PixelFormat::kAuto,
                                      OutputFormat output = OutputFormat::kBgr8) {
    CameraConfig c;
    c.driver = "v4l2";
    c.widthPx = 640;
    c.heightPx = 480;
    c.frameRateHz = 30.0;
    c.output = output;
    c.v4l2.device = device;
    c.v4l2.pixelFormat = format;
    Result<std::unique_ptr<FrameSource>> s =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return s.ok() ? std::move(*s) : nullptr;
}

TEST(V4l2Source, FourccNamesAreReadable) {
    EXPECT_EQ(fourccToString(V4L2_PIX_FMT_YUYV), "YUYV");
    EXPECT_EQ(fourccToString(V4L2_PIX_FMT_MJPEG), "MJPG");
    EXPECT_EQ(fourccToString(V4L2_PIX_FMT_GREY), "GREY");
    EXPECT_EQ(fourccToString(V4L2_PIX_FMT_RGB24), "RGB3");
}

TEST(V4l2Source, MissingDeviceIsNamedInTheError) {
    SystemClock clock;
    auto src = makeV4l2("/dev/video-camploc-missing", clock);
    ASSERT_TRUE(src);
    Status s = src->start();
    ASSERT_FALSE(s.ok()) << "a missing device must fail start()";
    EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(s.error().message,
                HasSubstr("camera device '/dev/video-camploc-missing' not found"));
    EXPECT_THAT(s.error().message, HasSubstr("/dev/v4l/by-id"));
    EXPECT_EQ(src->status().lastError, s.error().message) << "the status carries the reason";
    EXPECT_EQ(src->status().state, SourceState::kLost) << "a missing device is retried";
    Result<Frame> f = src->next(0);
    ASSERT_FALSE(f.ok()) << "a source without its device has no frames";
    EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
}

TEST(V4l2Source, MissingDeviceIsRetriedWithDoublingBackoff) {
    SimulatedClock clock;
    CameraConfig c;
    c.driver = "v4l2";
    c.v4l2.device = "/dev/video-camploc-missing";
    c.v4l2.reopenInitialMs = 100;
    c.v4l2.reopenMaxMs = 350;
    Result<std::unique_ptr<FrameSource>> made =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    ASSERT_TRUE(made.ok()) << made.error().message;
    FrameSource& src = **made;
    ASSERT_FALSE(src.start().ok());
    Result<Frame> early = src.next(0);
    ASSERT_FALSE(early.ok());
    EXPECT_THAT(early.error().message, HasSubstr("next reopen in 100 ms"))
        << "no reopen attempt before the first backoff has passed";
    // Each failed attempt doubles the delay, up to reopen_max_ms.
    const std::vector<std::string> expected = {"reopen attempt 1 failed", "next in 200 ms",
                                               "reopen attempt 2 failed", "next in 350 ms",
                                               "reopen attempt 3 failed", "next in 350 ms"};
    MonotonicNs waitMs = 100;
    for (std::size_t i = 0; i < expected.size(); i += 2) {
        clock.advance(waitMs * kNsPerMillisecond);
        // The attempt runs on the source's reopener thread: next() reports it
        // started, then in progress, then its result.
        Result<Frame> f = src.next(0);
        for (int calls = 0; calls < 20'000 && !f.ok() &&
                            (f.error().message.find("started") != std::string::npos ||
                             f.error().message.find("in progress") != std::string::npos);
             ++calls) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            f = src.next(0);
        }
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
        EXPECT_THAT(f.error().message, HasSubstr(expected[i]));
        EXPECT_THAT(f.error().message, HasSubstr(expected[i + 1]));
        waitMs = i == 0 ? 200 : 350;
        EXPECT_EQ(src.status().state, SourceState::kLost);
    }
    EXPECT_EQ(src.status().reopenCount, 0u);
}

TEST(V4l2Source, ByIdNameIsLookedUpAndMissingOnesAreReported) {
    Result<std::filesystem::path> p = resolveV4l2Device("usb-Camploc_No_Such_Camera-video-index0");
    ASSERT_FALSE(p.ok());
    EXPECT_THAT(p.error().message, HasSubstr("usb-Camploc_No_Such_Camera-video-index0"));
}

TEST(V4l2Source, ANodeThatIsNotAV4l2DeviceIsRejected) {
    SystemClock clock;
    auto src = makeV4l2("/dev/null", clock);
    ASSERT_TRUE(src);
    Status s = src->start();
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kUnsupported);
    EXPECT_THAT(s.error().message, HasSubstr("/dev/null: not a V4L2 device"));
    EXPECT_EQ(src->status().state, SourceState::kFailed)
        << "a node that is not a camera is a configuration error, not a lost camera";
}

TEST(V4l2Source, StreamsFromVivid) {
    const std::optional<V4l2DeviceInfo> vivid = findVivid();
    if (!vivid) {
        GTEST_SKIP() << "no vivid /dev/video* capture device (modprobe vivid); runs in the qemu "
                        "bench";
    }
    SystemClock clock;
    for (V4l2PixelFormat format :
         {V4l2PixelFormat::kYuyv, V4l2PixelFormat::kRgb24, V4l2PixelFormat::kGrey}) {
        SCOPED_TRACE(std::string(toString(format)));
        auto src = makeV4l2(vivid->path.string(), clock, format);
        ASSERT_TRUE(src);
        Status s = src->start();
        ASSERT_TRUE(s.ok()) << s.error().message;
        const StreamInfo info = src->streamInfo();
        EXPECT_GT(info.widthPx, 0);
        EXPECT_GT(info.heightPx, 0);
        std::uint64_t lastSeq = 0;
        MonotonicNs lastNs = 0;
        for (int i = 0; i < 8; ++i) {
            Result<Frame> f = src->next(2 * kNsPerSecond);
            ASSERT_TRUE(f.ok()) << "frame " << i << ": " << f.error().message;
            EXPECT_EQ(f->image.cols, info.widthPx);
            EXPECT_EQ(f->image.rows, info.heightPx);
            EXPECT_EQ(f->image.type(), CV_8UC3);
            if (i > 0) {
                EXPECT_GT(f->sequence, lastSeq) << "sequence numbers must increase";
                EXPECT_GT(f->captureNs, lastNs) << "driver timestamps must increase";
            }
            // The driver passes the device's CLOCK_MONOTONIC stamp through.
            // vivid stamps each frame with its nominal time (stream start
            // plus whole frame periods), which can be up to a period ahead
            // of the moment its thread filled the buffer (seen in the qemu
            // guest: 30 ms at 25 Hz), so the stamp is allowed two periods
            // into the future. The lower bound only tells the clocks apart
            // (a CLOCK_REALTIME or zero stamp is decades off); how old a
            // frame is when it is handed out depends on the machine's load.
            const MonotonicNs periodNs =
                info.frameRateHz > 0 ? static_cast<MonotonicNs>(kNsPerSecond / info.frameRateHz)
                                     : kNsPerSecond / 10;
            EXPECT_LE(f->captureNs, clock.nowNs() + 2 * periodNs)
                << "a CLOCK_MONOTONIC capture time, at most two frame periods ahead";
            EXPECT_GT(f->captureNs, clock.nowNs() - 60 * kNsPerSecond)
                << "a CLOCK_MONOTONIC capture time (not CLOCK_REALTIME, not zero)";
            lastSeq = f->sequence;
            lastNs = f->captureNs;
        }
        const FrameSourceStatus st = src->status();
        EXPECT_EQ(st.state, SourceState::kStreaming);
        EXPECT_EQ(st.framesDelivered, 8u);
        src->stop();
        EXPECT_EQ(src->status().state, SourceState::kStopped);
    }
}

TEST(V4l2Source, VividNewestFrameAfterASlowConsumerCountsDrops) {
    const std::optional<V4l2DeviceInfo> vivid = findVivid();
    if (!vivid) {
        GTEST_SKIP() << "no vivid /dev/video* capture device; runs in the qemu bench";
    }
    SystemClock clock;
    auto src = makeV4l2(vivid->path.string(), clock);
    ASSERT_TRUE(src && src->start().ok());
    Result<Frame> first = src->next(2 * kNsPerSecond);
    ASSERT_TRUE(first.ok()) << first.error().message;
    clock.sleepUntil(clock.nowNs() + 500 * kNsPerMillisecond);  // ~15 frames at 30 Hz
    Result<Frame> f = src->next(2 * kNsPerSecond);
    ASSERT_TRUE(f.ok()) << f.error().message;
    // The device filled every free buffer during the stall and then dropped
    // frames (V4L2 drivers do not overwrite a filled buffer), so the newest
    // frame it has is from early in the stall, however fast the machine is.
    // What the driver promises is to hand out the newest of the filled
    // buffers, not the oldest: the one right after `first` would be
    // first + 1.
    EXPECT_GE(f->sequence, first->sequence + 2)
        << "the newest filled buffer must be handed out, not the oldest queued one (sequence "
        << first->sequence << " before the stall, " << f->sequence << " after it)";
    EXPECT_GE(src->status().framesDropped, f->sequence - first->sequence - 1)
        << "frames skipped while the consumer was busy are drops";
}

TEST(V4l2Source, CamerasListingDescribesVividFormats) {
    const std::optional<V4l2DeviceInfo> vivid = findVivid();
    if (!vivid) {
        GTEST_SKIP() << "no vivid /dev/video* capture device; runs in the qemu bench";
    }
    bool found = false;
    for (const V4l2DeviceInfo& d : listV4l2Devices(true)) {
        if (d.path == vivid->path) {
            found = true;
            EXPECT_FALSE(d.formats.empty()) << "vivid offers several formats";
            bool yuyv = false;
            for (const auto& f : d.formats) {
                yuyv = yuyv || f.fourcc == V4L2_PIX_FMT_YUYV;
            }
            EXPECT_TRUE(yuyv) << "vivid offers YUYV";
        }
    }
    EXPECT_TRUE(found);
}

}  // namespace
}  // namespace camploc::hal
