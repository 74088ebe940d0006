// Simulated drives: a route through the camp's places (like Table 4.4 of the
// dissertation) sampled at a frame rate into a trajectory, rendered and
// written as a recording (hal::RecordingWriter) with the ground-truth pose,
// place and conditions of every frame.
//
// The rover turns on the spot towards the next place at turnRateDegPerS,
// drives there in a straight line at speedMps, and waits dwellS. A stop
// written "*name" is a kidnapping: the rover is teleported there. Frames in
// whiteout windows get the whiteout conditions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/core/time.h>
#include <camploc/sim/conditions.h>
#include <camploc/sim/renderer.h>
#include <camploc/sim/survey.h>

namespace camploc::sim {

/// How the simulated rover moves between the route's places.
enum class DriveMotion : std::uint8_t {
    /// Straight legs at constant speed, turns on the spot (the default: every
    /// figure measured before the rover motion existed used it).
    kLegs,
    /// As a tracked rover drives: accelerates from and brakes to each stop,
    /// turns while driving (arcs) when the new heading is within
    /// DriveOptions::arcMaxDeg, on the spot beyond it, and slows in turns.
    kRover,
};

struct DriveOptions {
    std::vector<std::string> route;  ///< place names, '*' prefix = teleport there
    double rateHz = 10.0;
    double speedMps = 1.5;
    double turnRateDegPerS = 30.0;  ///< the largest yaw rate (on the spot, in arcs)
    double dwellS = 1.0;
    DriveMotion motion = DriveMotion::kLegs;
    double accelerationMps2 = 0.5;  ///< rover motion: speeding up and braking
    double arcMaxDeg = 60.0;        ///< rover motion: larger heading changes start on the spot
    double exposureS = 1.0 / 60.0;  ///< turning smears the image by yaw rate x exposure
    std::vector<std::pair<double, double>> whiteoutS;  ///< [start, end) windows, seconds
    Conditions conditions;                             ///< the weather of the whole drive
    Conditions whiteout = [] {
        Conditions c;
        c.fogPerM = 0.15;
        c.streaks = 120;
        c.contrast = 0.2;
        return c;
    }();
    std::uint64_t seed = 1;
    MonotonicNs startNs = 1'000'000'000;
    std::string imageCodec = "png";
};

struct DriveFrame {
    MonotonicNs captureNs = 0;
    SitePose pose;
    int placeId = -1;
    Conditions conditions;
    bool teleported = false;  ///< first frame after a kidnapping
};

/// Samples the route. Errors name an unknown place or a bad option.
/// `camera` sets how much turning smears the image.
Result<std::vector<DriveFrame>> planDrive(const Scene& scene, const CameraModel& camera,
                                          const DriveOptions& options);

/// Renders the frames and writes the recording into `folder` (which must
/// not exist or be empty).
Status writeDrive(const Renderer& renderer, const std::vector<DriveFrame>& frames,
                  const DriveOptions& options, const std::filesystem::path& folder,
                  const ProgressFn& progress = {});

/// The drive system's odometry as a tracked rover's CAN bus carries it:
/// J1939 CCVS1 (wheel-based speed) and VDC2 (yaw rate), each at rateHz, with
/// the errors of tracks on snow and of a yaw-rate sensor, and faults on
/// request. Times are seconds from the drive's start.
struct OdometryOptions {
    double rateHz = 50.0;
    /// The tracks turn faster than the rover goes (slip on snow): the wheel
    /// speed is the true speed times this.
    double speedScale = 1.03;
    double speedNoiseMps = 0.02;        ///< white, 1 sigma
    double slipWhileTurningMps = 0.05;  ///< extra speed noise while turning
    double yawRateBiasRadS = 0.005;
    double yawRateNoiseRadS = 0.003;                  ///< white, 1 sigma
    std::vector<std::pair<double, double>> dropoutS;  ///< [start, end): no messages
    std::vector<std::pair<double, double>> freezeS;   ///< [start, end): yaw rate frozen
    std::vector<double> wildSpeedS;                   ///< one 60 m/s wheel speed at each
    std::uint8_t speedSource = 0x00;                  ///< CCVS1's source address
    std::uint8_t yawRateSource = 0x0B;                ///< VDC2's source address
    std::uint64_t seed = 1;
};

/// The file a drive's odometry goes to in its recording folder.
inline constexpr const char* kOdometryLogName = "odometry.log";

/// Writes the drive's odometry as a candump log (`interface` on each line,
/// time stamps on the recording's timeline). The motion between two frames
/// is the frames' difference spread evenly over the interval; a kidnapping
/// moves the rover without its tracks turning (no motion in the odometry).
Status writeOdometryLog(const std::vector<DriveFrame>& frames, const OdometryOptions& options,
                        const std::filesystem::path& file, std::string_view interface = "can0");

}  // namespace camploc::sim
