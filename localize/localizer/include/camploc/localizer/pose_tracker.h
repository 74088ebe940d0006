// The pose between stage-2 fixes: a Kalman filter on the rover's planar pose.
//
// The state is (x, y, yaw) in the site frame, their rates (vx, vy, yaw
// rate), and the drive system's odometry errors: the scale of its wheel
// speed and the bias of its yaw rate. A constant-velocity model with white
// acceleration noise moves it; a track starts at one fix and takes its
// velocity from the second (camera only) or from the odometry. Stage-2
// continuous poses correct it at their frame's capture time; a fix whose
// innovation is beyond the Mahalanobis gate is rejected, and a run of
// rejected fixes means the rover is not where the track says (a
// kidnapping): the track restarts at the latest fix. Past a position sigma
// bound the track is dropped, so a pose is only ever published with a sigma
// that says how good it is.
//
// Odometry (wheel speed and yaw rate, 50 Hz from CAN) updates the velocity
// through the measurement model speed = scale * (velocity along the
// heading), 0 = velocity across it (a tracked rover does not crab; slip is
// its noise), yaw rate = rate + bias: an extended Kalman filter, since that
// model is not linear in the state. Samples come newer than the fixes (a
// fix is of a frame captured before stage 2 ran on it), so the samples since
// the last fix are kept: a fix is applied at its capture time on the state
// re-propagated through the samples before it, and the ones after it are
// applied again. Without odometry it is the plain linear filter.
// Yaw differences are wrapped to (-pi, pi]. Fixes must come in capture
// order (the daemon's stage 2 returns them so); an older one is refused.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include <camploc/core/pose.h>
#include <camploc/core/time.h>

namespace camploc::localize {

struct PoseTrackerSettings {
    /// White acceleration noise of the motion model, m/s^2 (1 sigma): how
    /// fast the rover may change its velocity between fixes.
    double accelerationSigma = 0.5;
    /// White yaw acceleration noise, rad/s^2 (1 sigma).
    double yawAccelerationSigma = 0.5;
    /// The track is dropped when its position sigma passes this, m.
    double maxPositionSigmaM = 3.0;
    /// Squared Mahalanobis distance beyond which a fix is rejected (3 degrees
    /// of freedom: 16.27 is the chi-square 99.9 % quantile).
    double gateChi2 = 16.27;
    /// Consecutive rejected fixes that restart the track at the latest one.
    /// They must agree among themselves: each one's offset from the track
    /// within the gate (2 degrees of freedom, position) of the one
    /// before's, or the run starts again at it (stage 2 wrong in two ways
    /// is no evidence that the track is wrong).
    int rejectionsToRestart = 3;
    /// That gate: chi-square 99.9 % for 2 degrees of freedom.
    double rejectedAgreeChi2 = 13.82;
    /// The second fix of a track sets its velocity (the difference of the
    /// two) when it is at most this long after the first, s; later, the
    /// track starts again at it.
    double maxVelocityBaseS = 2.0;
    /// Velocity sigma of a track started from one fix, m/s.
    double initialSpeedSigma = 1.5;
    /// Yaw-rate sigma of a track started from one fix, rad/s.
    double initialYawRateSigma = 0.5;
    /// Odometry: white noise of one wheel-speed sample, m/s (1 sigma), plus
    /// this fraction of the speed.
    double odometrySpeedSigma = 0.4;
    double odometrySpeedSigmaFraction = 0.02;
    /// Velocity across the heading (slip), m/s (1 sigma).
    double lateralSpeedSigma = 0.1;
    /// White noise of one yaw-rate sample, rad/s (1 sigma).
    double odometryYawRateSigma = 0.05;
    /// Prior of the wheel-speed scale error (1 sigma, around 1) and of the
    /// yaw-rate bias (rad/s), and how fast each may drift (per sqrt(s)).
    double speedScaleSigma = 0.05;
    double yawRateBiasSigma = 0.02;
    double speedScaleDrift = 0.002;
    double yawRateBiasDrift = 0.0005;
    /// Odometry samples kept after the last fix, at most: older ones are
    /// folded into the state (a fix older than them can no longer use them).
    std::size_t maxOdometryHistory = 3000;
    /// Each fix's sigma is multiplied by this (its covariance by the square)
    /// before it goes in: stage 2's covariances come from the reprojection
    /// residuals of one frame's inliers and are optimistic, so the tracked
    /// pose's sigma would be too. 1 takes them as they are.
    double fixSigmaScale = 2.0;
};

class PoseTracker {
public:
    enum class FixVerdict : std::uint8_t {
        kStarted,     ///< no track before (or it was dropped): started here
        kApplied,     ///< within the gate: the track corrected
        kRejected,    ///< beyond the gate: ignored
        kRestarted,   ///< the last of a run of rejected fixes: the track restarted here
        kOutOfOrder,  ///< older than the track's time: ignored
    };

    struct Counts {
        std::uint64_t applied = 0;
        std::uint64_t rejected = 0;
        std::uint64_t restarts = 0;          ///< after a run of rejected fixes
        std::uint64_t dropped = 0;           ///< the sigma bound was passed
        std::uint64_t odometry = 0;          ///< odometry samples applied
        std::uint64_t odometryRejected = 0;  ///< beyond the gate
    };

    /// One odometry sample: either value may be missing (that message is
    /// stale, or not configured).
    struct Odometry {
        MonotonicNs tNs = 0;
        std::optional<double> speedMps;     ///< forward wheel speed
        std::optional<double> yawRateRadS;  ///< counter-clockwise positive
    };

    explicit PoseTracker(PoseTrackerSettings settings = {});

    /// A stage-2 pose (with its covariance, widened by fixSigmaScale) of the
    /// frame captured at `captureNs`.
    FixVerdict addFix(MonotonicNs captureNs, const SitePose& fix);
    /// An odometry sample. Without a track it is kept for the next one;
    /// one older than the last fix or the last sample is ignored.
    void addOdometry(const Odometry& sample);
    /// The odometry's error as the filter has it: wheel-speed scale, yaw-rate bias.
    double speedScale() const { return x_(6); }
    double yawRateBiasRadS() const { return x_(7); }
    /// The tracked pose at `atNs` (predicted from the last fix), or nullopt
    /// when there is no track or its position sigma at `atNs` is past the
    /// bound (the track is then dropped).
    std::optional<SitePose> poseAt(MonotonicNs atNs);
    bool tracking() const { return tracking_; }
    /// Capture time of the last fix applied (or started from).
    MonotonicNs lastFixNs() const { return t_; }
    /// Fixes the gate rejected since this track started.
    int rejectedInTrack() const { return rejectedInTrack_; }
    void reset();
    const Counts& counts() const { return counts_; }

private:
    static constexpr int kN = 8;  ///< x, y, yaw, vx, vy, yaw rate, speed scale, yaw-rate bias
    using State = Eigen::Matrix<double, kN, 1>;
    using Covariance = Eigen::Matrix<double, kN, kN>;

    /// Two fixes closer than this are one for the velocity (0.5 ms).
    static constexpr MonotonicNs kMinVelocityBaseNs = 500'000;

    void start(MonotonicNs captureNs, const SitePose& fix);
    void startFromTwo(MonotonicNs captureNs, const SitePose& fix);
    void predict(double dtS, State& x, Covariance& p) const;
    /// Predict to the sample's time and apply it; false when gated out.
    bool applyOdometry(const Odometry& o, MonotonicNs& t, State& x, Covariance& p) const;
    /// The state at the newest sample (head_), from the last fix's through
    /// the kept samples.
    void rebuildHead();
    void resetOdometryErrors();

    PoseTrackerSettings s_;
    bool tracking_ = false;
    MonotonicNs t_ = 0;
    State x_ = State::Zero();
    Covariance p_ = Covariance::Zero();
    /// Samples after the last fix, oldest first, and the state at the
    /// newest of them.
    std::deque<Odometry> odometry_;
    MonotonicNs headT_ = 0;
    State headX_ = State::Zero();
    Covariance headP_ = Covariance::Zero();
    bool odometryInTrack_ = false;  ///< a sample was applied since the track started
    int rejectedRun_ = 0;
    /// The last rejected fix's offset from the track (fix minus predicted
    /// position) and that offset's covariance, for the run's agreement.
    Eigen::Vector2d rejectedOffset_ = Eigen::Vector2d::Zero();
    Eigen::Matrix2d rejectedOffsetCov_ = Eigen::Matrix2d::Identity();
    int rejectedInTrack_ = 0;
    int fixes_ = 0;  ///< in this track, counted up to 2
    Counts counts_;
};

}  // namespace camploc::localize
