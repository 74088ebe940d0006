// The geometric map sections: building per-place models from a survey,
// writing them to a map file and reading them back.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/core/yaml.h>
#include <camploc/geometric/geo_map.h>
#include <camploc/mapping/geo_build.h>

#include "../geometric/synthetic_place.h"

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;

const char* kSite = R"(site:
  name: geo-camp
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
places:
  - id: 3
    name: patio
    grids: [{name: g, origin_m: [1, 2], spacing_m: 0.5, rows: 1, cols: 3, headings: 4}]
  - {id: 7, name: dome}
  - {id: 9, name: tents}
edges:
  - [3, 7]
  - [7, 9]
)";

constexpr int kCells = 3;
constexpr int kHeadings = 4;

SiteDescription site() {
    return parseSiteDescription(kSite, "site.yaml");
}

CameraIntrinsics intrinsics() {
    return CameraIntrinsics{200.0, 200.0, 159.5, 59.5};
}

/// A survey: place 3 has a 3-cell x 4-heading grid (one image each, with
/// labels), place 7 has five free posed views, place 9 only unposed images.
SurveyManifest writeSurvey(const std::filesystem::path& dir) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "images");
    const geotest::SyntheticPlace grid(kCells, kHeadings, 320, 120, 7);
    const geotest::SyntheticPlace free(5, 1, 320, 120, 11);
    std::vector<SurveyImage> images;
    auto add = [&](const cv::Mat& m, const std::string& name, int placeId) -> SurveyImage& {
        cv::imwrite((dir / name).string(), m);
        images.push_back({});
        images.back().image = name;
        images.back().placeId = placeId;
        return images.back();
    };
    for (int c = 0; c < kCells; ++c) {
        for (int h = 0; h < kHeadings; ++h) {
            SurveyImage& s =
                add(grid.view(c, h, 0, 0, 0, 0, 0),
                    "images/g_c" + std::to_string(c) + "_h" + std::to_string(h) + ".png", 3);
            SitePose p;
            p.xEastM = 1.0 + 0.5 * c;
            p.yNorthM = 2.0;
            p.yawRad = wrapAngleRad(h * std::numbers::pi / 2);
            s.pose = p;
            s.gridLabel = SurveyGridLabel{"g", c, h};
        }
    }
    for (int i = 0; i < 5; ++i) {
        SurveyImage& s =
            add(free.view(i, 0, 0, 0, 0, 0, 0), "images/dome_" + std::to_string(i) + ".png", 7);
        SitePose p;
        p.xEastM = 10.0 + i;
        p.yNorthM = -4.0;
        p.yawRad = 0.3 * i;
        s.pose = p;
    }
    for (int i = 0; i < 2; ++i) {
        add(free.view(i, 0, 5, 5, 0, 0, 0), "images/tents_" + std::to_string(i) + ".png", 9);
    }
    saveSurveyManifest(images, dir / "manifest.csv");
    return loadSurveyManifest(dir / "manifest.csv");
}

FeatureOptions features() {
    FeatureOptions f;
    f.maxFeatures = 200;
    return f;
}

std::filesystem::path tmp(const std::string& name) {
    return std::filesystem::path(testing::TempDir()) / name;
}

TEST(GeoMapBuild, LabelsGridAndFreeViewsAndSkipsUnposedPlaces) {
    const SurveyManifest survey = writeSurvey(tmp("geo_map_build"));
    auto models = buildGeometricModels(survey, site(), intrinsics(), features(), ModelOptions{});
    ASSERT_TRUE(models.ok()) << models.error().message;
    ASSERT_EQ(models->size(), 3u);
    ASSERT_NE((*models)[0], nullptr) << "the grid place has posed images";
    ASSERT_NE((*models)[1], nullptr) << "the dome has posed images";
    EXPECT_EQ((*models)[2], nullptr) << "the tents have no posed image: expected no model";

    const GeometricModel& g = *(*models)[0];
    ASSERT_EQ(g.views().size(), static_cast<std::size_t>(kCells * kHeadings));
    EXPECT_EQ(g.cells().size(), static_cast<std::size_t>(kCells));
    EXPECT_NEAR(g.headingBins().binWidthRad, std::numbers::pi / 2, 1e-12)
        << "4 heading bins: expected 90-degree bins";
    for (std::size_t v = 0; v < g.views().size(); ++v) {
        EXPECT_EQ(g.views()[v].cell, static_cast<int>(v) / kHeadings) << "view " << v;
        EXPECT_EQ(g.views()[v].headingBin, static_cast<int>(v) % kHeadings) << "view " << v;
        EXPECT_GT(g.views()[v].features.keypoints.size(), 30u) << "view " << v;
        EXPECT_LE(g.views()[v].features.keypoints.size(), 200u) << "view " << v;
    }
    const GeometricModel& d = *(*models)[1];
    EXPECT_EQ(d.views().size(), 5u);
    EXPECT_EQ(d.cells().size(), 5u) << "free posed views: expected one cell per view";
    EXPECT_EQ(d.headingBins().binWidthRad, 0.0) << "free views: bins carry no yaw";
    EXPECT_NEAR(d.views()[3].pose.xEastM, 13.0, 1e-9);
    EXPECT_EQ(d.intrinsics().fxPx, 200.0);
}

TEST(GeoMapBuild, CapsViewsAndKeypointsPerPlace) {
    const SurveyManifest survey = writeSurvey(tmp("geo_map_caps"));
    ModelOptions mo;
    mo.maxViewsPerPlace = 4;
    mo.maxKeypointsPerPlace = 240;
    auto models = buildGeometricModels(survey, site(), intrinsics(), features(), mo);
    ASSERT_TRUE(models.ok()) << models.error().message;
    for (int p = 0; p < 2; ++p) {
        const GeometricModel& m = *(*models)[p];
        EXPECT_EQ(m.views().size(), 4u) << "place index " << p << ": expected the view cap";
        std::size_t kp = 0;
        for (const ReferenceView& v : m.views()) {
            kp += v.features.keypoints.size();
        }
        EXPECT_LE(kp, 240u) << "place index " << p << ": expected the keypoint cap";
        EXPECT_GT(kp, 100u) << "place index " << p;
    }
    // The grid place keeps views of every cell: they are farthest apart.
    EXPECT_EQ((*models)[0]->cells().size(), static_cast<std::size_t>(kCells));
}

TEST(GeoMapBuild, MissingImageIsNamed) {
    SurveyManifest survey = writeSurvey(tmp("geo_map_missing"));
    std::filesystem::remove(survey.imagePath(survey.images[13]));
    auto models = buildGeometricModels(survey, site(), intrinsics(), features(), ModelOptions{});
    ASSERT_FALSE(models.ok()) << "expected an error for a missing image";
    EXPECT_THAT(models.error().message, HasSubstr("dome_1.png"));
}

TEST(GeoMapFile, RoundTripThroughAMapFile) {
    const SurveyManifest survey = writeSurvey(tmp("geo_map_roundtrip"));
    const SiteDescription s = site();
    auto models = buildGeometricModels(survey, s, intrinsics(), features(), ModelOptions{});
    ASSERT_TRUE(models.ok()) << models.error().message;
    MapFileWriter writer;
    ASSERT_TRUE(writer.addSection("site", formatSiteDescription(s)).ok());
    std::vector<const GeometricModel*> byPlace;
    for (const auto& m : *models) {
        byPlace.push_back(m.get());
    }
    ASSERT_TRUE(addGeometricSections(writer, s, byPlace).ok());
    const std::filesystem::path path = tmp("geo_map_roundtrip.map");
    ASSERT_TRUE(writer.write(path).ok());

    auto reader = MapFileReader::open(path);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    EXPECT_TRUE(reader->hasSection("geo.3"));
    EXPECT_TRUE(reader->hasSection("geo.7"));
    EXPECT_FALSE(reader->hasSection("geo.9")) << "no model: expected no section";
    auto back = readGeometricModels(*reader, s);
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->size(), 3u);
    EXPECT_EQ((*back)[2], nullptr);
    for (int p = 0; p < 2; ++p) {
        const GeometricModel& a = *(*models)[p];
        ASSERT_NE((*back)[p], nullptr) << "place index " << p;
        const GeometricModel& b = *(*back)[p];
        ASSERT_EQ(a.views().size(), b.views().size());
        EXPECT_EQ(a.headingBins().binWidthRad, b.headingBins().binWidthRad);
        EXPECT_EQ(a.intrinsics().cxPx, b.intrinsics().cxPx);
        for (std::size_t v = 0; v < a.views().size(); ++v) {
            const ReferenceView& va = a.views()[v];
            const ReferenceView& vb = b.views()[v];
            EXPECT_EQ(va.cell, vb.cell);
            EXPECT_EQ(va.headingBin, vb.headingBin);
            EXPECT_EQ(va.pose.yawRad, vb.pose.yawRad);
            ASSERT_EQ(va.features.keypoints.size(), vb.features.keypoints.size());
            EXPECT_EQ(cv::norm(va.features.descriptors, vb.features.descriptors, cv::NORM_INF), 0.0)
                << "place index " << p << " view " << v << ": descriptors differ after reading";
        }
    }
    // The model read back localizes a query as the built one does.
    const geotest::SyntheticPlace grid(kCells, kHeadings, 320, 120, 7);
    auto query = extractFeatures(grid.view(1, 2, 3, 2, 1.0, 2.0, 5), features());
    ASSERT_TRUE(query.ok());
    LocalizeOptions lo;
    lo.continuous = false;
    auto fa = localizeGeometric(*(*models)[0], *query, intrinsics(), lo);
    auto fb = localizeGeometric(*(*back)[0], *query, intrinsics(), lo);
    ASSERT_TRUE(fa.ok()) << fa.error().message;
    ASSERT_TRUE(fb.ok()) << fb.error().message;
    EXPECT_EQ(fb->cell, 1) << "expected the query's cell";
    EXPECT_EQ(fb->headingBin, std::optional<int>(2)) << "expected the query's heading bin";
    EXPECT_EQ(fa->cellClusteredMatches, fb->cellClusteredMatches);
}

TEST(GeoMapFile, MapWithoutGeoSectionsGivesAllNull) {
    MapFileWriter writer;
    ASSERT_TRUE(writer.addSection("site", formatSiteDescription(site())).ok());
    ASSERT_TRUE(writer.addSection("topo.other", "x").ok());
    auto reader = MapFileReader::parse(writer.serialise(), "plain.map");
    ASSERT_TRUE(reader.ok());
    auto models = readGeometricModels(*reader, site());
    ASSERT_TRUE(models.ok()) << models.error().message;
    ASSERT_EQ(models->size(), 3u) << "expected one entry per place";
    for (const auto& m : *models) {
        EXPECT_EQ(m, nullptr);
    }
}

TEST(GeoMapFile, CorruptSectionIsAClearError) {
    const SurveyManifest survey = writeSurvey(tmp("geo_map_corrupt"));
    auto models = buildGeometricModels(survey, site(), intrinsics(), features(), ModelOptions{});
    ASSERT_TRUE(models.ok()) << models.error().message;
    std::string bytes = serializeGeometricModel(*(*models)[1]);
    bytes[bytes.size() / 2] ^= 0x5a;  // the section CRC is recomputed; the model's is not
    MapFileWriter writer;
    ASSERT_TRUE(writer.addSection("geo.7", bytes).ok());
    auto reader = MapFileReader::parse(writer.serialise(), "camp.map");
    ASSERT_TRUE(reader.ok());
    auto back = readGeometricModels(*reader, site());
    ASSERT_FALSE(back.ok()) << "expected a corrupt model to be refused";
    EXPECT_EQ(back.error().code, ErrorCode::kCorrupt);
    EXPECT_THAT(back.error().message, HasSubstr("camp.map: section 'geo.7'"));
    EXPECT_THAT(back.error().message, HasSubstr("checksum"));

    MapFileWriter garbage;
    ASSERT_TRUE(garbage.addSection("geo.3", "not a model").ok());
    auto r2 = MapFileReader::parse(garbage.serialise(), "camp.map");
    ASSERT_TRUE(r2.ok());
    auto b2 = readGeometricModels(*r2, site());
    ASSERT_FALSE(b2.ok());
    EXPECT_THAT(b2.error().message, HasSubstr("section 'geo.3'"));
}

TEST(GeoMapFile, SectionOfAnUnknownPlaceIsAnError) {
    const SurveyManifest survey = writeSurvey(tmp("geo_map_unknown"));
    auto models = buildGeometricModels(survey, site(), intrinsics(), features(), ModelOptions{});
    ASSERT_TRUE(models.ok()) << models.error().message;
    for (const std::string name : {"geo.42", "geo.x"}) {
        MapFileWriter writer;
        ASSERT_TRUE(writer.addSection(name, serializeGeometricModel(*(*models)[0])).ok());
        auto reader = MapFileReader::parse(writer.serialise(), "camp.map");
        ASSERT_TRUE(reader.ok());
        auto back = readGeometricModels(*reader, site());
        ASSERT_FALSE(back.ok()) << name << ": expected an error";
        EXPECT_EQ(back.error().code, ErrorCode::kCorrupt);
        EXPECT_THAT(back.error().message, HasSubstr("section '" + name + "'"));
        EXPECT_THAT(back.error().message, HasSubstr("no place with id"));
    }
}

TEST(GeoMapFile, WrongEntryCountIsRefused) {
    MapFileWriter writer;
    const Status s = addGeometricSections(writer, site(), {nullptr});
    ASSERT_FALSE(s.ok());
    EXPECT_THAT(s.error().message, HasSubstr("1 entries for the 3 places"));
}

TEST(FarthestSampling, PicksSpreadPosesDeterministically) {
    std::vector<SitePose> poses(4);
    poses[1].xEastM = 1.0;
    poses[2].xEastM = 2.0;
    poses[3].xEastM = 10.0;
    EXPECT_EQ(samplePosesFarthest(poses, 2), (std::vector<std::size_t>{0, 3}));
    EXPECT_EQ(samplePosesFarthest(poses, 3), (std::vector<std::size_t>{0, 3, 2}));
    EXPECT_EQ(samplePosesFarthest(poses, 0), (std::vector<std::size_t>{0, 1, 2, 3}));
    // Heading counts: same place, opposite headings are far apart.
    std::vector<SitePose> turn(3);
    turn[1].yawRad = 0.1;
    turn[2].yawRad = std::numbers::pi;
    EXPECT_EQ(samplePosesFarthest(turn, 2), (std::vector<std::size_t>{0, 2}));
}

TEST(SurveyCameraFile, ReadsTheSimulatorsCameraYaml) {
    const std::filesystem::path p = tmp("geo_camera.yaml");
    std::ofstream(p) << "camera:\n  model: pinhole\n  width_px: 640\n  height_px: 240\n"
                        "  fx_px: 320.0\n  fy_px: 321.0\n  cx_px: 319.5\n  cy_px: 119.5\n"
                        "  height_m: 1.5\n  pitch_deg: 0.0\n";
    const SurveyCamera c = loadSurveyCamera(p);
    EXPECT_EQ(c.widthPx, 640);
    EXPECT_EQ(c.heightPx, 240);
    EXPECT_EQ(c.intrinsics.fxPx, 320.0);
    EXPECT_EQ(c.intrinsics.fyPx, 321.0);
    EXPECT_EQ(c.intrinsics.cxPx, 319.5);
    EXPECT_EQ(c.intrinsics.cyPx, 119.5);

    std::ofstream(p) << "camera:\n  width_px: 640\n  height_px: 240\n  fx_px: 320\n"
                        "  cx_px: 319.5\n  cy_px: 119.5\n";
    try {
        (void)loadSurveyCamera(p);
        ADD_FAILURE() << "expected an error for a missing fy_px";
    } catch (const ConfigError& e) {
        EXPECT_THAT(e.what(), HasSubstr("geo_camera.yaml"));
        EXPECT_THAT(e.what(), HasSubstr("fy_px"));
    }
}

}  // namespace
}  // namespace camploc::localize
