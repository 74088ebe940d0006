// The topological stage's output: a belief over the places of a site.
#pragma once

#include <cstddef>
#include <vector>

namespace camploc {

/// Posterior over the places of a map, indexed by place index (the position of
/// the place in the site description, not its id).
struct PlaceBelief {
    std::vector<double> logPosterior;  ///< natural-log posteriors, log-sum-exp normalised
    int bestIndex = -1;                ///< argmax of logPosterior, -1 when empty
    double confidence = 0.0;           ///< posterior probability of bestIndex in [0, 1]
    bool lost = false;                 ///< no place explains the image, or the belief is flat

    std::size_t size() const { return logPosterior.size(); }
};

}  // namespace camploc
