// camploc sim ...: the camp simulator (survey, drive, render, contact-sheet,
// site). A thin front end over camploc::sim.
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include <camploc/sim/contact_sheet.h>
#include <camploc/sim/drive.h>
#include <camploc/sim/renderer.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/survey.h>

#include "commands.h"
#include "outputs.h"

namespace camploc::tools {

namespace {

struct CameraArgs {
    int widthPx = 640;
    int heightPx = 240;
    double fovDeg = 90.0;
    double heightM = 1.5;
    double pitchDeg = 0.0;

    void add(CLI::App* app) {
        app->add_option("--width", widthPx, "image width, pixels")->capture_default_str();
        app->add_option("--height", heightPx, "image height, pixels (240 or 480 typical)")
            ->capture_default_str();
        app->add_option("--fov-deg", fovDeg, "horizontal field of view, degrees")
            ->capture_default_str();
        app->add_option("--camera-height-m", heightM, "lens height above the snow, metres")
            ->capture_default_str();
        app->add_option("--pitch-deg", pitchDeg, "camera pitch, degrees (positive up)")
            ->capture_default_str();
    }
    sim::CameraModel model() const {
        return sim::CameraModel::withFieldOfView(widthPx, heightPx, fovDeg, heightM, pitchDeg);
    }
};

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

sim::Conditions conditionsOrThrow(const std::string& text) {
    Result<sim::Conditions> c = sim::parseConditions(text);
    if (!c.ok()) {
        throw std::invalid_argument(c.error().message);
    }
    return *c;
}

// Progress on stderr, at most about once a second, with a rate.
sim::ProgressFn progressPrinter(const std::string& what) {
    auto start =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    auto last = std::make_shared<double>(-1.0);
    return [what, start, last](std::size_t done, std::size_t total) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
        if (done != total && s - *last < 1.0) {
            return;
        }
        *last = s;
        fmt::print(stderr, "{}: {}/{} images ({:.0f}%), {:.1f} s, {:.0f} images/s\n", what, done,
                   total, 100.0 * done / std::max<std::size_t>(1, total), s,
                   s > 0 ? done / s : 0.0);
    };
}

void registerSurvey(CLI::App* sim) {
    struct Args {
        std::string scene, out, places, format = "png";
        sim::SurveyOptions options;
        CameraArgs camera;
        bool noGrids = false, noPlaces = false, clean = false, force = false;
        std::string sampling = "random";
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = sim->add_subcommand(
        "survey",
        "render a survey (place images + geometric grids), its manifest and site description");
    cmd->add_option("scene", a->scene, "scene file (YAML)")->required();
    cmd->add_option("-o,--out", a->out, "output folder (absent or empty, or see --force)")
        ->required();
    cmd->add_flag("--force", a->force,
                  "write into a non-empty output folder: first remove what a survey writes "
                  "there (images/, manifest.csv, site.yaml, camera.yaml) and nothing else");
    cmd->add_option("--images-per-place", a->options.imagesPerPlace, "random images per place")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    cmd->add_option("--grid-images", a->options.imagesPerGridCellHeading,
                    "images per grid cell and heading")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000));
    cmd->add_option("--sampling", a->sampling,
                    "place images: random (random pose and conditions per image) or drive "
                    "(along the tracks between place centroids, a few drives each under one "
                    "weather)")
        ->capture_default_str()
        ->check(CLI::IsMember({"random", "drive"}));
    cmd->add_option("--drives", a->options.drives, "drive sampling: drives (weathers)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--heading-spread-deg", a->options.driveHeadingSpreadDeg,
                    "drive sampling: headings vary uniformly within +- this about the track")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 180.0));
    cmd->add_option("--lateral-spread-m", a->options.driveLateralSpreadM,
                    "drive sampling: positions vary uniformly within +- this across the track")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 100.0));
    cmd->add_option("--edge-margin-m", a->options.edgeMarginM,
                    "place images: keep the camera at least this far inside the place's extent "
                    "(views near an edge look like the neighbour's)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1000.0));
    cmd->add_option("--places", a->places, "comma-separated place names (default: all)");
    cmd->add_flag("--no-grids", a->noGrids, "skip the geometric grids");
    cmd->add_flag("--no-places", a->noPlaces, "skip the random place images");
    cmd->add_flag("--clean", a->clean, "no varied conditions: overcast, no noise or blur");
    cmd->add_option("--noise-fraction", a->options.outdoorMix.noiseFraction,
                    "share of images with Gaussian noise of variance 0.003")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    sim::ConditionMix& mix = a->options.outdoorMix;
    cmd->add_option("--clear-fraction", mix.clearFraction, "share of clear skies, sun 12-30 deg")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--low-sun-fraction", mix.lowSunFraction, "share of low sun, 2-10 deg")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--flat-light-fraction", mix.flatLightFraction, "share of flat light")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--blowing-snow-fraction", mix.blowingSnowFraction, "share of blowing snow")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--blur-fraction", mix.blurFraction, "share of motion blur")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--exposure-spread-ev", mix.exposureSpreadEv,
                    "exposure varies uniformly within +- this many stops")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 3.0));
    cmd->add_option("--format", a->format, "image format")
        ->capture_default_str()
        ->check(CLI::IsMember({"png", "jpg"}));
    cmd->add_option("--seed", a->options.seed, "random seed")->capture_default_str();
    cmd->add_option("-j,--jobs", a->options.jobs,
                    "rendering threads (output does not depend on it)")
        ->capture_default_str()
        ->check(CLI::Range(1, 64));
    a->camera.add(cmd);
    cmd->callback([a] {
        const std::unique_ptr<sim::Scene> scene = sim::loadScene(a->scene);
        prepareOutputFolder("--out", a->out, a->force,
                            {"images", "manifest.csv", "site.yaml", "camera.yaml"},
                            {{"scene", a->scene}});
        const sim::Renderer renderer(*scene, a->camera.model());
        sim::SurveyOptions o = a->options;
        o.places = splitList(a->places);
        o.gridImages = !a->noGrids;
        o.placeImages = !a->noPlaces;
        o.imageExtension = a->format;
        o.sampling =
            a->sampling == "drive" ? sim::PlaceSampling::kDrive : sim::PlaceSampling::kRandom;
        o.indoorMix.noiseFraction = o.outdoorMix.noiseFraction;
        o.indoorMix.blurFraction = o.outdoorMix.blurFraction;
        o.indoorMix.exposureSpreadEv = o.outdoorMix.exposureSpreadEv;
        if (a->clean) {
            o.varyNothing();
        }
        fmt::print("survey of scene {} ({} places) into {}\n", scene->name, scene->places.size(),
                   a->out);
        std::fflush(stdout);  // before the progress lines on stderr
        const sim::SurveySummary s =
            sim::writeSurvey(renderer, o, a->out, progressPrinter("survey"));
        fmt::print("wrote {} place images and {} grid images; manifest {}, site {}, camera {}\n",
                   s.placeImages, s.gridImages, s.manifest.string(), s.site.string(),
                   s.camera.string());
    });
}

/// A START_S:END_S window of `option`.
std::pair<double, double> window(const char* option, const std::string& w) {
    const std::size_t colon = w.find(':');
    try {
        if (colon == std::string::npos) {
            throw std::invalid_argument("no colon");
        }
        const double a = std::stod(w.substr(0, colon)), b = std::stod(w.substr(colon + 1));
        if (!(b > a)) {
            throw std::invalid_argument("empty");
        }
        return {a, b};
    } catch (const std::exception&) {
        throw std::invalid_argument(
            fmt::format("{}: expected START_S:END_S with END_S > START_S, found '{}'", option, w));
    }
}

void registerDrive(CLI::App* sim) {
    struct Args {
        std::string scene, out, route, routeName, conditions = "overcast";
        std::vector<std::string> whiteout;
        sim::DriveOptions options;
        CameraArgs camera;
        bool force = false;
        bool odometry = false;
        sim::OdometryOptions odo;
        std::vector<std::string> dropout, freeze;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = sim->add_subcommand(
        "drive", "render a drive along a route of places into a recording with ground truth");
    cmd->add_option("scene", a->scene, "scene file (YAML)")->required();
    cmd->add_option("-o,--out", a->out,
                    "recording folder (must not exist or be empty, or see --force)")
        ->required();
    cmd->add_flag("--force", a->force,
                  "replace the recording in the output folder: first remove what a drive writes "
                  "there (recording.yaml, index.tsv, frames/); any other file there is refused");
    auto* route = cmd->add_option("--route", a->route,
                                  "comma-separated place names; '*name' teleports there "
                                  "(a kidnapping)");
    auto* routeName =
        cmd->add_option("--route-name", a->routeName, "a route defined in the scene's routes:");
    route->excludes(routeName);
    cmd->add_option("--rate-hz", a->options.rateHz, "frame rate")->capture_default_str();
    cmd->add_option("--speed-mps", a->options.speedMps, "driving speed")->capture_default_str();
    cmd->add_option("--turn-rate-deg-s", a->options.turnRateDegPerS, "turning rate on the spot")
        ->capture_default_str();
    cmd->add_option("--dwell-s", a->options.dwellS, "time spent stopped at each place")
        ->capture_default_str();
    cmd->add_option("--motion", a->options.motion,
                    "legs: straight legs at constant speed, turns on the spot; rover: as a "
                    "tracked rover drives (accelerates and brakes, turns in arcs within "
                    "--arc-max-deg of the new heading, on the spot beyond)")
        ->transform(CLI::CheckedTransformer(
            std::map<std::string, sim::DriveMotion>{{"legs", sim::DriveMotion::kLegs},
                                                    {"rover", sim::DriveMotion::kRover}},
            CLI::ignore_case))
        ->default_str("legs");
    cmd->add_option("--acceleration-mps2", a->options.accelerationMps2,
                    "rover motion: speeding up and braking, m/s^2")
        ->capture_default_str();
    cmd->add_option("--arc-max-deg", a->options.arcMaxDeg,
                    "rover motion: heading changes beyond this start with a turn on the spot")
        ->capture_default_str();
    cmd->add_option("--conditions", a->conditions,
                    "weather of the drive: presets joined by '+' (clear, overcast, low-sun, "
                    "flat-light, blowing-snow, noise, ...) or key=value items")
        ->capture_default_str();
    cmd->add_option("--whiteout", a->whiteout, "whiteout window START_S:END_S (repeatable)");
    cmd->add_flag("--odometry", a->odometry,
                  "also write the drive system's odometry (J1939 CCVS1 + VDC2, candump) to "
                  "odometry.log in the recording");
    cmd->add_option("--odometry-rate-hz", a->odo.rateHz, "odometry message rate")
        ->capture_default_str();
    cmd->add_option("--odometry-speed-scale", a->odo.speedScale,
                    "wheel speed / true speed (slip on snow)")
        ->capture_default_str();
    cmd->add_option("--odometry-speed-noise", a->odo.speedNoiseMps, "wheel speed noise, m/s")
        ->capture_default_str();
    cmd->add_option("--odometry-yaw-bias", a->odo.yawRateBiasRadS, "yaw-rate bias, rad/s")
        ->capture_default_str();
    cmd->add_option("--odometry-yaw-noise", a->odo.yawRateNoiseRadS, "yaw-rate noise, rad/s")
        ->capture_default_str();
    cmd->add_option("--odometry-dropout", a->dropout,
                    "no odometry messages in START_S:END_S (repeatable)");
    cmd->add_option("--odometry-freeze", a->freeze,
                    "yaw rate frozen at its value in START_S:END_S (repeatable)");
    cmd->add_option("--odometry-wild", a->odo.wildSpeedS,
                    "a 60 m/s wheel speed at T_S (repeatable)");
    cmd->add_option("--codec", a->options.imageCodec, "frame image codec")
        ->capture_default_str()
        ->check(CLI::IsMember({"png", "jpg"}));
    cmd->add_option("--seed", a->options.seed, "random seed")->capture_default_str();
    a->camera.add(cmd);
    cmd->callback([a] {
        const std::unique_ptr<sim::Scene> scene = sim::loadScene(a->scene);
        sim::DriveOptions o = a->options;
        if (!a->routeName.empty()) {
            auto it = scene->routes.find(a->routeName);
            if (it == scene->routes.end()) {
                throw std::invalid_argument(
                    fmt::format("{}: no route named '{}' under routes:", a->scene, a->routeName));
            }
            o.route = it->second;
        } else {
            o.route = splitList(a->route);
        }
        if (o.route.empty()) {
            throw std::invalid_argument("give --route or --route-name");
        }
        o.conditions = conditionsOrThrow(a->conditions);
        for (const std::string& w : a->whiteout) {
            o.whiteoutS.push_back(window("--whiteout", w));
        }
        sim::OdometryOptions odo = a->odo;
        odo.seed = o.seed;
        for (const std::string& w : a->dropout) {
            odo.dropoutS.push_back(window("--odometry-dropout", w));
        }
        for (const std::string& w : a->freeze) {
            odo.freezeS.push_back(window("--odometry-freeze", w));
        }
        prepareOutputFolder("--out", a->out, a->force,
                            {"recording.yaml", "index.tsv", "frames", sim::kOdometryLogName},
                            {{"scene", a->scene}});
        const sim::CameraModel camera = a->camera.model();
        Result<std::vector<sim::DriveFrame>> frames = sim::planDrive(*scene, camera, o);
        if (!frames.ok()) {
            throw std::invalid_argument(frames.error().message);
        }
        const sim::Renderer renderer(*scene, camera);
        fmt::print("drive through {} stops of scene {}: {} frames at {} Hz ({:.1f} s) into {}\n",
                   o.route.size(), scene->name, frames->size(), o.rateHz, frames->size() / o.rateHz,
                   a->out);
        std::fflush(stdout);
        if (Status s = sim::writeDrive(renderer, *frames, o, a->out, progressPrinter("drive"));
            !s.ok()) {
            throw std::runtime_error(s.error().message);
        }
        if (a->odometry) {
            const std::filesystem::path log = std::filesystem::path(a->out) / sim::kOdometryLogName;
            if (Status s = sim::writeOdometryLog(*frames, odo, log); !s.ok()) {
                throw std::runtime_error(s.error().message);
            }
            fmt::print("wrote odometry {} ({} Hz, speed scale {}, yaw-rate bias {} rad/s)\n",
                       log.string(), odo.rateHz, odo.speedScale, odo.yawRateBiasRadS);
        }
        int teleports = 0;
        for (const sim::DriveFrame& f : *frames) {
            teleports += f.teleported ? 1 : 0;
        }
        fmt::print("wrote recording {} ({} frames, {} kidnappings, {} whiteout windows)\n", a->out,
                   frames->size(), teleports, o.whiteoutS.size());
    });
}

void registerRender(CLI::App* sim) {
    struct Args {
        std::string scene, out, conditions = "overcast";
        double xM = 0, yM = 0, yawDeg = 0;
        std::uint64_t seed = 1;
        CameraArgs camera;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = sim->add_subcommand("render", "render one image at a pose");
    cmd->add_option("scene", a->scene, "scene file (YAML)")->required();
    cmd->add_option("-o,--out", a->out, "image file (.png or .jpg)")->required();
    cmd->add_option("--x-m", a->xM, "camera position east, metres")->required();
    cmd->add_option("--y-m", a->yM, "camera position north, metres")->required();
    cmd->add_option("--yaw-deg", a->yawDeg, "heading, degrees CCW from east")->required();
    cmd->add_option("--conditions", a->conditions, "presets joined by '+' or key=value items")
        ->capture_default_str();
    cmd->add_option("--seed", a->seed, "random seed")->capture_default_str();
    a->camera.add(cmd);
    cmd->callback([a] {
        const std::unique_ptr<sim::Scene> scene = sim::loadScene(a->scene);
        const sim::Renderer renderer(*scene, a->camera.model());
        SitePose pose;
        pose.xEastM = a->xM;
        pose.yNorthM = a->yM;
        pose.yawRad = wrapAngleRad(degToRad(a->yawDeg));
        const sim::Conditions c = conditionsOrThrow(a->conditions);
        const cv::Mat img = renderer.render(pose, c, a->seed);
        refuseOutputThatIsAnInput("--out", a->out, {{"scene", a->scene}});
        sim::writeImageFile(img, a->out);
        fmt::print("{}: {}x{} at ({:.2f}, {:.2f}) yaw {:.1f} deg, place {}, conditions {}\n",
                   a->out, img.cols, img.rows, a->xM, a->yM, a->yawDeg,
                   scene->placeIdAt({a->xM, a->yM}), sim::formatConditions(c));
    });
}

void registerContactSheet(CLI::App* sim) {
    struct Args {
        std::string scene, out, tiles;
        int columns = 4;
        double scale = 0.5;
        std::uint64_t seed = 1;
        CameraArgs camera;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = sim->add_subcommand("contact-sheet", "render a labelled grid of sample images");
    cmd->add_option("scene", a->scene, "scene file (YAML)")->required();
    cmd->add_option("-o,--out", a->out, "PNG file")->required();
    cmd->add_option("--tiles", a->tiles,
                    "comma-separated PLACE@CONDITIONS tiles (default: every place, conditions "
                    "cycling through the presets)");
    cmd->add_option("--columns", a->columns, "tiles per row")->capture_default_str();
    cmd->add_option("--scale", a->scale, "tile scale")->capture_default_str();
    cmd->add_option("--seed", a->seed, "random seed")->capture_default_str();
    a->camera.add(cmd);
    cmd->callback([a] {
        const std::unique_ptr<sim::Scene> scene = sim::loadScene(a->scene);
        const sim::Renderer renderer(*scene, a->camera.model());
        std::vector<sim::ContactTile> tiles;
        if (a->tiles.empty()) {
            const char* presets[] = {"overcast",          "clear",        "low-sun",
                                     "flat-light",        "blowing-snow", "overcast+noise",
                                     "clear+motion-blur", "whiteout"};
            std::size_t i = 0;
            for (const sim::ScenePlace& p : scene->places) {
                tiles.push_back({p.place.name, presets[i++ % 8]});
            }
        } else {
            for (const std::string& t : splitList(a->tiles)) {
                const std::size_t at = t.find('@');
                tiles.push_back(
                    {t.substr(0, at), at == std::string::npos ? "overcast" : t.substr(at + 1)});
            }
        }
        fmt::print(stderr, "rendering {} tiles\n", tiles.size());
        Result<cv::Mat> sheet =
            sim::makeContactSheet(renderer, tiles, a->columns, a->scale, a->seed);
        if (!sheet.ok()) {
            throw std::invalid_argument(sheet.error().message);
        }
        refuseOutputThatIsAnInput("--out", a->out, {{"scene", a->scene}});
        sim::writeImageFile(*sheet, a->out);
        fmt::print("{}: {} tiles, {}x{} pixels\n", a->out, tiles.size(), sheet->cols, sheet->rows);
    });
}

void registerSite(CLI::App* sim) {
    auto scene = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    CLI::App* cmd =
        sim->add_subcommand("site", "write the site description (places, tags, edges) of a scene");
    cmd->add_option("scene", *scene, "scene file (YAML)")->required();
    cmd->add_option("-o,--out", *out, "site description file (YAML)")->required();
    cmd->callback([scene, out] {
        const std::unique_ptr<sim::Scene> s = sim::loadScene(*scene);
        const localize::SiteDescription site = s->siteDescription();
        refuseOutputThatIsAnInput("--out", *out, {{"scene", *scene}});
        localize::saveSiteDescription(site, *out);
        fmt::print("{}: site {} with {} places and {} edges\n", *out, site.name(),
                   site.placeCount(), site.edges().size());
    });
}

}  // namespace

void registerSimCommands(CLI::App& app) {
    CLI::App* sim = app.add_subcommand("sim",
                                       "the camp simulator: render surveys, drives and images "
                                       "of a synthetic polar camp")
                        ->require_subcommand(1);
    registerSurvey(sim);
    registerDrive(sim);
    registerRender(sim);
    registerContactSheet(sim);
    registerSite(sim);
}

}  // namespace camploc::tools
