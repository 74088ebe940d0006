// The test-pattern driver, paced on a simulated clock.
#include <gtest/gtest.h>

#include <camploc/hal/camera.h>

namespace camploc::hal {
namespace {

std::unique_ptr<FrameSource> makePattern(Clock& clock, PatternKind kind, OutputFormat out) {
    CameraConfig c;
    c.driver = "pattern";
    c.widthPx = 64;
    c.heightPx = 48;
    c.frameRateHz = 10.0;
    c.output = out;
    c.pattern.kind = kind;
    Result<std::unique_ptr<FrameSource>> s =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return std::move(*s);
}

TEST(PatternSource, DeliversFramesAtTheConfiguredRate) {
    SimulatedClock clock(5 * kNsPerSecond);
    auto src = makePattern(clock, PatternKind::kBars, OutputFormat::kBgr8);
    ASSERT_TRUE(src->start().ok());
    for (std::uint64_t i = 0; i < 5; ++i) {
        Result<Frame> f = src->next(kNsPerSecond);
        ASSERT_TRUE(f.ok()) << f.error().message;
        EXPECT_EQ(f->sequence, i);
        EXPECT_EQ(f->captureNs, 5 * kNsPerSecond + static_cast<MonotonicNs>(i) * 100'000'000)
            << "frame " << i << " should be captured at start + i * 100 ms";
        EXPECT_EQ(f->image.size(), cv::Size(64, 48));
        EXPECT_EQ(f->image.type(), CV_8UC3);
    }
    EXPECT_EQ(src->status().framesDelivered, 5u);
    EXPECT_EQ(src->status().framesDropped, 0u);
    EXPECT_EQ(src->status().state, SourceState::kStreaming);
}

TEST(PatternSource, ASlowConsumerGetsTheNewestFrameAndDropsAreCounted) {
    SimulatedClock clock;
    auto src = makePattern(clock, PatternKind::kChecker, OutputFormat::kGray8);
    ASSERT_TRUE(src->start().ok());
    ASSERT_TRUE(src->next(0).ok());
    clock.advance(350'000'000);  // 3.5 periods of work
    Result<Frame> f = src->next(0);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->sequence, 3u) << "the newest frame due at 350 ms is frame 3";
    EXPECT_EQ(f->image.type(), CV_8UC1);
    EXPECT_EQ(src->status().framesDropped, 2u) << "frames 1 and 2 were never taken";
}

TEST(PatternSource, TimeoutWithoutANewFrameIsUnavailable) {
    SimulatedClock clock;
    auto src = makePattern(clock, PatternKind::kNoise, OutputFormat::kBgr8);
    ASSERT_TRUE(src->start().ok());
    ASSERT_TRUE(src->next(0).ok());
    Result<Frame> f = src->next(10'000'000);  // the next frame is 100 ms away
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kUnavailable);
    EXPECT_EQ(clock.nowNs(), 10'000'000) << "next() must wait out its timeout on the clock";
}

TEST(PatternSource, NoiseIsDeterministicPerFrame) {
    SimulatedClock c1;
    SimulatedClock c2;
    auto a = makePattern(c1, PatternKind::kNoise, OutputFormat::kBgr8);
    auto b = makePattern(c2, PatternKind::kNoise, OutputFormat::kBgr8);
    ASSERT_TRUE(a->start().ok());
    ASSERT_TRUE(b->start().ok());
    Result<Frame> fa = a->next(0);
    Result<Frame> fb = b->next(0);
    ASSERT_TRUE(fa.ok() && fb.ok());
    EXPECT_EQ(cv::norm(fa->image, fb->image, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace camploc::hal
