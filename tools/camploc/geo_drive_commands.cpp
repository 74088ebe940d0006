// camploc eval geo-drive: stage 2 alone on a recorded drive with ground truth
// (camploc::eval's evaluateGeoDrive on a camploc recording), each frame
// localized in the geometric model of its true place with the daemon's
// stage-2 options; prints the summary table and writes the per-frame CSV.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/eval/geo_drive.h>
#include <camploc/hal/recording.h>
#include <camploc/localizer/localizer.h>
#include <camploc/localizer/site_map.h>

#include "commands.h"
#include "outputs.h"

namespace camploc::tools {

namespace {

struct GeoDriveArgs {
    std::string map;
    std::string drive;
    std::string csv;
    int maxFeatures = localize::LocalizerSettings{}.stage2MaxFeatures;
    double featureDownscale = localize::LocalizerSettings{}.stage2FeatureDownscale;
    int every = 1;
    double maxTiltDeg = localize::LocalizeOptions{}.maxTiltDeg;
    bool noFieldOverlap = false;
    int minInliers = localize::LocalizeOptions{}.minInliers;
    double ratio = localize::LocalizeOptions{}.ratio;
    int minAgreeingViews = localize::LocalizerSettings{}.stage2MinAgreeingViews;
    double consensusYawDeg = localize::LocalizeOptions{}.consensusYawDeg;
    bool noResection = !localize::LocalizerSettings{}.stage2Resection;
};

void runGeoDrive(const GeoDriveArgs& a) {
    if (!a.csv.empty()) {
        const std::filesystem::path drive(a.drive);
        refuseOutputThatIsAnInput("--csv", a.csv,
                                  {{"--map", a.map},
                                   {"--drive", drive / "recording.yaml"},
                                   {"--drive", drive / "index.tsv"},
                                   {"--drive", drive / "frames"}});
    }
    Result<std::shared_ptr<const localize::SiteMap>> map = localize::loadSiteMap(a.map);
    if (!map) {
        throw std::runtime_error(map.error().message);
    }
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(a.drive);
    if (!rec) {
        throw std::runtime_error(rec.error().message);
    }
    for (const std::string& w : rec->warnings()) {
        std::cerr << "warning: " << w << "\n";
    }
    // The daemon's stage-2 options for these settings, but for the overrides.
    localize::LocalizerSettings settings;
    settings.stage2MaxFeatures = a.maxFeatures;
    settings.stage2FeatureDownscale = a.featureDownscale;
    settings.stage2MinAgreeingViews = a.minAgreeingViews;
    settings.stage2Resection = !a.noResection;
    const localize::StageOptions stages = localize::stageOptions(settings);
    localize::LocalizeOptions lo = stages.stage2;
    lo.maxTiltDeg = a.maxTiltDeg;
    lo.requireFieldOverlap = !a.noFieldOverlap;
    lo.minInliers = a.minInliers;
    lo.ratio = a.ratio;
    lo.consensusYawDeg = a.consensusYawDeg;

    localize::GeoDriveInput input;
    for (const hal::RecordingEntry& e : rec->entries()) {
        input.truth.push_back(e.truth);
    }
    input.load = [&rec](std::size_t i) -> Result<cv::Mat> {
        Result<Frame> frame = rec->loadFrame(i);
        if (!frame) {
            return frame.error();
        }
        return frame->image;
    };
    Result<localize::GeoDriveReport> report = localize::evaluateGeoDrive(
        **map, input, stages.features, lo, a.every,
        [](std::string_view, std::size_t done, std::size_t total) {
            std::cerr << fmt::format("\r  frame {}/{}", done, total) << std::flush;
        });
    if (!report) {
        throw std::runtime_error(report.error().message);
    }
    std::cerr << "\n";
    const std::vector<localize::GeoDriveSample>& samples = report->samples;
    // One list per PositionSource value (kResected is the last).
    constexpr int kSources = static_cast<int>(localize::PositionSource::kResected) + 1;
    std::vector<const localize::GeoDriveSample*> all, bySource[kSources], near, far;
    int refused = 0;
    for (const localize::GeoDriveSample& s : samples) {
        if (!s.fix) {
            ++refused;
            continue;
        }
        all.push_back(&s);
        bySource[static_cast<int>(s.source)].push_back(&s);
        (s.nearestViewM <= 1.0 ? near : far).push_back(&s);
    }
    fmt::print(
        "eval geo-drive: {} frames of {} localized in their true place's model of {} "
        "({} outside a place with a geometric model); {} metric poses, {} without\n\n",
        samples.size(), a.drive, a.map, report->skipped, all.size(), refused);
    fmt::print("{}\n", localize::geoDriveTableHeader());
    fmt::print("{}\n", localize::geoDriveTableRow("all", all));
    for (int k = 1; k < kSources; ++k) {
        if (!bySource[k].empty()) {
            fmt::print("{}\n", localize::geoDriveTableRow(
                                   localize::toString(static_cast<localize::PositionSource>(k)),
                                   bySource[k]));
        }
    }
    fmt::print("{}\n", localize::geoDriveTableRow("truth within 1 m of a reference view", near));
    fmt::print("{}\n",
               localize::geoDriveTableRow("truth more than 1 m from every reference view", far));
    if (!a.csv.empty()) {
        if (const Status st = writeFileAtomically(a.csv, localize::geoDriveCsv(samples)); !st) {
            throw std::runtime_error(st.error().message);
        }
    }
}

}  // namespace

void registerGeoDriveCommands(CLI::App& app) {
    CLI::App* eval = sharedSubcommand(app, "eval", "evaluations on datasets and surveys");
    auto a = std::make_shared<GeoDriveArgs>();
    CLI::App* cmd = eval->add_subcommand(
        "geo-drive",
        "stage 2 alone on a recorded drive with ground truth: each frame localized in the "
        "geometric model of its true place (the daemon's stage-2 options); position and "
        "heading errors and how often the published sigma covers them, per position source");
    cmd->add_option("--map", a->map,
                    "map file with geometric sections (camploc map build "
                    "--geometric)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--drive", a->drive, "recording folder with ground truth (camploc sim drive)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--csv", a->csv, "write per-frame results as CSV");
    cmd->add_option("--max-features", a->maxFeatures, "SIFT features per frame (the daemon's)")
        ->capture_default_str()
        ->check(CLI::Range(20, 20000));
    cmd->add_option("--feature-downscale", a->featureDownscale,
                    "SIFT on the frame resized by this (the daemon's)")
        ->capture_default_str()
        ->check(CLI::Range(0.25, 1.0));
    cmd->add_option("--every", a->every, "localize every Nth frame")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--max-tilt-deg", a->maxTiltDeg,
                    "refuse a verified view whose relative rotation tilts the vertical by more "
                    "(negative: off)")
        ->capture_default_str();
    cmd->add_flag("--no-field-overlap", a->noFieldOverlap,
                  "accept verified views whose relative yaw leaves no overlap of the fields "
                  "of view");
    cmd->add_option("--min-inliers", a->minInliers, "a verified view's RANSAC inliers")
        ->capture_default_str()
        ->check(CLI::Range(5, 1000));
    cmd->add_option("--ratio", a->ratio, "nearest-neighbour ratio test")
        ->capture_default_str()
        ->check(CLI::Range(0.1, 1.0));
    cmd->add_option("--min-agreeing-views", a->minAgreeingViews,
                    "verified views that must agree on the heading for a continuous pose "
                    "(the daemon's)")
        ->capture_default_str()
        ->check(CLI::Range(1, 50));
    cmd->add_option("--consensus-yaw-deg", a->consensusYawDeg,
                    "verified views agreeing on the heading within this give the pose (180: "
                    "all of them)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 180.0));
    cmd->add_flag("--no-resection", a->noResection,
                  "bearings only: no resection from points triangulated between survey views");
    cmd->callback([a] { runGeoDrive(*a); });
}

}  // namespace camploc::tools
