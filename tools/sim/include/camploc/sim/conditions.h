// Imaging conditions of one simulated image: sky and sun, exposure, flat
// light, blowing snow, sensor noise and motion blur.
//
// Conditions are written to survey manifests and recordings as a compact
// ';'-separated list of key=value items (no commas), e.g.
//   "sky=overcast;sun_el=8;sun_az=140;ev=-0.3;contrast=0.8;fog=0.02;streaks=40;noise=0.003;blur=4@30"
// and parsed back by parseConditions.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include <camploc/core/result.h>

namespace camploc::sim {

enum class Sky { kClear, kOvercast };

struct Conditions {
    Sky sky = Sky::kOvercast;
    double sunElevationDeg = 20.0;  ///< used when the sky is clear
    double sunAzimuthDeg = 135.0;   ///< compass direction of the sun, clockwise from north
    double exposureEv = 0.0;        ///< exposure change in stops: x 2^ev
    double contrast = 1.0;          ///< 1 = normal; < 1 flat light towards whiteout
    double fogPerM = 0.0;           ///< blowing-snow extinction, 1/m (0.15 ~ whiteout)
    int streaks = 0;                ///< blowing-snow streaks across the image
    double noiseVariance = 0.0;     ///< Gaussian sensor noise, variance on [0,1] intensities
    double motionBlurPx = 0.0;      ///< length of the motion-blur line, pixels
    double motionBlurAngleDeg = 0.0;

    /// Equal when they format to the same text.
    bool operator==(const Conditions& other) const = default;
};

/// The dissertation's noise test: variance 0.003 on [0, 1] intensities.
inline constexpr double kDissertationNoiseVariance = 0.003;

std::string formatConditions(const Conditions& c);
/// Parses the format above or a preset name (clear, overcast, low-sun,
/// flat-light, blowing-snow, whiteout, noise, motion-blur; combinable with
/// '+', e.g. "overcast+noise"). Errors name the bad item.
Result<Conditions> parseConditions(const std::string& text);

/// What a survey may vary.
struct ConditionMix {
    bool indoor = false;          ///< no sky, sun, fog or blowing snow
    double noiseFraction = 0.25;  ///< share of images with the dissertation's noise
    double blurFraction = 0.15;
    double blowingSnowFraction = 0.15;
    double flatLightFraction = 0.10;
    double lowSunFraction = 0.25;
    double clearFraction = 0.30;  ///< clear sky with a higher sun; the rest is overcast
    double exposureSpreadEv = 0.5;
};

/// Draws the conditions of one survey image.
Conditions randomConditions(const ConditionMix& mix, std::mt19937_64& rng);

}  // namespace camploc::sim
