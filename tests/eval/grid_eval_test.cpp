// Tests of the grid evaluation helpers (localize/geometric_eval.h): the
// ten-fold split, the dissertation's noise and the survey grid loader.
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include <camploc/eval/geometric_eval.h>

namespace camploc::localize {
namespace {

TEST(GeoGridEval, StratifiedFoldsCoverEveryCellAndQueryEachImageOnce) {
    std::vector<int> cells, headings;
    for (int c = 0; c < 4; ++c) {
        for (int h = 0; h < 8; ++h) {
            for (int i = 0; i < 10; ++i) {
                cells.push_back(c);
                headings.push_back(h);
            }
        }
    }
    const auto folds = stratifiedFolds(cells, headings, 10, 3);
    ASSERT_EQ(folds.size(), 10u);
    std::vector<int> queried(cells.size(), 0);
    for (const auto& [refs, queries] : folds) {
        EXPECT_EQ(refs.size() + queries.size(), cells.size()) << "a fold splits all images";
        EXPECT_EQ(queries.size(), 32u) << "10 images per (cell, heading): one of each per fold";
        std::set<std::pair<int, int>> seen;
        for (int q : queries) {
            ++queried[q];
            seen.insert({cells[q], headings[q]});
        }
        EXPECT_EQ(seen.size(), 32u) << "every (cell, heading) in every fold's test set";
        const std::set<int> refSet(refs.begin(), refs.end());
        for (int q : queries) {
            EXPECT_EQ(refSet.count(q), 0u) << "image " << q << " is both query and reference";
        }
    }
    for (std::size_t i = 0; i < queried.size(); ++i) {
        EXPECT_EQ(queried[i], 1) << "image " << i << " must be a query exactly once";
    }
    EXPECT_NE(stratifiedFolds(cells, headings, 10, 4)[0].second, folds[0].second)
        << "another seed gives another split";
    // Fewer images per heading than folds: the deal continues across the
    // headings of a cell, so every fold still holds every cell.
    std::vector<int> c2, h2;
    for (int c = 0; c < 3; ++c) {
        for (int h = 0; h < 8; ++h) {
            for (int i = 0; i < 3; ++i) {
                c2.push_back(c);
                h2.push_back(h);
            }
        }
    }
    for (const auto& [refs, queries] : stratifiedFolds(c2, h2, 10, 1)) {
        std::set<int> seen;
        for (int q : queries) {
            seen.insert(c2[q]);
        }
        EXPECT_EQ(seen.size(), 3u) << "every cell in every fold";
    }
}

TEST(GeoGridEval, NoiseHasTheRequestedVarianceOnUnitIntensities) {
    const cv::Mat grey(200, 300, CV_8UC1, cv::Scalar(128));
    const cv::Mat noisy = addGaussianNoise(grey, 0.003, 9);
    cv::Mat diff;
    noisy.convertTo(diff, CV_64F, 1.0 / 255.0);
    diff -= 128.0 / 255.0;
    cv::Scalar mean, sd;
    cv::meanStdDev(diff, mean, sd);
    EXPECT_NEAR(sd[0] * sd[0], 0.003, 0.0003) << "variance 0.003 on [0, 1] intensities";
    EXPECT_NEAR(mean[0], 0.0, 0.003) << "zero-mean noise";
    EXPECT_EQ(cv::norm(noisy, addGaussianNoise(grey, 0.003, 9), cv::NORM_INF), 0.0)
        << "deterministic for a seed";
}

TEST(GeoGridEval, LoadsOneGridOfASurveyAndNamesTheOthers) {
    const auto dir =
        std::filesystem::temp_directory_path() /
        ("camploc-grid-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::create_directories(dir);
    {
        std::ofstream m(dir / "manifest.csv");
        m << "image,place_id,x_m,y_m,yaw_deg,grid,cell,heading_bin,conditions\n"
          << "images/a/c00_h0_00.png,20,1.0,2.0,0.5,a,0,0,overcast\n"
          << "images/a/c01_h1_00.png,20,1.3,2.0,180.5,a,1,1,overcast\n"
          << "images/b/c00_h0_00.png,21,5.0,2.0,0.0,b,0,0,overcast\n"
          << "images/p/00000.png,20,1.0,2.0,10.0,,,,overcast\n";
        std::ofstream c(dir / "camera.yaml");
        c << "camera:\n  model: pinhole\n  width_px: 640\n  height_px: 240\n  fx_px: 320\n"
             "  fy_px: 321\n  cx_px: 319.5\n  cy_px: 119.5\n  height_m: 1.5\n  pitch_deg: 0\n";
    }
    Result<GridDataset> loaded = loadSurveyGrid(dir, "a");
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const GridDataset& g = *loaded;
    ASSERT_EQ(g.images.size(), 2u) << "only grid a's images";
    EXPECT_EQ(g.cells[1], 1);
    EXPECT_EQ(g.headingBins[1], 1);
    EXPECT_DOUBLE_EQ(g.intrinsics.fyPx, 321.0);
    EXPECT_NEAR(radToDeg(g.bins.binWidthRad), 180.0, 1e-9) << "two heading bins seen";
    EXPECT_NEAR(radToDeg(g.bins.binZeroYawRad), 0.5, 1e-6) << "bin zero from the labelled yaws";
    EXPECT_EQ(g.images[0].image, dir / "images/a/c00_h0_00.png");
    Result<GridDataset> missing = loadSurveyGrid(dir, "garage-1ft");
    ASSERT_FALSE(missing.ok()) << "a missing grid must be an error";
    EXPECT_NE(missing.error().message.find("grids present: a, b"), std::string::npos)
        << "the error lists the grids the survey has: " << missing.error().message;
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace camploc::localize
