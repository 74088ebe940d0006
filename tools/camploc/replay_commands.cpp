// camploc replay report: what camplocd published for a recorded drive,
// against the drive's ground truth (tools/replay/report.h does the
// computation; this file decodes the inputs and draws the map, which is
// presentation only).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/files.h>
#include <camploc/hal/recording.h>
#include <camploc/replay/report.h>
#include <camploc/replay/tum.h>
#include <camploc/sim/survey.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>

#include "camp_map_drawing.h"
#include "commands.h"
#include "outputs.h"
#include "replay_can_log.h"

namespace camploc::tools {

namespace {

struct ReplayReportArgs {
    std::string canLog;
    std::string recording;
    std::string map;
    std::string site;
    std::string markdown;
    std::string csv;
    std::string png;
    std::string plotTime;
    std::string tum;
    std::string tumGt;
    double toleranceMs = 0;
    double kidnapJumpM = 5.0;
    std::vector<std::string> windows;  ///< LABEL:START_S:END_S
    std::int64_t playedFromNs = -1;    ///< -1: not played through a device
};

std::vector<replay::TruthFrame> readTruth(const std::filesystem::path& folder) {
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(folder);
    if (!rec) {
        throw std::runtime_error(rec.error().message);
    }
    for (const std::string& w : rec->warnings()) {
        fmt::print(stderr, "warning: {}\n", w);
    }
    std::vector<replay::TruthFrame> out;
    for (const hal::RecordingEntry& e : rec->entries()) {
        if (!e.truth) {
            continue;
        }
        out.push_back({e.sequence, e.captureNs, e.truth->pose, e.truth->placeId, std::nullopt});
    }
    if (out.empty()) {
        throw std::runtime_error(
            fmt::format("{}: the recording has no ground truth to compare with", folder.string()));
    }
    return out;
}

localize::SiteDescription readSite(const ReplayReportArgs& a) {
    if (!a.site.empty()) {
        return localize::loadSiteDescription(a.site);
    }
    Result<localize::MapFileReader> reader = localize::MapFileReader::open(a.map);
    if (!reader) {
        throw std::runtime_error(reader.error().message);
    }
    Result<std::string_view> text = reader->section("site");
    if (!text) {
        throw std::runtime_error(text.error().message);
    }
    return localize::parseSiteDescription(std::string(*text), a.map + ": section 'site'");
}

/// The camp map: places (restricted ones shaded), edges between centroids,
/// the true trajectory (green, broken at kidnappings) and the estimates (red).
void drawMap(const localize::SiteDescription& site, const replay::ReplayReport& r,
             const std::string& title, const std::string& path) {
    SiteBounds bounds = siteBounds(site);
    for (const replay::MatchedFrame& m : r.perFrame) {
        bounds.grow(m.truth.pose.xEastM, m.truth.pose.yNorthM);
    }
    const CampCanvas canvas = fittedCanvas(bounds, 1000, 50, 60);
    const CampProjection& px = canvas.px;
    const double scale = canvas.pxPerM;
    cv::Mat img(canvas.size, CV_8UC3, cv::Scalar(255, 255, 255));
    PlaceStyle places;
    places.restrictedFill = cv::Scalar(200, 200, 245);
    places.outline = places.restrictedOutline = cv::Scalar(180, 180, 180);
    drawPlaces(img, site, px, places);
    drawEdges(img, site, px, EdgeStyle{false, cv::Scalar(215, 190, 150), std::nullopt});
    drawPlaceLabels(img, site, px,
                    LabelStyle{true, 3, cv::Scalar(160, 120, 60), false, cv::Scalar(110, 110, 110),
                               std::nullopt});
    // True trajectory, broken at kidnappings.
    std::vector<bool> jump(r.perFrame.size(), false);
    for (const replay::Kidnapping& k : r.kidnappings) {
        jump[k.frame] = true;
        const auto& t = r.perFrame[k.frame].truth.pose;
        cv::drawMarker(img, px(t.xEastM, t.yNorthM), cv::Scalar(0, 120, 255), cv::MARKER_STAR, 18,
                       2);
    }
    for (std::size_t i = 1; i < r.perFrame.size(); ++i) {
        if (jump[i]) {
            continue;
        }
        const auto& a = r.perFrame[i - 1].truth.pose;
        const auto& b = r.perFrame[i].truth.pose;
        cv::line(img, px(a.xEastM, a.yNorthM), px(b.xEastM, b.yNorthM), cv::Scalar(0, 150, 0), 2,
                 cv::LINE_AA);
    }
    for (const replay::MatchedFrame& m : r.perFrame) {
        if (m.estimate && m.estimate->hasPosition()) {
            const cv::Scalar colour =
                m.placeCorrect ? cv::Scalar(0, 0, 220) : cv::Scalar(200, 0, 200);
            cv::circle(img, px(*m.estimate->xEastM, *m.estimate->yNorthM), 2, colour, cv::FILLED,
                       cv::LINE_AA);
        }
    }
    cv::putText(img, title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    cv::putText(img,
                "green: true trajectory, red: estimated positions (magenta: wrong place), "
                "orange star: kidnapping, shaded: restricted",
                cv::Point(10, 45), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
    drawScaleText(img, scale);
    sim::writeImageFile(img, path);  // throws naming the file and the errno
}

/// A step of 1, 2 or 5 times a power of ten that cuts `span` into about
/// `ticks` intervals.
double niceStep(double span, int ticks) {
    const double raw = std::max(span, 1e-9) / ticks;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0}) {
        if (m * p >= raw) {
            return m * p;
        }
    }
    return 10.0 * p;
}

/// Error and published uncertainty over the drive: the position error (red)
/// and three times the published position sigma (blue) of every frame with a
/// site position against its capture time from the first frame, each line
/// broken where a frame has none; magenta crosses where the estimate named
/// the wrong place (on the error, or on the time axis for a frame without a
/// position); grey vertical lines at kidnappings.
void drawTimePlot(const replay::ReplayReport& r, const std::string& title,
                  const std::string& path) {
    const int widthPx = 1200, heightPx = 520, left = 70, right = 20, top = 70, bottom = 50;
    const int plotW = widthPx - left - right, plotH = heightPx - top - bottom;
    const MonotonicNs t0 = r.perFrame.empty() ? 0 : r.perFrame.front().truth.captureNs;
    double tMax = 1.0, yMax = 0.1;
    for (const replay::MatchedFrame& m : r.perFrame) {
        tMax = std::max(tMax, nsToSeconds(m.truth.captureNs - t0));
        if (m.positionErrorM) {
            yMax = std::max(yMax, *m.positionErrorM);
        }
        if (m.positionErrorM && m.estimate->positionSigmaM) {
            yMax = std::max(yMax, 3.0 * *m.estimate->positionSigmaM);
        }
    }
    const double yStep = niceStep(yMax, 8);
    yMax = std::ceil(yMax / yStep) * yStep;
    const double tStep = niceStep(tMax, 12);
    auto px = [&](double tS, double yM) {
        return cv::Point(static_cast<int>(std::lround(left + tS / tMax * plotW)),
                         static_cast<int>(std::lround(top + plotH - yM / yMax * plotH)));
    };
    cv::Mat img(heightPx, widthPx, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar grid(225, 225, 225), ink(60, 60, 60);
    for (double y = 0; y <= yMax + 1e-9; y += yStep) {
        cv::line(img, px(0, y), px(tMax, y), grid, 1);
        cv::putText(img, fmt::format("{:g}", y), px(0, y) + cv::Point(-50, 4),
                    cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
    }
    for (double t = 0; t <= tMax + 1e-9; t += tStep) {
        cv::line(img, px(t, 0), px(t, yMax), grid, 1);
        cv::putText(img, fmt::format("{:g}", t), px(t, 0) + cv::Point(-8, 18),
                    cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
    }
    cv::rectangle(img, px(0, yMax), px(tMax, 0), ink, 1);
    cv::putText(img, "drive time (s)", cv::Point(left + plotW / 2 - 50, heightPx - 10),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    cv::putText(img, "m", cv::Point(left - 50, top - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
                cv::LINE_AA);
    for (const replay::Kidnapping& k : r.kidnappings) {
        const double t = nsToSeconds(r.perFrame[k.frame].truth.captureNs - t0);
        cv::line(img, px(t, 0), px(t, yMax), cv::Scalar(150, 150, 150), 1);
    }
    // One polyline per run of consecutive frames that have the value.
    auto series = [&](auto value, const cv::Scalar& colour) {
        std::vector<cv::Point> run;
        auto flush = [&] {
            if (run.size() == 1) {
                cv::circle(img, run.front(), 1, colour, cv::FILLED, cv::LINE_AA);
            } else if (run.size() > 1) {
                cv::polylines(img, std::vector<std::vector<cv::Point>>{run}, false, colour, 1,
                              cv::LINE_AA);
            }
            run.clear();
        };
        for (const replay::MatchedFrame& m : r.perFrame) {
            const std::optional<double> v = value(m);
            if (!v) {
                flush();
                continue;
            }
            run.push_back(px(nsToSeconds(m.truth.captureNs - t0), std::min(*v, yMax)));
        }
        flush();
    };
    series(
        [](const replay::MatchedFrame& m) -> std::optional<double> {
            if (!m.positionErrorM || !m.estimate->positionSigmaM) {
                return std::nullopt;
            }
            return 3.0 * *m.estimate->positionSigmaM;
        },
        cv::Scalar(200, 90, 0));
    series([](const replay::MatchedFrame& m) { return m.positionErrorM; }, cv::Scalar(0, 0, 220));
    for (const replay::MatchedFrame& m : r.perFrame) {
        if (m.estimate && m.truth.placeId >= 0 && !m.placeCorrect) {
            cv::drawMarker(img,
                           px(nsToSeconds(m.truth.captureNs - t0),
                              std::min(m.positionErrorM.value_or(0.0), yMax)),
                           cv::Scalar(200, 0, 200), cv::MARKER_TILTED_CROSS, 7, 1);
        }
    }
    cv::putText(img, title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    cv::putText(img,
                "red: position error, blue: 3 x published position sigma, magenta x: wrong "
                "place, grey: kidnapping",
                cv::Point(10, 45), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
    sim::writeImageFile(img, path);  // throws naming the file and the errno
}

void writeText(const std::string& path, const std::string& text) {
    if (Status s = writeFileAtomically(path, text); !s) {
        throw std::runtime_error(s.error().message);
    }
}

/// Each frame's distance to the edge of its true place's extent polygon, for
/// places that have one.
void fillBorderDistances(const localize::SiteDescription& site,
                         std::vector<replay::TruthFrame>& truth) {
    for (replay::TruthFrame& f : truth) {
        const std::optional<std::size_t> i = site.indexOfId(f.placeId);
        if (f.placeId < 0 || !i) {
            continue;
        }
        const std::optional<double> d =
            site.places()[*i].signedEdgeDistanceM(Eigen::Vector2d(f.pose.xEastM, f.pose.yNorthM));
        if (d) {
            f.borderDistanceM = std::abs(*d);
        }
    }
}

void runReport(const ReplayReportArgs& a) {
    if (a.map.empty() == a.site.empty()) {
        throw std::runtime_error("replay report: give exactly one of --map and --site");
    }
    const std::filesystem::path folder(a.recording);
    const std::vector<InputPath> inputs{{"--can", a.canLog},
                                        {"--map", a.map},
                                        {"--site", a.site},
                                        {"--recording", folder / "recording.yaml"},
                                        {"--recording", folder / "index.tsv"},
                                        {"--recording", folder / "frames"}};
    // --tum's ground truth goes to --tum-gt, or beside --tum as TUM.gt.
    const std::string tumGt = a.tumGt.empty() && !a.tum.empty() ? a.tum + ".gt" : a.tumGt;
    for (const auto& [option, path] :
         {std::pair{"--markdown", &a.markdown}, std::pair{"--csv", &a.csv},
          std::pair{"--png", &a.png}, std::pair{"--plot-time", &a.plotTime},
          std::pair{"--tum", &a.tum},
          std::pair{a.tumGt.empty() ? "--tum (its .gt)" : "--tum-gt", &tumGt}}) {
        if (!path->empty()) {
            refuseOutputThatIsAnInput(option, *path, inputs);
        }
    }
    const localize::SiteDescription site = readSite(a);
    const ReplayCanLog log = decodeReplayCanLog(a.canLog);
    std::vector<replay::TruthFrame> truth = readTruth(a.recording);
    if (log.estimates.empty()) {
        throw std::runtime_error(
            fmt::format("{}: no LocalizationStatus frames in {} lines; is this camplocd's CAN log?",
                        a.canLog, log.lines));
    }
    if (a.playedFromNs >= 0) {
        // The drive reached camplocd through a V4L2 device (`camploc camera
        // play --loop`): the truth is what the device showed at each
        // estimate's capture time, pass after pass.
        Result<hal::RecordingReader> rec = hal::RecordingReader::open(a.recording);
        if (!rec) {
            throw std::runtime_error(rec.error().message);
        }
        const double rateHz = rec->header().frameRateHz;
        const MonotonicNs intervalNs =
            rateHz > 0 ? secondsToNs(1.0 / rateHz)
                       : (truth.size() > 1 ? (truth.back().captureNs - truth.front().captureNs) /
                                                 static_cast<MonotonicNs>(truth.size() - 1)
                                           : kNsPerSecond / 10);
        MonotonicNs untilNs = a.playedFromNs;
        for (const replay::Estimate& e : log.estimates) {
            untilNs = std::max(untilNs, e.captureNs().value_or(e.sendNs) + 1);
        }
        truth = replay::playedTimeline(truth, a.playedFromNs, intervalNs, untilNs);
        fmt::print("played from {} ns: {} frames shown in {} passes\n", a.playedFromNs,
                   truth.size(), truth.size() / std::max<std::size_t>(1, rec->entries().size()));
    }
    fillBorderDistances(site, truth);
    replay::ReportOptions o;
    o.toleranceNs = static_cast<MonotonicNs>(a.toleranceMs * 1e6);
    o.kidnapJumpM = a.kidnapJumpM;
    for (const std::string& w : a.windows) {
        o.windows.push_back(replay::parseWindowSpec(w).value());  // checked by the option
    }
    const replay::ReplayReport r = replay::computeReport(truth, log.estimates, log.heartbeats, o);
    fmt::print("replay report: {} against {} (site {})\n", a.canLog, a.recording, site.name());
    if (log.badLines || log.badCrc) {
        fmt::print("CAN log: {} malformed lines, {} frames failing their CRC (skipped)\n",
                   log.badLines, log.badCrc);
    }
    fmt::print("{}", replay::formatReportText(r));
    if (!a.markdown.empty()) {
        writeText(a.markdown, replay::formatReportMarkdown(r));
    }
    if (!a.csv.empty()) {
        writeText(a.csv, replay::formatReportCsv(r));
    }
    if (!a.tum.empty()) {
        const std::vector<replay::TumPose> est = replay::estimatedTrajectory(r);
        const std::vector<replay::TumPose> gt = replay::truthTrajectory(r);
        const std::string gtPath = a.tumGt.empty() ? a.tum + ".gt" : a.tumGt;
        writeText(a.tum, replay::formatTum(est));
        writeText(gtPath, replay::formatTum(gt));
        fmt::print("TUM trajectories: {} ({} estimated poses), {} (their ground truth)\n", a.tum,
                   est.size(), gtPath);
    }
    if (!a.png.empty()) {
        drawMap(
            site, r,
            fmt::format("{}: {:.1f} % correct place, position error median {:.2f} m", site.name(),
                        100.0 * r.placeCorrectFraction(), r.poses.positionErrorM.median),
            a.png);
    }
    if (!a.plotTime.empty()) {
        drawTimePlot(r,
                     fmt::format("{}: position error and 3 sigma over time, {} of {} frames with a "
                                 "site position",
                                 site.name(), r.poses.count, r.frames),
                     a.plotTime);
    }
}

}  // namespace

void registerReplayCommands(CLI::App& app) {
    CLI::App* replayCmd = sharedSubcommand(app, "replay", "results of a replayed drive");
    auto a = std::make_shared<ReplayReportArgs>();
    CLI::App* report = replayCmd->add_subcommand(
        "report",
        "compare camplocd's CAN output for a recorded drive with its ground truth: correct "
        "place, position and heading errors, relocalization after kidnappings, throughput, "
        "latency; text, Markdown, CSV, a PNG of the camp map and one of the error over time");
    report->add_option("--can", a->canLog, "candump log written by camplocd")
        ->required()
        ->check(CLI::ExistingFile);
    report->add_option("--recording", a->recording, "the drive's recording folder (ground truth)")
        ->required()
        ->check(CLI::ExistingDirectory);
    report->add_option("--map", a->map, "map file (its site section is used)");
    report->add_option("--site", a->site, "site description (YAML), instead of --map");
    report->add_option("--markdown", a->markdown, "write the summary as a Markdown table");
    report->add_option("--csv", a->csv, "write one CSV row per recorded frame");
    report->add_option("--png", a->png, "write the camp map with true and estimated trajectories");
    report->add_option("--plot-time", a->plotTime,
                       "write a PNG of the position error and 3 x its published sigma over the "
                       "drive's time, wrong places marked");
    report->add_option("--tum", a->tum,
                       "write the estimated trajectory in TUM format (timestamp tx ty tz qx qy "
                       "qz qw; every frame with a site position and heading, at its capture "
                       "time) and its ground truth beside it (FILE.gt, or --tum-gt)");
    report->add_option("--tum-gt", a->tumGt,
                       "where --tum writes the ground truth of the same frames (default FILE.gt)");
    report
        ->add_option("--tolerance-ms", a->toleranceMs,
                     "largest capture-time difference for a match (0: half the frame interval)")
        ->check(CLI::NonNegativeNumber);
    report
        ->add_option("--kidnap-jump-m", a->kidnapJumpM,
                     "a ground-truth jump longer than this between frames is a kidnapping")
        ->check(CLI::PositiveNumber);
    report
        ->add_option("--window", a->windows,
                     "score the stretch LABEL:START_S:END_S (seconds from the first frame, as "
                     "`camploc sim drive --whiteout` and the odometry faults take them) on its "
                     "own: errors and 3-sigma coverage in it, when the odometry was reported not "
                     "ok, frames to tracking again after it, the largest position jump "
                     "(repeatable)")
        ->check([](const std::string& v) {
            Result<replay::WindowSpec> w = replay::parseWindowSpec(v);
            return w ? std::string() : w.error().message;
        });
    report
        ->add_option("--played-from-ns", a->playedFromNs,
                     "the drive was played (looped) into a V4L2 output device by `camploc "
                     "camera play` from this CLOCK_MONOTONIC time (it prints it): match each "
                     "estimate to the frame the device showed at its capture time")
        ->check(CLI::NonNegativeNumber);
    report->callback([a] { runReport(*a); });
}

}  // namespace camploc::tools
