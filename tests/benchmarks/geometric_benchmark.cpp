// Speed of stage 2 (geometric localization) on a synthetic 20-cell x
// 8-heading place of 640x240 frames (tests/geometric/synthetic_place.h).
//
//   BM_Extract            SIFT extraction of one frame (features, downscale %,
//                         octave layers)
//   BM_Localize           matching + clustering + heading (+ continuous pose)
//                         for pre-extracted features, indexed vs linear, with
//                         1x / 4x / 16x reference views per (cell, heading);
//                         continuous:0 is the search alone
//   BM_IndexKnn           the kNN query alone (k, FLANN checks, trees, bytes
//                         or floats, k-means tree; own:1 = stage 2's distance
//                         and result set, own:0 = OpenCV's)
//   BM_BruteForceMatch    the verification's re-match (floats or bytes)
//   BM_RelativePose       the verification of one view (RANSAC method)
//   BM_WholeStage         extraction + localization of one frame, one core,
//                         1x / 4x / 16x reference views, with and without the
//                         standpoint search
//
// Run on one core: taskset -c 1 ./build/tests/geometric_benchmark (the program
// calls cv::setNumThreads(1)); CPU time is the figure to read on a shared
// machine.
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
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <camploc/geometric/geometric.h>

#include "../geometric/synthetic_place.h"
#include "descriptor_index.h"

namespace {

using namespace camploc;
using namespace camploc::localize;

constexpr int kCells = 20;
constexpr int kHeadings = 8;

// The features the real-time configuration extracts: SIFT on the half-size
// image (cv::SIFT doubles it again internally), 300 features.
FeatureOptions realTimeFeatures() {
    FeatureOptions fo;
    fo.maxFeatures = 300;
    fo.downscale = 0.5;
    return fo;
}

struct Bench {
    geotest::SyntheticPlace place{kCells, kHeadings, 640, 240};
    CameraIntrinsics k{500, 500, 319.5, 119.5};
    std::vector<ReferenceView> base;
    std::vector<cv::Mat> queries;
    std::vector<std::pair<int, int>> truth;
    std::vector<ImageFeatures> queryFeatures;
    std::map<std::pair<int, bool>, std::unique_ptr<GeometricModel>> models;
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

    // The base views re-extracted with the real-time configuration.
    std::vector<ReferenceView> realTimeBase;
    const std::vector<ReferenceView>& baseViews(bool realTime) {
        if (!realTime) {
            return base;
        }
        if (realTimeBase.empty()) {
            realTimeBase = base;
            for (ReferenceView& v : realTimeBase) {
                const int c = v.cell, h = v.headingBin;
                v.features = extractFeatures(place.view(c, h, 0, 0, 0, 2.0, 1 + c * 8 + h),
                                             realTimeFeatures())
                                 .value();
            }
        }
        return realTimeBase;
    }

    /// The place with `multiplier` views per (cell, heading): the base view
    /// and jittered copies of it (features of the real-time configuration
    /// when realTime, else 300 features at full size).
    const GeometricModel& model(int multiplier, bool realTime = false) {
        auto& m = models[{multiplier, realTime}];
        if (!m) {
            std::vector<ReferenceView> views;
            cv::RNG rng(static_cast<std::uint64_t>(multiplier));
            for (const ReferenceView& v : baseViews(realTime)) {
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
    fo.octaveLayers = static_cast<int>(state.range(2));
    std::size_t i = 0, kps = 0;
    for (auto _ : state) {
        auto f = extractFeatures(b.queries[i++ % b.queries.size()], fo);
        kps += f->keypoints.size();
        benchmark::DoNotOptimize(f);
    }
    state.counters["keypoints"] = static_cast<double>(kps) / state.iterations();
}
BENCHMARK(BM_Extract)
    ->ArgNames({"features", "downscale%", "layers"})
    ->Args({0, 100, 3})
    ->Args({500, 100, 3})
    ->Args({300, 100, 3})
    ->Args({300, 75, 3})
    ->Args({300, 50, 3})
    ->Args({300, 50, 2})
    ->Unit(benchmark::kMillisecond);

void BM_Localize(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const bool indexed = state.range(0) != 0;
    const int multiplier = static_cast<int>(state.range(1));
    const GeometricModel& model = b.model(multiplier);
    LocalizeOptions o = options(indexed, multiplier);
    o.continuous = state.range(2) != 0;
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
    ->ArgNames({"indexed", "x", "continuous"})
    ->Args({1, 1, 1})
    ->Args({0, 1, 1})
    ->Args({1, 1, 0})
    ->Args({0, 1, 0})
    ->Args({1, 4, 1})
    ->Args({0, 4, 1})
    ->Args({1, 4, 0})
    ->Args({0, 4, 0})
    ->Args({1, 16, 1})
    ->Args({0, 16, 1})
    ->Args({1, 16, 0})
    ->Args({0, 16, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(6);

// The kNN query of the indexed search alone: a FLANN kd-tree index built
// like the model's (4 trees) over every descriptor of the 1x place, on the
// same values as bytes (bytes:1, what the model uses since 20 December;
// SIFT's are integers in [0, 255], so the distances are the same) or as
// floats (bytes:0, the model before).
// Distance: cvflann::L2<T>, or ByteL2 (stage 2's, localize/src/descriptor_index.h);
// sorted: query with knnSearchSorted (stage 2's) instead of cvflann's knnSearch.
template <typename Distance>
void indexKnn(benchmark::State& state, const cv::Mat& all, int k, int checks, int trees,
              int kmeansBranching, bool sorted) {
    using T = typename Distance::ElementType;
    Bench& b = bench();
    const int depth = cv::DataType<T>::depth;
    cv::Mat data;
    all.convertTo(data, depth);
    std::vector<cv::Mat> queries;
    for (const ImageFeatures& f : b.queryFeatures) {
        queries.emplace_back();
        f.descriptors.convertTo(queries.back(), depth);
    }
    // kmeansBranching > 0: FLANN's hierarchical k-means tree instead of the
    // randomised kd-trees (its "checks" also count leaf points examined).
    const cvflann::IndexParams params =
        kmeansBranching > 0
            ? static_cast<cvflann::IndexParams>(cvflann::KMeansIndexParams(kmeansBranching, 5))
            : static_cast<cvflann::IndexParams>(cvflann::KDTreeIndexParams(trees));
    cvflann::Index<Distance> index(cvflann::Matrix<T>(data.ptr<T>(), data.rows, data.cols), params);
    index.buildIndex();
    std::size_t i = 0;
    cv::Mat idx, dist;
    for (auto _ : state) {
        const cv::Mat& q = queries[i++ % queries.size()];
        idx.create(q.rows, k, CV_32S);
        dist.create(q.rows, k, CV_32F);
        cvflann::Matrix<int> mi(idx.ptr<int>(), q.rows, k);
        cvflann::Matrix<float> md(dist.ptr<float>(), q.rows, k);
        const cvflann::Matrix<T> mq(const_cast<T*>(q.ptr<T>()), q.rows, q.cols);
        if (sorted) {
            knnSearchSorted(index, mq, mi, md, k, cvflann::SearchParams(checks));
        } else {
            index.knnSearch(mq, mi, md, k, cvflann::SearchParams(checks));
        }
        benchmark::DoNotOptimize(idx);
    }
}

void BM_IndexKnn(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const GeometricModel& model = b.model(1, true);
    std::vector<cv::Mat> parts;
    for (const ReferenceView& v : model.views()) {
        parts.push_back(v.features.descriptors);
    }
    cv::Mat all;
    cv::vconcat(parts, all);
    const int k = static_cast<int>(state.range(0));
    const int checks = static_cast<int>(state.range(1));
    const int trees = static_cast<int>(state.range(2));
    const int kmeans = static_cast<int>(state.range(4));
    if (state.range(5) != 0) {
        indexKnn<ByteL2>(state, all, k, checks, trees, kmeans, true);
    } else if (state.range(3) != 0) {
        indexKnn<cvflann::L2<unsigned char>>(state, all, k, checks, trees, kmeans, false);
    } else {
        indexKnn<cvflann::L2<float>>(state, all, k, checks, trees, kmeans, false);
    }
}
BENCHMARK(BM_IndexKnn)
    ->ArgNames({"k", "checks", "trees", "bytes", "kmeans", "own"})
    ->Args({24, 64, 4, 0, 0, 0})
    ->Args({24, 64, 4, 1, 0, 0})
    ->Args({24, 64, 4, 1, 0, 1})
    ->Args({24, 32, 4, 0, 0, 0})
    ->Args({24, 32, 4, 1, 0, 0})
    ->Args({24, 32, 4, 1, 0, 1})
    ->Args({24, 64, 2, 0, 0, 0})
    ->Args({24, 64, 1, 0, 0, 0})
    ->Args({24, 16, 4, 0, 0, 0})
    ->Args({24, 32, 1, 0, 0, 0})
    ->Args({24, 16, 1, 0, 0, 0})
    ->Args({24, 16, 2, 0, 0, 0})
    ->Args({8, 32, 4, 0, 0, 0})
    ->Args({24, 64, 0, 0, 16, 0})
    ->Args({24, 32, 0, 0, 16, 0})
    ->Args({24, 64, 0, 0, 32, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(48);

// The verification's re-match alone: cv::BFMatcher 2-NN of a query's
// descriptors against its true view's, on floats (bytes:0, what the stage
// does) or on the same values as bytes (bytes:1; slower, see
// floatDescriptors in localize/src/geometric_impl.h).
void BM_BruteForceMatch(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const GeometricModel& model = b.model(1, true);
    const int depth = state.range(0) != 0 ? CV_8U : CV_32F;
    std::vector<std::pair<cv::Mat, cv::Mat>> pairs;
    for (std::size_t q = 0; q < b.queries.size(); ++q) {
        const int v = b.truth[q].first * kHeadings + b.truth[q].second;
        std::pair<cv::Mat, cv::Mat> p;
        b.queryFeatures[q].descriptors.convertTo(p.first, depth);
        model.views()[v].features.descriptors.convertTo(p.second, depth);
        pairs.push_back(std::move(p));
    }
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& p = pairs[i++ % pairs.size()];
        matcher.knnMatch(p.first, p.second, knn, 2);
        benchmark::DoNotOptimize(knn);
    }
}
BENCHMARK(BM_BruteForceMatch)
    ->ArgNames({"bytes"})
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(48);

// One view's verification: the query's ratio-tested matches to its true
// view, then estimateRelativePose with the given RANSAC method.
void BM_RelativePose(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const GeometricModel& model = b.model(1);
    struct Pair {
        std::vector<cv::Point2f> ref, query;
    };
    std::vector<Pair> pairs;
    cv::BFMatcher matcher(cv::NORM_L2);
    for (std::size_t q = 0; q < b.queries.size(); ++q) {
        const int v = b.truth[q].first * kHeadings + b.truth[q].second;
        const ImageFeatures& ref = model.views()[v].features;
        std::vector<std::vector<cv::DMatch>> knn;
        cv::Mat queryBytes;  // the model's descriptors are bytes
        b.queryFeatures[q].descriptors.convertTo(queryBytes, CV_8U);
        matcher.knnMatch(queryBytes, ref.descriptors, knn, 2);
        Pair p;
        for (const auto& m : knn) {
            if (m.size() == 2 && m[0].distance < 0.8 * m[1].distance) {
                p.query.push_back(b.queryFeatures[q].keypoints[m[0].queryIdx].pt);
                p.ref.push_back(ref.keypoints[m[0].trainIdx].pt);
            }
        }
        pairs.push_back(std::move(p));
    }
    RelativePoseOptions o;
    o.method = static_cast<RansacMethod>(state.range(0));
    o.maxIterations = static_cast<int>(state.range(1));
    std::size_t i = 0, points = 0;
    int ok = 0;
    for (auto _ : state) {
        const Pair& p = pairs[i++ % pairs.size()];
        points += p.ref.size();
        auto rel = estimateRelativePose(p.ref, b.k, p.query, b.k, o);
        ok += rel ? 1 : 0;
        benchmark::DoNotOptimize(rel);
    }
    state.counters["points"] = static_cast<double>(points) / state.iterations();
    state.counters["verified"] = static_cast<double>(ok) / state.iterations();
}
BENCHMARK(BM_RelativePose)
    ->ArgNames({"method", "iters"})  // 0 RANSAC, 1 USAC_FAST, 2 USAC_ACCURATE
    ->Args({0, 1000})
    ->Args({0, 200})
    ->Args({1, 1000})
    ->Args({2, 1000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(48);

// The whole stage for one frame. realtime:1 is the real-time configuration
// (realTimeFeatures(), a model built from the same extraction); realtime:0
// the full-size 300-feature extraction against the benchmark's model. x: the
// reference views per (cell, heading) as in BM_Localize; standpoint: the
// standpoint search over that many cells (0: off, the default). Counters:
// correct = cell (the answer, LocalizeOptions::cellDecision) and heading bin
// right; vote_correct = the vote's cell and heading bin right; verified =
// views verified per frame.
void BM_WholeStage(benchmark::State& state) {
    cv::setNumThreads(1);
    Bench& b = bench();
    const bool realTime = state.range(0) != 0;
    const int multiplier = static_cast<int>(state.range(2));
    const GeometricModel& model = b.model(multiplier, realTime);
    const FeatureOptions fo = realTime ? realTimeFeatures() : b.fo;
    LocalizeOptions o = options(true, multiplier);
    o.continuous = state.range(1) != 0;
    o.standpointCells = static_cast<int>(state.range(3));
    std::size_t i = 0;
    for (auto _ : state) {
        auto fix = localizeGeometricImage(model, b.queries[i++ % b.queries.size()], fo, b.k, o);
        benchmark::DoNotOptimize(fix);
    }
    int correct = 0, voteCorrect = 0;
    std::size_t verified = 0;
    for (std::size_t q = 0; q < b.queries.size(); ++q) {
        const auto fix = localizeGeometricImage(model, b.queries[q], fo, b.k, o);
        if (!fix) {
            continue;
        }
        const bool heading = fix->headingBin == b.truth[q].second;
        correct += fix->cell == b.truth[q].first && heading;
        voteCorrect += fix->voteCell == b.truth[q].first && heading;
        verified += fix->verified.size();
    }
    const double n = static_cast<double>(b.queries.size());
    state.counters["views"] = static_cast<double>(model.views().size());
    state.counters["correct"] = correct / n;
    state.counters["vote_correct"] = voteCorrect / n;
    state.counters["verified"] = static_cast<double>(verified) / n;
}
BENCHMARK(BM_WholeStage)
    ->ArgNames({"realtime", "continuous", "x", "standpoint"})
    ->Args({1, 1, 1, 0})
    ->Args({1, 0, 1, 0})
    ->Args({1, 1, 1, 5})
    ->Args({1, 1, 4, 0})
    ->Args({1, 0, 4, 0})
    ->Args({1, 1, 4, 5})
    ->Args({1, 1, 16, 0})
    ->Args({1, 0, 16, 0})
    ->Args({1, 1, 16, 5})
    ->Args({0, 1, 1, 0})
    ->Args({0, 0, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(24);

}  // namespace

BENCHMARK_MAIN();
