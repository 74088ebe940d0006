// Regression tests of stage 2 on real data. The Strecha fountain-P11 (each image
// localized against the other ten, images downscaled to 768x512). The
// ceilings are about twice the errors measured when this test was written
// (docs/geometric.md: position median 0.022 m, p90 0.081 m; heading median
// 0.05 deg, p90 0.32 deg; 11 of 11 fixes).
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include <camploc/eval/geometric_eval.h>

namespace camploc::localize {
namespace {

std::filesystem::path datasetsRoot() {
    if (const char* env = std::getenv("CAMPLOC_DATASETS"); env != nullptr && *env != '\0') {
        return env;
    }
    return std::filesystem::path(CAMPLOC_SOURCE_DIR) / ".." / "shared" / "datasets";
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
}

// KITTI sequence 1, odd frames against even ones, with resection from the
// posed references (the car's camera is level at one height). Measured when
// this test was written (docs/geometric.md): position median 0.011 m, p90
// 0.041 m; heading median 0.01 deg, p90 0.05 deg; bearings alone gave 0.080
// / 0.188 m. The ceilings are two to six times the measured figures and
// below the bearings' median.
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
    EXPECT_LE(s.p90HeadingErrorDeg, 0.3) << "90th percentile heading error, degrees";
}

}  // namespace
}  // namespace camploc::localize
