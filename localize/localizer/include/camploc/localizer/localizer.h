// The Localizer: one frame in, one result out.
//
// It runs stage 1 (the topological belief over places) on every frame,
// decides whether stage 2 runs and on which place (the believed place, when
// stage 1 is confident, not lost, and the place has a geometric model), runs
// stage 2 there, and turns the two into the pose to publish, its source and
// its geodetic coordinates. `localize()` does all of it inline.
//
// The daemon may run stage 2 elsewhere (a worker thread, or overlapped with
// the next frame in lock-step replay): it then calls the same steps one by
// one (observe, stage2Place, stage2Request, runStage2, result), so what is
// decided is the same whichever way it is scheduled. A Stage2Request owns all
// it needs (it keeps the map alive), so it can run on any thread while the
// Localizer goes on with the next frame.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/frame.h>
#include <camploc/core/place_belief.h>
#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/core/time.h>
#include <camploc/geometric/geometric.h>
#include <camploc/localizer/pose_tracker.h>
#include <camploc/localizer/site_map.h>
#include <camploc/site/geodesy.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {

/// What the two stages run with (the daemon's `localizer:` section).
struct LocalizerSettings {
    ClassifierKind classifier = ClassifierKind::kHmm;
    bool detectOutliers = true;    ///< stage 1's learned "lost" thresholds
    bool stage2 = true;            ///< run the geometric stage where a place has a model
    double stage2BudgetMs = 60.0;  ///< time budget of one stage-2 run, (0, 1000] ms
    int stage2MaxFeatures = 500;   ///< SIFT keypoints of a query image
    /// SIFT runs on the query frame resized by this, [0.25, 1]. cv::SIFT
    /// doubles its input first, so 0.5 detects on a base of the frame's own
    /// size: about a third of the full-size cost (docs/geometric.md, Speed).
    double stage2FeatureDownscale = 0.5;
    /// With stage2Resection off: verified reference views that must agree on
    /// the heading before stage 2 gives a continuous pose, [1, 8]
    /// (LocalizeOptions::minAgreeingViews); otherwise the fix's cell answer
    /// is published, heading unknown. On the demo drive one view alone was
    /// 12.1 deg median / 104 deg p90 off in heading, two agreeing views
    /// 3.0 / 16.2 deg (docs/geometric.md).
    int stage2MinAgreeingViews = 2;
    /// The continuous pose from resection on scene points triangulated
    /// between the survey's posed views (LocalizeOptions::PositionSolve::
    /// kResectionOnly): the rover's camera is level at one height, as the
    /// survey's was. Off: from the bearings of stage2MinAgreeingViews
    /// agreeing views. On the demo drive, stage 2 alone: 132 poses 0.23 /
    /// 1.09 m off (median / p90), against 53 poses 4.95 / 11.8 m
    /// (docs/geometric.md).
    bool stage2Resection = true;
    /// Track the pose between stage-2 fixes (PoseTracker, TrackedPose):
    /// publish the tracked pose on every frame while its sigma is within
    /// the bound, take the place from the tracked position, and run stage
    /// 2 in that place.
    bool tracker = true;
    PoseTrackerSettings trackerSettings;
    /// How far past its place's edge a tracked position may go before the
    /// place changes, m.
    double placeHysteresisM = 0.2;
    /// Consecutive frames on which stage 1 is confident of a place that is
    /// neither the tracked place nor next to it (the challenger) before the
    /// track can be dropped (the rover is elsewhere: a kidnapping, or a
    /// track gone astray) ...
    int stage1DisagreementsToDrop = 2;
    /// ... and stage 2's continuous poses of the challenger (beyond the
    /// track's gate) since the track was last confirmed, needed to drop it,
    int challengerFixesToDrop = 1;
    /// ... or its cell answers (a verified view without a continuous
    /// pose), 0: cell answers never drop a track. A cell answer is weak
    /// evidence (sigma 7-9 m, and stage 2 verifies views of wrong places
    /// for many frames in a row where stage 1 is wrong too): a track the
    /// drive system's odometry carries takes the second count, a camera-only
    /// one the first.
    int challengerCellAnswersToDrop = 1;
    int challengerCellAnswersToDropWithOdometry = 0;
    /// ... and only when that place's extent is farther than this (plus 3
    /// sigma) from the tracked position, m: stage 1 confusing a place a few
    /// metres away (across a corner, near an edge) is not a kidnapping.
    double stage1ElsewhereM = 30.0;
    /// When the track has gone this long without a fix and stage 1 is
    /// confident of another place (a neighbour too), stage 2 runs there on
    /// every other frame, s: the tracked place's views may no longer be
    /// the ones the camera sees. 0 never.
    double searchStage1AfterS = 0.5;
};

/// The stages' options for a set of settings: the one mapping from the
/// daemon's settings to what the stages take, used by the Localizer and by
/// every tool that imitates the daemon.
struct StageOptions {
    LocalizerOptions stage1;
    FeatureOptions features;  ///< stage 2's SIFT on the query frame
    LocalizeOptions stage2;   ///< without a deadline (Stage2Request adds it)
};
StageOptions stageOptions(const LocalizerSettings& settings);

/// The intrinsics stage 2 uses for a query image of `widthPx`: the
/// configured (or the stream's) ones when valid, else those of the place's
/// survey camera scaled to the image width.
CameraIntrinsics queryIntrinsicsFor(const std::optional<CameraIntrinsics>& configured,
                                    const GeometricModel& model, int widthPx);

/// One stage-2 run, self-contained: the map it runs against (kept alive),
/// the place, the frame and the options as they were when it was made.
struct Stage2Request {
    std::shared_ptr<const SiteMap> map;
    std::size_t placeIndex = 0;
    Frame frame;
    FeatureOptions features;
    LocalizeOptions options;
    CameraIntrinsics intrinsics;
    double budgetMs = 0.0;
};

/// What a stage-2 run gave: a fix, or the refusal with its reason.
struct Stage2Outcome {
    std::size_t placeIndex = 0;
    MonotonicNs captureNs = 0;  ///< of the frame it ran on
    std::int64_t durationNs = 0;
    Result<GeometricFix> fix = fail(ErrorCode::kUnavailable, "not run");
};

/// Where a published pose came from.
enum class PoseOrigin : std::uint8_t {
    kContinuous,  ///< stage 2's continuous pose (with covariance)
    kCell,        ///< stage 2's cell answer (the cell's position, the bin's heading)
    kTracked,     ///< the pose tracker's, predicted from earlier continuous poses
};

/// The pose to publish and what it rests on.
struct PoseEstimate {
    SitePose pose;
    PoseOrigin origin = PoseOrigin::kCell;
    MonotonicNs captureNs = 0;   ///< of the frame the pose is from: its true age
    int inliers = 0;             ///< the best verified view's inliers
    std::size_t placeIndex = 0;  ///< the place stage 2 ran in
    std::optional<GeodeticFix> geodetic;
};

/// What became of a stage-2 outcome.
enum class Stage2Verdict : std::uint8_t {
    kFix,      ///< its pose is published
    kRefused,  ///< stage 2 found no pose (too few matches, timeout ...)
    kStale,    ///< the belief moved to another place while it ran
};

/// One frame's result.
struct LocalizerResult {
    /// Stage 1's belief; empty when stage 1 failed (stage1Error says why).
    std::optional<PlaceBelief> belief;
    std::optional<Error> stage1Error;
    std::int64_t stage1Ns = 0;
    std::optional<Stage2Outcome> stage2;  ///< when stage 2 ran on this frame
    std::optional<Stage2Verdict> verdict;
    std::optional<PoseEstimate> pose;  ///< the metric pose to publish, if any
};

/// Runs a request on the calling thread. With `now` (a monotonic clock in
/// ns), stage 2 stops at the request's budget; without, it runs to the end
/// (lock-step replay: the output depends on the recording alone). The
/// duration is measured on `steadyNow`.
Stage2Outcome runStage2(const Stage2Request& request, const std::function<MonotonicNs()>& now,
                        const std::function<MonotonicNs()>& steadyNow);

class Localizer {
public:
    struct Options {
        LocalizerSettings settings;
        /// Stage 2 runs when stage 1's best-place posterior is at least this
        /// (the daemon's "confident" threshold).
        double stage2ConfidenceAbove = 0.8;
        /// Intrinsics of the query images (see queryIntrinsicsFor).
        std::optional<CameraIntrinsics> queryIntrinsics;
    };

    /// `map` must be non-null.
    Localizer(std::shared_ptr<const SiteMap> map, Options options);
    /// A copy with the same belief: it can localize the next frame ahead
    /// (lock-step overlap) and be kept or dropped.
    Localizer(const Localizer& other);
    Localizer& operator=(const Localizer&) = delete;

    const std::shared_ptr<const SiteMap>& map() const { return map_; }
    const Options& options() const { return options_; }
    /// Global relocalization: the belief restarts (uniform).
    void reset();

    /// Stage 1 on a frame: the updated belief.
    Result<PlaceBelief> observe(const cv::Mat& image);
    /// The place stage 2 runs on for this belief, if any (none without a
    /// belief: no frame this tick): `trackedPlace` (TrackedPose::place())
    /// when it has a geometric model, else the believed place when stage 1
    /// is confident.
    std::optional<std::size_t> stage2Place(
        const std::optional<PlaceBelief>& belief,
        std::optional<std::size_t> trackedPlace = std::nullopt) const;
    /// A stage-2 run of `frame` in place `placeIndex`, with today's options.
    Stage2Request stage2Request(std::size_t placeIndex, const Frame& frame) const;
    /// Judges a stage-2 outcome against the belief of the tick that
    /// publishes it (the outcome may be from an earlier frame): the pose to
    /// publish, or why there is none. While `tracking`, a fix of another
    /// place than the belief's is not stale: the tracker's gate judges it.
    Stage2Verdict judge(const std::optional<PlaceBelief>& belief, const Stage2Outcome& outcome,
                        std::optional<PoseEstimate>* pose, bool tracking = false) const;

    /// All of it, inline: stage 1, stage 2 when called for (budgeted on
    /// `now` when given, see runStage2), the pose to publish.
    LocalizerResult localize(const Frame& frame, const std::function<MonotonicNs()>& now,
                             const std::function<MonotonicNs()>& steadyNow);

private:
    std::shared_ptr<const SiteMap> map_;
    Options options_;
    StageOptions stages_;
    std::unique_ptr<TopoLocalizer> topo_;
};

/// The Localizer's last step when the tracker is on: each frame's stage-2
/// pose (if any) goes into a PoseTracker, and the pose to publish is the
/// tracked one at the frame's capture time, in the place that holds it.
/// It is kept beside the Localizer, not in it, so that a copy of the
/// Localizer running ahead on the next frame does not fork the track.
class TrackedPose {
public:
    /// Why the last track ended.
    enum class End : std::uint8_t {
        kNone,             ///< none has ended since this TrackedPose was made
        kSigmaBound,       ///< its position sigma passed the bound between fixes
        kStage1Elsewhere,  ///< stage 1 kept naming a place away from it (a kidnapping)
        kGateRestart,      ///< a run of fixes beyond the gate: restarted at the last one
        kReset,            ///< reset() (a belief reset command)
    };

    /// The part of the settings it runs with.
    struct Options {
        bool on = true;  ///< LocalizerSettings::tracker
        PoseTrackerSettings tracker;
        double placeHysteresisM = 0.2;
        int stage1DisagreementsToDrop = 2;
        /// LocalizerSettings::challengerFixesToDrop: stage 2's continuous
        /// poses of the place stage 1 names instead (beyond the gate), with
        /// no fix inside the gate meanwhile, ...
        int challengerFixesToDrop = 1;
        /// ... or its cell answers (LocalizerSettings::challengerCellAnswersToDrop,
        /// and ...WithOdometry while odometry carries the track).
        int challengerCellAnswersToDrop = 1;
        int challengerCellAnswersToDropWithOdometry = 0;
        double stage1ElsewhereM = 30.0;
        /// LocalizerSettings::searchStage1AfterS.
        double searchStage1AfterS = 0.5;
        /// Stage 1 is confident at this best-place posterior (the daemon's
        /// "confident" threshold).
        double stage1ConfidentAbove = 0.8;
    };
    /// Those of `settings`, stage 1 confident at `stage1ConfidentAbove`.
    static Options optionsFor(const LocalizerSettings& settings, double stage1ConfidentAbove);

    explicit TrackedPose(const Options& options) : s_(options), tracker_(options.tracker) {}

    /// The frame captured at `frameNs`, stage 1's belief on it and the
    /// stage-2 pose judged on this tick (possibly of an earlier frame): the
    /// pose to publish. Off, or without a track, that is `fix` unchanged.
    std::optional<PoseEstimate> step(const SiteMap& map, MonotonicNs frameNs,
                                     const std::optional<PlaceBelief>& belief,
                                     const std::optional<PoseEstimate>& fix);
    /// The place holding the tracked position, while there is a track.
    std::optional<std::size_t> place() const { return place_; }
    /// The place the next frame's stage 2 is to run in (Localizer::stage2Place's
    /// `trackedPlace`): the tracked place, or, on every other frame, the
    /// place stage 1 names instead while it keeps naming one away from the
    /// track (the challenger), or while the track goes without fixes, so
    /// that stage 2 can confirm either the track or stage 1.
    std::optional<std::size_t> stage2Place() const {
        if (turn_ && (challenger_ || searched_)) {
            return challenger_ ? challenger_ : searched_;
        }
        return place_;
    }
    bool tracking() const { return s_.on && tracker_.tracking(); }
    bool on() const { return s_.on; }
    /// Stage 1 has named the challenger often enough to end the track once
    /// stage 2 verifies a view of it: the track may be lost. Its pose then
    /// goes out with half the distance to the challenger's centroid added
    /// to its position sigma in quadrature (the rover is here or there).
    bool challenged() const {
        return tracking() && challenger_ && disagreeRun_ >= s_.stage1DisagreementsToDrop;
    }
    /// Capture time of the track's last fix, while there is a track.
    std::optional<MonotonicNs> lastFixNs() const {
        return tracking() ? std::optional<MonotonicNs>(tracker_.lastFixNs()) : std::nullopt;
    }
    /// Fixes the gate rejected in this track (0 without one).
    int rejectedInTrack() const { return tracking() ? tracker_.rejectedInTrack() : 0; }
    End lastEnd() const { return lastEnd_; }
    /// Ends the track (a belief reset: the next fixes start a new one).
    void reset();
    /// The drive system's odometry (ignored with the tracker off).
    void addOdometry(const PoseTracker::Odometry& sample) {
        if (s_.on) {
            tracker_.addOdometry(sample);
            if (sample.speedMps) {
                lastSpeedNs_ = sample.tNs;
            }
        }
    }
    /// The drive system's wheel speed reached the track within the last
    /// kOdometryCarriesNs before `frameNs`.
    bool odometryCarries(MonotonicNs frameNs) const {
        return lastSpeedNs_ && frameNs - *lastSpeedNs_ <= kOdometryCarriesNs;
    }
    static constexpr MonotonicNs kOdometryCarriesNs = 1'000'000'000;
    const PoseTracker::Counts& counts() const { return tracker_.counts(); }

    /// Tracks dropped because stage 1 kept naming a place elsewhere.
    std::uint64_t stage1Drops() const { return stage1Drops_; }

private:
    Options s_;
    PoseTracker tracker_;
    std::optional<std::size_t> place_;
    /// Frames in a row on which stage 1 confidently named a place away
    /// from the track, the last such place (the challenger) and stage 2's
    /// fixes there beyond the gate since the track was last confirmed.
    int disagreeRun_ = 0;
    std::optional<std::size_t> challenger_;
    int challengerFixes_ = 0;
    int challengerCells_ = 0;
    /// Time of the last odometry sample with a wheel speed.
    std::optional<MonotonicNs> lastSpeedNs_;
    /// The place stage 1 confidently names instead of the tracked one (or
    /// its neighbour) while the track has had no fix for searchStage1AfterS.
    std::optional<std::size_t> searched_;
    /// Whether the next frame's stage 2 goes to the challenger (or the
    /// searched place); flips every frame while there is one.
    bool turn_ = false;
    std::uint64_t stage1Drops_ = 0;
    End lastEnd_ = End::kNone;
    /// The last tracked pose published.
    std::optional<SitePose> last_;

    void end(End why);
    void clearChallenge();
};

}  // namespace camploc::localize
