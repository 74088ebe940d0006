#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/eval/topo_eval.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/topological/topo_map.h>

namespace camploc::localize {
namespace {

std::vector<std::filesystem::path> sortedFiles(const std::filesystem::path& dir,
                                               const std::string& ext) {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.is_regular_file() && e.path().extension() == ext) {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

Result<cv::Mat> readImage(const std::filesystem::path& p) {
    cv::Mat m = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (m.empty()) {
        return fail(ErrorCode::kNotFound, fmt::format("{}: cannot read the image", p.string()));
    }
    return m;
}

std::vector<PrPoint> precisionRecall(const std::vector<double>& confidence,
                                     const std::vector<bool>& correct) {
    std::vector<std::size_t> order(confidence.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return confidence[a] > confidence[b]; });
    std::vector<PrPoint> pr;
    int answered = 0, right = 0;
    const double total = static_cast<double>(confidence.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        ++answered;
        right += correct[order[k]] ? 1 : 0;
        // One point per distinct confidence (ties are withheld together).
        if (k + 1 == order.size() || confidence[order[k + 1]] < confidence[order[k]]) {
            pr.push_back({confidence[order[k]], static_cast<double>(right) / answered,
                          static_cast<double>(right) / total});
        }
    }
    return pr;
}

double recallAtPrecision(const std::vector<PrPoint>& pr, double precision) {
    double best = 0.0;
    for (const PrPoint& p : pr) {
        if (p.precision >= precision) {
            best = std::max(best, p.recall);
        }
    }
    return best;
}

}  // namespace

Result<std::filesystem::path> findDatasets(const std::filesystem::path& fallback) {
    if (const char* env = std::getenv("CAMPLOC_DATASETS"); env != nullptr && *env != '\0') {
        if (std::filesystem::is_directory(env)) {
            return std::filesystem::path(env);
        }
        return fail(ErrorCode::kNotFound, fmt::format("CAMPLOC_DATASETS={}: no such folder", env));
    }
    if (std::filesystem::is_directory(fallback)) {
        return fallback;
    }
    return fail(
        ErrorCode::kNotFound,
        fmt::format("datasets folder {} not found (set CAMPLOC_DATASETS)", fallback.string()));
}

Result<VprInput> loadNordland(const std::filesystem::path& root, int frames, int tolerance,
                              bool winterReference) {
    VprInput in;
    in.name = winterReference ? "nordland winter (reference) vs summer (query)"
                              : "nordland summer (reference) vs winter (query)";
    const auto summer = sortedFiles(root / "nordland" / "summer", ".png");
    const auto winter = sortedFiles(root / "nordland" / "winter", ".png");
    if (summer.empty() || winter.empty()) {
        return fail(
            ErrorCode::kNotFound,
            fmt::format("{}: no nordland/summer or nordland/winter PNG files", root.string()));
    }
    const std::size_t n =
        std::min({summer.size(), winter.size(), static_cast<std::size_t>(frames)});
    for (std::size_t i = 0; i < n; ++i) {
        if (summer[i].filename() != winter[i].filename()) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("nordland: frame {} is {} in summer, {} in winter", i,
                                    summer[i].filename().string(), winter[i].filename().string()));
        }
        in.reference.push_back(winterReference ? winter[i] : summer[i]);
        in.query.push_back(winterReference ? summer[i] : winter[i]);
        in.exactMatch.push_back(static_cast<int>(i));
        std::vector<int> tol;
        for (int d = -tolerance; d <= tolerance; ++d) {
            const int j = static_cast<int>(i) + d;
            if (j >= 0 && j < static_cast<int>(n)) {
                tol.push_back(j);
            }
        }
        in.toleranceMatch.push_back(tol);
    }
    in.toleranceLabel = fmt::format("+-{} frames", tolerance);
    return in;
}

Result<VprInput> loadCorridor(const std::filesystem::path& root) {
    VprInput in;
    in.name = "corridor ref vs query";
    in.reference = sortedFiles(root / "corridor" / "ref", ".jpg");
    in.query = sortedFiles(root / "corridor" / "query", ".jpg");
    const std::filesystem::path gtPath = root / "corridor" / "ground_truth.csv";
    std::ifstream gt(gtPath);
    if (in.reference.empty() || in.query.empty() || !gt) {
        return fail(ErrorCode::kNotFound,
                    fmt::format("{}: corridor/ref, corridor/query or ground_truth.csv missing",
                                root.string()));
    }
    std::string line;
    std::getline(gt, line);  // header
    int lineNo = 1;
    in.exactMatch.assign(in.query.size(), -1);
    in.toleranceMatch.assign(in.query.size(), {});
    while (std::getline(gt, line)) {
        ++lineNo;
        if (line.empty()) {
            continue;
        }
        const std::size_t comma = line.find(',');
        std::istringstream refs(comma == std::string::npos ? "" : line.substr(comma + 1));
        int q = -1;
        try {
            q = std::stoi(line.substr(0, comma));
        } catch (const std::exception&) {
            q = -1;
        }
        if (q < 0 || q >= static_cast<int>(in.query.size())) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}:{}: bad query index", gtPath.string(), lineNo));
        }
        std::vector<int> m;
        for (int r; refs >> r;) {
            m.push_back(r);
        }
        if (m.empty()) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}:{}: no reference indices", gtPath.string(), lineNo));
        }
        in.toleranceMatch[static_cast<std::size_t>(q)] = m;
        in.exactMatch[static_cast<std::size_t>(q)] = m[m.size() / 2];
    }
    in.toleranceLabel = "ground_truth.csv";
    return in;
}

void localContrastNormalise(std::vector<double>& values, int halfWindow) {
    const std::size_t n = values.size();
    if (halfWindow <= 0 || n < 2) {
        return;
    }
    // Prefix sums of the values and their squares make every window O(1).
    std::vector<double> s(n + 1, 0.0), s2(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        s[i + 1] = s[i] + values[i];
        s2[i + 1] = s2[i] + values[i] * values[i];
    }
    const std::size_t w = static_cast<std::size_t>(halfWindow);
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t lo = i >= w ? i - w : 0;
        const std::size_t hi = std::min(n, i + w + 1);
        const double m = static_cast<double>(hi - lo);
        const double mean = (s[hi] - s[lo]) / m;
        const double var = std::max(0.0, (s2[hi] - s2[lo]) / m - mean * mean);
        out[i] = (values[i] - mean) / std::max(std::sqrt(var), 1e-9);
    }
    values = std::move(out);
}

Result<VprReport> evaluateVpr(const VprInput& in, const VprOptions& o, const ProgressFn& progress) {
    if (o.placeSize < 1) {
        return fail(ErrorCode::kInvalidArgument, "eval vpr: place size must be >= 1");
    }
    const std::size_t nRef = in.reference.size();
    const std::size_t places =
        (nRef + static_cast<std::size_t>(o.placeSize) - 1) / static_cast<std::size_t>(o.placeSize);
    std::vector<DescriptorConfig> cfgs;
    for (const std::string& n : o.train.descriptors) {
        Result<DescriptorConfig> c = parseDescriptorName(n);
        if (!c) {
            return c.error();
        }
        cfgs.push_back(*c);
    }
    Result<std::vector<Eigen::MatrixXd>> refRaw = extractDescriptors(
        cfgs, nRef, [&](std::size_t i) { return readImage(in.reference[i]); }, o.train.threads,
        progress);
    if (!refRaw) {
        return refRaw.error();
    }
    Result<std::vector<Eigen::MatrixXd>> qRaw = extractDescriptors(
        cfgs, in.query.size(), [&](std::size_t i) { return readImage(in.query[i]); },
        o.train.threads, progress);
    if (!qRaw) {
        return qRaw.error();
    }
    std::vector<int> placeOf(nRef);
    for (std::size_t i = 0; i < nRef; ++i) {
        placeOf[i] = static_cast<int>(i / static_cast<std::size_t>(o.placeSize));
    }
    Result<TopoModel> model = trainTopoModel(*refRaw, placeOf, places, o.train, {}, progress);
    if (!model) {
        return model.error();
    }
    // Places along the route form a chain: place i is adjacent to i + 1.
    std::vector<std::vector<std::size_t>> graph(places);
    for (std::size_t p = 0; p + 1 < places; ++p) {
        graph[p].push_back(p + 1);
        graph[p + 1].push_back(p);
    }
    const TransitionModel transitions =
        o.routeStep == 0 ? TransitionModel(graph, o.transitions)
                         : TransitionModel::alongRoute(places, o.routeStep, o.transitions);
    ForwardFilter filter(transitions, o.filter);
    std::vector<std::vector<double>> lls;
    const std::size_t nq = in.query.size();
    std::vector<int> mlBest(nq), hmmBest(nq);
    std::vector<double> mlConf(nq), hmmConf(nq);
    for (std::size_t q = 0; q < nq; ++q) {
        std::vector<std::vector<double>> raw;
        for (const Eigen::MatrixXd& m : *qRaw) {
            const Eigen::RowVectorXd r = m.row(static_cast<Eigen::Index>(q));
            raw.emplace_back(r.data(), r.data() + r.size());
        }
        lls.push_back(model->logLikelihoodsFromRaw(raw));
        localContrastNormalise(lls.back(), o.contrastHalfWindow);
        const PlaceBelief ml = classifyMaximumLikelihood(lls.back());
        mlBest[q] = ml.bestIndex;
        mlConf[q] = ml.confidence;
        Result<PlaceBelief> b = filter.update(Observation{&lls.back(), false});
        if (!b) {
            return b.error();
        }
        hmmBest[q] = b->bestIndex;
        hmmConf[q] = b->confidence;
        if (progress) {
            progress("queries", q + 1, nq);
        }
    }
    Result<std::vector<int>> vit = viterbiDecode(transitions, lls, o.filter.likelihoodScale);
    if (!vit) {
        return vit.error();
    }
    const auto inPlace = [&](int ref, int place) { return ref >= 0 && ref / o.placeSize == place; };
    const auto score = [&](const std::string& name, const std::vector<int>& best,
                           const std::vector<double>* conf) {
        VprMethodResult r;
        r.method = name;
        r.queries = static_cast<int>(nq);
        r.answers = best;
        if (conf != nullptr) {
            r.confidence = *conf;
        }
        std::vector<bool> tolerant(nq);
        for (std::size_t q = 0; q < nq; ++q) {
            const bool exact = inPlace(in.exactMatch[q], best[q]);
            bool tol = false;
            for (int ref : in.toleranceMatch[q]) {
                tol = tol || inPlace(ref, best[q]);
            }
            r.correctExact += exact;
            r.correctTolerant += tol;
            tolerant[q] = tol;
        }
        if (conf != nullptr) {
            r.pr = precisionRecall(*conf, tolerant);
            r.recallAtPrecision99 = recallAtPrecision(r.pr, 0.99);
            r.recallAtPrecision100 = recallAtPrecision(r.pr, 1.0);
        }
        return r;
    };
    VprReport report;
    report.dataset = in.name;
    report.places = static_cast<int>(places);
    report.methods.push_back(score("ml", mlBest, &mlConf));
    report.methods.push_back(score("hmm-forward", hmmBest, &hmmConf));
    report.methods.push_back(score("viterbi", *vit, nullptr));
    return report;
}

}  // namespace camploc::localize

namespace camploc::localize {
namespace {

/// Ten equal-width confidence bins; `ece` = sum over bins of
/// (share of answers) x |accuracy - mean confidence|.
std::vector<ReliabilityBin> reliabilityTable(const std::vector<double>& confidence,
                                             const std::vector<bool>& right, double& ece) {
    std::vector<ReliabilityBin> bins(10);
    std::vector<double> sumConf(10, 0.0);
    std::vector<long> hits(10, 0);
    for (std::size_t b = 0; b < bins.size(); ++b) {
        bins[b].lower = static_cast<double>(b) / 10.0;
        bins[b].upper = static_cast<double>(b + 1) / 10.0;
    }
    for (std::size_t i = 0; i < confidence.size(); ++i) {
        const auto b = static_cast<std::size_t>(std::clamp(confidence[i] * 10.0, 0.0, 9.0));
        ++bins[b].count;
        sumConf[b] += confidence[i];
        hits[b] += right[i] ? 1 : 0;
    }
    ece = 0.0;
    for (std::size_t b = 0; b < bins.size(); ++b) {
        if (bins[b].count == 0) {
            continue;
        }
        const double n = static_cast<double>(bins[b].count);
        bins[b].meanConfidence = sumConf[b] / n;
        bins[b].accuracy = static_cast<double>(hits[b]) / n;
        ece += n / static_cast<double>(confidence.size()) *
               std::abs(bins[b].accuracy - bins[b].meanConfidence);
    }
    return bins;
}

/// The temperature T (log-likelihoods x T before the softmax) that minimises
/// the expected calibration error of the best place's posterior over `rows`,
/// on a logarithmic grid from 1e-6 to 10 (20 steps a decade): one parameter,
/// so a grid is exact enough and cannot diverge. (Minimising the negative log
/// posterior instead was tried: a few confidently wrong images dominate it and
/// it leaves the answers underconfident.)
double fitTemperature(const std::vector<std::vector<double>>& ll, const std::vector<int>& truth,
                      const std::vector<std::size_t>& rows) {
    double best = 1.0, bestEce = std::numeric_limits<double>::infinity();
    std::vector<double> scaled, confidence(rows.size());
    std::vector<bool> right(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
        const std::vector<double>& v = ll[rows[k]];
        right[k] =
            static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin()) == truth[rows[k]];
    }
    for (int step = -120; step <= 20; ++step) {
        const double t = std::pow(10.0, step / 20.0);
        for (std::size_t k = 0; k < rows.size(); ++k) {
            scaled.assign(ll[rows[k]].begin(), ll[rows[k]].end());
            for (double& v : scaled) {
                v *= t;
            }
            confidence[k] =
                std::exp(*std::max_element(scaled.begin(), scaled.end()) - logSumExp(scaled));
        }
        double ece = 0.0;
        (void)reliabilityTable(confidence, right, ece);
        if (ece < bestEce) {
            bestEce = ece;
            best = t;
        }
    }
    return best;
}

}  // namespace

Result<std::vector<EvalRoute>> loadRoutes(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        return fail(ErrorCode::kNotFound,
                    fmt::format("{}: cannot open the route file", path.string()));
    }
    std::vector<EvalRoute> routes;
    std::string line;
    for (int lineNo = 1; std::getline(in, line); ++lineNo) {
        if (const std::size_t hash = line.find('#'); hash != std::string::npos) {
            line.resize(hash);
        }
        if (line.find_first_not_of(" \t\r") == std::string::npos) {
            continue;
        }
        const std::size_t colon = line.find(':');
        const auto bad = [&](const std::string& why) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("{}:{}: {}", path.string(), lineNo, why));
        };
        if (colon == std::string::npos) {
            return bad("expected 'name: id id *id ...'");
        }
        EvalRoute r;
        r.name = line.substr(0, colon);
        r.name.erase(0, r.name.find_first_not_of(" \t"));
        r.name.erase(r.name.find_last_not_of(" \t") + 1);
        if (r.name.empty()) {
            return bad("route without a name");
        }
        std::istringstream ids(line.substr(colon + 1));
        for (std::string tok; ids >> tok;) {
            const bool teleport = tok[0] == '*';
            const std::string num = teleport ? tok.substr(1) : tok;
            int id = 0;
            const auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), id);
            if (ec != std::errc() || ptr != num.data() + num.size() || num.empty()) {
                return bad(fmt::format("'{}' is not a place id", tok));
            }
            if (teleport && r.placeIds.empty()) {
                return bad("a route cannot start with a teleport");
            }
            r.placeIds.push_back(id);
            r.teleportBefore.push_back(teleport);
        }
        if (r.placeIds.empty()) {
            return bad(fmt::format("route '{}' visits no place", r.name));
        }
        routes.push_back(std::move(r));
    }
    if (routes.empty()) {
        return fail(ErrorCode::kInvalidArgument, fmt::format("{}: no routes", path.string()));
    }
    return routes;
}

namespace {

/// Calls fn(i, j, metres) for every ordered pair of posed survey images of
/// different places whose yaws are within `headingToleranceDeg`. All pairs:
/// a survey has a few thousand images, so O(n^2) is a fraction of a second
/// and needs no spatial index.
template <typename Fn>
void forEachSameHeadingPair(const SurveyManifest& survey, const std::vector<int>& placeOf,
                            double headingToleranceDeg, Fn&& fn) {
    const std::size_t n = std::min(survey.images.size(), placeOf.size());
    const double tolerance = headingToleranceDeg * std::numbers::pi / 180.0;
    for (std::size_t i = 0; i < n; ++i) {
        const std::optional<SitePose>& a = survey.images[i].pose;
        if (!a) {
            continue;
        }
        for (std::size_t j = 0; j < n; ++j) {
            const std::optional<SitePose>& b = survey.images[j].pose;
            if (!b || placeOf[j] == placeOf[i]) {
                continue;
            }
            const double turn = std::remainder(a->yawRad - b->yawRad, 2.0 * std::numbers::pi);
            if (std::abs(turn) <= tolerance) {
                fn(i, j, std::hypot(a->xEastM - b->xEastM, a->yNorthM - b->yNorthM));
            }
        }
    }
}

}  // namespace

std::vector<double> otherPlaceViewDistances(const SurveyManifest& survey,
                                            const std::vector<int>& placeOf,
                                            double headingToleranceDeg) {
    std::vector<double> out(survey.images.size(), std::numeric_limits<double>::infinity());
    forEachSameHeadingPair(
        survey, placeOf, headingToleranceDeg,
        [&](std::size_t i, std::size_t, double m) { out[i] = std::min(out[i], m); });
    return out;
}

std::vector<std::vector<int>> placesViewedNearby(const SurveyManifest& survey,
                                                 const std::vector<int>& placeOf, double radiusM,
                                                 double headingToleranceDeg) {
    std::vector<std::set<int>> near(survey.images.size());
    forEachSameHeadingPair(survey, placeOf, headingToleranceDeg,
                           [&](std::size_t i, std::size_t j, double m) {
                               if (m <= radiusM) {
                                   near[i].insert(placeOf[j]);
                               }
                           });
    std::vector<std::vector<int>> out;
    for (const std::set<int>& s : near) {
        out.emplace_back(s.begin(), s.end());
    }
    return out;
}

Result<TenfoldReport> evaluateTenfold(const SurveyManifest& survey, const SiteDescription& site,
                                      const std::vector<EvalRoute>& routes,
                                      const std::vector<ClassifierKind>& classifiers,
                                      const TenfoldOptions& o, const ProgressFn& progress) {
    if (o.folds < 2 || o.minImagesPerVisit < 1 || o.maxImagesPerVisit < o.minImagesPerVisit) {
        return fail(ErrorCode::kInvalidArgument,
                    "eval topo: folds must be >= 2 and 1 <= min <= max images per visit");
    }
    Result<std::vector<int>> placeOf = surveyPlaceIndices(survey, site);
    if (!placeOf) {
        return placeOf.error();
    }
    // Route place ids -> indices.
    std::vector<std::vector<std::size_t>> routeIdx;
    for (const EvalRoute& r : routes) {
        std::vector<std::size_t> idx;
        for (int id : r.placeIds) {
            const std::optional<std::size_t> i = site.indexOfId(id);
            if (!i) {
                return fail(ErrorCode::kInvalidArgument,
                            fmt::format("route '{}': place id {} is not in the site", r.name, id));
            }
            idx.push_back(*i);
        }
        routeIdx.push_back(idx);
    }
    // Each evaluated set's parts; the distinct descriptors are extracted once.
    std::vector<std::vector<FusionPart>> sets;
    std::vector<std::string> setNames;
    std::vector<std::string> distinct;
    std::vector<DescriptorConfig> cfgs;
    std::vector<std::vector<std::size_t>> setColumns;
    for (const std::string& spec : o.train.descriptors) {
        Result<std::vector<FusionPart>> parts = parseFusion(spec);
        if (!parts) {
            return parts.error();
        }
        std::vector<std::size_t> columns;
        for (const FusionPart& part : *parts) {
            auto it = std::find(distinct.begin(), distinct.end(), part.descriptor);
            if (it == distinct.end()) {
                distinct.push_back(part.descriptor);
                cfgs.push_back(*parseDescriptorName(part.descriptor));
                it = distinct.end() - 1;
            }
            columns.push_back(static_cast<std::size_t>(it - distinct.begin()));
        }
        setNames.push_back(fusionName(*parts));
        sets.push_back(std::move(parts).value());
        setColumns.push_back(std::move(columns));
    }
    Result<std::vector<Eigen::MatrixXd>> raw = extractDescriptors(
        cfgs, survey.images.size(), [&](std::size_t i) { return loadSurveyImage(survey, i); },
        o.train.threads, progress);
    if (!raw) {
        return raw.error();
    }
    // Folds: each place's images shuffled and dealt into o.folds sets.
    const std::size_t places = site.placeCount();
    std::vector<int> foldOf(survey.images.size(), 0);
    std::vector<std::vector<std::vector<std::size_t>>> testImages(
        static_cast<std::size_t>(o.folds), std::vector<std::vector<std::size_t>>(places));
    {
        std::mt19937 rng(o.seed);
        std::vector<std::vector<std::size_t>> ofPlace(places);
        for (std::size_t i = 0; i < placeOf->size(); ++i) {
            ofPlace[static_cast<std::size_t>((*placeOf)[i])].push_back(i);
        }
        for (std::size_t p = 0; p < places; ++p) {
            if (ofPlace[p].size() < static_cast<std::size_t>(o.folds)) {
                return fail(ErrorCode::kInvalidArgument,
                            fmt::format("eval topo: place {} has {} images, fewer than {} folds",
                                        site.places()[p].name, ofPlace[p].size(), o.folds));
            }
            std::shuffle(ofPlace[p].begin(), ofPlace[p].end(), rng);
            for (std::size_t k = 0; k < ofPlace[p].size(); ++k) {
                const int f = static_cast<int>(k % static_cast<std::size_t>(o.folds));
                foldOf[ofPlace[p][k]] = f;
                testImages[static_cast<std::size_t>(f)][p].push_back(ofPlace[p][k]);
            }
        }
    }
    const std::vector<std::vector<std::size_t>> graph = placeGraph(site);
    struct Acc {
        long total = 0, correct = 0, correctWithinTolerance = 0;
        std::vector<double> foldFraction;
        std::vector<int> localize, kidnap;
        int never = 0;
        std::vector<double> confidence, temperedConfidence, temperature;
        std::vector<bool> right;
    };
    // acc[descriptor][route][classifier]
    std::vector<std::vector<std::vector<Acc>>> acc(
        sets.size(),
        std::vector<std::vector<Acc>>(routes.size(), std::vector<Acc>(classifiers.size())));
    std::vector<TenfoldCheck> checks(sets.size());
    const std::vector<double> borderDistance = otherPlaceViewDistances(survey, *placeOf);
    const bool havePoses = std::any_of(survey.images.begin(), survey.images.end(),
                                       [](const SurveyImage& img) { return img.pose.has_value(); });
    // Places an answer may name and still be right within the edge
    // tolerance, per image (empty when not scored).
    const std::vector<std::vector<int>> nearby =
        havePoses && o.edgeToleranceM > 0 ? placesViewedNearby(survey, *placeOf, o.edgeToleranceM)
                                          : std::vector<std::vector<int>>{};
    const std::vector<double> borderEdges{
        0.0, 2.5, 5.0, 10.0, 15.0, 20.0, std::numeric_limits<double>::infinity()};
    const std::size_t totalSteps = sets.size() * static_cast<std::size_t>(o.folds);
    std::size_t step = 0;
    for (std::size_t d = 0; d < sets.size(); ++d) {
        TopoTrainOptions train = o.train;
        train.descriptors.clear();
        train.weights.clear();
        std::vector<Eigen::MatrixXd> rawD;
        for (std::size_t k = 0; k < sets[d].size(); ++k) {
            train.descriptors.push_back(sets[d][k].descriptor);
            train.weights.push_back(sets[d][k].weight);
            rawD.push_back((*raw)[setColumns[d][k]]);
        }
        // Pass 1: the fold models, the pairing check, and every image's
        // log-likelihoods under the model of the fold that tests it.
        std::vector<TopoModel> models;
        std::vector<std::vector<double>> heldOut(foldOf.size());
        for (int f = 0; f < o.folds; ++f) {
            std::vector<std::size_t> trainRows;
            for (std::size_t i = 0; i < foldOf.size(); ++i) {
                if (foldOf[i] != f) {
                    trainRows.push_back(i);
                }
            }
            Result<TopoModel> model = trainTopoModel(rawD, *placeOf, places, train, trainRows);
            if (!model) {
                return fail(model.error().code,
                            fmt::format("descriptor {} fold {}: {}", setNames[d], f + 1,
                                        model.error().message));
            }
            TenfoldCheck& check = checks[d];
            check.descriptor = setNames[d];
            if (check.confusion.empty()) {
                check.confusion.assign(places, std::vector<long>(places, 0));
                for (std::size_t b = 0; havePoses && b + 1 < borderEdges.size(); ++b) {
                    check.byBorderDistance.push_back({borderEdges[b], borderEdges[b + 1]});
                }
            }
            for (std::size_t i = 0; i < foldOf.size(); ++i) {
                std::vector<std::vector<double>> rowRaw;
                for (const Eigen::MatrixXd& m : rawD) {
                    const Eigen::RowVectorXd row = m.row(static_cast<Eigen::Index>(i));
                    rowRaw.emplace_back(row.data(), row.data() + row.size());
                }
                std::vector<double> ll = model->logLikelihoodsFromRaw(rowRaw);
                const int best = classifyMaximumLikelihood(ll).bestIndex;
                const bool ok = best == (*placeOf)[i];
                if (foldOf[i] == f) {
                    ++check.testImages;
                    check.testCorrect += ok;
                    if (best >= 0) {
                        ++check.confusion[static_cast<std::size_t>((*placeOf)[i])]
                                         [static_cast<std::size_t>(best)];
                    }
                    for (BorderBin& bin : check.byBorderDistance) {
                        const double dist = borderDistance[i];
                        if (survey.images[i].pose && dist >= bin.fromM &&
                            (dist < bin.toM || std::isinf(bin.toM))) {
                            ++bin.images;
                            bin.correct += ok;
                            break;
                        }
                    }
                    heldOut[i] = std::move(ll);
                } else {
                    ++check.trainImages;
                    check.trainCorrect += ok;
                }
            }
            models.push_back(std::move(model).value());
            if (progress) {
                progress("folds", ++step, totalSteps);
            }
        }
        // Pass 2: the routes.
        for (int f = 0; f < o.folds; ++f) {
            const TopoModel* model = &models[static_cast<std::size_t>(f)];
            // Temperature of fold f: fitted on the held-out log-likelihoods
            // of the other folds' images only (never on fold f's labels).
            std::vector<std::size_t> calibrationRows;
            for (std::size_t i = 0; i < foldOf.size(); ++i) {
                if (foldOf[i] != f) {
                    calibrationRows.push_back(i);
                }
            }
            const double temperature = fitTemperature(heldOut, *placeOf, calibrationRows);
            for (std::size_t r = 0; r < routes.size(); ++r) {
                // The same image sequence for every descriptor and classifier.
                std::mt19937 rng(o.seed * 7919u + static_cast<unsigned>(f) * 104729u +
                                 static_cast<unsigned>(r) * 1299709u);
                std::uniform_int_distribution<int> count(o.minImagesPerVisit, o.maxImagesPerVisit);
                std::vector<std::size_t> images;
                std::vector<int> truth;
                std::vector<std::size_t> teleportAt;
                for (std::size_t v = 0; v < routeIdx[r].size(); ++v) {
                    const std::size_t p = routeIdx[r][v];
                    if (routes[r].teleportBefore[v]) {
                        teleportAt.push_back(images.size());
                    }
                    const std::vector<std::size_t>& pool =
                        testImages[static_cast<std::size_t>(f)][p];
                    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
                    const int n = count(rng);
                    for (int k = 0; k < n; ++k) {
                        images.push_back(pool[pick(rng)]);
                        truth.push_back(static_cast<int>(p));
                    }
                }
                // Test images of fold f: their log-likelihoods under model f
                // were computed in pass 1.
                std::vector<std::vector<double>> lls;
                for (std::size_t img : images) {
                    lls.push_back(heldOut[img]);
                }
                for (std::size_t c = 0; c < classifiers.size(); ++c) {
                    LocalizerOptions lo = o.localizer;
                    lo.classifier = classifiers[c];
                    TopoLocalizer loc(*model, graph, lo);
                    long right = 0;
                    long rightWithinTolerance = 0;
                    int first = -1;
                    std::vector<int> recovered(teleportAt.size(), -1);
                    for (std::size_t k = 0; k < lls.size(); ++k) {
                        Result<PlaceBelief> b = loc.update(lls[k]);
                        if (!b) {
                            return b.error();
                        }
                        const bool ok = b->bestIndex == truth[k];
                        right += ok;
                        if (!nearby.empty()) {
                            const std::vector<int>& near = nearby[images[k]];
                            rightWithinTolerance +=
                                ok || std::binary_search(near.begin(), near.end(), b->bestIndex);
                        }
                        Acc& cal = acc[d][r][c];
                        cal.confidence.push_back(b->confidence);
                        cal.right.push_back(ok);
                        if (classifiers[c] == ClassifierKind::kMaximumLikelihood) {
                            std::vector<double> scaled = lls[k];
                            for (double& v : scaled) {
                                v *= temperature;
                            }
                            cal.temperedConfidence.push_back(
                                classifyMaximumLikelihood(scaled).confidence);
                        }
                        if (ok && first < 0) {
                            first = static_cast<int>(k) + 1;
                        }
                        for (std::size_t t = 0; t < teleportAt.size(); ++t) {
                            if (ok && recovered[t] < 0 && k >= teleportAt[t]) {
                                recovered[t] = static_cast<int>(k - teleportAt[t]) + 1;
                            }
                        }
                    }
                    Acc& a = acc[d][r][c];
                    a.temperature.push_back(temperature);
                    a.total += static_cast<long>(lls.size());
                    a.correct += right;
                    a.correctWithinTolerance += rightWithinTolerance;
                    a.foldFraction.push_back(static_cast<double>(right) /
                                             static_cast<double>(lls.size()));
                    if (first > 0) {
                        a.localize.push_back(first);
                    } else {
                        ++a.never;
                    }
                    for (int rec : recovered) {
                        if (rec > 0) {
                            a.kidnap.push_back(rec);
                        }
                    }
                }
            }
        }
    }
    TenfoldReport report;
    report.checks = std::move(checks);
    std::vector<TenfoldRow>& rows = report.rows;
    for (std::size_t r = 0; r < routes.size(); ++r) {
        for (std::size_t d = 0; d < sets.size(); ++d) {
            for (std::size_t c = 0; c < classifiers.size(); ++c) {
                const Acc& a = acc[d][r][c];
                TenfoldRow row;
                row.route = routes[r].name;
                row.descriptor = setNames[d];
                row.classifier = std::string(toString(classifiers[c]));
                row.totalImages = a.total;
                row.correct = a.correct;
                row.correctWithinTolerance = nearby.empty() ? -1 : a.correctWithinTolerance;
                row.bestFoldFraction =
                    *std::max_element(a.foldFraction.begin(), a.foldFraction.end());
                row.worstFoldFraction =
                    *std::min_element(a.foldFraction.begin(), a.foldFraction.end());
                row.neverLocalized = a.never;
                if (!a.localize.empty()) {
                    row.localizeAvg = std::accumulate(a.localize.begin(), a.localize.end(), 0.0) /
                                      static_cast<double>(a.localize.size());
                    row.localizeBest = *std::min_element(a.localize.begin(), a.localize.end());
                    row.localizeWorst = *std::max_element(a.localize.begin(), a.localize.end());
                }
                row.reliability = reliabilityTable(a.confidence, a.right, row.ece);
                if (!a.temperedConfidence.empty()) {
                    (void)reliabilityTable(a.temperedConfidence, a.right, row.eceTempered);
                    row.temperature =
                        std::accumulate(a.temperature.begin(), a.temperature.end(), 0.0) /
                        static_cast<double>(a.temperature.size());
                }
                if (!a.kidnap.empty()) {
                    row.kidnapAvg = std::accumulate(a.kidnap.begin(), a.kidnap.end(), 0.0) /
                                    static_cast<double>(a.kidnap.size());
                    row.kidnapBest = *std::min_element(a.kidnap.begin(), a.kidnap.end());
                    row.kidnapWorst = *std::max_element(a.kidnap.begin(), a.kidnap.end());
                }
                rows.push_back(row);
            }
        }
    }
    return report;
}

}  // namespace camploc::localize
