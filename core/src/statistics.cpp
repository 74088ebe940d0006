#include <algorithm>
#include <cmath>
#include <limits>

#include <camploc/core/statistics.h>

namespace camploc {

double quantile(std::vector<double> values, double q) {
    if (values.empty()) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    // std::sort then interpolate, rather than two std::nth_element calls: the
    // vectors are small (per-place training sets, a drive's errors) and this
    // keeps the result bit-identical to what the evaluation tables were made
    // with.
    std::sort(values.begin(), values.end());
    const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace camploc
