#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include <camploc/site/site.h>
#include <camploc/topological/gmm.h>
#include <camploc/topological/hmm.h>

namespace camploc::localize {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

Status checkLogLikelihoods(const std::vector<double>& ll, std::size_t n) {
    if (ll.size() != n) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("classifier: {} log-likelihoods for {} places", ll.size(), n));
    }
    for (double v : ll) {
        if (std::isnan(v) || v == std::numeric_limits<double>::infinity()) {
            return fail(ErrorCode::kInvalidArgument, "classifier: log-likelihood is NaN or +inf");
        }
    }
    return {};
}

}  // namespace

void finishBelief(PlaceBelief& b) {
    b.bestIndex = -1;
    b.confidence = 0.0;
    double best = kNegInf;
    for (std::size_t i = 0; i < b.logPosterior.size(); ++i) {
        if (b.logPosterior[i] > best) {
            best = b.logPosterior[i];
            b.bestIndex = static_cast<int>(i);
        }
    }
    if (b.bestIndex >= 0) {
        b.confidence = std::exp(best);
    }
}

// --- TransitionModel ---

TransitionModel::TransitionModel(const TransitionOptions& o) {
    if (!(o.variance > 0.0) || !(o.floorWeight > 0.0) || o.floorWeight >= 1.0) {
        throw std::invalid_argument("transition model: variance must be > 0, floor in (0, 1)");
    }
    // Shell weights: the Gaussian until it falls below the floor.
    for (int d = 0;; ++d) {
        const double w = std::exp(-static_cast<double>(d * d) / (2.0 * o.variance));
        if (w < o.floorWeight) {
            floorDistance_ = d;
            break;
        }
        shellWeights_.push_back(w);
    }
    shellWeights_.push_back(o.floorWeight);  // index floorDistance_: the floor
}

void TransitionModel::setRow(std::size_t i,
                             const std::vector<std::pair<std::size_t, int>>& nearPlaces,
                             double floorWeight) {
    const std::size_t n = near_.size();
    std::vector<std::size_t> count(static_cast<std::size_t>(floorDistance_), 0);
    for (const auto& [v, d] : nearPlaces) {
        ++count[static_cast<std::size_t>(d)];
    }
    const std::size_t farCount = n - nearPlaces.size();
    double rowSum = 0.0;
    for (int d = 0; d < floorDistance_; ++d) {
        if (count[static_cast<std::size_t>(d)] > 0) {
            rowSum += shellWeights_[static_cast<std::size_t>(d)];
        }
    }
    if (farCount > 0) {
        rowSum += floorWeight;
    }
    std::vector<Entry> entries;
    for (const auto& [v, d] : nearPlaces) {
        const auto ds = static_cast<std::size_t>(d);
        entries.push_back({v, shellWeights_[ds] / static_cast<double>(count[ds]) / rowSum});
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.to < b.to; });
    near_[i] = std::move(entries);
    far_[i] = farCount > 0 ? floorWeight / static_cast<double>(farCount) / rowSum : 0.0;
}

TransitionModel::TransitionModel(const std::vector<std::vector<std::size_t>>& neighbours,
                                 const TransitionOptions& o)
    : TransitionModel(o) {
    const std::size_t n = neighbours.size();
    near_.resize(n);
    far_.assign(n, 0.0);
    std::vector<int> dist(n, -1);
    std::vector<std::pair<std::size_t, int>> touched;
    for (std::size_t i = 0; i < n; ++i) {
        // Breadth-first search limited to the floor distance.
        touched.clear();
        std::deque<std::size_t> queue{i};
        dist[i] = 0;
        touched.push_back({i, 0});
        while (!queue.empty()) {
            const std::size_t u = queue.front();
            queue.pop_front();
            if (dist[u] + 1 >= floorDistance_) {
                continue;
            }
            for (std::size_t v : neighbours[u]) {
                if (v >= n) {
                    throw std::invalid_argument(
                        fmt::format("transition model: place {} has neighbour {} of {}", u, v, n));
                }
                if (dist[v] < 0) {
                    dist[v] = dist[u] + 1;
                    touched.push_back({v, dist[v]});
                    queue.push_back(v);
                }
            }
        }
        setRow(i, touched, o.floorWeight);
        for (const auto& [v, d] : touched) {
            dist[v] = -1;
        }
    }
}

TransitionModel TransitionModel::alongRoute(std::size_t places, int step,
                                            const TransitionOptions& o) {
    TransitionModel t(o);
    t.near_.resize(places);
    t.far_.assign(places, 0.0);
    std::vector<std::pair<std::size_t, int>> nearPlaces;
    for (std::size_t i = 0; i < places; ++i) {
        const long centre =
            std::clamp(static_cast<long>(i) + step, 0L, static_cast<long>(places) - 1);
        nearPlaces.clear();
        for (long j = centre - t.floorDistance_ + 1; j < centre + t.floorDistance_; ++j) {
            if (j >= 0 && j < static_cast<long>(places)) {
                nearPlaces.push_back(
                    {static_cast<std::size_t>(j), static_cast<int>(std::abs(j - centre))});
            }
        }
        t.setRow(i, nearPlaces, o.floorWeight);
    }
    return t;
}

TransitionModel TransitionModel::fromSite(const SiteDescription& site,
                                          const TransitionOptions& options) {
    std::vector<std::vector<std::size_t>> adj(site.placeCount());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        adj[i] = site.neighbours(i);
    }
    return TransitionModel(adj, options);
}

double TransitionModel::shellWeight(int distance) const {
    if (distance < 0) {
        return 0.0;
    }
    return shellWeights_[static_cast<std::size_t>(std::min(distance, floorDistance_))];
}

double TransitionModel::probability(std::size_t from, std::size_t to) const {
    const std::vector<Entry>& row = near_.at(from);
    auto it = std::lower_bound(row.begin(), row.end(), to,
                               [](const Entry& e, std::size_t v) { return e.to < v; });
    if (it != row.end() && it->to == to) {
        return it->probability;
    }
    return far_[from];
}

void TransitionModel::predict(const std::vector<double>& belief,
                              std::vector<double>& prediction) const {
    const std::size_t n = near_.size();
    // Every j receives sum_i belief_i far_i, corrected on the in-shell entries.
    double farMass = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        farMass += belief[i] * far_[i];
    }
    prediction.assign(n, farMass);
    for (std::size_t i = 0; i < n; ++i) {
        const double b = belief[i];
        if (b == 0.0) {
            continue;
        }
        for (const Entry& e : near_[i]) {
            prediction[e.to] += b * (e.probability - far_[i]);
        }
    }
}

// --- classifiers ---

PlaceBelief classifyMaximumLikelihood(const std::vector<double>& ll) {
    PlaceBelief b;
    const double lse = logSumExp(ll);
    b.logPosterior.resize(ll.size());
    for (std::size_t i = 0; i < ll.size(); ++i) {
        b.logPosterior[i] =
            std::isfinite(lse) ? ll[i] - lse : -std::log(static_cast<double>(ll.size()));
    }
    finishBelief(b);
    return b;
}

ForwardFilter::ForwardFilter(const TransitionModel& transitions, FilterOptions options)
    : transitions_(&transitions), options_(options) {
    reset();
}

ForwardFilter::ForwardFilter(const ForwardFilter& state, const TransitionModel& transitions)
    : ForwardFilter(state) {
    transitions_ = &transitions;
}

void ForwardFilter::reset() {
    const std::size_t n = transitions_->size();
    belief_.assign(n, n > 0 ? 1.0 / static_cast<double>(n) : 0.0);
}

Result<PlaceBelief> ForwardFilter::update(const Observation& obs) {
    const std::size_t n = transitions_->size();
    if (obs.logLikelihoods == nullptr) {
        return fail(ErrorCode::kInvalidArgument, "forward filter: no log-likelihoods");
    }
    const std::vector<double>& ll = *obs.logLikelihoods;
    if (Status s = checkLogLikelihoods(ll, n); !s) {
        return s.error();
    }
    transitions_->predict(belief_, prediction_);
    PlaceBelief b;
    b.logPosterior.resize(n);
    if (obs.outlier) {
        for (std::size_t j = 0; j < n; ++j) {
            b.logPosterior[j] = std::log(std::max(prediction_[j], 1e-300));
        }
        belief_ = prediction_;
        finishBelief(b);
        b.lost = true;
        return b;
    }
    // log posterior_j = log prediction_j + s * ll_j - log evidence.
    work_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
        work_[j] = std::log(std::max(prediction_[j], 1e-300)) + options_.likelihoodScale * ll[j];
    }
    double logEvidence = logSumExp(work_);
    if (options_.kidnapMarginNats > 0.0) {
        std::vector<double> scaled(n);
        for (std::size_t j = 0; j < n; ++j) {
            scaled[j] = options_.likelihoodScale * ll[j];
        }
        const double uniformEvidence = logSumExp(scaled) - std::log(static_cast<double>(n));
        if (logEvidence < uniformEvidence - options_.kidnapMarginNats) {
            // The predicted belief explains the frame far worse than "anywhere"
            // does: restart from the uniform belief.
            ++kidnapResets_;
            for (std::size_t j = 0; j < n; ++j) {
                work_[j] = scaled[j] - std::log(static_cast<double>(n));
            }
            logEvidence = uniformEvidence;
        }
    }
    for (std::size_t j = 0; j < n; ++j) {
        b.logPosterior[j] = work_[j] - logEvidence;
        belief_[j] = std::exp(b.logPosterior[j]);
    }
    finishBelief(b);
    b.lost = b.confidence < options_.minConfidence;
    return b;
}

NaiveBayesFilter::NaiveBayesFilter(std::size_t places, double floor)
    : places_(places),
      logFloor_(std::log(floor / static_cast<double>(std::max<std::size_t>(places, 1)))) {
    reset();
}

void NaiveBayesFilter::reset() {
    logBelief_.assign(places_, -std::log(static_cast<double>(std::max<std::size_t>(places_, 1))));
}

Result<PlaceBelief> NaiveBayesFilter::update(const std::vector<double>& ll) {
    if (Status s = checkLogLikelihoods(ll, places_); !s) {
        return s.error();
    }
    for (std::size_t j = 0; j < places_; ++j) {
        logBelief_[j] = std::max(logBelief_[j], logFloor_) + ll[j];
    }
    const double lse = logSumExp(logBelief_);
    PlaceBelief b;
    b.logPosterior.resize(places_);
    for (std::size_t j = 0; j < places_; ++j) {
        logBelief_[j] -= lse;
        b.logPosterior[j] = logBelief_[j];
    }
    finishBelief(b);
    return b;
}

Result<std::vector<int>> viterbiDecode(const TransitionModel& t,
                                       const std::vector<std::vector<double>>& lls, double scale) {
    const std::size_t n = t.size();
    const std::size_t steps = lls.size();
    std::vector<int> path(steps, -1);
    if (steps == 0 || n == 0) {
        return path;
    }
    std::vector<std::vector<std::uint32_t>> back(steps, std::vector<std::uint32_t>(n, 0));
    std::vector<double> delta(n), next(n);
    if (Status s = checkLogLikelihoods(lls[0], n); !s) {
        return s.error();
    }
    for (std::size_t j = 0; j < n; ++j) {
        delta[j] = -std::log(static_cast<double>(n)) + scale * lls[0][j];
    }
    std::vector<double> logFar(n);
    for (std::size_t i = 0; i < n; ++i) {
        logFar[i] = t.farProbability(i) > 0.0 ? std::log(t.farProbability(i)) : kNegInf;
    }
    for (std::size_t s = 1; s < steps; ++s) {
        if (Status st = checkLogLikelihoods(lls[s], n); !st) {
            return st.error();
        }
        // Best predecessor through the far term, shared by every place.
        double bestFar = kNegInf;
        std::uint32_t bestFarFrom = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (delta[i] + logFar[i] > bestFar) {
                bestFar = delta[i] + logFar[i];
                bestFarFrom = static_cast<std::uint32_t>(i);
            }
        }
        std::fill(next.begin(), next.end(), bestFar);
        std::vector<std::uint32_t>& bp = back[s];
        std::fill(bp.begin(), bp.end(), bestFarFrom);
        for (std::size_t i = 0; i < n; ++i) {
            for (const TransitionModel::Entry& e : t.nearEntries(i)) {
                const double v = delta[i] + std::log(e.probability);
                if (v > next[e.to]) {
                    next[e.to] = v;
                    bp[e.to] = static_cast<std::uint32_t>(i);
                }
            }
        }
        for (std::size_t j = 0; j < n; ++j) {
            delta[j] = next[j] + scale * lls[s][j];
        }
    }
    std::size_t best =
        static_cast<std::size_t>(std::max_element(delta.begin(), delta.end()) - delta.begin());
    for (std::size_t s = steps; s-- > 0;) {
        path[s] = static_cast<int>(best);
        best = back[s][best];
    }
    return path;
}

}  // namespace camploc::localize
