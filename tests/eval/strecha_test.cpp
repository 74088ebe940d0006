// Regression tests of stage 2 on real data. The Strecha fountain-P11 (each image
// localized against the other ten, images downscaled to 768x512). The
// ceilings are about twice the errors measured when this test was written
// (docs/geometric.md: position median 0.022 m, p90 0.081 m; heading median
// 0.05 deg, p90 0.32 deg; 11 of 11 fixes).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/core/pose.h>
#include <camploc/core/statistics.h>
#include <camploc/eval/geometric_eval.h>

namespace camploc::localize {
namespace {

std::filesystem::path datasetsRoot() {
    if (const char* env = std::getenv("CAMPLOC_DATASETS"); env != nullptr && *env != '\0') {
        return env;
    }
    return std::filesystem::path(CAMPLOC_SOURCE_DIR) / ".." / "shared" / "datasets";
}

/// The errors of the best constant answer on the queries: always the mean
/// of their true positions and the circular mean of their true headings
/// (in-sample, so as good as a constant can be on them). Every ceiling must
/// stand at most at half the constant's error, or a localizer answering one
/// fixed pose would meet it.
struct ConstantErrors {
    double medianPositionM = 0;
    double p90PositionM = 0;
    double medianHeadingDeg = 0;
    double p90HeadingDeg = 0;
};

ConstantErrors constantAnswerErrors(const std::vector<EvalSample>& samples) {
    double x = 0, y = 0, sinSum = 0, cosSum = 0;
    for (const EvalSample& e : samples) {
        x += e.truth.xEastM;
        y += e.truth.yNorthM;
        sinSum += std::sin(e.truth.yawRad);
        cosSum += std::cos(e.truth.yawRad);
    }
    const double n = std::max<double>(1.0, static_cast<double>(samples.size()));
    x /= n;
    y /= n;
    const double yaw = std::atan2(sinSum, cosSum);
    std::vector<double> pos, head;
    for (const EvalSample& e : samples) {
        pos.push_back(std::hypot(e.truth.xEastM - x, e.truth.yNorthM - y));
        head.push_back(std::abs(radToDeg(wrapAngleRad(e.truth.yawRad - yaw))));
    }
    return {quantile(pos, 0.5), quantile(pos, 0.9), quantile(head, 0.5), quantile(head, 0.9)};
}

/// Each ceiling at most half the constant answer's error.
void expectCeilingsBelowTheConstant(const ConstantErrors& c, double p50M, double p90M,
                                    double p50Deg, double p90Deg) {
    EXPECT_LE(2 * p50M, c.medianPositionM)
        << "the median position ceiling " << p50M
        << " m is not clearly below the constant answer's " << c.medianPositionM << " m";
    EXPECT_LE(2 * p90M, c.p90PositionM)
        << "the p90 position ceiling " << p90M << " m is not clearly below the constant answer's "
        << c.p90PositionM << " m";
    EXPECT_LE(2 * p50Deg, c.medianHeadingDeg)
        << "the median heading ceiling " << p50Deg
        << " deg is not clearly below the constant answer's " << c.medianHeadingDeg << " deg";
    EXPECT_LE(2 * p90Deg, c.p90HeadingDeg)
        << "the p90 heading ceiling " << p90Deg
        << " deg is not clearly below the constant answer's " << c.p90HeadingDeg << " deg";
}

TEST(GeoStrecha, FountainLeaveOneOutWithinMeasuredCeilings) {
    const auto folder = datasetsRoot() / "strecha" / "fountain-P11";
    if (!std::filesystem::is_directory(folder)) {
        GTEST_SKIP() << "dataset folder " << folder.string() << " is absent";
    }
    Result<PosedDataset> loaded = loadStrechaFountain(folder, 0.25);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const PosedDataset& data = *loaded;
    ASSERT_EQ(data.images.size(), 11u);
    FeatureOptions fo;
    fo.maxFeatures = 1500;
    const auto samples = evaluatePosedDataset(data, leaveOneOutFolds(11), fo, LocalizeOptions{});
    const EvalSummary s = summarize(samples);
    EXPECT_EQ(s.fixes, 11) << "every image should be localized";
    EXPECT_EQ(s.continuous, 11) << "every image should get a continuous pose";
    EXPECT_LE(s.medianPositionErrorM, 0.05) << "median position error, metres";
    EXPECT_LE(s.p90PositionErrorM, 0.20) << "90th percentile position error, metres";
    EXPECT_LE(s.medianHeadingErrorDeg, 0.2) << "median heading error, degrees";
    EXPECT_LE(s.p90HeadingErrorDeg, 1.0) << "90th percentile heading error, degrees";
    // The best constant answer (mean position and heading of the eleven
    // cameras) has errors median 5.02 m, p90 7.66 m, 34.2 deg and 49.2 deg.
    expectCeilingsBelowTheConstant(constantAnswerErrors(samples), 0.05, 0.20, 0.2, 1.0);
}

// KITTI sequence 1, odd frames against even ones, with resection from the
// posed references (the car's camera is level at one height). Measured when
// this test was written (docs/geometric.md): position median 0.011 m, p90
// 0.041 m; heading median 0.01 deg, p90 0.05 deg; bearings alone gave 0.080
// / 0.188 m (measured again on 24 December: 0.011 / 0.036 m, 0.015 / 0.065
// deg). The ceilings are two to six times the measured figures, below the
// bearings' median and at most half the best constant answer's errors.
TEST(GeoKitti, ResectionAlongTheRoadWithinMeasuredCeilings) {
    const auto folder = datasetsRoot() / "kitti" / "KITTI_sequence_1";
    if (!std::filesystem::is_directory(folder)) {
        GTEST_SKIP() << "dataset folder " << folder.string() << " is absent";
    }
    Result<PosedDataset> loaded = loadKittiSequence(folder);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const PosedDataset& data = *loaded;
    ASSERT_TRUE(data.levelCameras) << "KITTI's camera is level on the car";
    FeatureOptions fo;
    fo.maxFeatures = 1500;
    LocalizeOptions lo;
    lo.positionSolve = LocalizeOptions::PositionSolve::kResectionOrBearings;
    const auto samples =
        evaluatePosedDataset(data, alternateFolds(static_cast<int>(data.images.size())), fo, lo);
    const EvalSummary s = summarize(samples);
    EXPECT_EQ(s.continuous, 25) << "every odd frame should get a continuous pose";
    EXPECT_LE(s.medianPositionErrorM, 0.03) << "median position error, metres (bearings: 0.080)";
    EXPECT_LE(s.p90PositionErrorM, 0.12) << "90th percentile position error, metres";
    EXPECT_LE(s.medianHeadingErrorDeg, 0.1) << "median heading error, degrees";
    EXPECT_LE(s.p90HeadingErrorDeg, 0.2)
        << "90th percentile heading error, degrees (measured 0.065)";
    // The best constant answer (mean position and heading of the odd
    // frames) has errors median 14.4 m, p90 26.3 m, 0.27 deg and 0.53 deg:
    // the car drives almost straight, so the heading ceilings must be tight
    // (the p90 ceiling was 0.3 deg, more than half the constant's; now
    // 0.2 deg, three times the measured 0.065 deg).
    expectCeilingsBelowTheConstant(constantAnswerErrors(samples), 0.03, 0.12, 0.1, 0.2);
}

}  // namespace
}  // namespace camploc::localize
