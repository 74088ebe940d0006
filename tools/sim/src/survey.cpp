#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/core/files.h>
#include <camploc/core/parallel.h>
#include <camploc/sim/random.h>
#include <camploc/sim/survey.h>
#include <camploc/sim/textures.h>
#include <camploc/site/site.h>

namespace camploc::sim {

namespace {

SurveyTask placeTask(const localize::Place& place, int i, const SurveyOptions& options,
                     const Eigen::Vector2d& p, double yawDeg, const Conditions& conditions,
                     std::mt19937_64& rng) {
    SurveyTask t;
    t.image.image = fmt::format("images/{}/{:05d}.{}", place.name, i, options.imageExtension);
    t.image.placeId = place.id;
    SitePose pose;
    pose.xEastM = quantize(p.x(), 0.001);
    pose.yNorthM = quantize(p.y(), 0.001);
    pose.yawRad = wrapAngleRad(degToRad(yawDeg));
    t.image.pose = pose;
    t.conditions = conditions;
    t.image.conditions = formatConditions(t.conditions);
    t.seed = rng();
    return t;
}

/// Whether a camera may stand at p for an image of the place: inside its
/// extent and edge margin, in no other place, clear of structures.
bool insidePlace(const Scene& scene, const localize::Place& place, const Eigen::Vector2d& p,
                 const SurveyOptions& options) {
    if (!polygonContains(place.extentM, p) || scene.placeIdAt(p) != place.id ||
        scene.blocked(p, options.clearanceM)) {
        return false;
    }
    if (options.edgeMarginM > 0) {
        const std::optional<double> d = place.signedEdgeDistanceM(p);
        return d && *d >= options.edgeMarginM;
    }
    return true;
}

/// The weather of each drive: one draw from the mix per drive, the same for
/// every place (one drive passes through all of them).
std::vector<Conditions> driveWeather(const ConditionMix& mix, const SurveyOptions& options,
                                     std::uint64_t stream) {
    std::vector<Conditions> out;
    for (int d = 0; d < options.drives; ++d) {
        std::mt19937_64 rng(deriveSeed(options.seed, stream + static_cast<std::uint64_t>(d)));
        Conditions c = randomConditions(mix, rng);
        // Sensor noise and motion blur are drawn per image.
        c.noiseVariance = 0.0;
        c.motionBlurPx = 0.0;
        c.motionBlurAngleDeg = 0.0;
        out.push_back(c);
    }
    return out;
}

/// Drive sampling (survey.h): each image on one of the place's tracks (from
/// its centroid towards a neighbour's centroid, the part inside the place),
/// offset across the track, heading along it either way, under the weather
/// of drive i % drives with per-image sensor noise and blur from the mix.
void planDrivePlaceImages(const Scene& scene, const ScenePlace& sp, const SurveyOptions& options,
                          const std::vector<Conditions>& weather, const ConditionMix& mix,
                          std::mt19937_64& rng, std::vector<SurveyTask>& tasks) {
    const localize::Place& place = sp.place;
    if (!place.centroidM) {
        throw std::runtime_error(
            fmt::format("place '{}': drive sampling needs the place's centroid", place.name));
    }
    const Eigen::Vector2d centre = *place.centroidM;
    std::vector<Eigen::Vector2d> ends;
    for (const auto& [a, b] : scene.edgesById) {
        const int other = a == place.id ? b : (b == place.id ? a : -1);
        const ScenePlace* n = other < 0 ? nullptr : scene.placeById(other);
        if (n != nullptr && n->place.centroidM) {
            ends.push_back(*n->place.centroidM);
        }
    }
    for (int i = 0; i < options.imagesPerPlace; ++i) {
        // Every number drawn in a fixed order, so the stream stays aligned.
        Eigen::Vector2d p;
        double trackYawDeg = 0.0;
        int tries = 0;
        do {
            if (++tries > 5000) {
                throw std::runtime_error(fmt::format(
                    "place '{}': no free camera position on its tracks (clear of structures by "
                    "{} m, {} m inside its edge)",
                    place.name, options.clearanceM, options.edgeMarginM));
            }
            const double uEdge = uniform01(rng), uAlong = uniform01(rng), uAcross = uniform01(rng);
            const double uDir = uniform01(rng);
            Eigen::Vector2d dir(1.0, 0.0);
            double length = 0.0;
            if (!ends.empty()) {
                const std::size_t e =
                    std::min(ends.size() - 1,
                             static_cast<std::size_t>(uEdge * static_cast<double>(ends.size())));
                dir = ends[e] - centre;
                length = dir.norm();
                dir /= std::max(length, 1e-9);
            } else {
                dir = {std::cos(2 * std::numbers::pi * uEdge),
                       std::sin(2 * std::numbers::pi * uEdge)};
            }
            const Eigen::Vector2d across(-dir.y(), dir.x());
            p = centre + dir * (uAlong * length) +
                across * ((2 * uAcross - 1) * options.driveLateralSpreadM);
            trackYawDeg = radToDeg(std::atan2(dir.y(), dir.x())) + (uDir < 0.5 ? 0.0 : 180.0);
        } while (!insidePlace(scene, place, p, options));
        const double yawDeg =
            quantize(trackYawDeg + (2 * uniform01(rng) - 1) * options.driveHeadingSpreadDeg, 0.01);
        const Conditions sensor = randomConditions(mix, rng);
        Conditions c = weather[static_cast<std::size_t>(i % options.drives)];
        c.noiseVariance = sensor.noiseVariance;
        c.motionBlurPx = sensor.motionBlurPx;
        c.motionBlurAngleDeg = sensor.motionBlurAngleDeg;
        tasks.push_back(placeTask(place, i, options, p, yawDeg, c, rng));
    }
}

}  // namespace

void SurveyOptions::varyNothing() {
    outdoorMix = ConditionMix{.noiseFraction = 0,
                              .blurFraction = 0,
                              .blowingSnowFraction = 0,
                              .flatLightFraction = 0,
                              .lowSunFraction = 0,
                              .clearFraction = 0,
                              .exposureSpreadEv = 0};
    indoorMix = outdoorMix;
    indoorMix.indoor = true;
}

std::vector<SurveyTask> planSurvey(const Scene& scene, const SurveyOptions& options) {
    if (options.imageExtension != "png" && options.imageExtension != "jpg") {
        throw std::invalid_argument("image format must be png or jpg, not '" +
                                    options.imageExtension + "'");
    }
    std::set<std::string> wanted(options.places.begin(), options.places.end());
    for (const std::string& name : wanted) {
        if (scene.placeByName(name) == nullptr) {
            throw std::runtime_error(
                fmt::format("scene '{}' has no place named '{}'", scene.name, name));
        }
    }
    if (options.sampling == PlaceSampling::kDrive &&
        !(options.drives >= 1 && options.driveHeadingSpreadDeg >= 0 &&
          options.driveHeadingSpreadDeg <= 180 && options.driveLateralSpreadM >= 0)) {
        throw std::invalid_argument(
            "drive sampling: drives must be >= 1, heading spread in [0, 180] deg and lateral "
            "spread >= 0 m");
    }
    if (!(options.edgeMarginM >= 0)) {
        throw std::invalid_argument("edge margin must be >= 0 m");
    }
    const std::vector<Conditions> outdoorWeather =
        driveWeather(options.outdoorMix, options, 500000);
    const std::vector<Conditions> indoorWeather = driveWeather(options.indoorMix, options, 600000);
    std::vector<SurveyTask> tasks;
    for (std::size_t pi = 0; pi < scene.places.size(); ++pi) {
        const ScenePlace& sp = scene.places[pi];
        const localize::Place& place = sp.place;
        if (!wanted.empty() && wanted.count(place.name) == 0) {
            continue;
        }
        const ConditionMix& mix = sp.indoor ? options.indoorMix : options.outdoorMix;
        // Each place has its own stream, so surveying a subset of places
        // gives the same images for those places.
        std::mt19937_64 rng(deriveSeed(options.seed, 1000 + static_cast<std::uint64_t>(place.id)));
        if (options.placeImages && options.sampling == PlaceSampling::kDrive) {
            const std::vector<Conditions>& weather = sp.indoor ? indoorWeather : outdoorWeather;
            planDrivePlaceImages(scene, sp, options, weather, mix, rng, tasks);
        } else if (options.placeImages) {
            double minX = 1e300, minY = 1e300, maxX = -1e300, maxY = -1e300;
            for (const Eigen::Vector2d& c : place.extentM) {
                minX = std::min(minX, c.x());
                minY = std::min(minY, c.y());
                maxX = std::max(maxX, c.x());
                maxY = std::max(maxY, c.y());
            }
            for (int i = 0; i < options.imagesPerPlace; ++i) {
                Eigen::Vector2d p;
                int tries = 0;
                do {
                    if (++tries > 5000) {
                        throw std::runtime_error(fmt::format(
                            "place '{}': no free camera position inside its extent (clear of "
                            "structures by {} m, {} m inside its edge)",
                            place.name, options.clearanceM, options.edgeMarginM));
                    }
                    p = {minX + (maxX - minX) * uniform01(rng),
                         minY + (maxY - minY) * uniform01(rng)};
                } while (!insidePlace(scene, place, p, options));
                const double yawDeg = quantize(-180.0 + 360.0 * uniform01(rng), 0.01);
                tasks.push_back(
                    placeTask(place, i, options, p, yawDeg, randomConditions(mix, rng), rng));
            }
        }
        if (options.gridImages) {
            for (const localize::SurveyGrid& g : place.grids) {
                std::mt19937_64 grng(deriveSeed(options.seed, stableHash(g.name)));
                for (int cell = 0; cell < g.cellCount(); ++cell) {
                    for (int bin = 0; bin < g.headings; ++bin) {
                        for (int k = 0; k < options.imagesPerGridCellHeading; ++k) {
                            const Eigen::Vector2d c = g.cellCentreM(cell);
                            const double jx = (2 * uniform01(grng) - 1) * options.gridJitterM;
                            const double jy = (2 * uniform01(grng) - 1) * options.gridJitterM;
                            const double jyaw =
                                (2 * uniform01(grng) - 1) * options.gridJitterYawDeg;
                            SurveyTask t;
                            t.image.image = fmt::format("images/{}/c{:02d}_h{}_{:02d}.{}", g.name,
                                                        cell, bin, k, options.imageExtension);
                            t.image.placeId = place.id;
                            SitePose pose;
                            pose.xEastM = quantize(c.x() + jx, 0.0001);
                            pose.yNorthM = quantize(c.y() + jy, 0.0001);
                            pose.yawRad =
                                wrapAngleRad(degToRad(quantize(g.headingYawDeg(bin) + jyaw, 0.01)));
                            t.image.pose = pose;
                            t.image.gridLabel = localize::SurveyGridLabel{g.name, cell, bin};
                            t.conditions = randomConditions(mix, grng);
                            t.image.conditions = formatConditions(t.conditions);
                            t.seed = grng();
                            tasks.push_back(std::move(t));
                        }
                    }
                }
            }
        }
    }
    return tasks;
}

std::string formatCameraYaml(const CameraModel& c) {
    return fmt::format(
        "# Simulated pinhole camera (no distortion); pixel centres at integer coordinates.\n"
        "camera:\n"
        "  model: pinhole\n"
        "  width_px: {}\n"
        "  height_px: {}\n"
        "  fx_px: {:.6f}\n"
        "  fy_px: {:.6f}\n"
        "  cx_px: {:.6f}\n"
        "  cy_px: {:.6f}\n"
        "  height_m: {:.4f}\n"
        "  pitch_deg: {:.4f}\n",
        c.widthPx, c.heightPx, c.fxPx, c.fyPx, c.cxPx, c.cyPx, c.heightM, radToDeg(c.pitchRad));
}

void writeImageFile(const cv::Mat& image, const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    std::vector<int> params;
    if (ext == ".png") {
        params = {cv::IMWRITE_PNG_COMPRESSION, 1};
    } else if (ext == ".jpg") {
        params = {cv::IMWRITE_JPEG_QUALITY, 92};
    } else {
        throw std::runtime_error("cannot write '" + path.string() + "': use .png or .jpg");
    }
    std::vector<uchar> bytes;
    if (!cv::imencode(ext, image, bytes, params)) {
        throw std::runtime_error("cannot encode image '" + path.string() + "'");
    }
    const Status st = writeFileAtomically(
        path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    if (!st.ok()) {
        throw std::runtime_error(st.error().message);
    }
}

SurveySummary writeSurvey(const Renderer& renderer, const SurveyOptions& options,
                          const std::filesystem::path& folder, const ProgressFn& progress) {
    const Scene& scene = renderer.scene();
    const std::vector<SurveyTask> tasks = planSurvey(scene, options);
    std::set<std::filesystem::path> dirs;
    for (const SurveyTask& t : tasks) {
        dirs.insert((folder / t.image.image).parent_path());
    }
    for (const std::filesystem::path& d : dirs) {
        std::filesystem::create_directories(d);
    }
    // An image that fails throws; its exception is kept (the first one, in
    // time) and rethrown once every thread has stopped, as parallelFor must
    // not throw. Progress is reported after every image (the printer thins it).
    std::mutex errorMutex;
    std::exception_ptr error;
    const auto renderOne = [&](std::size_t i) -> Status {
        const SurveyTask& t = tasks[i];
        try {
            const cv::Mat img = renderer.render(*t.image.pose, t.conditions, t.seed);
            writeImageFile(img, folder / t.image.image);
            return {};
        } catch (...) {
            std::lock_guard lock(errorMutex);
            if (!error) {
                error = std::current_exception();
            }
            return fail(ErrorCode::kInternal,
                        "survey image '" + t.image.image.string() + "' failed");
        }
    };
    if (!parallelFor(tasks.size(), std::max(1, options.jobs), renderOne, progress)) {
        std::rethrow_exception(error);
    }
    SurveySummary summary;
    std::vector<localize::SurveyImage> rows;
    rows.reserve(tasks.size());
    for (const SurveyTask& t : tasks) {
        rows.push_back(t.image);
        (t.image.gridLabel ? summary.gridImages : summary.placeImages) += 1;
    }
    summary.manifest = folder / "manifest.csv";
    summary.site = folder / "site.yaml";
    summary.camera = folder / "camera.yaml";
    localize::saveSurveyManifest(rows, summary.manifest);
    localize::saveSiteDescription(scene.siteDescription(), summary.site);
    const Status st = writeFileAtomically(summary.camera, formatCameraYaml(renderer.camera()));
    if (!st.ok()) {
        throw std::runtime_error(st.error().message);
    }
    return summary;
}

}  // namespace camploc::sim
