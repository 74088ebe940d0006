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
    /// For an image `widthPx` wide of a camera calibrated with its principal
    /// point at the centre (the survey's: width 2 cx + 1): scaled to that
    /// width when it differs by more than 2 px, else unchanged. How a map's
    /// survey camera is applied to frames of another size.
    CameraIntrinsics forWidth(int widthPx) const;
    /// K, the 3x3 camera matrix.
    cv::Matx33d matrix() const;

    bool operator==(const CameraIntrinsics&) const = default;
};

}  // namespace camploc
