// Place classifiers over per-place log-likelihoods (section 4.1.2): the hidden
// Markov model's forward filter (online) and Viterbi decoding (offline), with
// the distance-based transition model of Table 4.1, and the dissertation's
// baselines, maximum likelihood and naive Bayes.
#pragma once

#include <cstddef>
#include <vector>

#include <camploc/core/place_belief.h>
#include <camploc/core/result.h>

namespace camploc::localize {

class SiteDescription;

struct TransitionOptions {
    /// Variance of the zero-mean Gaussian over hop distance: the total weight
    /// at distance d is exp(-d^2 / (2 variance)) (1.0 in the dissertation).
    double variance = 1.0;
    /// Minimum total weight (0.001): once the Gaussian falls below it, every
    /// farther place shares this floor weight uniformly.
    double floorWeight = 0.001;
};

/// Row-normalised transition probabilities P(next = j | now = i), stored
/// sparsely: for each place the "shells" of places closer than the floor
/// distance with their probabilities, plus one uniform probability shared by
/// every other place (farther or unreachable). Memory is O(places x shell
/// size), so the filter scales to large maps.
class TransitionModel {
public:
    struct Entry {
        std::size_t to;
        double probability;
    };

    /// From an adjacency list (undirected; neighbours[i] lists i's neighbours).
    /// Throws std::invalid_argument on an out-of-range neighbour or bad options.
    TransitionModel(const std::vector<std::vector<std::size_t>>& neighbours,
                    const TransitionOptions& options);
    static TransitionModel fromSite(const SiteDescription& site, const TransitionOptions& options);
    /// Not in the dissertation: places 0..n-1 along a route traversed at a
    /// known rate (a reference traversal, one place per frame or run). The
    /// same Table 4.1 weights, but the distance of j from i is |j - (i + step)|
    /// (clamped to the route's end): the Gaussian is centred on the place the
    /// robot is expected to reach next instead of on the current one. step 0
    /// is the dissertation's model on a chain.
    static TransitionModel alongRoute(std::size_t places, int step,
                                      const TransitionOptions& options);

    std::size_t size() const { return near_.size(); }
    /// Total weight for hop distance d (Table 4.1 before row normalisation).
    double shellWeight(int distance) const;
    /// Distance from which the floor applies (4 with the defaults).
    int floorDistance() const { return floorDistance_; }
    /// P(j | i); O(shell size).
    double probability(std::size_t from, std::size_t to) const;
    const std::vector<Entry>& nearEntries(std::size_t from) const { return near_[from]; }
    /// Probability of each place outside i's shells.
    double farProbability(std::size_t from) const { return far_[from]; }

    /// prediction[j] = sum_i belief[i] P(j | i), in O(places x shell size).
    void predict(const std::vector<double>& belief, std::vector<double>& prediction) const;

private:
    explicit TransitionModel(const TransitionOptions& options);
    /// Fills row i from (place, distance < floorDistance_) pairs.
    void setRow(std::size_t i, const std::vector<std::pair<std::size_t, int>>& nearPlaces,
                double floorWeight);

    std::vector<double> shellWeights_;  ///< index d < floorDistance_
    int floorDistance_ = 4;
    std::vector<std::vector<Entry>> near_;
    std::vector<double> far_;
};

/// Maximum likelihood (equation 4.2): no memory; the belief is the softmax of
/// the log-likelihoods (a flat prior).
PlaceBelief classifyMaximumLikelihood(const std::vector<double>& logLikelihoods);

struct FilterOptions {
    /// Multiplies every log-likelihood (a tempering exponent, 1 = none).
    /// Below 1 it widens over-confident densities of high-dimensional
    /// descriptors so the transition prior can act.
    double likelihoodScale = 1.0;
    /// Belief is flat ("lost") when the best place's posterior is below this.
    double minConfidence = 0.0;
    /// Kidnap recovery: when the observation's evidence under the predicted
    /// belief is this many nats below its evidence under a uniform belief, the
    /// robot cannot have got there by moving, so the belief restarts from
    /// uniform. <= 0 disables.
    double kidnapMarginNats = 3.0;
};

/// Per-frame input to a filter: the log-likelihoods and whether the frame is
/// an outlier (no place explains it; the caller's lost decision).
struct Observation {
    const std::vector<double>* logLikelihoods = nullptr;
    bool outlier = false;
};

/// The HMM forward filter, run online frame by frame. Beliefs are kept
/// normalised and combined with the log-likelihoods in the log domain, so
/// arbitrarily negative log-likelihoods never underflow.
class ForwardFilter {
public:
    ForwardFilter(const TransitionModel& transitions, FilterOptions options);
    /// A copy of `state`'s belief that borrows `transitions` (an equal model:
    /// the owner of a filter and its transitions copies both).
    ForwardFilter(const ForwardFilter& state, const TransitionModel& transitions);
    /// Back to the uniform belief (global localization).
    void reset();
    /// One frame. An outlier frame only predicts (the belief spreads) and is
    /// reported lost. Errors: wrong number of log-likelihoods, or NaN.
    Result<PlaceBelief> update(const Observation& observation);
    /// How many times the kidnap test restarted the belief.
    int kidnapResets() const { return kidnapResets_; }

private:
    const TransitionModel* transitions_;  // borrowed; must outlive the filter
    FilterOptions options_;
    std::vector<double> belief_;
    std::vector<double> prediction_;
    std::vector<double> work_;
    int kidnapResets_ = 0;
};

/// Naive Bayes (equation 4.3): posterior(t) ~ posterior(t-1) * likelihood(t)
/// with no transition model. As in the dissertation each place's prior is
/// held above a minimum (floor / places) so the classifier can change its
/// mind; computed in the log domain, so unlike the dissertation's it does not
/// collapse to ML by underflow.
class NaiveBayesFilter {
public:
    NaiveBayesFilter(std::size_t places, double floor = 0.001);
    void reset();
    Result<PlaceBelief> update(const std::vector<double>& logLikelihoods);

private:
    std::size_t places_;
    double logFloor_;
    std::vector<double> logBelief_;
};

/// Viterbi decoding of a whole sequence (offline): the most probable place
/// sequence under the transition model, uniform initial belief. Exact when
/// every in-shell probability is at least the row's far probability (true
/// for the Table 4.1 weights on graphs where a shell holds fewer than
/// weight/floor times as many places as lie beyond it).
Result<std::vector<int>> viterbiDecode(const TransitionModel& transitions,
                                       const std::vector<std::vector<double>>& logLikelihoods,
                                       double likelihoodScale = 1.0);

/// Fills bestIndex and confidence from logPosterior.
void finishBelief(PlaceBelief& belief);

}  // namespace camploc::localize
