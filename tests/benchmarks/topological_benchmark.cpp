// Stage 1 per-frame cost: descriptor + PCA + per-place mixtures + HMM update
// on a 640x240 colour frame, for 26 places (the dissertation's second map)
// and 1000 places (synthetic models). Run:
//   build/tests/topological_benchmark --benchmark_min_time=2
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/QR>
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <camploc/topological/topo_model.h>

namespace camploc::localize {
namespace {

struct Fixture {
    std::unique_ptr<TopoModel> model;
    std::vector<std::vector<std::size_t>> graph;
    cv::Mat frame;
};

TopoChannel makeChannel(std::size_t places, const std::string& descriptor, int mixtureComponents,
                        std::mt19937& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    const DescriptorConfig cfg = *parseDescriptorName(descriptor);
    const int k = cfg.defaultComponents() > 0 ? cfg.defaultComponents() : cfg.size();
    TopoChannel ch;
    ch.descriptor = cfg;
    if (cfg.defaultComponents() > 0) {
        // A random orthonormal basis stands in for a fitted one (same cost).
        const Eigen::MatrixXd a =
            Eigen::MatrixXd::NullaryExpr(cfg.size(), k, [&] { return g(rng); });
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
        const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(cfg.size(), k);
        ch.pca =
            PcaBasis(Eigen::VectorXd::Zero(cfg.size()), q.transpose(), Eigen::VectorXd::Ones(k));
    }
    for (std::size_t p = 0; p < places; ++p) {
        const Eigen::MatrixXd means =
            Eigen::MatrixXd::NullaryExpr(mixtureComponents, k, [&] { return 0.01 * g(rng); });
        const Eigen::MatrixXd vars = Eigen::MatrixXd::Constant(mixtureComponents, k, 1e-4);
        ch.mixtures.push_back(GaussianMixture::diagonal(
            std::vector<double>(static_cast<std::size_t>(mixtureComponents), 1.0), means, vars));
    }
    return ch;
}

/// `descriptors`: one name, or a fused set "a[:w]+b[:w]" (parseFusion).
Fixture makeFixture(std::size_t places, const std::string& descriptors, int mixtureComponents) {
    std::mt19937 rng(17);
    const Result<std::vector<FusionPart>> parts = parseFusion(descriptors);
    if (!parts) {
        throw std::invalid_argument(parts.error().message);
    }
    std::vector<TopoChannel> channels;
    for (const FusionPart& part : *parts) {
        channels.push_back(makeChannel(places, part.descriptor, mixtureComponents, rng));
        channels.back().weight = part.weight;
    }
    Fixture f;
    f.model = std::make_unique<TopoModel>(places, std::move(channels),
                                          std::vector<double>(places, -1e300));
    // A corridor-like graph: a chain with a cross link every 10 places.
    f.graph.resize(places);
    for (std::size_t p = 0; p + 1 < places; ++p) {
        f.graph[p].push_back(p + 1);
        f.graph[p + 1].push_back(p);
        if (p % 10 == 0 && p + 7 < places) {
            f.graph[p].push_back(p + 7);
            f.graph[p + 7].push_back(p);
        }
    }
    f.frame = cv::Mat(240, 640, CV_8UC3);
    cv::randu(f.frame, 0, 255);
    return f;
}

void BM_TopoFrame(benchmark::State& state, const std::string& descriptor, int components = 3) {
    const auto places = static_cast<std::size_t>(state.range(0));
    const Fixture f = makeFixture(places, descriptor, components);
    TopoLocalizer loc(*f.model, f.graph, LocalizerOptions{});
    for (auto _ : state) {
        Result<PlaceBelief> b = loc.localize(f.frame);
        benchmark::DoNotOptimize(b);
    }
    state.SetLabel(descriptor + ", " + std::to_string(components) + " components/place");
}

void BM_HmmUpdateOnly(benchmark::State& state) {
    const auto places = static_cast<std::size_t>(state.range(0));
    const Fixture f = makeFixture(places, "hu-grey", 1);
    TopoLocalizer loc(*f.model, f.graph, LocalizerOptions{});
    std::vector<double> ll(places);
    std::mt19937 rng(3);
    std::normal_distribution<double> g(-500.0, 20.0);
    for (double& v : ll) {
        v = g(rng);
    }
    for (auto _ : state) {
        Result<PlaceBelief> b = loc.update(ll);
        benchmark::DoNotOptimize(b);
    }
}

BENCHMARK_CAPTURE(BM_TopoFrame, colour_hist_1x1, std::string("colour-hist-1x1"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TopoFrame, colour_hist_3x3, std::string("colour-hist-3x3"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TopoFrame, colour_hist_1x1_hsv_norm, std::string("colour-hist-1x1-hsv-norm"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TopoFrame, colour_hist_1x1_hsv_norm_soft,
                  std::string("colour-hist-1x1-hsv-norm-soft"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
// The demo's map (tools/sample-camp.sh): the soft histogram fused with HOG,
// BIC's largest count of components per place.
BENCHMARK_CAPTURE(BM_TopoFrame, demo_soft_plus_hog_6_components,
                  std::string("colour-hist-1x1-hsv-norm-soft+hog"), 6)
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TopoFrame, hog, std::string("hog"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TopoFrame, thumbnail, std::string("thumbnail"))
    ->Arg(26)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HmmUpdateOnly)->Arg(26)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace camploc::localize

BENCHMARK_MAIN();
