// camploc eval ...: the topological stage's evaluations (docs/topological.md).
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/localize/topo_eval.h>

#include "commands.h"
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
    std::string csv;
    std::string prCsv;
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

}  // namespace

void registerEvalCommands(CLI::App& app) {
    CLI::App* eval = sharedSubcommand(app, "eval", "evaluations on datasets and surveys");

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
    vpr->add_option("--csv", a->csv, "write the recall table as CSV");
    vpr->add_option("--pr-csv", a->prCsv, "write the precision-recall curves as CSV");
    vpr->add_option("--threads", a->threads, "worker threads (0 = all cores)");
    vpr->callback([a] {
        Result<std::filesystem::path> root =
            localize::findDatasets(a->datasets.empty() ? "../shared/datasets" : a->datasets);
        if (!root) {
            failWith(root.error());
        }
        Result<localize::VprInput> in = a->dataset == "nordland"
                                            ? localize::loadNordland(*root, a->frames, a->tolerance)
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
            "{}: descriptor {}, {} places of {} frame(s), route step {}, likelihood scale {}\n",
            r->dataset, fmt::join(a->descriptors, "+"), r->places, a->placeSize, a->routeStep,
            a->likelihoodScale);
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
