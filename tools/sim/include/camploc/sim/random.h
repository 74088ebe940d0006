// The simulator's random draws, the same with every standard library: a
// scene, survey or drive renders to the same bytes wherever it is built.
#pragma once

#include <cmath>
#include <random>

namespace camploc::sim {

/// A uniform double in [0, 1) from the top 53 bits of the generator's raw
/// output. Written out rather than std::uniform_real_distribution, whose
/// algorithm each standard library implements its own way.
inline double uniform01(std::mt19937_64& rng) {
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// `v` rounded to a multiple of `step` (drawn poses and conditions are kept
/// on a grid, so their text form in manifests is exact).
inline double quantize(double v, double step) {
    return std::round(v / step) * step;
}

}  // namespace camploc::sim
