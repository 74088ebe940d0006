#include <cmath>

#include <Eigen/Cholesky>

#include <camploc/localizer/pose_tracker.h>

namespace camploc::localize {

namespace {

constexpr int kScale = 6, kBias = 7;

}  // namespace

PoseTracker::PoseTracker(PoseTrackerSettings settings) : s_(settings) {
    resetOdometryErrors();
}

void PoseTracker::resetOdometryErrors() {
    x_(kScale) = 1.0;
    x_(kBias) = 0.0;
    p_.row(kScale).setZero();
    p_.col(kScale).setZero();
    p_.row(kBias).setZero();
    p_.col(kBias).setZero();
    p_(kScale, kScale) = s_.speedScaleSigma * s_.speedScaleSigma;
    p_(kBias, kBias) = s_.yawRateBiasSigma * s_.yawRateBiasSigma;
}

void PoseTracker::reset() {
    // The odometry samples stay: the vehicle moved as they say, and the
    // next track starts at a fix older than some of them.
    tracking_ = false;
    rejectedRun_ = 0;
}

void PoseTracker::start(MonotonicNs captureNs, const SitePose& fix) {
    tracking_ = true;
    rejectedRun_ = 0;
    rejectedInTrack_ = 0;
    fixes_ = 1;
    odometryInTrack_ = false;
    t_ = captureNs;
    // The odometry's errors belong to the vehicle, not to the track: they
    // are kept (without their correlation to the old track's pose).
    const double scale = x_(kScale), bias = x_(kBias);
    const double scaleVar = p_(kScale, kScale), biasVar = p_(kBias, kBias);
    x_.setZero();
    x_ << fix.xEastM, fix.yNorthM, fix.yawRad, 0.0, 0.0, 0.0, scale, bias;
    p_.setZero();
    p_.topLeftCorner<3, 3>() = fix.covariance;
    // Until the second fix (or the odometry) gives the velocity, it is this prior.
    const double v2 = s_.initialSpeedSigma * s_.initialSpeedSigma;
    p_(3, 3) = v2;
    p_(4, 4) = v2;
    p_(5, 5) = s_.initialYawRateSigma * s_.initialYawRateSigma;
    p_(kScale, kScale) = scaleVar;
    p_(kBias, kBias) = biasVar;
    // Samples after the fix stay (they are newer than it); older ones go.
    while (!odometry_.empty() && odometry_.front().tNs <= captureNs) {
        odometry_.pop_front();
    }
    odometryInTrack_ = !odometry_.empty();
    rebuildHead();
}

void PoseTracker::predict(double dtS, State& x, Covariance& p) const {
    if (dtS == 0.0) {
        return;
    }
    Covariance f = Covariance::Identity();
    f.block<3, 3>(0, 3) = dtS * Eigen::Matrix3d::Identity();
    x = f * x;
    x(2) = wrapAngleRad(x(2));
    if (dtS < 0.0) {
        // Back a few milliseconds (a frame captured before the newest
        // odometry sample): the mean moves back, the covariance stays.
        p = f * p * f.transpose();
        return;
    }
    // Continuous white acceleration on each axis, integrated over dt: the
    // standard discrete noise of a constant-velocity model.
    const double q3 = dtS * dtS * dtS / 3.0, q2 = dtS * dtS / 2.0;
    Covariance q = Covariance::Zero();
    const double qa[3] = {s_.accelerationSigma * s_.accelerationSigma,
                          s_.accelerationSigma * s_.accelerationSigma,
                          s_.yawAccelerationSigma * s_.yawAccelerationSigma};
    for (int i = 0; i < 3; ++i) {
        q(i, i) = qa[i] * q3;
        q(i, i + 3) = q(i + 3, i) = qa[i] * q2;
        q(i + 3, i + 3) = qa[i] * dtS;
    }
    q(kScale, kScale) = s_.speedScaleDrift * s_.speedScaleDrift * dtS;
    q(kBias, kBias) = s_.yawRateBiasDrift * s_.yawRateBiasDrift * dtS;
    p = f * p * f.transpose() + q;
}

bool PoseTracker::applyOdometry(const Odometry& o, MonotonicNs& t, State& x, Covariance& p) const {
    predict(nsToSeconds(o.tNs - t), x, p);
    t = o.tNs;
    // Rows: wheel speed (when given), lateral speed (always: the
    // constraint holds whatever the odometry says), yaw rate (when given).
    const double c = std::cos(x(2)), sn = std::sin(x(2));
    const double along = x(3) * c + x(4) * sn, across = -x(3) * sn + x(4) * c;
    Eigen::Matrix<double, 3, kN> h = Eigen::Matrix<double, 3, kN>::Zero();
    Eigen::Vector3d innovation = Eigen::Vector3d::Zero();
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    int rows = 0;
    if (o.speedMps) {
        h(rows, 2) = x(kScale) * across;
        h(rows, 3) = x(kScale) * c;
        h(rows, 4) = x(kScale) * sn;
        h(rows, kScale) = along;
        innovation(rows) = *o.speedMps - x(kScale) * along;
        const double sigma =
            s_.odometrySpeedSigma + s_.odometrySpeedSigmaFraction * std::abs(*o.speedMps);
        r(rows) = sigma * sigma;
        ++rows;
    }
    h(rows, 2) = -along;
    h(rows, 3) = -sn;
    h(rows, 4) = c;
    innovation(rows) = -across;
    r(rows) = s_.lateralSpeedSigma * s_.lateralSpeedSigma;
    ++rows;
    if (o.yawRateRadS) {
        h(rows, 5) = 1.0;
        h(rows, kBias) = 1.0;
        innovation(rows) = *o.yawRateRadS - (x(5) + x(kBias));
        r(rows) = s_.odometryYawRateSigma * s_.odometryYawRateSigma;
        ++rows;
    }
    const Eigen::MatrixXd hr = h.topRows(rows);
    const Eigen::VectorXd nu = innovation.head(rows);
    const Eigen::MatrixXd s = hr * p * hr.transpose() + Eigen::MatrixXd(r.head(rows).asDiagonal());
    const Eigen::LDLT<Eigen::MatrixXd> sInv(s);
    // A wild value the monitor let through (or a kidnapped rover's wheels
    // spinning): the same chi-square gate as fixes, at the sample's dof.
    const double d2 = nu.dot(sInv.solve(nu));
    const double gate = rows == 3 ? s_.gateChi2 : rows == 2 ? 13.82 : 10.83;  // 99.9 %
    if (!(d2 <= gate)) {
        return false;
    }
    const Eigen::MatrixXd k = sInv.solve(hr * p).transpose();
    x += k * nu;
    x(2) = wrapAngleRad(x(2));
    Covariance ikh = Covariance::Identity();
    ikh -= k * hr;
    p = ikh * p * ikh.transpose() + k * r.head(rows).asDiagonal() * k.transpose();
    return true;
}

void PoseTracker::rebuildHead() {
    headT_ = t_;
    headX_ = x_;
    headP_ = p_;
    for (const Odometry& o : odometry_) {
        applyOdometry(o, headT_, headX_, headP_);
    }
}

void PoseTracker::addOdometry(const Odometry& sample) {
    if (!odometry_.empty() && sample.tNs <= odometry_.back().tNs) {
        return;
    }
    if (tracking_ && sample.tNs <= t_) {
        return;
    }
    odometry_.push_back(sample);
    if (!tracking_) {
        // Kept for the next track, whose first fix will be older than some.
        while (odometry_.size() > s_.maxOdometryHistory) {
            odometry_.pop_front();
        }
        return;
    }
    odometryInTrack_ = true;
    if (applyOdometry(sample, headT_, headX_, headP_)) {
        ++counts_.odometry;
    } else {
        ++counts_.odometryRejected;
    }
    if (odometry_.size() > s_.maxOdometryHistory) {
        // Fold the oldest into the last fix's state: a fix older than it can
        // no longer be applied on the samples before it.
        applyOdometry(odometry_.front(), t_, x_, p_);
        odometry_.pop_front();
    }
}

void PoseTracker::startFromTwo(MonotonicNs captureNs, const SitePose& fix) {
    // The velocity from the two fixes, whatever the speed: a car at 15 m/s
    // is as well started as a rover at 1 m/s, which one fix and a velocity
    // prior cannot do.
    const double dt = nsToSeconds(captureNs - t_);
    const Eigen::Vector3d first = x_.head<3>();
    const Eigen::Matrix3d firstCov = p_.topLeftCorner<3, 3>();
    Eigen::Vector3d d(fix.xEastM - first(0), fix.yNorthM - first(1),
                      wrapAngleRad(fix.yawRad - first(2)));
    x_.head<3>() << fix.xEastM, fix.yNorthM, fix.yawRad;
    x_.segment<3>(3) = d / dt;
    const double scaleVar = p_(kScale, kScale), biasVar = p_(kBias, kBias);
    p_.setZero();
    p_.topLeftCorner<3, 3>() = fix.covariance;
    p_.block<3, 3>(0, 3) = fix.covariance / dt;
    p_.block<3, 3>(3, 0) = fix.covariance / dt;
    p_.block<3, 3>(3, 3) = (fix.covariance + firstCov) / (dt * dt);
    p_(kScale, kScale) = scaleVar;
    p_(kBias, kBias) = biasVar;
    t_ = captureNs;
    fixes_ = 2;
    while (!odometry_.empty() && odometry_.front().tNs <= captureNs) {
        odometry_.pop_front();
    }
    rebuildHead();
}

PoseTracker::FixVerdict PoseTracker::addFix(MonotonicNs captureNs, const SitePose& stageFix) {
    SitePose fix = stageFix;
    fix.covariance *= s_.fixSigmaScale * s_.fixSigmaScale;
    if (!tracking_) {
        start(captureNs, fix);
        return FixVerdict::kStarted;
    }
    if (captureNs < t_) {
        return FixVerdict::kOutOfOrder;
    }
    // With odometry the velocity comes from it; without, from two fixes.
    if (fixes_ == 1 && !odometryInTrack_) {
        if (captureNs - t_ >= kMinVelocityBaseNs &&
            captureNs - t_ <= static_cast<MonotonicNs>(s_.maxVelocityBaseS * kNsPerSecond)) {
            startFromTwo(captureNs, fix);
            ++counts_.applied;
            return FixVerdict::kApplied;
        }
        if (captureNs - t_ > static_cast<MonotonicNs>(s_.maxVelocityBaseS * kNsPerSecond)) {
            start(captureNs, fix);  // too long ago to difference: start again here
            return FixVerdict::kStarted;
        }
    }
    // The state at the fix's capture time: from the last fix through the
    // samples before it.
    State x = x_;
    Covariance p = p_;
    MonotonicNs t = t_;
    std::size_t used = 0;
    for (; used < odometry_.size() && odometry_[used].tNs <= captureNs; ++used) {
        applyOdometry(odometry_[used], t, x, p);
    }
    predict(nsToSeconds(captureNs - t), x, p);
    Eigen::Vector3d innovation(fix.xEastM - x(0), fix.yNorthM - x(1),
                               wrapAngleRad(fix.yawRad - x(2)));
    const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + fix.covariance;
    const Eigen::LDLT<Eigen::Matrix3d> sInv(s);
    const double d2 = innovation.dot(sInv.solve(innovation));
    if (!(d2 <= s_.gateChi2)) {
        ++counts_.rejected;
        ++rejectedInTrack_;
        // The run goes on only while its fixes put the rover at the same
        // offset from the track (the track is off by that much): fixes
        // scattered around it are stage 2's errors, not the track's.
        const Eigen::Vector2d offset = innovation.head<2>();
        const Eigen::Matrix2d offsetCov = s.topLeftCorner<2, 2>();
        if (rejectedRun_ > 0) {
            const Eigen::Vector2d d = offset - rejectedOffset_;
            const Eigen::Matrix2d c = offsetCov + rejectedOffsetCov_;
            if (!(d.dot(c.ldlt().solve(d)) <= s_.rejectedAgreeChi2)) {
                rejectedRun_ = 0;
            }
        }
        rejectedOffset_ = offset;
        rejectedOffsetCov_ = offsetCov;
        if (++rejectedRun_ >= s_.rejectionsToRestart) {
            ++counts_.restarts;
            start(captureNs, fix);
            return FixVerdict::kRestarted;
        }
        return FixVerdict::kRejected;
    }
    // K = P H' S^-1 with H = [I3 0].
    const Eigen::Matrix<double, kN, 3> k = sInv.solve(p.topRows<3>()).transpose();
    x += k * innovation;
    x(2) = wrapAngleRad(x(2));
    // Joseph form: stays symmetric and positive under rounding.
    Covariance ikh = Covariance::Identity();
    ikh.leftCols<3>() -= k;
    p = ikh * p * ikh.transpose() + k * fix.covariance * k.transpose();
    x_ = x;
    p_ = p;
    t_ = captureNs;
    fixes_ = std::max(fixes_, 2);
    odometry_.erase(odometry_.begin(), odometry_.begin() + static_cast<std::ptrdiff_t>(used));
    rebuildHead();
    rejectedRun_ = 0;
    ++counts_.applied;
    return FixVerdict::kApplied;
}

std::optional<SitePose> PoseTracker::poseAt(MonotonicNs atNs) {
    if (!tracking_) {
        return std::nullopt;
    }
    State x = headX_;
    Covariance p = headP_;
    predict(nsToSeconds(atNs - headT_), x, p);
    SitePose pose;
    pose.xEastM = x(0);
    pose.yNorthM = x(1);
    pose.yawRad = x(2);
    pose.covariance = p.topLeftCorner<3, 3>();
    if (pose.positionSigmaM() > s_.maxPositionSigmaM) {
        tracking_ = false;
        ++counts_.dropped;
        return std::nullopt;
    }
    return pose;
}

}  // namespace camploc::localize
