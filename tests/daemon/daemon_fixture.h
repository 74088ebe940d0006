// The data the daemon tests run on, made with the camp simulator: a small
// survey of three places of the sample camp (main-dome, route-dome-garage,
// snow-patio with its geometric grid), the map built from it with the
// stage-2 model of the snow-patio grid, and the "short" drive through those places with a
// whiteout window. Generated once per build tree (under a file lock, so test
// processes running in parallel share it) in CAMPLOC_DAEMON_FIXTURE_DIR.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <opencv2/imgcodecs.hpp>
#include <sys/file.h>
#include <unistd.h>

#include <camploc/daemon/pipeline.h>
#include <camploc/geometric/geo_map.h>
#include <camploc/geometric/geometric.h>
#include <camploc/mapping/survey.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/sim/drive.h>
#include <camploc/sim/renderer.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/survey.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_map.h>

namespace camploc::daemon::testing {

inline const std::vector<std::string>& fixturePlaces() {
    static const std::vector<std::string> p{"main-dome", "route-dome-garage", "snow-patio"};
    return p;
}

/// Whiteout window of the drive, seconds from its start.
inline constexpr double kWhiteoutStartS = 20.0;
inline constexpr double kWhiteoutEndS = 27.0;
inline constexpr double kDriveRateHz = 5.0;

struct Fixture {
    std::filesystem::path dir;
    std::filesystem::path survey;  ///< manifest.csv
    std::filesystem::path site;    ///< site.yaml of the three places
    std::filesystem::path map;     ///< site.map (site + topological model)
    std::filesystem::path drive;   ///< recording folder
    /// A map of snow-patio alone (stage 1 is then sure of the place, so stage 2
    /// runs on every patio frame): the wiring of stage 2 on the same drive.
    std::filesystem::path patioMap;
};

inline localize::SiteDescription subsetSite(const localize::SiteDescription& full,
                                            const std::vector<std::string>& names) {
    std::vector<localize::Place> places;
    std::vector<int> ids;
    for (const std::string& n : names) {
        const std::optional<std::size_t> i = full.indexOfName(n);
        if (!i) {
            throw std::runtime_error("fixture: no place " + n);
        }
        places.push_back(full.places()[*i]);
        ids.push_back(places.back().id);
    }
    const auto has = [&](int id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); };
    std::vector<std::pair<int, int>> edges;
    for (const auto& e : full.edges()) {
        if (has(e.first) && has(e.second)) {
            edges.push_back(e);
        }
    }
    return localize::SiteDescription(full.name(), full.origin(), places, edges);
}

/// Stage-2 models from the survey's grid images (snow-patio's patio-1ft
/// grid), one entry per place index of the fixture site (null elsewhere).
inline std::vector<std::unique_ptr<localize::GeometricModel>> fixtureGeometricModels(
    const localize::SiteDescription& site, const localize::SurveyManifest& survey) {
    const localize::CameraIntrinsics k = sim::CameraModel().intrinsics();
    std::vector<std::unique_ptr<localize::GeometricModel>> out(site.placeCount());
    std::map<int, std::vector<localize::ReferenceView>> byPlace;
    int headings = 8;
    for (const localize::SurveyImage& img : survey.images) {
        if (!img.gridLabel || !img.pose) {
            continue;
        }
        const cv::Mat image = cv::imread(survey.imagePath(img).string(), cv::IMREAD_COLOR);
        Result<localize::ImageFeatures> features =
            localize::extractFeatures(image, localize::FeatureOptions{});
        if (!features) {
            throw std::runtime_error("fixture: " + features.error().message);
        }
        if (features->descriptors.rows < 8 || features->descriptors.cols != 128) {
            continue;  // a view of bare snow: nothing to match
        }
        localize::ReferenceView v;
        v.pose = *img.pose;
        v.cell = img.gridLabel->cell;
        v.headingBin = img.gridLabel->headingBin;
        v.features = std::move(features).value();
        byPlace[img.placeId].push_back(std::move(v));
    }
    for (auto& [placeId, views] : byPlace) {
        const std::optional<std::size_t> index = site.indexOfId(placeId);
        if (!index) {
            continue;
        }
        for (const localize::SurveyGrid& g : site.places()[*index].grids) {
            headings = g.headings;
        }
        out[*index] = std::make_unique<localize::GeometricModel>(
            std::move(views), k, localize::ModelOptions{},
            localize::HeadingBins{0.0, 2.0 * std::numbers::pi / headings});
    }
    return out;
}

inline void generateFixture(const Fixture& f) {
    const std::unique_ptr<sim::Scene> scene = sim::loadScene(
        std::filesystem::path(CAMPLOC_SOURCE_DIR) / "config/sites/sample-camp.scene.yaml");
    const sim::Renderer renderer(*scene, sim::CameraModel{});
    std::filesystem::remove_all(f.dir / "survey");
    std::filesystem::remove_all(f.drive);
    sim::SurveyOptions so;
    so.imagesPerPlace = 20;
    so.imagesPerGridCellHeading = 1;
    so.places = fixturePlaces();
    so.seed = 1;
    so.jobs = 2;
    const sim::SurveySummary summary = sim::writeSurvey(renderer, so, f.dir / "survey");
    const localize::SiteDescription site =
        subsetSite(localize::loadSiteDescription(summary.site), fixturePlaces());
    localize::saveSiteDescription(site, f.site);
    localize::SurveyManifest survey = localize::loadSurveyManifest(summary.manifest);
    // The topological model learns from the place images only.
    localize::SurveyManifest placeImages = survey;
    placeImages.images.clear();
    for (const localize::SurveyImage& img : survey.images) {
        if (!img.gridLabel) {
            placeImages.images.push_back(img);
        }
    }
    localize::TopoTrainOptions to;
    to.threads = 2;
    Result<localize::TopoModel> model = localize::buildTopoModel(placeImages, site, to);
    if (!model) {
        throw std::runtime_error("fixture: " + model.error().message);
    }
    localize::MapFileWriter writer;
    if (Status s = localize::addTopoSections(writer, site, *model); !s) {
        throw std::runtime_error("fixture: " + s.error().message);
    }
    // Stage 2 where the survey has a grid (snow-patio), in the map file.
    const std::vector<std::unique_ptr<localize::GeometricModel>> geometric =
        fixtureGeometricModels(site, survey);
    std::vector<const localize::GeometricModel*> byPlace;
    for (const auto& g : geometric) {
        byPlace.push_back(g.get());
    }
    if (Status s = localize::addGeometricSections(writer, site, byPlace); !s) {
        throw std::runtime_error("fixture: " + s.error().message);
    }
    if (Status s = writer.write(f.map); !s) {
        throw std::runtime_error("fixture: " + s.error().message);
    }
    {
        const localize::SiteDescription patio = subsetSite(site, {"snow-patio"});
        localize::SurveyManifest patioImages = placeImages;
        patioImages.images.clear();
        for (const localize::SurveyImage& img : placeImages.images) {
            if (patio.indexOfId(img.placeId)) {
                patioImages.images.push_back(img);
            }
        }
        Result<localize::TopoModel> pm = localize::buildTopoModel(patioImages, patio, to);
        if (!pm) {
            throw std::runtime_error("fixture: " + pm.error().message);
        }
        const std::vector<std::unique_ptr<localize::GeometricModel>> pg =
            fixtureGeometricModels(patio, survey);
        localize::MapFileWriter pw;
        if (Status s = localize::addTopoSections(pw, patio, *pm); !s) {
            throw std::runtime_error("fixture: " + s.error().message);
        }
        if (Status s = localize::addGeometricSections(pw, patio, {pg[0].get()}); !s) {
            throw std::runtime_error("fixture: " + s.error().message);
        }
        if (Status s = pw.write(f.patioMap); !s) {
            throw std::runtime_error("fixture: " + s.error().message);
        }
    }
    sim::DriveOptions d;
    d.route = {"main-dome", "route-dome-garage", "snow-patio"};
    d.rateHz = kDriveRateHz;
    d.whiteoutS = {{kWhiteoutStartS, kWhiteoutEndS}};
    // A full whiteout: the camp vanishes in the fog a few metres away.
    d.whiteout.fogPerM = 0.6;
    d.whiteout.contrast = 0.05;
    d.whiteout.streaks = 200;
    d.seed = 1;
    Result<std::vector<sim::DriveFrame>> frames = sim::planDrive(*scene, renderer.camera(), d);
    if (!frames) {
        throw std::runtime_error("fixture: " + frames.error().message);
    }
    if (Status s = sim::writeDrive(renderer, *frames, d, f.drive); !s) {
        throw std::runtime_error("fixture: " + s.error().message);
    }
}

/// The fixture, generated on first use.
inline const Fixture& fixture() {
    static const Fixture f = [] {
        Fixture x;
        x.dir = CAMPLOC_DAEMON_FIXTURE_DIR;
        x.survey = x.dir / "survey" / "manifest.csv";
        x.site = x.dir / "site.yaml";
        x.map = x.dir / "site.map";
        x.drive = x.dir / "drive";
        x.patioMap = x.dir / "patio.map";
        std::filesystem::create_directories(x.dir);
        const std::string lockPath = (x.dir / "lock").string();
        const int fd = ::open(lockPath.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
        if (fd < 0 || ::flock(fd, LOCK_EX) != 0) {
            throw std::runtime_error("fixture: cannot lock " + lockPath);
        }
        if (!std::filesystem::exists(x.dir / "complete")) {
            generateFixture(x);
            std::ofstream(x.dir / "complete") << "1\n";
        }
        ::close(fd);
        return x;
    }();
    return f;
}

/// The fixture's map (site, topological model, snow-patio's stage-2 model).
inline std::shared_ptr<const SiteMap> fixtureMapWithGeometry() {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    if (!map) {
        throw std::runtime_error(map.error().message);
    }
    return *map;
}

}  // namespace camploc::daemon::testing
