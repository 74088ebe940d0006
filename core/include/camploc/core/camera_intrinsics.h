// Pinhole intrinsics: what a recording or a camera says about its lens, and
// what the geometric stage needs to turn pixel matches into a relative pose.
#pragma once

#include <opencv2/core/matx.hpp>

namespace camploc {

/// Pinhole intrinsics of an undistorted image, pixels.
struct CameraIntrinsics {
    double fxPx = 0.0;
    double fyPx = 0.0;
    double cxPx = 0.0;
    double cyPx = 0.0;

    bool valid() const { return fxPx > 0.0 && fyPx > 0.0; }
    /// The intrinsics of the same camera after resizing the image by `factor`.
    CameraIntrinsics scaled(double factor) const;
    /// K, the 3x3 camera matrix.
    cv::Matx33d matrix() const;

    bool operator==(const CameraIntrinsics&) const = default;
};

}  // namespace camploc
