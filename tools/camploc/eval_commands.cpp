// camploc eval ...: the topological stage's evaluations (docs/topological.md).
#include <cmath>
#include <filesystem>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/files.h>
#include <camploc/eval/topo_eval.h>
#include <camploc/sim/survey.h>
#include <camploc/topological/topo_map.h>

#include "commands.h"
#include "outputs.h"
#include "progress.h"

namespace camploc::tools {
namespace {

[[noreturn]] void failWith(const Error& e) {
    throw std::runtime_error(e.message);
}

int defaultThreads() {
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

struct VprArgs {
    std::string dataset = "nordland";
    std::string datasets;
    std::vector<std::string> descriptors{"thumbnail"};
    int frames = 2000;
    int placeSize = 1;
    int tolerance = 2;
    int pca = -1;
    int components = 1;
    double floorFraction = 0.05;
    double likelihoodScale = 1.0;
    double variance = 1.0;
    int routeStep = 0;
    double kidnapMargin = 3.0;
    int contrast = 0;
    bool winterReference = false;
    std::string csv;
    std::string prCsv;
    std::string framesCsv;
    std::string prPng;
    int threads = 0;
};

std::string vprCsv(const localize::VprReport& r, const VprArgs& a) {
    std::string out =
        "dataset,descriptor,place_size,places,method,queries,correct_exact,recall_exact,"
        "correct_tolerant,recall_tolerant,recall_at_p99,recall_at_p100\n";
    for (const localize::VprMethodResult& m : r.methods) {
        out += fmt::format("{},{},{},{},{},{},{},{:.4f},{},{:.4f},{:.4f},{:.4f}\n", a.dataset,
                           fmt::join(a.descriptors, "+"), a.placeSize, r.places, m.method,
                           m.queries, m.correctExact, m.recallExact(), m.correctTolerant,
                           m.recallTolerant(), m.recallAtPrecision99, m.recallAtPrecision100);
    }
    return out;
}

/// Series colours (BGR) of the evaluation charts, in order.
const cv::Scalar kChartColours[] = {{180, 119, 31}, {14, 127, 255},  {44, 160, 44},
                                    {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};

/// Precision against recall (tolerant matching) of every method with a
/// confidence, as its answers below a falling confidence are withheld; a dot
/// marks each method's operating point with nothing withheld.
cv::Mat prChart(const std::string& title, const localize::VprReport& r) {
    const int w = 620, h = 480;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Rect plot(70, 60, w - 110, h - 150);
    const auto font = cv::FONT_HERSHEY_SIMPLEX;
    cv::putText(img, title, {10, 25}, font, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
    const auto at = [&](double recall, double precision) {
        return cv::Point(
            plot.x + static_cast<int>(std::lround(recall * plot.width)),
            plot.y + plot.height - static_cast<int>(std::lround(precision * plot.height)));
    };
    for (int t = 0; t <= 10; t += 2) {
        const cv::Point y0 = at(0, t / 10.0), x0 = at(t / 10.0, 0);
        cv::line(img, y0, at(1, t / 10.0), {220, 220, 220}, 1);
        cv::line(img, x0, at(t / 10.0, 1), {220, 220, 220}, 1);
        cv::putText(img, fmt::format("{:.1f}", t / 10.0), {y0.x - 35, y0.y + 4}, font, 0.4,
                    {0, 0, 0}, 1, cv::LINE_AA);
        cv::putText(img, fmt::format("{:.1f}", t / 10.0), {x0.x - 10, x0.y + 16}, font, 0.4,
                    {0, 0, 0}, 1, cv::LINE_AA);
    }
    cv::rectangle(img, plot, {0, 0, 0}, 1);
    cv::putText(img, "recall (tolerant)", {plot.x + plot.width / 2 - 60, plot.y + plot.height + 34},
                font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, "precision", {5, plot.y - 8}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    int legend = 0;
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
        const localize::VprMethodResult& method = r.methods[m];
        if (method.pr.empty()) {
            continue;
        }
        const cv::Scalar& c = kChartColours[m % std::size(kChartColours)];
        std::vector<cv::Point> line;
        for (const localize::PrPoint& p : method.pr) {
            line.push_back(at(p.recall, p.precision));
        }
        cv::polylines(img, line, false, c, 2, cv::LINE_AA);
        cv::circle(img, line.back(), 4, c, cv::FILLED, cv::LINE_AA);
        const int x = 20 + 300 * legend++;
        cv::rectangle(img, cv::Rect(x, h - 34, 14, 14), c, cv::FILLED);
        cv::putText(
            img,
            fmt::format("{} (at 99%: {:.1f}%)", method.method, 100 * method.recallAtPrecision99),
            {x + 20, h - 22}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    }
    return img;
}

}  // namespace

void registerEvalTopoCommand(CLI::App* eval);

void registerEvalCommands(CLI::App& app) {
    CLI::App* eval = sharedSubcommand(app, "eval", "evaluations on datasets and surveys");
    registerEvalTopoCommand(eval);

    auto a = std::make_shared<VprArgs>();
    CLI::App* vpr = eval->add_subcommand(
        "vpr", "place recognition: localize a query traversal against a reference traversal");
    vpr->add_option("--dataset", a->dataset, "nordland (summer vs winter) or corridor")
        ->check(CLI::IsMember({"nordland", "corridor"}));
    vpr->add_option("--datasets", a->datasets,
                    "datasets folder (default $CAMPLOC_DATASETS or ../shared/datasets)");
    vpr->add_option("--descriptor", a->descriptors, "descriptor(s); several are fused");
    vpr->add_option("--frames", a->frames, "nordland: frames per season")
        ->check(CLI::Range(2, 2000));
    vpr->add_flag("--winter-reference", a->winterReference,
                  "nordland: localize summer against winter (the seasons swapped)");
    vpr->add_option("--place-size", a->placeSize, "consecutive reference frames per place")
        ->check(CLI::Range(1, 1000));
    vpr->add_option("--tolerance", a->tolerance, "nordland: +- frames counted correct")
        ->check(CLI::Range(0, 100));
    vpr->add_option("--pca", a->pca, "PCA components (-1 = descriptor default, 0 = none)");
    vpr->add_option("--components", a->components, "mixture components per place")
        ->check(CLI::Range(1, 64));
    vpr->add_option("--variance-floor", a->floorFraction,
                    "per-place variance floor, fraction of the pooled variance")
        ->check(CLI::PositiveNumber);
    vpr->add_option("--likelihood-scale", a->likelihoodScale, "log-likelihood tempering exponent")
        ->check(CLI::PositiveNumber);
    vpr->add_option("--transition-variance", a->variance, "HMM distance variance (Table 4.1: 1)")
        ->check(CLI::PositiveNumber);
    vpr->add_option("--route-step", a->routeStep,
                    "0: Table 4.1 on the chain of places; k: centre the transitions k places ahead")
        ->check(CLI::Range(0, 100));
    vpr->add_option("--kidnap-margin", a->kidnapMargin,
                    "nats of evidence against the prediction that restart the belief (0 = off)");
    vpr->add_option("--local-contrast", a->contrast,
                    "z-score each frame's log-likelihoods over the places this many either side "
                    "along the route (SeqSLAM's local contrast; 0 = off)")
        ->check(CLI::Range(0, 1000));
    vpr->add_option("--csv", a->csv, "write the recall table as CSV");
    vpr->add_option("--pr-csv", a->prCsv, "write the precision-recall curves as CSV");
    vpr->add_option("--pr-png", a->prPng, "draw the precision-recall curves as a PNG");
    vpr->add_option("--frames-csv", a->framesCsv,
                    "write every query's expected reference and each method's answer as CSV");
    vpr->add_option("--threads", a->threads, "worker threads (0 = all cores)");
    vpr->callback([a] {
        Result<std::filesystem::path> root =
            localize::findDatasets(a->datasets.empty() ? "../shared/datasets" : a->datasets);
        if (!root) {
            failWith(root.error());
        }
        // Every output is checked before the (long) evaluation starts: none
        // may be a file of the dataset read.
        const std::vector<InputPath> inputs{{"--dataset", *root / a->dataset}};
        for (const auto& [option, path] :
             {std::pair{"--csv", &a->csv}, std::pair{"--pr-csv", &a->prCsv},
              std::pair{"--pr-png", &a->prPng}, std::pair{"--frames-csv", &a->framesCsv}}) {
            if (!path->empty()) {
                refuseOutputThatIsAnInput(option, *path, inputs);
            }
        }
        Result<localize::VprInput> in =
            a->dataset == "nordland"
                ? localize::loadNordland(*root, a->frames, a->tolerance, a->winterReference)
                : localize::loadCorridor(*root);
        if (!in) {
            failWith(in.error());
        }
        localize::VprOptions o;
        o.train.descriptors = a->descriptors;
        o.train.pcaComponents = a->pca;
        o.train.gmm.components = a->components;
        o.train.gmm.floorFraction = a->floorFraction;
        o.train.threads = a->threads > 0 ? a->threads : defaultThreads();
        o.placeSize = a->placeSize;
        o.routeStep = a->routeStep;
        o.filter.kidnapMarginNats = a->kidnapMargin;
        o.transitions.variance = a->variance;
        o.filter.likelihoodScale = a->likelihoodScale;
        o.contrastHalfWindow = a->contrast;
        fmt::print(stderr, "eval vpr: {}: {} reference, {} query frames\n", in->name,
                   in->reference.size(), in->query.size());
        ProgressBar bar;
        Result<localize::VprReport> r = localize::evaluateVpr(
            *in, o, [&](std::string_view s, std::size_t d, std::size_t t) { bar(s, d, t); });
        bar.finish();
        if (!r) {
            failWith(r.error());
        }
        fmt::print(
            "{}: descriptor {}, {} places of {} frame(s), route step {}, transition variance {}, "
            "likelihood scale {}, local contrast {}\n",
            r->dataset, fmt::join(a->descriptors, "+"), r->places, a->placeSize, a->routeStep,
            a->variance, a->likelihoodScale, a->contrast > 0 ? std::to_string(a->contrast) : "off");
        fmt::print(
            "| method | recall@1 exact | recall@1 {} | recall at 99% precision | at 100% |\n",
            in->toleranceLabel);
        fmt::print("|---|---|---|---|---|\n");
        for (const localize::VprMethodResult& m : r->methods) {
            const bool pr = !m.pr.empty();
            fmt::print("| {} | {:.1f}% ({}/{}) | {:.1f}% ({}/{}) | {} | {} |\n", m.method,
                       100 * m.recallExact(), m.correctExact, m.queries, 100 * m.recallTolerant(),
                       m.correctTolerant, m.queries,
                       pr ? fmt::format("{:.1f}%", 100 * m.recallAtPrecision99) : "n/a",
                       pr ? fmt::format("{:.1f}%", 100 * m.recallAtPrecision100) : "n/a");
        }
        if (!a->csv.empty()) {
            if (Status s = writeFileAtomically(a->csv, vprCsv(*r, *a)); !s) {
                failWith(s.error());
            }
        }
        if (!a->prPng.empty()) {
            sim::writeImageFile(
                prChart(fmt::format("{}, {}", r->dataset, fmt::join(a->descriptors, "+")), *r),
                a->prPng);
        }
        if (!a->framesCsv.empty()) {
            std::string out = "query,exact_reference";
            for (const localize::VprMethodResult& m : r->methods) {
                out += fmt::format(",{0}_place,{0}_confidence", m.method);
            }
            out += "\n";
            for (std::size_t q = 0; q < in->query.size(); ++q) {
                out += fmt::format("{},{}", q, in->exactMatch[q]);
                for (const localize::VprMethodResult& m : r->methods) {
                    out +=
                        fmt::format(",{},{}", m.answers[q],
                                    m.confidence.empty() ? std::string()
                                                         : fmt::format("{:.4f}", m.confidence[q]));
                }
                out += "\n";
            }
            if (Status s = writeFileAtomically(a->framesCsv, out); !s) {
                failWith(s.error());
            }
        }
        if (!a->prCsv.empty()) {
            std::string out = "method,confidence,precision,recall\n";
            for (const localize::VprMethodResult& m : r->methods) {
                for (const localize::PrPoint& p : m.pr) {
                    out += fmt::format("{},{:.6g},{:.4f},{:.4f}\n", m.method, p.confidence,
                                       p.precision, p.recall);
                }
            }
            if (Status s = writeFileAtomically(a->prCsv, out); !s) {
                failWith(s.error());
            }
        }
    });
}

}  // namespace camploc::tools

namespace camploc::tools {
namespace {

struct TopoArgs {
    std::string survey, site, routes, out;
    std::vector<std::string> descriptors{"grey-hist-1x1",   "colour-hist-1x1", "grey-hist-2x2",
                                         "colour-hist-2x2", "grey-hist-3x3",   "colour-hist-3x3",
                                         "hu-grey",         "hu-rgb",          "eigenimages"};
    std::vector<std::string> classifiers{"hmm", "ml", "bayes"};
    int folds = 10;
    int minImages = 3;
    int maxImages = 8;
    int components = 3;
    bool bic = false;
    int maxComponents = 6;
    int pca = -1;
    int lda = 0;
    double floorFraction = 1e-3;
    double likelihoodScale = 1.0;
    double transitionVariance = localize::TransitionOptions{}.variance;
    double kidnapMargin = 3.0;
    double edgeToleranceM = localize::TenfoldOptions{}.edgeToleranceM;
    unsigned seed = 1;
    int threads = 0;
};

std::string fmtOpt(double v, int prec) {
    return v < 0 ? "-" : fmt::format("{:.{}f}", v, prec);
}

/// "0-2.5 m", ..., ">= 20 m".
std::string bandLabel(const localize::BorderBin& b) {
    return std::isinf(b.toM) ? fmt::format(">= {:g} m", b.fromM)
                             : fmt::format("{:g}-{:g} m", b.fromM, b.toM);
}

/// A grouped bar chart of fractions (one group per entry of `groups`, one
/// bar per series, its percentage above it; values[g][s] < 0 draws no bar),
/// drawn with OpenCV like Figures 4.14-4.27. Fused descriptor names are long,
/// so a group is labelled by a letter and a key under the chart spells each
/// name out.
cv::Mat barChart(const std::string& title, const std::vector<std::string>& groups,
                 const std::vector<std::string>& series,
                 const std::vector<std::vector<double>>& values) {
    const auto font = cv::FONT_HERSHEY_SIMPLEX;
    const int n = static_cast<int>(groups.size());
    const auto letter = [](std::size_t d) {
        return d < 26 ? std::string(1, static_cast<char>('A' + d)) : std::to_string(d + 1);
    };
    std::vector<std::string> key;
    int keyWidth = 0;
    for (std::size_t d = 0; d < groups.size(); ++d) {
        key.push_back(fmt::format("{}  {}", letter(d), groups[d]));
        int baseline = 0;
        keyWidth = std::max(keyWidth, cv::getTextSize(key.back(), font, 0.4, 1, &baseline).width);
    }
    // The series legend: one entry every 120 px; the plot widens only when
    // the last entry would not fit under it.
    int legendRight = 0;
    if (!series.empty()) {
        int baseline = 0;
        legendRight = 60 + 120 * static_cast<int>(series.size() - 1) + 20 +
                      cv::getTextSize(series.back(), font, 0.45, 1, &baseline).width + 10;
    }
    const int plotHeight = 280;
    const int plotRight = std::max(140 + 110 * n, legendRight);
    const int w = std::max(plotRight, 80 + keyWidth);
    const int keyTop = 40 + plotHeight + 70;
    const int h = keyTop + 18 * n + 10;
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Rect plot(60, 40, plotRight - 80, plotHeight);
    cv::putText(img, title, {60, 25}, font, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
    for (int t = 0; t <= 10; t += 2) {
        const int y = plot.y + plot.height - plot.height * t / 10;
        cv::line(img, {plot.x, y}, {plot.x + plot.width, y}, {220, 220, 220}, 1);
        cv::putText(img, fmt::format("{}%", t * 10), {5, y + 4}, font, 0.4, {0, 0, 0}, 1,
                    cv::LINE_AA);
    }
    const int group = plot.width / n;
    const int bar = (group - 20) / static_cast<int>(series.size());
    for (std::size_t d = 0; d < groups.size(); ++d) {
        const int gx = plot.x + static_cast<int>(d) * group + 10;
        for (std::size_t c = 0; c < series.size() && c < values[d].size(); ++c) {
            const double v = values[d][c];
            if (v < 0) {
                continue;
            }
            const int bh = static_cast<int>(v * plot.height);
            const int bx = gx + static_cast<int>(c) * bar;
            cv::rectangle(img, cv::Rect(bx, plot.y + plot.height - bh, bar - 2, bh),
                          kChartColours[c % std::size(kChartColours)], cv::FILLED);
            cv::putText(img, fmt::format("{:.1f}", 100.0 * v), {bx, plot.y + plot.height - bh - 4},
                        font, 0.33, {0, 0, 0}, 1, cv::LINE_AA);
        }
        cv::putText(img, letter(d), {gx + (group - 20) / 2 - 4, plot.y + plot.height + 20}, font,
                    0.5, {0, 0, 0}, 1, cv::LINE_AA);
    }
    for (std::size_t c = 0; c < series.size(); ++c) {
        const int x = 60 + 120 * static_cast<int>(c);
        const int y = plot.y + plot.height + 34;
        cv::rectangle(img, cv::Rect(x, y, 14, 14), kChartColours[c % std::size(kChartColours)],
                      cv::FILLED);
        cv::putText(img, series[c], {x + 20, y + 12}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    }
    for (std::size_t d = 0; d < key.size(); ++d) {
        cv::putText(img, key[d], {60, keyTop + 18 * static_cast<int>(d) + 12}, font, 0.4, {0, 0, 0},
                    1, cv::LINE_AA);
    }
    return img;
}

}  // namespace

void registerEvalTopoCommand(CLI::App* eval) {
    auto a = std::make_shared<TopoArgs>();
    CLI::App* topo = eval->add_subcommand(
        "topo", "the dissertation's ten-fold protocol on a survey (Appendix A tables, charts)");
    topo->add_option("--survey", a->survey, "survey manifest (CSV)")->required();
    topo->add_option("--site", a->site, "site description (YAML)")->required();
    topo->add_option("--routes", a->routes, "route file (docs/topological.md)")->required();
    topo->add_option("--out", a->out,
                     "output prefix: writes <out>.md, <out>.csv, <out>-checks.csv, "
                     "<out>-confusion.csv, <out>-border.csv and .png (surveys with poses), "
                     "<out>-reliability.csv, "
                     "<out>-<route>.png")
        ->required();
    topo->add_option("--descriptor", a->descriptors,
                     "descriptor sets evaluated (each separately); a set fuses descriptors: "
                     "NAME[:WEIGHT]+NAME[:WEIGHT]...");
    topo->add_option("--classifier", a->classifiers, "hmm, ml, bayes");
    topo->add_option("--folds", a->folds, "folds")->check(CLI::Range(2, 100));
    topo->add_option("--min-images", a->minImages, "fewest test images per visit")
        ->check(CLI::Range(1, 1000));
    topo->add_option("--max-images", a->maxImages, "most test images per visit")
        ->check(CLI::Range(1, 1000));
    topo->add_option("--components", a->components, "mixture components per place")
        ->check(CLI::Range(1, 64));
    topo->add_flag("--bic", a->bic, "choose the component count by BIC (1..--max-components)");
    topo->add_option("--max-components", a->maxComponents, "largest count tried with --bic")
        ->check(CLI::Range(1, 64));
    topo->add_option("--pca", a->pca, "PCA components (-1 = descriptor default, 0 = none)");
    topo->add_option("--lda", a->lda,
                     "after the PCA, project onto this many linear discriminants of the places "
                     "(0 = off; at most places - 1)")
        ->check(CLI::Range(0, 100000));
    topo->add_option("--variance-floor", a->floorFraction,
                     "per-place variance floor, fraction of the pooled variance")
        ->check(CLI::PositiveNumber);
    topo->add_option("--likelihood-scale", a->likelihoodScale,
                     "HMM: log-likelihoods multiplied by this before the update")
        ->check(CLI::PositiveNumber);
    topo->add_option("--transition-variance", a->transitionVariance,
                     "HMM: variance of the Gaussian over hop distance (Table 4.1: 1)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    topo->add_option("--kidnap-margin", a->kidnapMargin,
                     "HMM: nats of evidence against the prediction that restart the belief "
                     "(0 = off)");
    topo->add_option("--edge-tolerance", a->edgeToleranceM,
                     "also count an answer right within tolerance when the answered place has a "
                     "survey image this many metres from the test image, facing the same way "
                     "(0 = off; posed surveys)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    topo->add_option("--seed", a->seed, "random seed of folds and image draws");
    topo->add_option("--threads", a->threads, "worker threads (0 = all cores)");
    topo->callback([a] {
        // The prefix names many files (see --out); a file that is one of the
        // inputs, or lies in the survey's image folder, is refused before the
        // evaluation starts.
        const std::filesystem::path surveyPath(a->survey);
        const std::vector<InputPath> inputs{{"--survey", surveyPath},
                                            {"--survey", surveyPath.parent_path() / "images"},
                                            {"--site", a->site},
                                            {"--routes", a->routes}};
        std::vector<std::string> suffixes{
            ".md",         ".csv",        "-checks.csv",     "-confusion.csv",
            "-border.csv", "-border.png", "-reliability.csv"};
        Result<std::vector<localize::EvalRoute>> routes = localize::loadRoutes(a->routes);
        if (!routes) {
            failWith(routes.error());
        }
        for (const localize::EvalRoute& r : *routes) {
            suffixes.push_back("-" + r.name + ".png");
        }
        for (const std::string& suffix : suffixes) {
            refuseOutputThatIsAnInput("--out", a->out + suffix, inputs);
        }
        const localize::SiteDescription site = localize::loadSiteDescription(a->site);
        const localize::SurveyManifest survey = localize::loadSurveyManifest(a->survey);
        std::vector<localize::ClassifierKind> classifiers;
        for (const std::string& c : a->classifiers) {
            Result<localize::ClassifierKind> k = localize::parseClassifier(c);
            if (!k) {
                failWith(k.error());
            }
            classifiers.push_back(*k);
        }
        localize::TenfoldOptions o;
        o.train.descriptors = a->descriptors;
        o.train.gmm.components = a->components;
        o.train.gmm.chooseByBic = a->bic;
        o.train.gmm.maxComponents = a->maxComponents;
        o.train.gmm.floorFraction = a->floorFraction;
        o.train.pcaComponents = a->pca;
        o.train.discriminantComponents = a->lda;
        o.localizer.filter.likelihoodScale = a->likelihoodScale;
        o.localizer.filter.kidnapMarginNats = a->kidnapMargin;
        o.localizer.transitions.variance = a->transitionVariance;
        o.train.threads = a->threads > 0 ? a->threads : defaultThreads();
        o.folds = a->folds;
        o.minImagesPerVisit = a->minImages;
        o.maxImagesPerVisit = a->maxImages;
        o.seed = a->seed;
        o.edgeToleranceM = a->edgeToleranceM;
        fmt::print(stderr, "eval topo: {} images, {} places, {} routes, {} descriptors, {} folds\n",
                   survey.images.size(), site.placeCount(), routes->size(), a->descriptors.size(),
                   a->folds);
        ProgressBar bar;
        Result<localize::TenfoldReport> report = localize::evaluateTenfold(
            survey, site, *routes, classifiers, o,
            [&](std::string_view s, std::size_t d, std::size_t t) { bar(s, d, t); });
        bar.finish();
        if (!report) {
            failWith(report.error());
        }
        const std::vector<localize::TenfoldRow>* rows = &report->rows;
        std::string csv =
            "route,descriptor,classifier,total_images,correct,fraction,best_fold,worst_fold,"
            "localize_avg,localize_best,localize_worst,kidnap_avg,kidnap_best,kidnap_worst,"
            "never_localized_folds,ece,ece_tempered,temperature,correct_within_tolerance,"
            "fraction_within_tolerance\n";
        std::string md =
            "### Pairing check (maximum likelihood per image, no route)\n\n"
            "| descriptor | training images right (resubstitution) | test images right |\n"
            "|---|---|---|\n";
        std::string checksCsv =
            "descriptor,train_images,train_correct,train_accuracy,test_images,test_correct,"
            "test_accuracy\n";
        for (const localize::TenfoldCheck& c : report->checks) {
            md += fmt::format("| {} | {:.1f}% ({}/{}) | {:.1f}% ({}/{}) |\n", c.descriptor,
                              100 * c.trainAccuracy(), c.trainCorrect, c.trainImages,
                              100 * c.testAccuracy(), c.testCorrect, c.testImages);
            checksCsv += fmt::format("{},{},{},{:.4f},{},{},{:.4f}\n", c.descriptor, c.trainImages,
                                     c.trainCorrect, c.trainAccuracy(), c.testImages, c.testCorrect,
                                     c.testAccuracy());
        }
        // Confusion of the test images (maximum likelihood), all folds: the
        // CSV has every non-zero cell, the Markdown the most frequent
        // confusions per descriptor set.
        std::string confusionCsv =
            "descriptor,true_place_id,true_place,ml_place_id,ml_place,images\n";
        md +=
            "\n### Most frequent confusions (test images, maximum likelihood)\n\n"
            "| descriptor | true place | taken for | images | share of the true place's "
            "test images |\n|---|---|---|---|---|\n";
        for (const localize::TenfoldCheck& c : report->checks) {
            struct Cell {
                std::size_t truth, guess;
                long n;
                long rowTotal;
            };
            std::vector<Cell> wrong;
            for (std::size_t t = 0; t < c.confusion.size(); ++t) {
                long rowTotal = 0;
                for (long n : c.confusion[t]) {
                    rowTotal += n;
                }
                for (std::size_t g = 0; g < c.confusion[t].size(); ++g) {
                    const long n = c.confusion[t][g];
                    if (n == 0) {
                        continue;
                    }
                    const localize::Place& pt = site.places()[t];
                    const localize::Place& pg = site.places()[g];
                    confusionCsv += fmt::format("{},{},{},{},{},{}\n", c.descriptor, pt.id, pt.name,
                                                pg.id, pg.name, n);
                    if (g != t) {
                        wrong.push_back({t, g, n, rowTotal});
                    }
                }
            }
            std::stable_sort(wrong.begin(), wrong.end(),
                             [](const Cell& x, const Cell& y) { return x.n > y.n; });
            for (std::size_t k = 0; k < std::min<std::size_t>(5, wrong.size()); ++k) {
                const Cell& w = wrong[k];
                md += fmt::format("| {} | {} ({}) | {} ({}) | {} | {:.0f}% |\n", c.descriptor,
                                  site.places()[w.truth].name, site.places()[w.truth].id,
                                  site.places()[w.guess].name, site.places()[w.guess].id, w.n,
                                  100.0 * static_cast<double>(w.n) /
                                      static_cast<double>(std::max<long>(1, w.rowTotal)));
            }
        }
        // Test images right by distance to another place's view facing the
        // same way (surveys with poses only).
        std::string borderCsv = "descriptor,from_m,to_m,test_images,test_correct,accuracy\n";
        bool haveBorder = false;
        for (const localize::TenfoldCheck& c : report->checks) {
            haveBorder = haveBorder || !c.byBorderDistance.empty();
        }
        if (haveBorder) {
            md += fmt::format(
                "\n### Test images right by distance to another place's view\n\n"
                "![border]({}-border.png)\n\n"
                "Distance from each test image to the nearest survey image of another "
                "place facing within 25 degrees of the same way (maximum likelihood, "
                "all folds).\n\n"
                "| descriptor | distance | test images | right |\n|---|---|---|---|\n",
                std::filesystem::path(a->out).filename().string());
        }
        for (const localize::TenfoldCheck& c : report->checks) {
            for (const localize::BorderBin& b : c.byBorderDistance) {
                // A band with no test images has no accuracy: '-' and an empty field.
                md += fmt::format(
                    "| {} | {} | {} | {} |\n", c.descriptor, bandLabel(b), b.images,
                    b.images > 0 ? fmt::format("{:.1f}%", 100 * b.accuracy()) : std::string("-"));
                borderCsv += fmt::format(
                    "{},{:g},{},{},{},{}\n", c.descriptor, b.fromM,
                    std::isinf(b.toM) ? std::string("inf") : fmt::format("{:g}", b.toM), b.images,
                    b.correct, b.images > 0 ? fmt::format("{:.4f}", b.accuracy()) : std::string());
            }
        }
        std::string reliabilityCsv =
            "route,descriptor,classifier,confidence_from,confidence_to,answers,mean_confidence,"
            "accuracy\n";
        std::string currentRoute;
        for (const localize::TenfoldRow& r : *rows) {
            csv += fmt::format(
                "{},{},{},{},{},{:.4f},{:.4f},{:.4f},{:.2f},{},{},{},{},{},{},{:.4f},{},{},{},{}\n",
                r.route, r.descriptor, r.classifier, r.totalImages, r.correct, r.fraction(),
                r.bestFoldFraction, r.worstFoldFraction, r.localizeAvg, r.localizeBest,
                r.localizeWorst, fmtOpt(r.kidnapAvg, 2), r.kidnapBest, r.kidnapWorst,
                r.neverLocalized, r.ece, fmtOpt(r.eceTempered, 4),
                r.temperature > 0 ? fmt::format("{:.3g}", r.temperature) : "-",
                r.correctWithinTolerance < 0 ? "-" : std::to_string(r.correctWithinTolerance),
                r.correctWithinTolerance < 0 ? "-"
                                             : fmt::format("{:.4f}", r.fractionWithinTolerance()));
            for (const localize::ReliabilityBin& b : r.reliability) {
                reliabilityCsv += fmt::format("{},{},{},{:.1f},{:.1f},{},{:.4f},{:.4f}\n", r.route,
                                              r.descriptor, r.classifier, b.lower, b.upper, b.count,
                                              b.meanConfidence, b.accuracy);
            }
            if (r.route != currentRoute) {
                currentRoute = r.route;
                md += fmt::format(
                    "\n### Route {}\n\n![{}]({}-{}.png)\n\n| descriptor | classifier | total "
                    "images | "
                    "correct | fraction | within {:g} m of its view | best fold | worst fold | "
                    "localize avg | best | worst | kidnap avg | best | worst | ECE | ECE tempered "
                    "(T) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                    r.route, r.route, std::filesystem::path(a->out).filename().string(), r.route,
                    a->edgeToleranceM);
            }
            md += fmt::format(
                "| {} | {} | {} | {} | {:.1f}% | {} | {:.1f}% | {:.1f}% | {:.2f} | {} | {} | "
                "{} | {} | {} | {:.3f} | {} |\n",
                r.descriptor, r.classifier, r.totalImages, r.correct, 100 * r.fraction(),
                r.correctWithinTolerance < 0
                    ? std::string("-")
                    : fmt::format("{:.1f}%", 100 * r.fractionWithinTolerance()),
                100 * r.bestFoldFraction, 100 * r.worstFoldFraction, r.localizeAvg, r.localizeBest,
                r.localizeWorst, fmtOpt(r.kidnapAvg, 2),
                r.kidnapBest < 0 ? "-" : std::to_string(r.kidnapBest),
                r.kidnapWorst < 0 ? "-" : std::to_string(r.kidnapWorst), r.ece,
                r.eceTempered < 0 ? "-"
                                  : fmt::format("{:.3f} ({:.3g})", r.eceTempered, r.temperature));
        }
        for (const localize::EvalRoute& route : *routes) {
            std::vector<localize::TenfoldRow> mine;
            for (const localize::TenfoldRow& r : *rows) {
                if (r.route == route.name) {
                    mine.push_back(r);
                }
            }
            std::vector<std::string> descNames;
            for (const std::string& n : a->descriptors) {
                descNames.push_back(localize::fusionName(*localize::parseFusion(n)));
            }
            std::vector<std::vector<double>> values(
                descNames.size(), std::vector<double>(a->classifiers.size(), -1.0));
            for (std::size_t d = 0; d < descNames.size(); ++d) {
                for (std::size_t c = 0; c < a->classifiers.size(); ++c) {
                    for (const localize::TenfoldRow& r : mine) {
                        if (r.descriptor == descNames[d] && r.classifier == a->classifiers[c]) {
                            values[d][c] = r.fraction();
                        }
                    }
                }
            }
            const std::string png = a->out + "-" + route.name + ".png";
            sim::writeImageFile(barChart("route " + route.name + ": fraction localized", descNames,
                                         a->classifiers, values),
                                png);
        }
        if (haveBorder) {
            // Test images right (ML) by distance to another place's view: one
            // group per descriptor set, one bar per distance band.
            std::vector<std::string> setNames, bands;
            std::vector<std::vector<double>> values;
            for (const localize::TenfoldCheck& c : report->checks) {
                setNames.push_back(c.descriptor);
                values.emplace_back();
                bands.clear();
                for (const localize::BorderBin& b : c.byBorderDistance) {
                    bands.push_back(bandLabel(b));
                    values.back().push_back(b.images > 0 ? b.accuracy() : -1.0);
                }
            }
            const std::string png = a->out + "-border.png";
            sim::writeImageFile(barChart("test images right by distance to another place's view",
                                         setNames, bands, values),
                                png);
        }
        if (Status s = writeFileAtomically(a->out + ".csv", csv); !s) {
            failWith(s.error());
        }
        if (Status s = writeFileAtomically(a->out + "-reliability.csv", reliabilityCsv); !s) {
            failWith(s.error());
        }
        if (Status s = writeFileAtomically(a->out + "-checks.csv", checksCsv); !s) {
            failWith(s.error());
        }
        if (Status s = writeFileAtomically(a->out + "-confusion.csv", confusionCsv); !s) {
            failWith(s.error());
        }
        if (haveBorder) {
            if (Status s = writeFileAtomically(a->out + "-border.csv", borderCsv); !s) {
                failWith(s.error());
            }
        }
        if (Status s = writeFileAtomically(a->out + ".md", md); !s) {
            failWith(s.error());
        }
        fmt::print("{}", md);
    });
}

}  // namespace camploc::tools
