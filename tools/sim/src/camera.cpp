#include <cmath>
#include <stdexcept>

#include <camploc/sim/camera.h>

namespace camploc::sim {

CameraModel CameraModel::withFieldOfView(int widthPx, int heightPx, double horizontalFovDeg,
                                         double heightM, double pitchDeg) {
    if (horizontalFovDeg <= 1.0 || horizontalFovDeg >= 179.0) {
        throw std::invalid_argument("horizontal field of view must be in (1, 179) degrees");
    }
    CameraModel c;
    c.widthPx = widthPx;
    c.heightPx = heightPx;
    c.fxPx = 0.5 * widthPx / std::tan(0.5 * degToRad(horizontalFovDeg));
    c.fyPx = c.fxPx;
    c.cxPx = 0.5 * (widthPx - 1);
    c.cyPx = 0.5 * (heightPx - 1);
    c.heightM = heightM;
    c.pitchRad = degToRad(pitchDeg);
    c.validate();
    return c;
}

void CameraModel::validate() const {
    if (widthPx < 16 || heightPx < 16 || widthPx > 8192 || heightPx > 8192) {
        throw std::invalid_argument("camera size must be 16..8192 pixels a side");
    }
    if (!valid()) {
        throw std::invalid_argument("camera intrinsics need " + intrinsicsBoundsText());
    }
    if (!(heightM > 0.05) || heightM > 100) {
        throw std::invalid_argument("camera height must be in (0.05, 100] m");
    }
    if (std::abs(pitchRad) > degToRad(60.0)) {
        throw std::invalid_argument("camera pitch must be within +-60 degrees");
    }
}

CameraPose CameraPose::fromSitePose(const SitePose& pose, const CameraModel& camera) {
    const double cy = std::cos(pose.yawRad), sy = std::sin(pose.yawRad);
    const double cp = std::cos(camera.pitchRad), sp = std::sin(camera.pitchRad);
    const Eigen::Vector3d forward(cp * cy, cp * sy, sp);
    const Eigen::Vector3d right(sy, -cy, 0.0);
    const Eigen::Vector3d down = forward.cross(right);
    CameraPose p;
    p.worldToCamera.row(0) = right.transpose();
    p.worldToCamera.row(1) = down.transpose();
    p.worldToCamera.row(2) = forward.transpose();
    p.centreM = Eigen::Vector3d(pose.xEastM, pose.yNorthM, camera.heightM);
    return p;
}

std::optional<Eigen::Vector2d> projectPoint(const CameraModel& camera, const SitePose& pose,
                                            const Eigen::Vector3d& worldM) {
    const Eigen::Vector3d pc = CameraPose::fromSitePose(pose, camera).toCamera(worldM);
    if (pc.z() <= 1e-9) {
        return std::nullopt;
    }
    return Eigen::Vector2d(camera.fxPx * pc.x() / pc.z() + camera.cxPx,
                           camera.fyPx * pc.y() / pc.z() + camera.cyPx);
}

}  // namespace camploc::sim
