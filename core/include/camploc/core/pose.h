// Poses in the site frame.
//
// The site frame is a local east-north plane with its origin at the site's
// geodetic origin: x east and y north in metres (optionally rotated by the
// site's grid angle, see localize/site.h). Yaw is the direction the camera
// looks, in radians, counter-clockwise from +x (east), wrapped to (-pi, pi].
// So yaw 0 looks east and yaw pi/2 looks north; the compass heading clockwise
// from north is pi/2 - yaw (localize/geodesy.h converts to true heading).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace camploc {

/// Wraps an angle in radians to (-pi, pi].
inline double wrapAngleRad(double angleRad) {
    double a = std::remainder(angleRad, 2.0 * std::numbers::pi);  // [-pi, pi]
    return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

constexpr double degToRad(double deg) { return deg * std::numbers::pi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

/// A planar pose in the site frame with its uncertainty.
struct SitePose {
    double xEastM = 0.0;   ///< metres east of the site origin
    double yNorthM = 0.0;  ///< metres north of the site origin
    double yawRad = 0.0;   ///< camera direction, CCW from east, (-pi, pi]
    /// Covariance of (x [m], y [m], yaw [rad]); row/column order x, y, yaw.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();

    double positionSigmaM() const {
        return std::sqrt(std::max(0.0, 0.5 * (covariance(0, 0) + covariance(1, 1))));
    }
    double yawSigmaRad() const { return std::sqrt(std::max(0.0, covariance(2, 2))); }
};

}  // namespace camploc
