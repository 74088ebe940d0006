#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/yaml.h>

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

TEST(CameraIntrinsics, ValidMeansWithinTheBounds) {
    EXPECT_TRUE(kSurvey.valid());
    EXPECT_TRUE((CameraIntrinsics{300.0, 300.0, -50.0, 2000.0}.valid()))
        << "a principal point outside the image is allowed";
    EXPECT_FALSE(CameraIntrinsics{}.valid()) << "zero focal lengths";
    EXPECT_FALSE((CameraIntrinsics{300.0, 2e6, 319.5, 119.5}.valid()));
    EXPECT_FALSE((CameraIntrinsics{300.0, 300.0, 2e6, 119.5}.valid()));
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_FALSE((CameraIntrinsics{inf, 300.0, 319.5, 119.5}.valid()));
    EXPECT_FALSE((CameraIntrinsics{300.0, 300.0, 319.5, std::nan("")}.valid()));
}

TEST(CameraIntrinsics, ParsedWithTheSameBounds) {
    YamlMap ok = loadYamlString("{fx_px: 300, fy_px: 301, cx_px: 319.5, cy_px: 119.5}", "k.yaml");
    const CameraIntrinsics k = parseCameraIntrinsics(ok);
    EXPECT_EQ(k, (CameraIntrinsics{300.0, 301.0, 319.5, 119.5}));
    EXPECT_TRUE(k.valid());

    YamlMap zero = loadYamlString("{fx_px: 0, fy_px: 300, cx_px: 0, cy_px: 0}", "k.yaml");
    try {
        (void)parseCameraIntrinsics(zero);
        ADD_FAILURE() << "a zero focal length is out of bounds";
    } catch (const ConfigError& e) {
        EXPECT_THAT(e.what(), ::testing::HasSubstr("fx_px: expected a number in [0.001, 1000000]"));
    }
    YamlMap missing = loadYamlString("{fx_px: 300, fy_px: 300, cx_px: 0}", "k.yaml");
    EXPECT_THROW((void)parseCameraIntrinsics(missing), ConfigError);
}

}  // namespace
}  // namespace camploc
