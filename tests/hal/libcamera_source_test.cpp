// The libcamera driver's no-camera path on the real camera manager: a clear
// message listing what libcamera found. Runs whenever the build has
// libcamera; the loss and reopen handling is tested on fakes in
// libcamera_reopen_test.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/hal/camera.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

TEST(LibcameraSource, UnknownCameraFailsListingWhatWasFound) {
    if (!haveLibcamera()) {
        GTEST_SKIP() << "this build has no libcamera driver (libcamera-dev not found)";
    }
    SystemClock clock;
    CameraConfig c;
    c.driver = "libcamera";
    c.libcamera.camera = "camploc-test-no-such-camera";
    Result<std::unique_ptr<FrameSource>> s =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    ASSERT_TRUE(s.ok()) << s.error().message;
    Status st = (*s)->start();
    ASSERT_FALSE(st.ok()) << "a camera id nobody has must not start";
    EXPECT_EQ(st.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(st.error().message, HasSubstr("camera 'camploc-test-no-such-camera' not found"));
    EXPECT_THAT(st.error().message, HasSubstr("libcamera found "));
    EXPECT_EQ((*s)->status().lastError, st.error().message);
    EXPECT_EQ((*s)->status().state, SourceState::kLost)
        << "a camera that is not there yet is looked up again with backoff";
    Result<Frame> f = (*s)->next(1'000'000);
    ASSERT_FALSE(f.ok()) << "no frames from a camera that did not start";
    EXPECT_EQ(f.error().code, ErrorCode::kDeviceLost);
    EXPECT_THAT(f.error().message, HasSubstr("next reopen in"));
}

TEST(LibcameraSource, EnumerationAgreesWithTheNoCameraMessage) {
    if (!haveLibcamera()) {
        GTEST_SKIP() << "this build has no libcamera driver";
    }
    const FrameSourceRegistry r = FrameSourceRegistry::withBuiltinDrivers();
    const DriverEntry* d = r.find("libcamera");
    ASSERT_NE(d, nullptr);
    ASSERT_TRUE(d->enumerate);
    Result<std::vector<CameraDescription>> cams = d->enumerate();
    ASSERT_TRUE(cams.ok()) << cams.error().message;
    SystemClock clock;
    CameraConfig c;
    c.driver = "libcamera";
    c.libcamera.camera = std::to_string(cams->size());  // one past the last index
    Result<std::unique_ptr<FrameSource>> s = r.create(c, clock);
    ASSERT_TRUE(s.ok());
    Status st = (*s)->start();
    ASSERT_FALSE(st.ok()) << "index " << cams->size() << " is past the last camera";
    EXPECT_THAT(st.error().message,
                HasSubstr("libcamera found " + std::to_string(cams->size()) + " camera"));
}

}  // namespace
}  // namespace camploc::hal
