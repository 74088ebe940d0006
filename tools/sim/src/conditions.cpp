#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include <camploc/sim/conditions.h>
#include <camploc/sim/random.h>

namespace camploc::sim {

namespace {

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, sep)) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

bool parseNumber(const std::string& text, double& out) {
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, out);
    return ec == std::errc() && ptr == end && std::isfinite(out);
}

bool applyPreset(const std::string& name, Conditions& c) {
    if (name == "clear") {
        c.sky = Sky::kClear;
        c.sunElevationDeg = 25;
    } else if (name == "overcast") {
        c.sky = Sky::kOvercast;
    } else if (name == "low-sun") {
        c.sky = Sky::kClear;
        c.sunElevationDeg = 6;
    } else if (name == "flat-light") {
        c.sky = Sky::kOvercast;
        c.contrast = 0.35;
        c.fogPerM = 0.01;
    } else if (name == "blowing-snow") {
        c.sky = Sky::kOvercast;
        c.fogPerM = 0.03;
        c.streaks = 60;
        c.contrast = 0.8;
    } else if (name == "whiteout") {
        c.sky = Sky::kOvercast;
        c.fogPerM = 0.15;
        c.streaks = 120;
        c.contrast = 0.2;
    } else if (name == "noise") {
        c.noiseVariance = kDissertationNoiseVariance;
    } else if (name == "motion-blur") {
        c.motionBlurPx = 6;
    } else if (name == "clean") {
        c = Conditions{};
    } else {
        return false;
    }
    return true;
}

}  // namespace

std::string formatConditions(const Conditions& c) {
    std::string s = c.sky == Sky::kClear ? "sky=clear" : "sky=overcast";
    if (c.sky == Sky::kClear) {
        s += fmt::format(";sun_el={:g};sun_az={:g}", c.sunElevationDeg, c.sunAzimuthDeg);
    }
    if (c.exposureEv != 0.0) {
        s += fmt::format(";ev={:g}", c.exposureEv);
    }
    if (c.contrast != 1.0) {
        s += fmt::format(";contrast={:g}", c.contrast);
    }
    if (c.fogPerM != 0.0) {
        s += fmt::format(";fog={:g}", c.fogPerM);
    }
    if (c.streaks != 0) {
        s += fmt::format(";streaks={}", c.streaks);
    }
    if (c.noiseVariance != 0.0) {
        s += fmt::format(";noise={:g}", c.noiseVariance);
    }
    if (c.motionBlurPx != 0.0) {
        s += fmt::format(";blur={:g}@{:g}", c.motionBlurPx, c.motionBlurAngleDeg);
    }
    return s;
}

Result<Conditions> parseConditions(const std::string& text) {
    Conditions c;
    if (text.find('=') == std::string::npos) {
        for (const std::string& name : split(text, '+')) {
            if (!applyPreset(name, c)) {
                return fail(
                    ErrorCode::kInvalidArgument,
                    fmt::format("conditions: unknown preset '{}' (expected clear, overcast, "
                                "low-sun, flat-light, blowing-snow, whiteout, noise, "
                                "motion-blur, clean, or key=value items)",
                                name));
            }
        }
        return c;
    }
    for (const std::string& item : split(text, ';')) {
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("conditions: item '{}' is not key=value", item));
        }
        const std::string key = item.substr(0, eq);
        const std::string value = item.substr(eq + 1);
        auto number = [&](double lo, double hi, double& out) -> Status {
            if (!parseNumber(value, out) || out < lo || out > hi) {
                return fail(ErrorCode::kInvalidArgument,
                            fmt::format("conditions: {}: expected a number in [{}, {}], found '{}'",
                                        key, lo, hi, value));
            }
            return {};
        };
        Status st;
        double v = 0;
        if (key == "sky") {
            if (value == "clear") {
                c.sky = Sky::kClear;
            } else if (value == "overcast") {
                c.sky = Sky::kOvercast;
            } else {
                return fail(
                    ErrorCode::kInvalidArgument,
                    fmt::format("conditions: sky: expected clear or overcast, found '{}'", value));
            }
        } else if (key == "sun_el") {
            st = number(0, 90, c.sunElevationDeg);
        } else if (key == "sun_az") {
            st = number(-360, 360, c.sunAzimuthDeg);
        } else if (key == "ev") {
            st = number(-4, 4, c.exposureEv);
        } else if (key == "contrast") {
            st = number(0.05, 2, c.contrast);
        } else if (key == "fog") {
            st = number(0, 1, c.fogPerM);
        } else if (key == "streaks") {
            st = number(0, 1000, v);
            c.streaks = static_cast<int>(v);
        } else if (key == "noise") {
            st = number(0, 0.25, c.noiseVariance);
        } else if (key == "blur") {
            const std::size_t at = value.find('@');
            const std::string len = value.substr(0, at);
            if (!parseNumber(len, c.motionBlurPx) || c.motionBlurPx < 0 || c.motionBlurPx > 64 ||
                (at != std::string::npos &&
                 !parseNumber(value.substr(at + 1), c.motionBlurAngleDeg))) {
                return fail(ErrorCode::kInvalidArgument,
                            fmt::format("conditions: blur: expected LENGTH_PX[@ANGLE_DEG] with "
                                        "length 0..64, found '{}'",
                                        value));
            }
        } else {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("conditions: unknown key '{}' (expected sky, sun_el, sun_az, "
                                    "ev, contrast, fog, streaks, noise, blur)",
                                    key));
        }
        if (!st.ok()) {
            return st.error();
        }
    }
    return c;
}

Conditions randomConditions(const ConditionMix& mix, std::mt19937_64& rng) {
    Conditions c;
    // Draw every number in a fixed order whatever the outcome, so one
    // image's conditions never shift the stream for the next ones.
    const double uSky = uniform01(rng), uSunEl = uniform01(rng), uSunAz = uniform01(rng),
                 uEv = uniform01(rng);
    const double uFlat = uniform01(rng), uFlatAmount = uniform01(rng), uSnow = uniform01(rng),
                 uSnowAmount = uniform01(rng);
    const double uNoise = uniform01(rng), uBlur = uniform01(rng), uBlurLen = uniform01(rng),
                 uBlurAngle = uniform01(rng);
    c.exposureEv = quantize((2 * uEv - 1) * mix.exposureSpreadEv, 0.01);
    if (uNoise < mix.noiseFraction) {
        c.noiseVariance = kDissertationNoiseVariance;
    }
    if (uBlur < mix.blurFraction) {
        c.motionBlurPx = quantize(2 + 8 * uBlurLen, 0.5);
        // Mostly horizontal (the rover turning), sometimes along a slant (bumps).
        c.motionBlurAngleDeg = uBlurAngle < 0.7 ? 0.0 : quantize(-30 + 60 * uBlurAngle, 1);
    }
    if (mix.indoor) {
        return c;
    }
    if (uSky < mix.clearFraction) {
        c.sky = Sky::kClear;
        c.sunElevationDeg = quantize(12 + 18 * uSunEl, 0.5);
    } else if (uSky < mix.clearFraction + mix.lowSunFraction) {
        c.sky = Sky::kClear;
        c.sunElevationDeg = quantize(2 + 8 * uSunEl, 0.5);
    } else {
        c.sky = Sky::kOvercast;
    }
    c.sunAzimuthDeg = quantize(360 * uSunAz, 1);
    if (uFlat < mix.flatLightFraction) {
        c.sky = Sky::kOvercast;
        c.contrast = quantize(0.3 + 0.3 * uFlatAmount, 0.01);
        c.fogPerM = quantize(0.005 + 0.01 * uFlatAmount, 0.001);
    } else if (uSnow < mix.blowingSnowFraction) {
        c.fogPerM = quantize(0.01 + 0.04 * uSnowAmount, 0.001);
        c.streaks = static_cast<int>(20 + 80 * uSnowAmount);
        c.contrast = quantize(0.95 - 0.3 * uSnowAmount, 0.01);
    }
    return c;
}

}  // namespace camploc::sim
