// A two-place map made from synthetic images, cheap enough for unit tests
// and ThreadSanitizer: place 0 ("textured", grey shapes, with a geometric
// model of 2 cells x 2 headings) and place 1 ("blue", a blue-tinted other
// canvas, no geometric model), no simulator rendering.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <camploc/geometric/geometric.h>
#include <camploc/localizer/site_map.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/site.h>
#include <camploc/topological/descriptor.h>
#include <camploc/topological/topo_map.h>
#include <camploc/topological/topo_model.h>

#include "../geometric/synthetic_place.h"

namespace camploc::localize::testing {

inline constexpr int kSyntheticWidthPx = 320;
inline constexpr int kSyntheticHeightPx = 120;

struct SyntheticCamp {
    geotest::SyntheticPlace textured{2, 2, kSyntheticWidthPx, kSyntheticHeightPx, 7};
    geotest::SyntheticPlace other{2, 2, kSyntheticWidthPx, kSyntheticHeightPx, 11};

    cv::Mat texturedView(int cell, int heading, double dxPx, unsigned seed) const {
        cv::Mat bgr;
        cv::cvtColor(textured.view(cell, heading, dxPx, 0.0, 0.0, 2.0, seed), bgr,
                     cv::COLOR_GRAY2BGR);
        return bgr;
    }
    cv::Mat blueView(int cell, int heading, double dxPx, unsigned seed) const {
        const cv::Mat g = other.view(cell, heading, dxPx, 0.0, 0.0, 2.0, seed);
        cv::Mat half = g * 0.4;
        cv::Mat bgr;
        cv::merge(std::vector<cv::Mat>{g, half, half}, bgr);
        return bgr;
    }
};

/// The map of `camp`: stage 1 from 6 training images per place, stage 2 in
/// the textured place from one posed view per cell and heading (cell c at
/// x = c m, heading h at yaw 0.5 h rad), intrinsics fx = fy = 160 px.
inline std::shared_ptr<const SiteMap> buildSyntheticMap(const SyntheticCamp& camp) {
    std::vector<Place> places(2);
    places[0].id = 1;
    places[0].name = "textured";
    places[1].id = 2;
    places[1].name = "blue";
    auto site = std::make_unique<SiteDescription>("synthetic", GeodeticOrigin{-75.1, 123.3, 3200.0},
                                                  places, std::vector<std::pair<int, int>>{{1, 2}});

    // Stage 1: a colour histogram, 6 training images per place.
    const std::string descriptor = "colour-hist-1x1";
    Result<DescriptorConfig> config = parseDescriptorName(descriptor);
    EXPECT_TRUE(config.ok());
    std::vector<cv::Mat> images;
    std::vector<int> placeOfRow;
    for (int p = 0; p < 2; ++p) {
        for (int i = 0; i < 6; ++i) {
            images.push_back(p == 0 ? camp.texturedView(i % 2, i / 2 % 2, 3.0 * i, 100 + i)
                                    : camp.blueView(i % 2, i / 2 % 2, 3.0 * i, 200 + i));
            placeOfRow.push_back(p);
        }
    }
    Result<std::vector<Eigen::MatrixXd>> raw = extractDescriptors(
        {*config}, images.size(), [&](std::size_t i) -> Result<cv::Mat> { return images[i]; }, 1);
    EXPECT_TRUE(raw.ok()) << raw.error().message;
    TopoTrainOptions train;
    train.descriptors = {descriptor};
    train.pcaComponents = 2;
    train.gmm.components = 1;
    train.threads = 1;
    Result<TopoModel> model = trainTopoModel(*raw, placeOfRow, 2, train);
    EXPECT_TRUE(model.ok()) << model.error().message;

    // Stage 2 in the textured place: one posed view per cell and heading.
    std::vector<ReferenceView> views;
    FeatureOptions features;
    for (int cell = 0; cell < 2; ++cell) {
        for (int heading = 0; heading < 2; ++heading) {
            ReferenceView v;
            v.pose.xEastM = 1.0 * cell;
            v.pose.yNorthM = 0.0;
            v.pose.yawRad = 0.5 * heading;
            v.cell = cell;
            v.headingBin = heading;
            Result<ImageFeatures> f =
                extractFeatures(camp.textured.view(cell, heading, 0.0, 0.0, 0.0, 0.0, 1), features);
            EXPECT_TRUE(f.ok()) << f.error().message;
            v.features = std::move(f).value();
            views.push_back(std::move(v));
        }
    }
    std::vector<std::unique_ptr<GeometricModel>> geometric(2);
    geometric[0] = std::make_unique<GeometricModel>(std::move(views),
                                                    CameraIntrinsics{160.0, 160.0, 160.0, 60.0},
                                                    ModelOptions{}, HeadingBins{0.0, 0.5});

    TopoMap topo;
    topo.site = std::move(site);
    topo.model = std::make_unique<TopoModel>(std::move(model).value());
    Result<std::shared_ptr<const SiteMap>> map =
        makeSiteMap(std::move(topo), std::move(geometric), "synthetic.map");
    EXPECT_TRUE(map.ok()) << map.error().message;
    return *map;
}

}  // namespace camploc::localize::testing
