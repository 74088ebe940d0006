// Renderer geometry, determinism and the direction each condition moves the image.
#include <cmath>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <camploc/sim/camera.h>
#include <camploc/sim/conditions.h>
#include <camploc/sim/renderer.h>

#include "sim_test_util.h"

namespace camploc::sim {
namespace {

using testing::sampleCamp;

// A black board 10 m east of the origin, facing west, with white markers.
const char* kBoardScene = R"(
site:
  name: board
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
materials:
  black: {texture: solid, colour: [0, 0, 0]}
  white: {texture: solid, colour: [255, 255, 255]}
structures:
  - {type: panel, centre_m: [10.05, 0], width_m: 8, height_m: 5, facing_deg: 180, material: black}
  - {type: panel, centre_m: [10, 0.8], width_m: 0.3, height_m: 0.3, base_m: 1.9, facing_deg: 180, material: white}
  - {type: panel, centre_m: [10, -1.5], width_m: 2, height_m: 1, base_m: 1.0, facing_deg: 180, material: white}
places:
  - {id: 1, name: field, rect_m: [-5, -5, 30, 5]}
)";

cv::Mat grey(const cv::Mat& bgr) {
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    return g;
}

double meanOf(const cv::Mat& img) {
    return cv::mean(grey(img))[0];
}

double stdOf(const cv::Mat& img) {
    cv::Scalar m, s;
    cv::meanStdDev(grey(img), m, s);
    return s[0];
}

double sharpness(const cv::Mat& img) {
    cv::Mat lap;
    cv::Laplacian(grey(img), lap, CV_64F);
    cv::Scalar m, s;
    cv::meanStdDev(lap, m, s);
    return s[0] * s[0];
}

Conditions preset(const std::string& text) {
    Result<Conditions> c = parseConditions(text);
    EXPECT_TRUE(c.ok()) << text;
    return c.valueOr(Conditions{});
}

SitePose poseAt(double x, double y, double yawDeg) {
    SitePose p;
    p.xEastM = x;
    p.yNorthM = y;
    p.yawRad = wrapAngleRad(degToRad(yawDeg));
    return p;
}

TEST(SimCamera, ProjectsKnownPointsAnalytically) {
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0, 1.5, 0.0);
    EXPECT_NEAR(cam.fxPx, 320.0, 1e-9) << "90 degrees over 640 px is f = 320 px";
    // Straight ahead at lens height: the principal point.
    auto p = projectPoint(cam, poseAt(0, 0, 0), {10, 0, 1.5});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), 319.5, 1e-9);
    EXPECT_NEAR(p->y(), 119.5, 1e-9);
    // Looking east, south is to the right and up is up.
    p = projectPoint(cam, poseAt(0, 0, 0), {10, -1, 2.5});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), 319.5 + 32.0, 1e-9);
    EXPECT_NEAR(p->y(), 119.5 - 32.0, 1e-9);
    // Looking north (yaw 90 degrees), east is to the right.
    p = projectPoint(cam, poseAt(0, 0, 90), {2, 10, 1.5});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), 319.5 + 64.0, 1e-9);
    // Behind the camera: nothing.
    EXPECT_FALSE(projectPoint(cam, poseAt(0, 0, 0), {-5, 0, 1.5}).has_value());
    // Pitched up by atan(0.1): a point 1 m above the lens at 10 m is at the centre.
    const CameraModel up =
        CameraModel::withFieldOfView(640, 240, 90.0, 1.5, radToDeg(std::atan(0.1)));
    p = projectPoint(up, poseAt(0, 0, 0), {10, 0, 2.5});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->y(), 119.5, 1e-9);
}

TEST(SimRender, KnownPointLandsOnThePredictedPixel) {
    const std::unique_ptr<Scene> scene = parseScene(kBoardScene, "board.yaml");
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0);
    const Renderer renderer(*scene, cam);
    for (const SitePose& pose : {poseAt(0, 0, 0), poseAt(1.3, 0.4, 6.0), poseAt(-2, -0.7, -3.5)}) {
        const cv::Mat g = grey(renderer.renderClean(pose));
        const auto predicted = projectPoint(cam, pose, {10, 0.8, 2.05});
        ASSERT_TRUE(predicted.has_value());
        // Intensity-weighted centroid of the white marker in a window around it.
        const cv::Rect win(static_cast<int>(predicted->x()) - 12,
                           static_cast<int>(predicted->y()) - 12, 25, 25);
        double sw = 0, sx = 0, sy = 0;
        for (int r = win.y; r < win.y + win.height; ++r) {
            for (int c = win.x; c < win.x + win.width; ++c) {
                const double w = std::max(0.0, g.at<uchar>(r, c) - 60.0);
                sw += w;
                sx += w * c;
                sy += w * r;
            }
        }
        ASSERT_GT(sw, 0) << "marker not found near the predicted pixel";
        EXPECT_NEAR(sx / sw, predicted->x(), 0.5) << "column of the marker's centre";
        EXPECT_NEAR(sy / sw, predicted->y(), 0.5) << "row of the marker's centre";
    }
}

TEST(SimRender, HeadOnQuadHasTheExpectedSize) {
    const std::unique_ptr<Scene> scene = parseScene(kBoardScene, "board.yaml");
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0);
    const Renderer renderer(*scene, cam);
    const cv::Mat g = grey(renderer.renderClean(poseAt(0, 0, 0)));
    // The 2 m x 1 m quad at 10 m: 64 x 32 pixels, centred at (319.5 + 48, 119.5).
    const int row = 119, col = 367;
    int width = 0, height = 0;
    for (int c = 0; c < g.cols; ++c) {
        width += g.at<uchar>(row, c) > 110 && std::abs(c - col) < 50;
    }
    for (int r = 0; r < g.rows; ++r) {
        height += g.at<uchar>(r, col) > 110 && std::abs(r - row) < 40;  // not the snow below
    }
    EXPECT_NEAR(width, 64, 1) << "2 m at 10 m with f = 320 px";
    EXPECT_NEAR(height, 32, 1) << "1 m at 10 m with f = 320 px";
}

TEST(SimRender, NearerFacesHideFartherOnesWhateverTheDrawingOrder) {
    const std::unique_ptr<Scene> scene = parseScene(kBoardScene, "board.yaml");
    const Renderer renderer(*scene, CameraModel::withFieldOfView(640, 240, 90.0));
    // From far to the side the white quad (0.05 m in front of the board)
    // must still cover the board where it is.
    const cv::Mat g = grey(renderer.renderClean(poseAt(0, -6, 20)));
    cv::Mat white = g > 110;
    EXPECT_GT(cv::countNonZero(white), 500) << "the white quad should stay visible";
}

TEST(SimRender, SameInputsGiveTheSameImageByteForByte) {
    const Renderer renderer(sampleCamp(), CameraModel::withFieldOfView(640, 240, 90.0));
    const SitePose pose = poseAt(0, -80, 45);
    const Conditions c = preset("blowing-snow+noise+motion-blur");
    const std::uint64_t h1 = imageHash(renderer.render(pose, c, 42));
    const std::uint64_t h2 = imageHash(renderer.render(pose, c, 42));
    EXPECT_EQ(h1, h2) << "two renders of the same pose, conditions and seed";
    EXPECT_NE(h1, imageHash(renderer.render(pose, c, 43))) << "another seed, other noise";
    // Rendering on two threads at once gives the same bytes.
    std::uint64_t t1 = 0, t2 = 0;
    std::thread a([&] { t1 = imageHash(renderer.render(pose, c, 42)); });
    std::thread b([&] { t2 = imageHash(renderer.render(pose, c, 42)); });
    a.join();
    b.join();
    EXPECT_EQ(t1, h1);
    EXPECT_EQ(t2, h1);
    // A fresh scene load and renderer reproduce it too.
    const std::unique_ptr<Scene> again =
        loadScene(testing::sourceDir() / "config/sites/sample-camp.scene.yaml");
    const Renderer renderer2(*again, CameraModel::withFieldOfView(640, 240, 90.0));
    EXPECT_EQ(imageHash(renderer2.render(pose, c, 42)), h1) << "after reloading the scene";
}

class SimConditions : public ::testing::Test {
protected:
    SimConditions() : renderer_(sampleCamp(), CameraModel::withFieldOfView(640, 240, 90.0)) {}
    cv::Mat render(const std::string& conditions) const {
        return renderer_.render(pose_, preset(conditions), 7);
    }
    Renderer renderer_;
    SitePose pose_ = poseAt(0, -80, 45);  // the patio, facing its boards
};

TEST_F(SimConditions, ExposureMovesTheMean) {
    const double base = meanOf(render("overcast"));
    EXPECT_GT(meanOf(render("sky=overcast;ev=0.5")), base + 5) << "+0.5 EV should brighten";
    EXPECT_LT(meanOf(render("sky=overcast;ev=-1")), base - 40) << "-1 EV should darken a lot";
}

TEST_F(SimConditions, FlatLightAndWhiteoutRemoveContrast) {
    const double base = stdOf(render("overcast"));
    ASSERT_GT(base, 15) << "the patio view should have contrast to begin with";
    EXPECT_LT(stdOf(render("flat-light")), 0.5 * base) << "flat light: contrast 0.35";
    EXPECT_LT(stdOf(render("whiteout")), 0.25 * base) << "whiteout: almost nothing left";
}

TEST_F(SimConditions, BlowingSnowLowersContrastAndBrightensDarkThings) {
    const cv::Mat clean = render("overcast");
    const cv::Mat snow = render("blowing-snow");
    EXPECT_LT(stdOf(snow), 0.9 * stdOf(clean)) << "blowing snow should lower contrast";
    EXPECT_GT(meanOf(snow), meanOf(clean) - 1.0) << "fog and streaks do not darken";
    cv::Mat darkMask = grey(clean) < 80;
    ASSERT_GT(cv::countNonZero(darkMask), 100);
    EXPECT_GT(cv::mean(grey(snow), darkMask)[0], cv::mean(grey(clean), darkMask)[0] + 10)
        << "dark surfaces should pale in blowing snow";
}

TEST_F(SimConditions, NoiseHasTheDissertationsVariance) {
    const cv::Mat clean = render("overcast");
    const cv::Mat noisy = render("overcast+noise");
    // Variance of the difference on [0, 1], away from clipping at 0 and 255.
    double s = 0, s2 = 0;
    long n = 0;
    for (int r = 0; r < clean.rows; ++r) {
        for (int c = 0; c < clean.cols; ++c) {
            const cv::Vec3b a = clean.at<cv::Vec3b>(r, c);
            const cv::Vec3b b = noisy.at<cv::Vec3b>(r, c);
            for (int k = 0; k < 3; ++k) {
                if (a[k] < 50 || a[k] > 205) {
                    continue;
                }
                const double d = (b[k] - a[k]) / 255.0;
                s += d;
                s2 += d * d;
                ++n;
            }
        }
    }
    ASSERT_GT(n, 20000) << "need enough unclipped samples";
    const double var = s2 / n - (s / n) * (s / n);
    EXPECT_NEAR(var, kDissertationNoiseVariance, 0.1 * kDissertationNoiseVariance)
        << "Gaussian noise of variance 0.003 on [0, 1] (8-bit rounding adds 1/12 level^2)";
    EXPECT_NEAR(s / n, 0.0, 0.002) << "the noise is zero-mean";
}

TEST_F(SimConditions, MotionBlurRemovesDetail) {
    const double base = sharpness(render("overcast"));
    EXPECT_LT(sharpness(render("motion-blur")), 0.5 * base) << "6 px horizontal blur";
    EXPECT_LT(sharpness(render("sky=overcast;blur=6@30")), 0.5 * base) << "6 px slanted blur";
}

TEST(SimConditionsLight, LowSunRaisesSnowReliefContrastAndClearSkyIsBlue) {
    // Looking west from the board scene's origin: open snow and sky only.
    const std::unique_ptr<Scene> scene = parseScene(kBoardScene, "board.yaml");
    const Renderer renderer(*scene, CameraModel::withFieldOfView(640, 240, 90.0));
    const SitePose pose = poseAt(0, 0, 180);
    auto render = [&](const std::string& c) { return renderer.render(pose, preset(c), 7); };
    auto groundStd = [&](const std::string& c) {
        const cv::Mat g = grey(render(c));
        cv::Scalar m, sd;
        cv::meanStdDev(g.rowRange(g.rows - 40, g.rows), m, sd);
        return sd[0];
    };
    const double overcast = groundStd("overcast");
    const double high = groundStd("sky=clear;sun_el=40;sun_az=300");
    const double low = groundStd("sky=clear;sun_el=4;sun_az=300");
    EXPECT_GT(low, 1.2 * high) << "a low sun rakes the sastrugi";
    EXPECT_GT(low, 2.0 * overcast) << "overcast light is flat";
    auto skyBlueness = [&](const std::string& c) {
        const cv::Scalar m = cv::mean(render(c).rowRange(0, 10));
        return m[0] - m[2];  // blue minus red
    };
    EXPECT_GT(skyBlueness("clear"), 40.0) << "a clear polar sky is blue";
    EXPECT_LT(std::abs(skyBlueness("overcast")), 10.0) << "an overcast sky is grey";
}

TEST(SimConditionsText, FormatParsesBackAndBadTextIsRefused) {
    std::mt19937_64 rng(5);
    for (int i = 0; i < 200; ++i) {
        const Conditions c = randomConditions(ConditionMix{}, rng);
        const std::string text = formatConditions(c);
        EXPECT_EQ(text.find(','), std::string::npos) << "manifest fields cannot hold commas";
        Result<Conditions> back = parseConditions(text);
        ASSERT_TRUE(back.ok()) << text << ": " << back.error().message;
        EXPECT_EQ(formatConditions(*back), text);
    }
    EXPECT_FALSE(parseConditions("sky=foggy").ok());
    EXPECT_FALSE(parseConditions("fog=-1").ok());
    EXPECT_FALSE(parseConditions("colour=3").ok());
    EXPECT_FALSE(parseConditions("overcast+sunset").ok());
    const Result<Conditions> noisy = parseConditions("overcast+noise");
    ASSERT_TRUE(noisy.ok());
    EXPECT_DOUBLE_EQ(noisy->noiseVariance, 0.003);
}

TEST(SimConditionsText, IndoorMixNeverHasWeather) {
    std::mt19937_64 rng(9);
    ConditionMix indoor;
    indoor.indoor = true;
    int noisy = 0;
    for (int i = 0; i < 400; ++i) {
        const Conditions c = randomConditions(indoor, rng);
        EXPECT_EQ(c.fogPerM, 0.0);
        EXPECT_EQ(c.streaks, 0);
        EXPECT_EQ(c.contrast, 1.0);
        noisy += c.noiseVariance > 0;
    }
    EXPECT_NEAR(noisy / 400.0, indoor.noiseFraction, 0.07) << "share of noisy images";
}

}  // namespace
}  // namespace camploc::sim
