// camploc eval geo: stage 2 (geometric localization) on posed public datasets.
// A thin front end over localize/geometric_eval.h; the plot is drawn here
// because it is presentation only.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/files.h>
#include <camploc/localize/geometric_eval.h>

#include "commands.h"

namespace camploc::tools {

namespace {

struct GeoEvalArgs {
    std::string dataset;
    std::string datasetsDir;
    double downscale = 0.25;
    int maxFeatures = 1500;
    std::string search = "indexed";
    std::string csv;
    std::string plot;
    bool noContinuous = false;
    int verifyViews = 4;
    double priorWeight = 0.005;
};

std::filesystem::path datasetsRoot(const std::string& given) {
    if (!given.empty()) {
        return given;
    }
    if (const char* env = std::getenv("CAMPLOC_DATASETS"); env != nullptr && *env != '\0') {
        return env;
    }
    return std::filesystem::path("..") / "shared" / "datasets";
}

// Top-down plot: references grey, truth green, estimates red joined to truth.
void drawPlot(const localize::PosedDataset& data, const std::vector<localize::EvalSample>& samples,
              const std::string& title, const std::string& path) {
    const int sizePx = 800, marginPx = 60;
    double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
    for (const auto& im : data.images) {
        minX = std::min(minX, im.pose.xEastM);
        maxX = std::max(maxX, im.pose.xEastM);
        minY = std::min(minY, im.pose.yNorthM);
        maxY = std::max(maxY, im.pose.yNorthM);
    }
    const double span = std::max({maxX - minX, maxY - minY, 1e-3});
    const double scale = (sizePx - 2 * marginPx) / span;
    auto px = [&](double x, double y) {
        return cv::Point(static_cast<int>(marginPx + (x - minX) * scale),
                         static_cast<int>(sizePx - marginPx - (y - minY) * scale));
    };
    cv::Mat img(sizePx, sizePx, CV_8UC3, cv::Scalar(255, 255, 255));
    const double arrowM = 0.06 * span;
    auto arrow = [&](const SitePose& p, const cv::Scalar& colour, int thickness) {
        const cv::Point a = px(p.xEastM, p.yNorthM);
        const cv::Point b =
            px(p.xEastM + arrowM * std::cos(p.yawRad), p.yNorthM + arrowM * std::sin(p.yawRad));
        cv::circle(img, a, 4, colour, cv::FILLED, cv::LINE_AA);
        cv::line(img, a, b, colour, thickness, cv::LINE_AA);
    };
    for (const auto& im : data.images) {
        arrow(im.pose, cv::Scalar(170, 170, 170), 1);
    }
    for (const auto& s : samples) {
        arrow(s.truth, cv::Scalar(0, 160, 0), 2);
    }
    cv::putText(img, title, cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    cv::putText(img, "grey: all images, green: truth of queries, red: error vector to estimate",
                cv::Point(10, 48), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
    cv::putText(img, fmt::format("scale: 1 m = {:.0f} px", scale), cv::Point(10, sizePx - 15),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    // The estimates are drawn from samples' errors in the CSV; here from the
    // truth and the stored estimate.
    for (const auto& s : samples) {
        if (s.fix) {
            const cv::Point a = px(s.truth.xEastM, s.truth.yNorthM);
            const cv::Point b = px(s.estimate.xEastM, s.estimate.yNorthM);
            cv::line(img, a, b, cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
            arrow(s.estimate, cv::Scalar(0, 0, 220), 1);
        }
    }
    if (!cv::imwrite(path, img)) {
        throw std::runtime_error(fmt::format("{}: cannot write the plot", path));
    }
}

void runGeoEval(const GeoEvalArgs& a) {
    const std::filesystem::path root = datasetsRoot(a.datasetsDir);
    localize::PosedDataset data;
    std::vector<std::pair<std::vector<int>, std::vector<int>>> folds;
    if (a.dataset == "strecha") {
        const auto folder = root / "strecha" / "fountain-P11";
        if (!std::filesystem::is_directory(folder)) {
            throw std::runtime_error(
                fmt::format("{}: dataset folder not found (set --datasets or CAMPLOC_DATASETS)",
                            folder.string()));
        }
        data = localize::loadStrechaFountain(folder, a.downscale);
        folds = localize::leaveOneOutFolds(static_cast<int>(data.images.size()));
    } else {
        const auto folder = root / "kitti" / "KITTI_sequence_1";
        if (!std::filesystem::is_directory(folder)) {
            throw std::runtime_error(
                fmt::format("{}: dataset folder not found (set --datasets or CAMPLOC_DATASETS)",
                            folder.string()));
        }
        data = localize::loadKittiSequence(folder);
        folds = localize::alternateFolds(static_cast<int>(data.images.size()));
    }
    localize::FeatureOptions fo;
    fo.maxFeatures = a.maxFeatures;
    localize::LocalizeOptions lo;
    lo.search =
        a.search == "linear" ? localize::SearchMode::kLinear : localize::SearchMode::kIndexed;
    lo.continuous = !a.noContinuous;
    lo.maxVerifyViews = a.verifyViews;
    lo.interpolationPriorWeight = a.priorWeight;
    std::cerr << fmt::format(
        "eval geo: {} ({} images, {} folds), SIFT max {} features, {} search\n", data.name,
        data.images.size(), folds.size(), fo.maxFeatures, a.search);
    const auto samples =
        localize::evaluatePosedDataset(data, folds, fo, lo, [](int done, int total) {
            std::cerr << fmt::format("\r  {}/{} images", done, total) << std::flush;
        });
    std::cerr << "\n";
    fmt::print(
        "image,fix,continuous,position_error_m,heading_error_deg,position_sigma_m,"
        "heading_sigma_deg,answered_ref,nearest_ref,stage_ms,refusal\n");
    std::string csv =
        "image,truth_x_m,truth_y_m,truth_yaw_deg,fix,continuous,est_x_m,est_y_m,est_yaw_deg,"
        "position_error_m,heading_error_deg,position_sigma_m,heading_sigma_deg,answered_ref,"
        "nearest_ref,stage_ms\n";
    for (const auto& s : samples) {
        fmt::print("{},{},{},{:.3f},{:.2f},{:.3f},{:.2f},{},{},{:.1f},{}\n", s.image, s.fix,
                   s.continuous, s.positionErrorM, s.headingErrorDeg, s.positionSigmaM,
                   s.headingSigmaDeg, s.answeredReference, s.nearestReference, s.stageMs,
                   s.refusal);
        csv += fmt::format(
            "{},{:.4f},{:.4f},{:.3f},{},{},{:.4f},{:.4f},{:.3f},{:.4f},{:.3f},{:.4f},"
            "{:.3f},{},{},{:.2f}\n",
            s.image, s.truth.xEastM, s.truth.yNorthM, radToDeg(s.truth.yawRad), s.fix ? 1 : 0,
            s.continuous ? 1 : 0, s.estimate.xEastM, s.estimate.yNorthM,
            radToDeg(s.estimate.yawRad), s.positionErrorM, s.headingErrorDeg, s.positionSigmaM,
            s.headingSigmaDeg, s.answeredReference, s.nearestReference, s.stageMs);
    }
    const localize::EvalSummary sum = localize::summarize(samples);
    fmt::print(
        "summary: {} queries, {} fixes, {} continuous, nearest reference chosen {}; "
        "position error median {:.3f} m, p90 {:.3f} m; heading error median {:.2f} deg, "
        "p90 {:.2f} deg; stage median {:.1f} ms\n",
        sum.queries, sum.fixes, sum.continuous, sum.nearestReferenceChosen,
        sum.medianPositionErrorM, sum.p90PositionErrorM, sum.medianHeadingErrorDeg,
        sum.p90HeadingErrorDeg, sum.medianStageMs);
    if (!a.csv.empty()) {
        if (const Status st = writeFileAtomically(a.csv, csv); !st) {
            throw std::runtime_error(st.error().message);
        }
    }
    if (!a.plot.empty()) {
        drawPlot(data, samples,
                 fmt::format("{}: position err median {:.2f} m, heading err median {:.1f} deg",
                             data.name, sum.medianPositionErrorM, sum.medianHeadingErrorDeg),
                 a.plot);
    }
}

}  // namespace

void registerGeoCommands(CLI::App& app) {
    CLI::App* eval = sharedSubcommand(app, "eval", "evaluations on datasets and surveys");
    auto a = std::make_shared<GeoEvalArgs>();
    CLI::App* geo = eval->add_subcommand(
        "geo",
        "stage 2 (geometric) on posed public datasets: Strecha fountain-P11 leave-one-out, "
        "KITTI sequence 1 even frames as references, odd frames localized");
    geo->add_option("--dataset", a->dataset, "strecha or kitti")
        ->required()
        ->check(CLI::IsMember({"strecha", "kitti"}));
    geo->add_option("--datasets", a->datasetsDir,
                    "datasets folder (default $CAMPLOC_DATASETS, else ../shared/datasets)");
    geo->add_option("--downscale", a->downscale, "Strecha image resize factor (0.25: 768x512)")
        ->check(CLI::Range(0.05, 1.0));
    geo->add_option("--max-features", a->maxFeatures, "SIFT features per image (0: unlimited)")
        ->check(CLI::Range(0, 100000));
    geo->add_option("--search", a->search, "indexed (FLANN) or linear")
        ->check(CLI::IsMember({"indexed", "linear"}));
    geo->add_option("--csv", a->csv, "write per-image results as CSV");
    geo->add_option("--plot", a->plot, "write a top-down PNG plot");
    geo->add_option("--verify-views", a->verifyViews, "best views verified geometrically")
        ->check(CLI::Range(1, 50));
    geo->add_option("--prior-weight", a->priorWeight,
                    "weight of the near-the-references prior in the position solve")
        ->check(CLI::Range(0.0, 10.0));
    geo->add_flag("--no-continuous", a->noContinuous, "bin (nearest reference) answer only");
    geo->callback([a] { runGeoEval(*a); });
}

}  // namespace camploc::tools
