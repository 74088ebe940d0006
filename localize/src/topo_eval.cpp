#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/localize/topo_eval.h>
#include <camploc/localize/topo_map.h>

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

Result<VprInput> loadNordland(const std::filesystem::path& root, int frames, int tolerance) {
    VprInput in;
    in.name = "nordland summer (reference) vs winter (query)";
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
        in.reference.push_back(summer[i]);
        in.query.push_back(winter[i]);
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
