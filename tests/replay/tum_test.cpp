// TUM trajectory export of the replay report: written, read back, and
// compared with what went in.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/replay/report.h>
#include <camploc/replay/tum.h>

namespace camploc::replay {
namespace {

using ::testing::HasSubstr;

constexpr MonotonicNs kFrameNs = 100 * kNsPerMillisecond;  // 10 Hz
constexpr MonotonicNs kStartNs = 1'000'000'000;

/// 12 frames along a curve; every third estimate has no site position.
struct Drive {
    std::vector<TruthFrame> truth;
    std::vector<Estimate> estimates;
};

Drive drive() {
    Drive d;
    for (int i = 0; i < 12; ++i) {
        TruthFrame f;
        f.sequence = static_cast<std::uint64_t>(i);
        f.captureNs = kStartNs + i * kFrameNs;
        f.pose.xEastM = 2.0 * i;
        f.pose.yNorthM = -1.0 + 0.1 * i * i;
        f.pose.yawRad = -3.0 + 0.5 * i;  // crosses +-pi
        f.pose.yawRad = std::remainder(f.pose.yawRad, 2 * std::numbers::pi);
        f.placeId = 1;
        d.truth.push_back(f);
        Estimate e;
        e.sendNs = f.captureNs + 30 * kNsPerMillisecond;
        e.ageS = 0.030;
        e.placeId = 1;
        e.mode = 2;
        if (i % 3 != 2) {
            e.xEastM = f.pose.xEastM + 0.25;
            e.yNorthM = f.pose.yNorthM - 0.5;
            e.yawRad = std::remainder(f.pose.yawRad + 0.1, 2 * std::numbers::pi);
            e.poseSource = 0;
        }
        d.estimates.push_back(e);
    }
    return d;
}

double yawDiff(double a, double b) {
    return std::abs(std::remainder(a - b, 2 * std::numbers::pi));
}

TEST(ReplayTum, EstimatesAndTruthReadBack) {
    const Drive d = drive();
    const ReplayReport r = computeReport(d.truth, d.estimates, {}, ReportOptions{});
    const std::string estText = formatTum(estimatedTrajectory(r));
    const std::string gtText = formatTum(truthTrajectory(r));
    EXPECT_THAT(estText, ::testing::StartsWith("# timestamp tx ty tz qx qy qz qw\n"));
    Result<std::vector<TumPose>> est = parseTum(estText, "est.tum");
    Result<std::vector<TumPose>> gt = parseTum(gtText, "est.tum.gt");
    ASSERT_TRUE(est) << est.error().message;
    ASSERT_TRUE(gt) << gt.error().message;
    // 12 frames, frames 2, 5, 8 and 11 without a position.
    ASSERT_EQ(est->size(), 8u) << "expected one line per estimate with a position\n" << estText;
    ASSERT_EQ(gt->size(), 8u) << "expected the truth of the same frames\n" << gtText;
    std::size_t k = 0;
    for (int i = 0; i < 12; ++i) {
        if (i % 3 == 2) {
            continue;
        }
        const TruthFrame& t = d.truth[static_cast<std::size_t>(i)];
        const Estimate& e = d.estimates[static_cast<std::size_t>(i)];
        const TumPose& pe = (*est)[k];
        const TumPose& pg = (*gt)[k];
        ++k;
        const double timeS = static_cast<double>(t.captureNs) * 1e-9;
        EXPECT_NEAR(pe.timeS, timeS, 1e-9) << "frame " << i << ": the frame's capture time";
        EXPECT_NEAR(pg.timeS, timeS, 1e-9) << "frame " << i;
        EXPECT_NEAR(pe.x, *e.xEastM, 1e-6) << "frame " << i;
        EXPECT_NEAR(pe.y, *e.yNorthM, 1e-6) << "frame " << i;
        EXPECT_NEAR(pe.z, 0.0, 1e-12) << "frame " << i;
        EXPECT_NEAR(pg.x, t.pose.xEastM, 1e-6) << "frame " << i;
        EXPECT_NEAR(pg.y, t.pose.yNorthM, 1e-6) << "frame " << i;
        EXPECT_LT(yawDiff(tumYawRad(pe), *e.yawRad), 1e-8) << "frame " << i << ": estimated yaw";
        EXPECT_LT(yawDiff(tumYawRad(pg), t.pose.yawRad), 1e-8) << "frame " << i << ": true yaw";
        // A unit quaternion, rotation about z only.
        EXPECT_NEAR(pe.qx * pe.qx + pe.qy * pe.qy + pe.qz * pe.qz + pe.qw * pe.qw, 1.0, 1e-8);
        EXPECT_NEAR(pe.qx, 0.0, 1e-12);
        EXPECT_NEAR(pe.qy, 0.0, 1e-12);
    }
    EXPECT_EQ(truthTrajectory(r, true).size(), 12u) << "allFrames: every recorded frame";
}

TEST(ReplayTum, YawOfAQuaternionAboutZ) {
    TumPose p;
    p.qz = std::sin(0.5 * 2.0);
    p.qw = std::cos(0.5 * 2.0);
    EXPECT_NEAR(tumYawRad(p), 2.0, 1e-12);
}

TEST(ReplayTum, BadLinesNameTheLineAndField) {
    Result<std::vector<TumPose>> few = parseTum("# c\n1 2 3\n", "a.tum");
    ASSERT_FALSE(few);
    EXPECT_THAT(few.error().message, HasSubstr("a.tum:2: expected 8 fields"));
    Result<std::vector<TumPose>> bad = parseTum("\n1 2 3 4 5 6 x 8\n", "b.tum");
    ASSERT_FALSE(bad);
    EXPECT_THAT(bad.error().message, HasSubstr("b.tum:2: qz: expected a number, found 'x'"));
}

}  // namespace
}  // namespace camploc::replay
