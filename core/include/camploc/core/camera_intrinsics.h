// Pinhole intrinsics: what a recording or a camera says about its lens, and
// what the geometric stage needs to turn pixel matches into a relative pose.
#pragma once

#include <cmath>
#include <string>

#include <opencv2/core/matx.hpp>

namespace camploc {

class YamlMap;

/// Pinhole intrinsics of an undistorted image, pixels.
struct CameraIntrinsics {
    /// The bounds of every camera's intrinsics, wherever they come from (a
    /// camera configuration, a recording header, a survey's camera.yaml, a
    /// map, the simulator): focal lengths in [kMinFocalPx, kMaxFocalPx], the
    /// principal point (which may lie outside the image) within
    /// kMaxPrincipalPointPx of the origin.
    static constexpr double kMinFocalPx = 1e-3;
    static constexpr double kMaxFocalPx = 1e6;
    static constexpr double kMaxPrincipalPointPx = 1e6;

    double fxPx = 0.0;
    double fyPx = 0.0;
    double cxPx = 0.0;
    double cyPx = 0.0;

    /// Within the bounds above (so finite): intrinsics every stage can use.
    bool valid() const {
        const auto focal = [](double f) { return f >= kMinFocalPx && f <= kMaxFocalPx; };
        const auto centre = [](double c) { return std::abs(c) <= kMaxPrincipalPointPx; };
        return focal(fxPx) && focal(fyPx) && centre(cxPx) && centre(cyPx);
    }
    /// The intrinsics of the same camera after resizing the image by `factor`.
    CameraIntrinsics scaled(double factor) const;
    /// For an image `widthPx` wide of a camera calibrated with its principal
    /// point at the centre (the survey's: width 2 cx + 1): scaled to that
    /// width when it differs by more than 2 px, else unchanged. How a map's
    /// survey camera is applied to frames of another size.
    CameraIntrinsics forWidth(int widthPx) const;
    /// K, the 3x3 camera matrix.
    cv::Matx33d matrix() const;

    bool operator==(const CameraIntrinsics&) const = default;
};

/// The bounds of CameraIntrinsics::valid() in words, for messages: "focal
/// lengths in [0.001, 1000000] px, principal point within 1000000 px".
std::string intrinsicsBoundsText();

/// Reads the keys fx_px, fy_px, cx_px and cy_px of `map` (a camera
/// configuration's `intrinsics:`, a recording header's, a survey's
/// `camera:`), each a number within CameraIntrinsics' bounds; a missing key
/// or a value out of bounds throws ConfigError naming it. The map's other
/// keys, and finish(), are the caller's.
CameraIntrinsics parseCameraIntrinsics(YamlMap& map);

}  // namespace camploc
