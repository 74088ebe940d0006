// The simulated camera: an ideal pinhole at a fixed height above the snow,
// pitched about its horizontal axis, no roll and no lens distortion.
//
// Camera frame: x right, y down, z forward (OpenCV). At yaw 0 and pitch 0 the
// camera looks east (+x of the site frame) with the image's right towards
// south. Pitch is positive looking up.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/pose.h>

namespace camploc::sim {

/// The pinhole intrinsics (fxPx, fyPx, cxPx, cyPx: by default 90 degrees
/// horizontal field of view at 640 px, the principal point at the centre),
/// the image size and the camera's placement.
struct CameraModel : CameraIntrinsics {
    CameraModel() : CameraIntrinsics{320.0, 320.0, 319.5, 119.5} {}

    int widthPx = 640;
    int heightPx = 240;
    double heightM = 1.5;  ///< lens above the snow surface
    double pitchRad = 0.0;

    /// A camera of the given size with the given horizontal field of view,
    /// square pixels and the principal point at the image centre.
    static CameraModel withFieldOfView(int widthPx, int heightPx, double horizontalFovDeg,
                                       double heightM = 1.5, double pitchDeg = 0.0);
    const CameraIntrinsics& intrinsics() const { return *this; }
    /// Throws std::invalid_argument for a size, intrinsics (CameraIntrinsics::
    /// valid), height or pitch out of range.
    void validate() const;

    bool operator==(const CameraModel&) const = default;
};

/// The camera's placement for one image: world-to-camera rotation and the
/// camera centre in the site frame.
struct CameraPose {
    Eigen::Matrix3d worldToCamera = Eigen::Matrix3d::Identity();
    Eigen::Vector3d centreM = Eigen::Vector3d::Zero();

    static CameraPose fromSitePose(const SitePose& pose, const CameraModel& camera);
    Eigen::Vector3d toCamera(const Eigen::Vector3d& worldM) const {
        return worldToCamera * (worldM - centreM);
    }
};

/// Projects a point of the site frame to pixel coordinates (column, row, the
/// centre of the top-left pixel at (0, 0)); empty when the point is not in
/// front of the camera.
std::optional<Eigen::Vector2d> projectPoint(const CameraModel& camera, const SitePose& pose,
                                            const Eigen::Vector3d& worldM);

}  // namespace camploc::sim
