// The pose tracker (PoseTracker: the Kalman filter between stage-2 fixes)
// and TrackedPose (the Localizer's last step: the tracked pose, the place
// holding it, stage 1 as the consistency check), on hand-made fixes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/localizer/localizer.h>
#include <camploc/localizer/pose_tracker.h>
#include <camploc/site/site.h>

namespace camploc::localize {
namespace {

constexpr MonotonicNs kFixPeriodNs = 200 * kNsPerMillisecond;

SitePose fixAt(double x, double y, double yaw, double sigmaM = 0.1, double sigmaRad = 0.02) {
    SitePose p;
    p.xEastM = x;
    p.yNorthM = y;
    p.yawRad = yaw;
    p.covariance.diagonal() << sigmaM * sigmaM, sigmaM * sigmaM, sigmaRad * sigmaRad;
    return p;
}

// A rover driving east at 1 m/s with fixes every 0.2 s (0.1 m noise): one
// second after the last fix the tracker puts it where it went on, where
// the last fix is 1 m behind; its sigma grows with the time since the fix,
// and past the bound the track is dropped rather than published.
TEST(PoseTracker, PredictsAlongTheVelocityAndDropsTheTrackPastItsSigmaBound) {
    PoseTrackerSettings s;
    PoseTracker tracker(s);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.1);
    MonotonicNs t = kNsPerSecond;
    for (int i = 0; i < 20; ++i, t += kFixPeriodNs) {
        const double x = nsToSeconds(t - kNsPerSecond);  // 1 m/s from x = 0
        const PoseTracker::FixVerdict v = tracker.addFix(t, fixAt(x + noise(rng), noise(rng), 0.0));
        EXPECT_EQ(v, i == 0 ? PoseTracker::FixVerdict::kStarted : PoseTracker::FixVerdict::kApplied)
            << "fix " << i;
    }
    const MonotonicNs last = t - kFixPeriodNs;
    const double lastX = nsToSeconds(last - kNsPerSecond);
    std::optional<SitePose> ahead = tracker.poseAt(last + kNsPerSecond);
    ASSERT_TRUE(ahead.has_value()) << "1 s after the last fix the track is within its bound";
    constexpr double kToleranceM = 0.25;  // holding the last fix is 1 m off
    EXPECT_NEAR(ahead->xEastM, lastX + 1.0, kToleranceM) << "x one second on, at 1 m/s";
    EXPECT_NEAR(ahead->yNorthM, 0.0, kToleranceM);
    double previousSigma = 0.0;
    for (int k = 0; k <= 10; ++k) {
        std::optional<SitePose> p = tracker.poseAt(last + k * 100 * kNsPerMillisecond);
        ASSERT_TRUE(p.has_value()) << k * 100 << " ms after the last fix";
        EXPECT_GT(p->positionSigmaM(), previousSigma)
            << "sigma grows with the time since the fix (" << k * 100 << " ms)";
        previousSigma = p->positionSigmaM();
    }
    EXPECT_FALSE(tracker.poseAt(last + 30 * kNsPerSecond).has_value())
        << "30 s without a fix: sigma past " << s.maxPositionSigmaM << " m, no pose";
    EXPECT_FALSE(tracker.tracking()) << "the track is dropped";
    EXPECT_EQ(tracker.counts().dropped, 1u);
    EXPECT_EQ(tracker.addFix(last + 31 * kNsPerSecond, fixAt(50.0, 0.0, 0.0)),
              PoseTracker::FixVerdict::kStarted)
        << "the next fix starts a new track";
}

// Each fix goes in with its sigma times fixSigmaScale: a track started from
// one fix of 0.1 m has 0.2 m at the default scale 2, 0.1 m at scale 1, and
// a fix the gate would take at its own sigma can be beyond it widened less.
TEST(PoseTracker, FixSigmaScaleWidensEveryFixsSigma) {
    for (const double scale : {1.0, 2.0, 3.0}) {
        PoseTrackerSettings s;
        s.fixSigmaScale = scale;
        PoseTracker tracker(s);
        tracker.addFix(kNsPerSecond, fixAt(0.0, 0.0, 0.0, 0.1, 0.02));
        const std::optional<SitePose> p = tracker.poseAt(kNsPerSecond);
        ASSERT_TRUE(p.has_value());
        EXPECT_NEAR(p->positionSigmaM(), 0.1 * scale, 1e-9) << "scale " << scale;
        EXPECT_NEAR(p->yawSigmaRad(), 0.02 * scale, 1e-9) << "scale " << scale;
    }
    EXPECT_DOUBLE_EQ(PoseTrackerSettings{}.fixSigmaScale, 2.0) << "the default doubles them";
    // A fix 1 m off 0.2 s after ten standing still (0.1 m sigma each):
    // beyond the gate at scale 1, within it at scale 3.
    for (const double scale : {1.0, 3.0}) {
        PoseTrackerSettings s;
        s.fixSigmaScale = scale;
        s.initialSpeedSigma = 0.1;
        PoseTracker tracker(s);
        MonotonicNs t = kNsPerSecond;
        for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
            tracker.addFix(t, fixAt(0.0, 0.0, 0.0));
        }
        EXPECT_EQ(tracker.addFix(t, fixAt(1.0, 0.0, 0.0)), scale == 1.0
                                                               ? PoseTracker::FixVerdict::kRejected
                                                               : PoseTracker::FixVerdict::kApplied)
            << "scale " << scale;
    }
}

// A fix 5 m off the track is rejected by the gate and leaves the track as
// it was; three in a row (the rover is elsewhere) restart it at the last.
// A fix older than the track is refused.
TEST(PoseTracker, GatesOutliersRestartsAfterARunOfThemAndRefusesOldFixes) {
    PoseTracker tracker;
    MonotonicNs t = kNsPerSecond;
    for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
        tracker.addFix(t, fixAt(0.0, 0.0, 0.0));
    }
    EXPECT_EQ(tracker.addFix(t, fixAt(5.0, 0.0, 0.0)), PoseTracker::FixVerdict::kRejected);
    std::optional<SitePose> p = tracker.poseAt(t);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->xEastM, 0.0, 0.05) << "a rejected fix does not move the track";
    EXPECT_EQ(tracker.addFix(t - kNsPerSecond, fixAt(0.0, 0.0, 0.0)),
              PoseTracker::FixVerdict::kOutOfOrder);
    EXPECT_EQ(tracker.addFix(t + kFixPeriodNs, fixAt(5.0, 0.0, 0.0)),
              PoseTracker::FixVerdict::kRejected);
    EXPECT_EQ(tracker.addFix(t + 2 * kFixPeriodNs, fixAt(5.0, 0.1, 0.0)),
              PoseTracker::FixVerdict::kRestarted);
    p = tracker.poseAt(t + 2 * kFixPeriodNs);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->xEastM, 5.0, 1e-9) << "restarted at the last fix";
    EXPECT_NEAR(p->yNorthM, 0.1, 1e-9);
    EXPECT_EQ(tracker.counts().rejected, 3u);
    EXPECT_EQ(tracker.counts().restarts, 1u);
}

// Fixes beyond the gate restart the track only when they agree among
// themselves on where the rover is: stage 2 wrong in different ways (one
// fix 5 m east, the next 5 m west) is no evidence that the track is wrong,
// three in a row 5 m east are.
TEST(PoseTracker, ARunOfRejectedFixesRestartsTheTrackOnlyWhenTheyAgree) {
    PoseTracker tracker;
    MonotonicNs t = kNsPerSecond;
    for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
        tracker.addFix(t, fixAt(0.0, 0.0, 0.0));
    }
    const std::vector<double> scattered{5.0, -5.0, 5.0, -5.0, 5.0, -5.0};
    for (std::size_t i = 0; i < scattered.size(); ++i, t += kFixPeriodNs) {
        EXPECT_EQ(tracker.addFix(t, fixAt(scattered[i], 0.0, 0.0)),
                  PoseTracker::FixVerdict::kRejected)
            << "fix " << i << " at x " << scattered[i]
            << ": rejected, and no run of agreeing ones to restart on";
    }
    std::optional<SitePose> p = tracker.poseAt(t);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->xEastM, 0.0, 0.1) << "the track holds through scattered outliers";
    EXPECT_EQ(tracker.counts().restarts, 0u);
    // -5 (the last above), then -5 and -5.1: the third agreeing one restarts.
    EXPECT_EQ(tracker.addFix(t, fixAt(-5.0, 0.0, 0.0)), PoseTracker::FixVerdict::kRejected);
    t += kFixPeriodNs;
    EXPECT_EQ(tracker.addFix(t, fixAt(-5.1, 0.0, 0.0)), PoseTracker::FixVerdict::kRestarted)
        << "three in a row put the rover 5 m west of the track";
    EXPECT_EQ(tracker.counts().restarts, 1u);
}

// Heading due west, the fixes' yaw jitters across +-pi (3.13, -3.13: 0.02
// rad apart, not 6.26): the yaw difference is wrapped, so every fix is
// applied and the estimate stays at pi.
TEST(PoseTracker, YawIsWrappedAcrossPi) {
    PoseTracker tracker;
    MonotonicNs t = kNsPerSecond;
    for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
        const double yaw = wrapAngleRad(std::numbers::pi + (i % 2 == 0 ? -0.01 : 0.01));
        EXPECT_EQ(tracker.addFix(t, fixAt(0.0, 0.0, yaw)),
                  i == 0 ? PoseTracker::FixVerdict::kStarted : PoseTracker::FixVerdict::kApplied)
            << "fix " << i << " at yaw " << yaw;
    }
    std::optional<SitePose> p = tracker.poseAt(t - kFixPeriodNs);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(wrapAngleRad(p->yawRad - std::numbers::pi), 0.0, 0.02) << "yaw " << p->yawRad;
}

// The published sigma means what it says: over 300 drives with fixes as
// noisy as their covariance and a speed that changes as the model allows,
// the error half a second after the last fix is within 3 sigma on at least
// 97 % of them (a Gaussian gives 98.9 % for a 2-D error against its mean
// per-axis sigma).
TEST(PoseTracker, ThreeSigmaCoversThePredictedError) {
    std::mt19937 rng(11);
    std::normal_distribution<double> unit(0.0, 1.0);
    int within = 0;
    constexpr int kDrives = 300;
    for (int d = 0; d < kDrives; ++d) {
        PoseTracker tracker;
        double x = 0.0, v = 1.0;
        MonotonicNs t = kNsPerSecond;
        for (int i = 0; i < 15; ++i, t += kFixPeriodNs) {
            tracker.addFix(t, fixAt(x + 0.1 * unit(rng), 0.1 * unit(rng), 0.02 * unit(rng)));
            v += 0.3 * std::sqrt(0.2) * unit(rng);
            x += 0.2 * v;
        }
        const MonotonicNs last = t - kFixPeriodNs;
        x -= 0.2 * v;  // x at the last fix
        const double xAhead = x + 0.5 * v;
        std::optional<SitePose> p = tracker.poseAt(last + kNsPerSecond / 2);
        ASSERT_TRUE(p.has_value());
        const double err = std::hypot(p->xEastM - xAhead, p->yNorthM);
        within += err <= 3.0 * p->positionSigmaM() ? 1 : 0;
    }
    EXPECT_GE(within, 0.97 * kDrives) << within << " of " << kDrives << " within 3 sigma";
}

/// A tracked rover's drive, 50 Hz: 1 m/s with an arc, a turn on the
/// spot, a stop and a start again; its true pose at each step.
struct DriveStep {
    MonotonicNs t = 0;
    double x = 0.0, y = 0.0, yaw = 0.0, speed = 0.0, yawRate = 0.0;
};
std::vector<DriveStep> roverDrive(double seconds) {
    std::vector<DriveStep> d;
    DriveStep s;
    s.t = kNsPerSecond;
    constexpr double kDt = 0.02;
    for (int i = 0; i * kDt < seconds; ++i) {
        const double t = i * kDt;
        const double phase = std::fmod(t, 24.0);
        // 0-8 s straight at 1 m/s, 8-14 s an arc (0.15 rad/s), 14-16 s a
        // turn on the spot (0.5 rad/s), 16-18 s stopped, 18-20 s speeding
        // up, 20-24 s straight.
        s.speed = phase < 14.0   ? 1.0
                  : phase < 18.0 ? 0.0
                  : phase < 20.0 ? 0.5 * (phase - 18.0)
                                 : 1.0;
        s.yawRate = phase >= 8.0 && phase < 14.0 ? 0.15 : phase >= 14.0 && phase < 16.0 ? 0.5 : 0.0;
        d.push_back(s);
        s.x += s.speed * std::cos(s.yaw) * kDt;
        s.y += s.speed * std::sin(s.yaw) * kDt;
        s.yaw = wrapAngleRad(s.yaw + s.yawRate * kDt);
        s.t += static_cast<MonotonicNs>(kDt * kNsPerSecond);
    }
    return d;
}

struct GapRun {
    int posedInGap = 0, stepsInGap = 0, within3 = 0;
    double endErrorM = 0.0, maxErrorM = 0.0, scale = 1.0;
};

/// Fixes at 5 Hz (0.05 m, 0.01 rad noise; each 100 ms late: the odometry
/// up to its arrival is in first) except in [gapFromS, gapToS); odometry at
/// 50 Hz reading 3 % fast with a 0.005 rad/s yaw-rate bias and white noise,
/// when `odometry`.
GapRun runGap(bool odometry, unsigned seed, double gapFromS, double gapToS) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> unit(0.0, 1.0);
    PoseTracker tracker;
    const std::vector<DriveStep> drive = roverDrive(gapToS + 2.0);
    GapRun r;
    for (std::size_t i = 0; i < drive.size(); ++i) {
        const DriveStep& now = drive[i];
        const double tS = nsToSeconds(now.t - drive[0].t);
        if (odometry) {
            PoseTracker::Odometry o;
            o.tNs = now.t;
            o.speedMps = 1.03 * now.speed + 0.02 * unit(rng);
            o.yawRateRadS = now.yawRate + 0.005 + 0.005 * unit(rng);
            tracker.addOdometry(o);
        }
        // The fix of the frame captured 100 ms (5 steps) ago arrives now.
        if (i >= 5 && (i - 5) % 10 == 0) {
            const DriveStep& seen = drive[i - 5];
            const double seenS = nsToSeconds(seen.t - drive[0].t);
            if (seenS < gapFromS || seenS >= gapToS) {
                tracker.addFix(seen.t, fixAt(seen.x + 0.05 * unit(rng), seen.y + 0.05 * unit(rng),
                                             seen.yaw + 0.01 * unit(rng), 0.05, 0.01));
            }
        }
        if (tS >= gapFromS + 0.1 && tS < gapToS && i % 5 == 0) {
            ++r.stepsInGap;
            if (const std::optional<SitePose> p = tracker.poseAt(now.t)) {
                ++r.posedInGap;
                const double err = std::hypot(p->xEastM - now.x, p->yNorthM - now.y);
                r.within3 += err <= 3.0 * p->positionSigmaM() ? 1 : 0;
                r.maxErrorM = std::max(r.maxErrorM, err);
                r.endErrorM = err;
            }
        }
    }
    r.scale = tracker.speedScale();
    return r;
}

// A 10 s whiteout after 12 s of fixes, through the arc and the turn on the
// spot: with odometry (3 % scale error, yaw-rate bias, both learned from the
// fixes before) the track goes on through it and its 3 sigma holds; camera
// only, the constant-velocity model passes its sigma bound within a few
// seconds, and where it still publishes it is metres off in the turn.
TEST(PoseTracker, OdometryCarriesTheTrackThroughATenSecondGapAndHoldsItsSigma) {
    constexpr int kDrives = 60;
    int posed = 0, steps = 0, within3 = 0, cameraPosed = 0;
    std::vector<double> endErr, maxErr, scales;
    for (int d = 0; d < kDrives; ++d) {
        const GapRun o = runGap(true, 100u + static_cast<unsigned>(d), 12.0, 22.0);
        const GapRun c = runGap(false, 100u + static_cast<unsigned>(d), 12.0, 22.0);
        posed += o.posedInGap;
        steps += o.stepsInGap;
        within3 += o.within3;
        cameraPosed += c.posedInGap;
        endErr.push_back(o.endErrorM);
        maxErr.push_back(o.maxErrorM);
        scales.push_back(o.scale);
    }
    std::sort(endErr.begin(), endErr.end());
    std::sort(maxErr.begin(), maxErr.end());
    std::sort(scales.begin(), scales.end());
    const double endP50 = endErr[kDrives / 2], maxP90 = maxErr[kDrives * 9 / 10];
    const double scaleP50 = scales[kDrives / 2];
    std::printf(
        "10 s gap: with odometry a pose on %d of %d steps, %.1f %% within 3 sigma, error at the "
        "end p50 %.3f m, max p90 %.3f m, speed scale p50 %.4f; camera only a pose on %d\n",
        posed, steps, 100.0 * within3 / std::max(1, posed), endP50, maxP90, scaleP50, cameraPosed);
    // Measured (25 December, 60 drives): a pose on 5940 of 5940 steps, 98.4 %
    // within 3 sigma, error at the end p50 0.21 m, largest error p90 0.26 m,
    // scale 1.0385; camera only a pose on 2520 of them (1440 with the sigma
    // bound at 1.5 m).
    EXPECT_EQ(posed, steps) << "with odometry a pose on every step of the gap";
    EXPECT_GE(within3, 0.95 * posed) << "3 sigma covers the error through the gap";
    EXPECT_LE(endP50, 0.35) << "median error after 10 s without a fix, metres";
    EXPECT_LE(maxP90, 0.45) << "90th percentile of the largest error in the gap, metres";
    EXPECT_LT(cameraPosed, steps / 2) << "camera only cannot bridge the gap within its bound";
    EXPECT_NEAR(scaleP50, 1.03, 0.02) << "the wheel speed's 3 % scale error is learned";
}

// With odometry newer than a fix (stage 2 ran on a frame captured before
// the latest samples), the fix is applied at its capture time, not refused,
// and the pose at the newest sample carries the correction forward.
TEST(PoseTracker, ALateFixIsAppliedAtItsCaptureTimeUnderNewerOdometry) {
    PoseTracker tracker;
    MonotonicNs t = kNsPerSecond;
    tracker.addFix(t, fixAt(0.0, 0.0, 0.0, 0.05, 0.01));
    for (int i = 1; i <= 50; ++i) {  // 1 s at 1 m/s east
        tracker.addOdometry({t + i * 20 * kNsPerMillisecond, 1.0, 0.0});
    }
    const MonotonicNs last = t + kNsPerSecond;
    // The frame of 0.5 s says the rover was 0.3 m north of where the track has it.
    EXPECT_EQ(tracker.addFix(t + kNsPerSecond / 2, fixAt(0.5, 0.3, 0.0, 0.05, 0.01)),
              PoseTracker::FixVerdict::kApplied);
    const std::optional<SitePose> p = tracker.poseAt(last);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->xEastM, 1.0, 0.1) << "1 s at 1 m/s";
    EXPECT_GT(p->yNorthM, 0.15) << "the late fix's correction carried to the newest sample";
    EXPECT_EQ(tracker.counts().odometry, 50u);
}

/// Three places side by side along x: west [0, 10], middle [10, 20] (its
/// edges touch both), and far [100, 110] (next to nobody), y in [0, 10].
SiteMap threePlaces() {
    std::vector<Place> places(3);
    const double x0[3] = {0.0, 10.0, 100.0};
    const char* names[3] = {"west", "middle", "far"};
    for (int i = 0; i < 3; ++i) {
        places[i].id = i + 1;
        places[i].name = names[i];
        places[i].extentM = {
            {x0[i], 0.0}, {x0[i] + 10.0, 0.0}, {x0[i] + 10.0, 10.0}, {x0[i], 10.0}};
    }
    SiteMap map;
    map.site = std::make_unique<SiteDescription>("three", GeodeticOrigin{-75.1, 123.3, 3200.0},
                                                 places, std::vector<std::pair<int, int>>{{1, 2}});
    map.geodesy = std::make_unique<SiteGeodesy>(map.site->origin());
    return map;
}

PoseEstimate continuousAt(MonotonicNs t, double x, double y) {
    PoseEstimate e;
    e.pose = fixAt(x, y, 0.0);
    e.origin = PoseOrigin::kContinuous;
    e.captureNs = t;
    return e;
}

PlaceBelief belief(int bestIndex, double confidence) {
    PlaceBelief b;
    b.bestIndex = bestIndex;
    b.confidence = confidence;
    return b;
}

// The place is the one holding the tracked position: it changes at the
// shared edge only once the position is past the hysteresis, and between
// fixes the tracked pose (origin kTracked, predicted to the frame) is
// published.
TEST(TrackedPose, ThePlaceHoldsTheTrackedPositionWithHysteresis) {
    const SiteMap map = threePlaces();
    TrackedPose::Options s;
    s.on = true;
    s.placeHysteresisM = 0.5;
    TrackedPose tracked(s);
    std::vector<int> places;
    MonotonicNs t = kNsPerSecond;
    // 0.2 m a frame east from x = 9, across the west/middle edge at x = 10.
    for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
        const double x = 9.0 + 0.2 * i;
        std::optional<PoseEstimate> p =
            tracked.step(map, t, belief(0, 1.0), continuousAt(t, x, 5.0));
        ASSERT_TRUE(p.has_value()) << "frame " << i;
        EXPECT_EQ(p->origin, PoseOrigin::kContinuous) << "a fix of this frame, frame " << i;
        places.push_back(tracked.place() ? static_cast<int>(*tracked.place()) : -1);
    }
    // x 9.0 .. 10.4 stays west (10.4 is 0.4 m past its edge), 10.6 and on middle.
    const std::vector<int> want{0, 0, 0, 0, 0, 0, 0, 0, 1, 1};
    EXPECT_EQ(places, want) << "the place changes 0.5 m past the shared edge";
    std::optional<PoseEstimate> between = tracked.step(map, t, belief(1, 1.0), std::nullopt);
    ASSERT_TRUE(between.has_value()) << "a frame without a fix still gets the tracked pose";
    EXPECT_EQ(between->origin, PoseOrigin::kTracked);
    EXPECT_EQ(between->captureNs, t) << "predicted to the frame's capture time";
    EXPECT_GT(between->pose.xEastM, 9.0 + 0.2 * 9) << "moved on east since the last fix";
}

// Stage 1 confident of a place away from the track (next to nobody the
// track is in, beyond the kidnapping distance) makes that place the
// challenger: stage 2 runs there on every other frame. Stage 1 alone does
// not end the track (near edges it names a wrong place for many frames); a
// fix that confirms the track forgives it; stage 2 verifying a view of the
// challenger while stage 1 keeps naming it (a kidnapping) drops the track,
// and that answer goes out.
TEST(TrackedPose, StageOneElsewhereAndStageTwoThereDropTheTrack) {
    const SiteMap map = threePlaces();
    TrackedPose::Options s;
    s.on = true;
    s.stage1ElsewhereM = 30.0;
    TrackedPose tracked(s);
    MonotonicNs t = kNsPerSecond;
    for (int i = 0; i < 5; ++i, t += kFixPeriodNs) {
        tracked.step(map, t, belief(0, 1.0), continuousAt(t, 5.0, 5.0));
    }
    ASSERT_TRUE(tracked.tracking());
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0))
        << "stage 2 in the track's place";
    tracked.step(map, t, belief(1, 1.0), std::nullopt);
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0))
        << "the neighbouring place agrees with the track";
    tracked.step(map, t, belief(2, 0.5), std::nullopt);
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0))
        << "an unconfident stage 1 does not count";

    // Stage 1 names the far place, many times: the track holds, and stage 2
    // alternates between the two places.
    std::vector<std::size_t> stage2Places;
    for (int i = 0; i < 6; ++i, t += kFixPeriodNs) {
        const std::optional<PoseEstimate> p = tracked.step(map, t, belief(2, 1.0), std::nullopt);
        ASSERT_TRUE(tracked.tracking()) << "stage 1 alone, frame " << i;
        stage2Places.push_back(tracked.stage2Place().value_or(99));
        // From the second such frame on the track is in doubt: the pose goes
        // out with half the distance to the far place (95 m to its edge, the
        // places having no centroid) as its sigma, so that it does not
        // claim to be sure where the rover may not be.
        ASSERT_TRUE(p.has_value()) << "frame " << i;
        EXPECT_EQ(tracked.challenged(), i >= 1) << "frame " << i;
        if (i == 0) {
            EXPECT_LT(p->pose.positionSigmaM(), 1.0) << "once: the track's own sigma";
        } else {
            EXPECT_NEAR(p->pose.positionSigmaM(), 47.5, 0.5) << "frame " << i;
        }
    }
    EXPECT_EQ(stage2Places, (std::vector<std::size_t>{2, 0, 2, 0, 2, 0}));

    // A fix inside the gate in the track's place: the disagreement is
    // forgiven, a cell answer of the far place on the next frame alone
    // drops nothing.
    tracked.step(map, t, belief(2, 1.0), continuousAt(t, 5.0, 5.0));
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0)) << "the track confirmed";
    EXPECT_FALSE(tracked.challenged()) << "the track confirmed";
    PoseEstimate cell;
    cell.origin = PoseOrigin::kCell;
    cell.pose = fixAt(105.0, 5.0, 0.0, 5.0, 1.0);
    cell.placeIndex = 2;
    cell.inliers = 20;
    cell.captureNs = t;
    tracked.step(map, t, belief(2, 1.0), cell);
    t += kFixPeriodNs;
    EXPECT_TRUE(tracked.tracking()) << "once stage 1, with stage 2 there not asked yet";
    EXPECT_EQ(tracked.stage1Drops(), 0u);
    cell.captureNs = t;
    std::optional<PoseEstimate> p = tracked.step(map, t, belief(2, 1.0), cell);
    EXPECT_FALSE(tracked.tracking())
        << "stage 1 twice and stage 2's verified view of the far place drop the track";
    EXPECT_EQ(tracked.stage1Drops(), 1u);
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kStage1Elsewhere);
    EXPECT_FALSE(tracked.place().has_value());
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->origin, PoseOrigin::kCell) << "without a track the stage-2 answer goes out";

    // Again with a continuous pose of the far place: it starts the new track
    // there.
    t += kFixPeriodNs;
    for (int i = 0; i < 5; ++i, t += kFixPeriodNs) {
        tracked.step(map, t, belief(0, 1.0), continuousAt(t, 5.0, 5.0));
    }
    for (int i = 0; i < 2; ++i, t += kFixPeriodNs) {
        tracked.step(map, t, belief(2, 1.0), std::nullopt);
    }
    PoseEstimate there = continuousAt(t, 105.0, 5.0);
    there.placeIndex = 2;
    p = tracked.step(map, t, belief(2, 1.0), there);
    EXPECT_TRUE(tracked.tracking()) << "a new track at the far place's fix";
    EXPECT_EQ(tracked.place(), std::optional<std::size_t>(2));
    EXPECT_EQ(tracked.stage1Drops(), 2u);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->pose.xEastM, 105.0, 1e-6) << "published from the new track";
}

// Stage 2's cell answers of the challenger are weak evidence (a wrong place
// is verified for as long as stage 1 names it): while the drive system's
// odometry carries the track they do not end it (by default), a continuous
// pose of the challenger does; with challengerCellAnswersToDropWithOdometry
// set, that many do. Without odometry for a second, one does again.
TEST(TrackedPose, CellAnswersOfTheChallengerDoNotEndATrackOdometryCarries) {
    const SiteMap map = threePlaces();
    const auto run = [&](int cellsWithOdometry, int cellFrames, bool odometry) {
        TrackedPose::Options s;
        s.on = true;
        s.challengerCellAnswersToDropWithOdometry = cellsWithOdometry;
        TrackedPose tracked(s);
        MonotonicNs t = kNsPerSecond;
        const auto standStill = [&] {
            // 50 Hz wheel speed 0 and yaw rate 0 up to this frame.
            if (odometry) {
                for (MonotonicNs u = t - kFixPeriodNs + 20 * kNsPerMillisecond; u <= t;
                     u += 20 * kNsPerMillisecond) {
                    tracked.addOdometry(PoseTracker::Odometry{u, 0.0, 0.0});
                }
            }
        };
        for (int i = 0; i < 5; ++i, t += kFixPeriodNs) {
            standStill();
            tracked.step(map, t, belief(0, 1.0), continuousAt(t, 5.0, 5.0));
        }
        PoseEstimate cell;
        cell.origin = PoseOrigin::kCell;
        cell.pose = fixAt(105.0, 5.0, 0.0, 5.0, 1.0);
        cell.placeIndex = 2;
        cell.inliers = 20;
        for (int i = 0; i < cellFrames; ++i, t += kFixPeriodNs) {
            standStill();
            EXPECT_EQ(tracked.odometryCarries(t), odometry) << "frame " << i;
            cell.captureNs = t;
            tracked.step(map, t, belief(2, 1.0), cell);
            if (!tracked.tracking()) {
                return std::pair<int, TrackedPose::End>{i + 1, tracked.lastEnd()};
            }
        }
        // Then a continuous pose of the challenger.
        standStill();
        PoseEstimate there = continuousAt(t, 105.0, 5.0);
        there.placeIndex = 2;
        tracked.step(map, t, belief(2, 1.0), there);
        EXPECT_EQ(tracked.place(), std::optional<std::size_t>(2))
            << "the challenger's continuous pose starts a track there";
        return std::pair<int, TrackedPose::End>{tracked.stage1Drops() == 1 ? cellFrames + 1 : -1,
                                                tracked.lastEnd()};
    };
    // Stage 1 names the far place from the first cell frame, which makes it
    // the challenger: cell answers count from the second frame on.
    EXPECT_EQ(run(0, 20, true).first, 21)
        << "odometry: 20 cell answers keep the track, the continuous pose ends it";
    EXPECT_EQ(run(3, 20, true).first, 4)
        << "odometry, 3 cell answers end it (the first comes before stage 1 named the place)";
    EXPECT_EQ(run(0, 20, false).first, 2) << "camera only: one cell answer ends it";
    EXPECT_EQ(run(0, 20, false).second, TrackedPose::End::kStage1Elsewhere);
}

// A track that goes without fixes while stage 1 is confident of another
// place, a neighbour too, sends stage 2 there on every other frame once
// searchStage1AfterS has passed since its last fix (the camera may see that
// place's views now); a fix inside the gate ends the search. Stage 1
// naming a neighbour does not challenge the track: it never ends it.
TEST(TrackedPose, WithoutFixesStageTwoAlsoLooksWhereStageOneSays) {
    const SiteMap map = threePlaces();
    TrackedPose::Options s;
    s.on = true;
    s.searchStage1AfterS = 0.5;
    TrackedPose tracked(s);
    MonotonicNs t = kNsPerSecond;
    // West at 1 m/s: the track stays well inside it for the second below.
    for (int i = 0; i < 5; ++i, t += kFixPeriodNs) {
        tracked.step(map, t, belief(0, 1.0), continuousAt(t, 2.0 + 0.1 * i, 5.0));
    }
    ASSERT_TRUE(tracked.tracking());
    const MonotonicNs lastFix = t - kFixPeriodNs;
    std::vector<std::size_t> stage2Places;
    for (int i = 0; i < 6; ++i, t += kFixPeriodNs) {
        tracked.step(map, t, belief(1, 1.0), std::nullopt);
        ASSERT_TRUE(tracked.tracking()) << "frame " << i;
        stage2Places.push_back(tracked.stage2Place().value_or(99));
    }
    // Frames 0.2 .. 1.2 s after the last fix: the tracked place up to 0.5 s,
    // then middle and west in turn.
    EXPECT_EQ(stage2Places, (std::vector<std::size_t>{0, 0, 1, 0, 1, 0}))
        << "first frame " << nsToSeconds(t - 6 * kFixPeriodNs - lastFix) << " s after the fix";
    EXPECT_EQ(tracked.stage1Drops(), 0u) << "a neighbour does not challenge the track";
    // A fix inside the gate (of the middle place's views): back to the
    // tracked place only.
    PoseEstimate fix = continuousAt(t, 3.1, 5.0);
    fix.placeIndex = 1;
    tracked.step(map, t, belief(1, 1.0), fix);
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0)) << "the track confirmed";
    tracked.step(map, t, belief(1, 1.0), std::nullopt);
    EXPECT_EQ(tracked.stage2Place(), std::optional<std::size_t>(0))
        << "0.2 s after a fix: no search yet";

    // Off (0): never.
    s.searchStage1AfterS = 0.0;
    TrackedPose never(s);
    t = kNsPerSecond;
    for (int i = 0; i < 5; ++i, t += kFixPeriodNs) {
        never.step(map, t, belief(0, 1.0), continuousAt(t, 2.0 + 0.1 * i, 5.0));
    }
    for (int i = 0; i < 10; ++i, t += kFixPeriodNs) {
        never.step(map, t, belief(1, 1.0), std::nullopt);
        EXPECT_EQ(never.stage2Place(), std::optional<std::size_t>(0)) << "frame " << i;
    }
}

// Each way a track ends is told apart (TrackerStatus LastTrackEnd on the
// bus): the sigma bound passed between fixes, stage 1 elsewhere, a run of
// fixes beyond the gate (restarted at the last), a reset.
TEST(TrackedPose, SaysWhyTheLastTrackEndedAndTheAgeOfItsFix) {
    const SiteMap map = threePlaces();
    TrackedPose tracked(TrackedPose::Options{});
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kNone);
    EXPECT_FALSE(tracked.lastFixNs().has_value()) << "no track, no fix age";
    MonotonicNs t = kNsPerSecond;
    auto fixes = [&](int n, double x) {
        for (int i = 0; i < n; ++i, t += kFixPeriodNs) {
            tracked.step(map, t, belief(0, 1.0), continuousAt(t, x, 5.0));
        }
    };
    fixes(5, 5.0);
    ASSERT_TRUE(tracked.tracking());
    EXPECT_EQ(tracked.lastFixNs(), t - kFixPeriodNs) << "the capture time of the last fix";
    EXPECT_EQ(tracked.rejectedInTrack(), 0);
    t += 30 * kNsPerSecond;
    EXPECT_FALSE(tracked.step(map, t, belief(0, 1.0), std::nullopt).has_value());
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kSigmaBound) << "30 s without a fix";
    EXPECT_FALSE(tracked.lastFixNs().has_value());

    fixes(5, 5.0);
    tracked.step(map, t, belief(2, 1.0), std::nullopt);
    t += kFixPeriodNs;
    PoseEstimate there = continuousAt(t, 105.0, 5.0);
    there.placeIndex = 2;
    tracked.step(map, t, belief(2, 1.0), there);
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kStage1Elsewhere);
    EXPECT_EQ(tracked.place(), std::optional<std::size_t>(2)) << "a new track at the far fix";

    tracked.reset();
    fixes(5, 5.0);
    tracked.step(map, t, belief(0, 1.0), continuousAt(t, 8.0, 5.0));  // 3 m off: rejected
    t += kFixPeriodNs;
    EXPECT_EQ(tracked.rejectedInTrack(), 1) << "one fix beyond the gate";
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kReset) << "a rejection ends nothing";
    fixes(2, 8.0);
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kGateRestart) << "three rejected in a row";
    EXPECT_TRUE(tracked.tracking()) << "restarted at the last fix";
    EXPECT_EQ(tracked.rejectedInTrack(), 0) << "a new track";

    tracked.reset();
    EXPECT_EQ(tracked.lastEnd(), TrackedPose::End::kReset);
    EXPECT_FALSE(tracked.tracking());
}

TEST(TrackedPose, OffPublishesTheFixUnchanged) {
    const SiteMap map = threePlaces();
    TrackedPose::Options s;
    s.on = false;
    TrackedPose tracked(s);
    const PoseEstimate fix = continuousAt(kNsPerSecond, 5.0, 5.0);
    std::optional<PoseEstimate> p = tracked.step(map, kNsPerSecond, belief(0, 1.0), fix);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->pose.xEastM, 5.0);
    EXPECT_FALSE(tracked.step(map, 2 * kNsPerSecond, belief(0, 1.0), std::nullopt).has_value())
        << "no pose between fixes with the tracker off";
    EXPECT_FALSE(tracked.place().has_value());
}

}  // namespace
}  // namespace camploc::localize
