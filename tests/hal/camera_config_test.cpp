// Camera configuration parsing and the driver registry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/hal/camera.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

CameraConfig parse(const std::string& text) {
    YamlMap top = loadYamlString(text, "camera.yaml");
    CameraConfig c = parseCameraConfig(top.required("camera").asMap(), "/base");
    top.finish();
    return c;
}

std::string errorOf(const std::string& text) {
    try {
        (void)parse(text);
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(CameraConfig, ParsesEveryKey) {
    const CameraConfig c = parse(R"(
camera:
  driver: v4l2
  width_px: 800
  height_px: 600
  frame_rate_hz: 20
  output: gray8
  controls: {exposure_us: 2000, gain: 16, white_balance_k: 5500}
  intrinsics: {fx_px: 500, fy_px: 501, cx_px: 400, cy_px: 300}
  v4l2:
    device: usb-Example_Cam-video-index0
    pixel_format: mjpeg
    buffers: 3
    reopen_initial_ms: 100
    reopen_max_ms: 2000
  libcamera: {camera: "1", role: video, buffers: 6, reopen_initial_ms: 300, reopen_max_ms: 9000}
  recording: {path: drives/a, mode: realtime, frame_rate_hz: 5, loop: true}
  pattern: {kind: checker}
)");
    EXPECT_EQ(c.driver, "v4l2");
    EXPECT_EQ(c.widthPx, 800);
    EXPECT_EQ(c.heightPx, 600);
    EXPECT_DOUBLE_EQ(c.frameRateHz, 20.0);
    EXPECT_EQ(c.output, OutputFormat::kGray8);
    EXPECT_DOUBLE_EQ(c.controls.exposureUs.value_or(-1), 2000.0);
    EXPECT_DOUBLE_EQ(c.controls.gain.value_or(-1), 16.0);
    EXPECT_DOUBLE_EQ(c.controls.whiteBalanceK.value_or(-1), 5500.0);
    ASSERT_TRUE(c.intrinsics.has_value());
    EXPECT_DOUBLE_EQ(c.intrinsics->fyPx, 501.0);
    EXPECT_EQ(c.v4l2.device, "usb-Example_Cam-video-index0");
    EXPECT_EQ(c.v4l2.pixelFormat, V4l2PixelFormat::kMjpeg);
    EXPECT_EQ(c.v4l2.bufferCount, 3);
    EXPECT_EQ(c.v4l2.reopenInitialMs, 100);
    EXPECT_EQ(c.v4l2.reopenMaxMs, 2000);
    EXPECT_EQ(c.libcamera.camera, "1");
    EXPECT_EQ(c.libcamera.role, LibcameraRole::kVideoRecording);
    EXPECT_EQ(c.libcamera.bufferCount, 6);
    EXPECT_EQ(c.libcamera.reopenInitialMs, 300);
    EXPECT_EQ(c.libcamera.reopenMaxMs, 9000);
    EXPECT_EQ(c.recording.path, std::filesystem::path("/base/drives/a"))
        << "relative paths are relative to the configuration file's folder";
    EXPECT_EQ(c.recording.mode, ReplayMode::kRealTime);
    EXPECT_TRUE(c.recording.loop);
    EXPECT_EQ(c.pattern.kind, PatternKind::kChecker);
}

TEST(CameraConfig, DefaultsNeedOnlyTheDriver) {
    const CameraConfig c = parse("camera:\n  driver: pattern\n");
    EXPECT_EQ(c.widthPx, 640);
    EXPECT_EQ(c.output, OutputFormat::kBgr8);
    EXPECT_EQ(c.v4l2.pixelFormat, V4l2PixelFormat::kAuto);
    EXPECT_EQ(c.libcamera.reopenInitialMs, c.v4l2.reopenInitialMs)
        << "both drivers back off the same way by default";
    EXPECT_EQ(c.libcamera.reopenMaxMs, c.v4l2.reopenMaxMs);
    EXPECT_FALSE(c.controls.exposureUs.has_value());
}

TEST(CameraConfig, UnknownKeyNamesFileLineAndKey) {
    const std::string e = errorOf("camera:\n  driver: v4l2\n  v4l2:\n    devcie: /dev/video0\n");
    EXPECT_THAT(e, HasSubstr("camera.yaml:4:5"));
    EXPECT_THAT(e, HasSubstr("unknown key 'devcie'"));
}

TEST(CameraConfig, BadValuesAreNamed) {
    EXPECT_THAT(errorOf("camera:\n  driver: v4l2\n  v4l2: {pixel_format: nv12}\n"),
                HasSubstr("one of auto, yuyv, mjpeg, grey, rgb24, bgr24"));
    EXPECT_THAT(errorOf("camera:\n  driver: v4l2\n  frame_rate_hz: 0\n"),
                HasSubstr("camera.frame_rate_hz"));
    EXPECT_THAT(errorOf("camera:\n  driver: recording\n"),
                HasSubstr("needs a 'recording:' section"));
    EXPECT_THAT(errorOf("camera:\n  driver: v4l2\n  v4l2: {reopen_initial_ms: 500, "
                        "reopen_max_ms: 100}\n"),
                HasSubstr("reopen_max_ms must not be smaller"));
    EXPECT_THAT(errorOf("camera:\n  driver: libcamera\n  libcamera: {reopen_initial_ms: 500, "
                        "reopen_max_ms: 100}\n"),
                HasSubstr("reopen_max_ms must not be smaller"));
    EXPECT_THAT(errorOf("camera:\n  driver: libcamera\n  libcamera: {reopen_initial_ms: 5}\n"),
                HasSubstr("camera.libcamera.reopen_initial_ms"));
}

TEST(FrameSourceRegistry, BuiltinDriversAreRegistered) {
    const FrameSourceRegistry r = FrameSourceRegistry::withBuiltinDrivers();
    std::vector<std::string> expected = {"v4l2", "recording", "pattern"};
    if (haveLibcamera()) {
        expected.insert(expected.begin() + 1, "libcamera");
    }
    EXPECT_EQ(r.names(), expected);
    EXPECT_EQ(r.find("libcamera") != nullptr, haveLibcamera());
}

TEST(FrameSourceRegistry, UnknownDriverIsRejectedListingTheKnownOnes) {
    const FrameSourceRegistry r = FrameSourceRegistry::withBuiltinDrivers();
    SimulatedClock clock;
    CameraConfig c;
    c.driver = "firewire";
    Result<std::unique_ptr<FrameSource>> s = r.create(c, clock);
    ASSERT_FALSE(s.ok()) << "an unknown driver name must be an error";
    EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(s.error().message, HasSubstr("unknown camera driver 'firewire'"));
    EXPECT_THAT(s.error().message, HasSubstr("known drivers: v4l2"));
    EXPECT_THAT(s.error().message, HasSubstr("recording, pattern"));
}

TEST(FrameSourceRegistry, ExtraDriversCanBeRegisteredButNotTwice) {
    FrameSourceRegistry r = FrameSourceRegistry::withBuiltinDrivers();
    DriverEntry fake;
    fake.name = "fake";
    fake.create = [](const CameraConfig&, Clock&) -> Result<std::unique_ptr<FrameSource>> {
        return fail(ErrorCode::kUnsupported, "fake driver reached");
    };
    ASSERT_TRUE(r.add(fake).ok());
    EXPECT_FALSE(r.add(fake).ok()) << "a duplicate name must be rejected";
    SimulatedClock clock;
    CameraConfig c;
    c.driver = "fake";
    Result<std::unique_ptr<FrameSource>> s = r.create(c, clock);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "fake driver reached") << "the registry must call the factory";
}

TEST(SequenceGapCounter, CountsMissingSequencesAndRestartsOnReset) {
    SequenceGapCounter g;
    EXPECT_EQ(g.observe(5), 0u);
    EXPECT_EQ(g.observe(6), 0u);
    EXPECT_EQ(g.observe(9), 2u);
    EXPECT_EQ(g.observe(3), 0u) << "a sequence going backwards starts a new run";
    EXPECT_EQ(g.observe(5), 1u);
    g.reset();
    EXPECT_EQ(g.observe(100), 0u);
}

}  // namespace
}  // namespace camploc::hal
