// Order statistics shared by training, evaluation and reports.
#pragma once

#include <vector>

namespace camploc {

/// The q-quantile (q in [0, 1], clamped) of `values` with linear
/// interpolation between the closest ranks (the "linear" method of
/// numpy.quantile); NaN when `values` is empty.
double quantile(std::vector<double> values, double q);

}  // namespace camploc
