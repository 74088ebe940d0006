// camploc eval geo-drive: stage 2 alone on a recorded drive with ground truth,
// against the geometric models of a map file, each frame localized in the
// model of its true place (stage 1 assumed right), with the daemon's stage-2
// options. It isolates the continuous pose and its published sigma from the
// place recognition: per position source, how far the poses are off and how
// often the published sigma covers the error.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/core/pose.h>
#include <camploc/daemon/config.h>
#include <camploc/geometric/geo_map.h>
#include <camploc/geometric/geometric.h>
#include <camploc/hal/recording.h>
#include <camploc/replay/report.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/topo_map.h>

#include "commands.h"

namespace camploc::tools {

namespace {

struct GeoDriveArgs {
    std::string map;
    std::string drive;
    std::string csv;
    int maxFeatures = daemon::LocalizerConfig{}.stage2MaxFeatures;
    double featureDownscale = daemon::LocalizerConfig{}.stage2FeatureDownscale;
    int every = 1;
    double maxTiltDeg = localize::LocalizeOptions{}.maxTiltDeg;
    bool noFieldOverlap = false;
    int minInliers = localize::LocalizeOptions{}.minInliers;
    double ratio = localize::LocalizeOptions{}.ratio;
    int minAgreeingViews = daemon::LocalizerConfig{}.stage2MinAgreeingViews;
    double consensusYawDeg = localize::LocalizeOptions{}.consensusYawDeg;
    bool noResection = !daemon::LocalizerConfig{}.stage2Resection;
};

struct DriveSample {
    std::size_t frame = 0;
    int placeId = -1;
    bool fix = false;
    localize::PositionSource source = localize::PositionSource::kNone;
    int verified = 0;
    int rotationOnly = 0;
    int bestInliers = 0;
    double positionErrorM = 0;
    double headingErrorDeg = 0;
    double positionSigmaM = 0;  ///< sqrt of the larger eigenvalue of the xy covariance
    double headingSigmaDeg = 0;
    double nearestViewM = 0;  ///< truth to the nearest reference view of the place
    SitePose truth;
    SitePose estimate;
    std::string views;  ///< verified views: "view@x;y;yaw_deg:inliers[r]" joined by spaces
    std::string refusal;
};

const char* sourceName(localize::PositionSource s) {
    switch (s) {
        case localize::PositionSource::kTriangulated:
            return "triangulated";
        case localize::PositionSource::kReference:
            return "reference";
        case localize::PositionSource::kStandpoint:
            return "standpoint";
        case localize::PositionSource::kResected:
            return "resected";
        case localize::PositionSource::kNone:
            break;
    }
    return "none";
}

std::string summaryRow(const std::string& name, const std::vector<const DriveSample*>& rows) {
    if (rows.empty()) {
        return fmt::format("| {} | 0 | - | - | - | - | - |", name);
    }
    std::vector<double> pe, he, ps;
    int p1 = 0, p3 = 0, h3 = 0;
    for (const DriveSample* s : rows) {
        pe.push_back(s->positionErrorM);
        he.push_back(s->headingErrorDeg);
        ps.push_back(s->positionSigmaM);
        p1 += s->positionErrorM <= s->positionSigmaM;
        p3 += s->positionErrorM <= 3.0 * s->positionSigmaM;
        h3 += s->headingErrorDeg <= 3.0 * s->headingSigmaDeg;
    }
    const double n = std::max<double>(1.0, static_cast<double>(rows.size()));
    return fmt::format(
        "| {} | {} | {:.2f} / {:.2f} m | {:.2f} m | {:.1f} % / {:.1f} % | "
        "{:.2f} / {:.2f} deg | {:.1f} % |",
        name, rows.size(), replay::percentile(pe, 50), replay::percentile(pe, 90),
        replay::percentile(ps, 50), 100.0 * p1 / n, 100.0 * p3 / n, replay::percentile(he, 50),
        replay::percentile(he, 90), 100.0 * h3 / n);
}

void runGeoDrive(const GeoDriveArgs& a) {
    Result<localize::MapFileReader> reader = localize::MapFileReader::open(a.map);
    if (!reader) {
        throw std::runtime_error(reader.error().message);
    }
    Result<localize::TopoMap> topo = localize::readTopoMap(*reader);
    if (!topo) {
        throw std::runtime_error(topo.error().message);
    }
    const localize::SiteDescription& site = *topo->site;
    Result<std::vector<std::unique_ptr<localize::GeometricModel>>> models =
        localize::readGeometricModels(*reader, site);
    if (!models) {
        throw std::runtime_error(models.error().message);
    }
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(a.drive);
    if (!rec) {
        throw std::runtime_error(rec.error().message);
    }
    for (const std::string& w : rec->warnings()) {
        std::cerr << "warning: " << w << "\n";
    }
    localize::FeatureOptions fo;
    fo.maxFeatures = a.maxFeatures;
    fo.downscale = a.featureDownscale;
    localize::LocalizeOptions lo;  // the daemon's (daemon/src/pipeline.cpp) but for:
    lo.maxTiltDeg = a.maxTiltDeg;
    lo.requireFieldOverlap = !a.noFieldOverlap;
    lo.minInliers = a.minInliers;
    lo.ratio = a.ratio;
    lo.minAgreeingViews = a.minAgreeingViews;
    lo.consensusYawDeg = a.consensusYawDeg;
    // As the daemon: resection alone, or the bearings alone.
    lo.positionSolve = a.noResection ? localize::LocalizeOptions::PositionSolve::kBearings
                                     : localize::LocalizeOptions::PositionSolve::kResectionOnly;
    std::vector<DriveSample> samples;
    std::size_t skipped = 0;
    const std::size_t total = rec->entries().size();
    for (std::size_t i = 0; i < total; i += static_cast<std::size_t>(a.every)) {
        std::cerr << fmt::format("\r  frame {}/{}", i + 1, total) << std::flush;
        const hal::RecordingEntry& e = rec->entries()[i];
        const std::optional<std::size_t> place =
            e.truth ? site.indexOfId(e.truth->placeId) : std::nullopt;
        if (!place || (*models)[*place] == nullptr) {
            ++skipped;
            continue;
        }
        const localize::GeometricModel& model = *(*models)[*place];
        Result<Frame> frame = rec->loadFrame(i);
        if (!frame) {
            throw std::runtime_error(frame.error().message);
        }
        // The survey camera, scaled to the frame's width (as the daemon does).
        const localize::CameraIntrinsics k = model.intrinsics().forWidth(frame->image.cols);
        DriveSample s;
        s.frame = i;
        s.placeId = e.truth->placeId;
        const SitePose& truth = e.truth->pose;
        s.truth = truth;
        s.nearestViewM = std::numeric_limits<double>::infinity();
        for (const localize::ReferenceView& v : model.views()) {
            s.nearestViewM = std::min(s.nearestViewM, std::hypot(v.pose.xEastM - truth.xEastM,
                                                                 v.pose.yNorthM - truth.yNorthM));
        }
        Result<localize::GeometricFix> fix =
            localize::localizeGeometricImage(model, frame->image, fo, k, lo);
        if (!fix) {
            s.refusal = fix.error().message;
        } else if (!fix->pose) {
            s.refusal = fix->note;
        } else {
            const SitePose& p = *fix->pose;
            s.fix = true;
            s.source = fix->positionSource;
            s.verified = static_cast<int>(fix->verified.size());
            s.estimate = p;
            for (const localize::VerifiedView& v : fix->verified) {
                s.rotationOnly += v.rotationOnly;
                s.bestInliers = std::max(s.bestInliers, v.inliers);
                const SitePose& rp = model.views()[static_cast<std::size_t>(v.view)].pose;
                s.views += fmt::format(
                    "{}{}@{:.2f};{:.2f};{:.1f}:{}/{}{}t{:.1f}y{:.1f}", s.views.empty() ? "" : " ",
                    v.view, rp.xEastM, rp.yNorthM, radToDeg(rp.yawRad), v.inliers, v.matches,
                    v.rotationOnly ? "r" : "", radToDeg(v.tiltRad), radToDeg(v.yawRad));
            }
            s.positionErrorM = std::hypot(p.xEastM - truth.xEastM, p.yNorthM - truth.yNorthM);
            s.headingErrorDeg = std::abs(radToDeg(wrapAngleRad(p.yawRad - truth.yawRad)));
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(
                p.covariance.block<2, 2>(0, 0));
            s.positionSigmaM = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
            s.headingSigmaDeg = radToDeg(std::sqrt(std::max(0.0, p.covariance(2, 2))));
        }
        samples.push_back(std::move(s));
    }
    std::cerr << "\n";
    // One list per PositionSource value (kResected is the last).
    constexpr int kSources = static_cast<int>(localize::PositionSource::kResected) + 1;
    std::vector<const DriveSample*> all, bySource[kSources], near, far;
    int refused = 0;
    for (const DriveSample& s : samples) {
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
        samples.size(), a.drive, a.map, skipped, all.size(), refused);
    fmt::print(
        "| poses | count | position error median / p90 | sigma median | "
        "within 1 / 3 sigma | heading error median / p90 | heading within 3 sigma |\n");
    fmt::print("|---|---|---|---|---|---|---|\n");
    fmt::print("{}\n", summaryRow("all", all));
    for (int k = 1; k < kSources; ++k) {
        if (!bySource[k].empty()) {
            fmt::print("{}\n", summaryRow(sourceName(static_cast<localize::PositionSource>(k)),
                                          bySource[k]));
        }
    }
    fmt::print("{}\n", summaryRow("truth within 1 m of a reference view", near));
    fmt::print("{}\n", summaryRow("truth more than 1 m from every reference view", far));
    if (!a.csv.empty()) {
        std::string csv =
            "frame,place_id,fix,source,verified,rotation_only,best_inliers,position_error_m,"
            "heading_error_deg,position_sigma_m,heading_sigma_deg,nearest_view_m,truth_x_m,truth_y_"
            "m,"
            "truth_yaw_deg,est_x_m,est_y_m,est_yaw_deg,views,refusal\n";
        for (const DriveSample& s : samples) {
            std::string why = s.refusal;
            std::replace(why.begin(), why.end(), ',', ';');
            csv += fmt::format(
                "{},{},{},{},{},{},{},{:.4f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f},{:.2f},"
                "{:.3f},{:.3f},{:.2f},{},{}\n",
                s.frame, s.placeId, s.fix ? 1 : 0, sourceName(s.source), s.verified, s.rotationOnly,
                s.bestInliers, s.positionErrorM, s.headingErrorDeg, s.positionSigmaM,
                s.headingSigmaDeg, s.nearestViewM, s.truth.xEastM, s.truth.yNorthM,
                radToDeg(s.truth.yawRad), s.estimate.xEastM, s.estimate.yNorthM,
                radToDeg(s.estimate.yawRad), s.views, why);
        }
        if (const Status st = writeFileAtomically(a.csv, csv); !st) {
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
