#include <gtest/gtest.h>

#include <camploc/core/camera_intrinsics.h>

namespace camploc {
namespace {

// A 640 x 240 survey camera (principal point at the centre pixel).
const CameraIntrinsics kSurvey{300.0, 300.0, 319.5, 119.5};

TEST(CameraIntrinsics, ScaledKeepsPixelCentres) {
    const CameraIntrinsics half = kSurvey.scaled(0.5);
    EXPECT_DOUBLE_EQ(half.fxPx, 150.0);
    EXPECT_DOUBLE_EQ(half.fyPx, 150.0);
    // The centre of a 640-wide image (319.5) is the centre of a 320-wide one.
    EXPECT_DOUBLE_EQ(half.cxPx, 159.5) << "expected (319.5 + 0.5) * 0.5 - 0.5";
    EXPECT_DOUBLE_EQ(half.cyPx, 59.5);
}

TEST(CameraIntrinsics, ForWidthScalesOnlyAnotherWidth) {
    EXPECT_EQ(kSurvey.forWidth(640), kSurvey) << "the survey's own width: unchanged";
    EXPECT_EQ(kSurvey.forWidth(641), kSurvey) << "within 2 px of the calibrated width: unchanged";
    EXPECT_EQ(kSurvey.forWidth(0), kSurvey) << "no width known: unchanged";
    const CameraIntrinsics half = kSurvey.forWidth(320);
    EXPECT_EQ(half, kSurvey.scaled(0.5)) << "a 320-wide frame: the survey camera at half size";
    const CameraIntrinsics twice = kSurvey.forWidth(1280);
    EXPECT_DOUBLE_EQ(twice.fxPx, 600.0);
    EXPECT_DOUBLE_EQ(twice.cxPx, 639.5);
}

}  // namespace
}  // namespace camploc
