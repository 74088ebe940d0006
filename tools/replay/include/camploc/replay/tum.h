// Trajectories in the TUM RGB-D benchmark's text format, so a replayed
// drive can be scored with the usual trajectory-evaluation tools:
//
//   # timestamp tx ty tz qx qy qz qw
//   1.100000000 12.345678 -3.210000 0.000000 0.000000 0.000000 0.382683 0.923880
//
// One pose per line: the time in seconds, the position in metres and the
// orientation as a unit quaternion (Hamilton, scalar last). Here the world
// frame is the site frame (x east, y north, z up, tz = 0) and the body's x
// axis points along the camera's yaw, so the quaternion is a rotation by the
// yaw about z.
#pragma once

#include <string>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/replay/report.h>

namespace camploc::replay {

struct TumPose {
    double timeS = 0;
    double x = 0, y = 0, z = 0;
    double qx = 0, qy = 0, qz = 0, qw = 1;
};

/// The yaw (radians, CCW about z) of a TUM orientation, from its rotation of
/// the body x axis projected onto the plane.
double tumYawRad(const TumPose& p);

/// The estimated trajectory: every recorded frame whose matched estimate has
/// a site position and heading, stamped with that frame's capture time.
std::vector<TumPose> estimatedTrajectory(const ReplayReport& report);
/// The ground truth of the same frames (the ones with an estimate), so the
/// two files pair line by line; with `allFrames` every recorded frame.
std::vector<TumPose> truthTrajectory(const ReplayReport& report, bool allFrames = false);

/// The text of a TUM file, with a comment line first naming the columns.
std::string formatTum(const std::vector<TumPose>& poses);
/// Reads TUM text ('#' comments and blank lines skipped); an error names
/// `name`:line and the field.
Result<std::vector<TumPose>> parseTum(const std::string& text, const std::string& name);

}  // namespace camploc::replay
