#include <cmath>

#include <fmt/format.h>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/yaml.h>

namespace camploc {

CameraIntrinsics CameraIntrinsics::scaled(double factor) const {
    // Pixel centres: a pixel at u in the original lands at (u + 0.5) * f - 0.5.
    return CameraIntrinsics{fxPx * factor, fyPx * factor, (cxPx + 0.5) * factor - 0.5,
                            (cyPx + 0.5) * factor - 0.5};
}

CameraIntrinsics CameraIntrinsics::forWidth(int widthPx) const {
    const double calibratedWidth = 2.0 * cxPx + 1.0;
    if (widthPx > 0 && std::abs(calibratedWidth - widthPx) > 2.0) {
        return scaled(widthPx / calibratedWidth);
    }
    return *this;
}

cv::Matx33d CameraIntrinsics::matrix() const {
    return cv::Matx33d(fxPx, 0.0, cxPx, 0.0, fyPx, cyPx, 0.0, 0.0, 1.0);
}

std::string intrinsicsBoundsText() {
    using K = CameraIntrinsics;
    return fmt::format("focal lengths in [{}, {}] px, principal point within {} px", K::kMinFocalPx,
                       K::kMaxFocalPx, K::kMaxPrincipalPointPx);
}

CameraIntrinsics parseCameraIntrinsics(YamlMap& map) {
    using K = CameraIntrinsics;
    CameraIntrinsics k;
    k.fxPx = map.required("fx_px").asDouble(K::kMinFocalPx, K::kMaxFocalPx);
    k.fyPx = map.required("fy_px").asDouble(K::kMinFocalPx, K::kMaxFocalPx);
    k.cxPx = map.required("cx_px").asDouble(-K::kMaxPrincipalPointPx, K::kMaxPrincipalPointPx);
    k.cyPx = map.required("cy_px").asDouble(-K::kMaxPrincipalPointPx, K::kMaxPrincipalPointPx);
    return k;
}

}  // namespace camploc
