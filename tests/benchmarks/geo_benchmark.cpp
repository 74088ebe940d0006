// Speed of stage 2 (geometric localization) on a synthetic 20-cell x
// 8-heading place of 640x240 frames (tests/geo/synthetic_place.h).
//
//   BM_Extract            SIFT extraction of one frame
//   BM_Localize           matching + clustering + heading (+ continuous pose)
//                         for pre-extracted features, indexed vs linear, with
//                         1x / 4x / 16x reference views per (cell, heading)
//   BM_WholeStage         extraction + localization of one frame, one core
//
// The 4x and 16x places add copies of each reference view whose keypoints
// are jittered by 0.5 px and descriptors by noise of 2 (of 0..255), so they
// cost like extra views without re-running SIFT on thousands of images.
// Counters: agree = fraction of queries on which indexed and linear search
// pick the same cell and heading; correct = fraction right.
#include <map>
#include <memory>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>

#include <camploc/localize/geometric.h>

#include "../geo/synthetic_place.h"

namespace {

using namespace camploc;
using namespace camploc::localize;

constexpr int kCells = 20;
constexpr int kHeadings = 8;

struct Bench {
    geotest::SyntheticPlace place{kCells, kHeadings, 640, 240};
    CameraIntrinsics k{500, 500, 319.5, 119.5};
    std::vector<ReferenceView> base;
    std::vector<cv::Mat> queries;
    std::vector<std::pair<int, int>> truth;
    std::vector<ImageFeatures> queryFeatures;
    std::map<int, std::unique_ptr<GeometricModel>> models;
    FeatureOptions fo;

    Bench() {
        fo.maxFeatures = 300;
        for (int c = 0; c < kCells; ++c) {
            for (int h = 0; h < kHeadings; ++h) {
                ReferenceView v;
                v.cell = c;
                v.headingBin = h;
                v.pose.xEastM = 0.3048 * (c % 5);
                v.pose.yNorthM = 0.3048 * (c / 5);
                v.pose.yawRad = wrapAngleRad(degToRad(45.0 * h));
                v.features =
                    extractFeatures(place.view(c, h, 0, 0, 0, 2.0, 1 + c * 8 + h), fo).value();
                base.push_back(std::move(v));
            }
        }
        cv::RNG rng(11);
        for (int i = 0; i < 24; ++i) {
            const int c = rng.uniform(0, kCells), h = rng.uniform(0, kHeadings);
            queries.push_back(place.view(c, h, rng.uniform(-4.0, 4.0), rng.uniform(-3.0, 3.0),
                                         rng.uniform(-1.5, 1.5), 3.0, 500 + i));
            truth.emplace_back(c, h);
            queryFeatures.push_back(extractFeatures(queries.back(), fo).value());
        }
    }

    const GeometricModel& model(int multiplier) {
        auto& m = models[multiplier];
        if (!m) {
            std::vector<ReferenceView> views;
            cv::RNG rng(static_cast<std::uint64_t>(multiplier));
            for (const ReferenceView& v : base) {
                for (int copy = 0; copy < multiplier; ++copy) {
                    ReferenceView c = v;
                    if (copy > 0) {
                        c.features.descriptors = v.features.descriptors.clone();
                        cv::Mat noise(c.features.descriptors.size(), CV_32F);
                        rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
                        c.features.descriptors += noise;
                        cv::max(c.features.descriptors, 0.0, c.features.descriptors);
                        for (cv::KeyPoint& kp : c.features.keypoints) {
                            kp.pt += cv::Point2f(static_cast<float>(rng.gaussian(0.5)),
                                                 static_cast<float>(rng.gaussian(0.5)));
                        }
                    }
                    views.push_back(std::move(c));
                }
            }
            m = std::make_unique<GeometricModel>(std::move(views), k, ModelOptions{},
                                                 HeadingBins{0.0, degToRad(45.0)});
        }
        return *m;
    }
};

Bench& bench() {
    static Bench b;  // built once, shared by the benchmark cases
    return b;
}

LocalizeOptions options(bool indexed, int multiplier) {
    LocalizeOptions o;
    o.search = indexed ? SearchMode::kIndexed : SearchMode::kLinear;
    o.indexNeighbours = std::max(24, 2 * multiplier + 8);
    return o;
}

void BM_Extract(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    FeatureOptions fo;
    fo.maxFeatures = static_cast<int>(state.range(0));
    fo.downscale = state.range(1) / 100.0;
    std::size_t i = 0, kps = 0;
    for (auto _ : state) {
        auto f = extractFeatures(b.queries[i++ % b.queries.size()], fo);
        kps += f->keypoints.size();
        benchmark::DoNotOptimize(f);
    }
    state.counters["keypoints"] = static_cast<double>(kps) / state.iterations();
}
BENCHMARK(BM_Extract)
    ->Args({0, 100})
    ->Args({500, 100})
    ->Args({300, 100})
    ->Args({300, 75})
    ->Unit(benchmark::kMillisecond);

void BM_Localize(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const bool indexed = state.range(0) != 0;
    const int multiplier = static_cast<int>(state.range(1));
    const GeometricModel& model = b.model(multiplier);
    const LocalizeOptions o = options(indexed, multiplier);
    std::size_t i = 0;
    for (auto _ : state) {
        auto fix = localizeGeometric(model, b.queryFeatures[i++ % b.queries.size()], b.k, o);
        benchmark::DoNotOptimize(fix);
    }
    // Agreement over 24 queries (6 at 16x, where the linear scan is slow).
    const std::size_t checked = multiplier >= 16 ? 6 : b.queries.size();
    int agree = 0, correct = 0;
    for (std::size_t q = 0; q < checked; ++q) {
        const auto a = localizeGeometric(model, b.queryFeatures[q], b.k, options(true, multiplier));
        const auto l =
            localizeGeometric(model, b.queryFeatures[q], b.k, options(false, multiplier));
        const auto& mine = indexed ? a : l;
        agree += a && l && a->cell == l->cell && a->headingBin == l->headingBin;
        correct += mine && mine->cell == b.truth[q].first && mine->headingBin == b.truth[q].second;
    }
    state.counters["views"] = static_cast<double>(model.views().size());
    state.counters["agree"] = static_cast<double>(agree) / checked;
    state.counters["correct"] = static_cast<double>(correct) / checked;
}
BENCHMARK(BM_Localize)
    ->ArgNames({"indexed", "x"})
    ->Args({1, 1})
    ->Args({0, 1})
    ->Args({1, 4})
    ->Args({0, 4})
    ->Args({1, 16})
    ->Args({0, 16})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(6);

void BM_WholeStage(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const GeometricModel& model = b.model(1);
    FeatureOptions fo = b.fo;
    fo.downscale = state.range(0) / 100.0;
    LocalizeOptions o = options(true, 1);
    o.continuous = state.range(1) != 0;
    std::size_t i = 0;
    for (auto _ : state) {
        auto fix = localizeGeometricImage(model, b.queries[i++ % b.queries.size()], fo, b.k, o);
        benchmark::DoNotOptimize(fix);
    }
}
BENCHMARK(BM_WholeStage)
    ->ArgNames({"downscale%", "continuous"})
    ->Args({100, 1})
    ->Args({100, 0})
    ->Args({75, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(24);

}  // namespace

BENCHMARK_MAIN();
