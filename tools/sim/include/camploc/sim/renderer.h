// Renders camera images of a scene: sky, textured snow ground, then every
// textured face warped by its plane-to-image homography and composited far
// to near with back-face culling, near-plane clipping and a depth buffer,
// then the imaging conditions.
//
// Deterministic: the same scene, camera, pose, conditions and seed give the
// same image byte for byte. Random effects (noise, streaks, ground albedo
// jitter) use streams seeded from `seed` only; OpenCV's internal parallel
// loops split rows between threads but compute each pixel identically.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/core/pose.h>
#include <camploc/sim/camera.h>
#include <camploc/sim/conditions.h>
#include <camploc/sim/scene.h>

namespace camploc::sim {

class Renderer {
public:
    /// Borrows the scene, which must outlive the renderer. Throws
    /// std::invalid_argument for an invalid camera.
    Renderer(const Scene& scene, CameraModel camera);

    const CameraModel& camera() const { return camera_; }
    const Scene& scene() const { return scene_; }

    /// Renders an 8-bit BGR image (camera().heightPx x camera().widthPx).
    /// Thread-safe: the renderer is not modified.
    cv::Mat render(const SitePose& pose, const Conditions& conditions, std::uint64_t seed) const;

    /// Geometry only: the scene under neutral overcast light, no effects.
    cv::Mat renderClean(const SitePose& pose) const;

    /// Faces in view of a pose after culling and clipping (for choosing
    /// views and for tests).
    int facesInView(const SitePose& pose) const;

private:
    const Scene& scene_;
    CameraModel camera_;
    cv::Mat groundDistanceM_;  ///< CV_32F horizontal distance of each pixel's ground hit; <0 sky
    cv::Mat rayUpness_;        ///< CV_32F elevation of each pixel's ray, radians
    cv::Mat groundInvDepth_;   ///< CV_32F 1 / camera-frame depth of the ground hit; 0 sky
    cv::Mat groundBin_;        ///< CV_16U log-spaced distance bin of the ground hit (fog table)
    cv::Mat groundTextureWeight_;  ///< CV_32F how much snow relief shows at that distance
    int horizonRow_ = 0;           ///< first row that holds any ground
};

/// FNV-1a 64-bit hash of an image's size, type and pixels (for determinism checks).
std::uint64_t imageHash(const cv::Mat& image);

/// A seed for item `index` of a stream seeded with `seed` (SplitMix64), so
/// each image's randomness is independent of the order images are made in.
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index);

}  // namespace camploc::sim
