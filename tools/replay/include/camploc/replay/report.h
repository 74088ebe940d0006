// The replay report: what camplocd published on CAN for a recorded drive,
// compared with the drive's ground truth.
//
// Pure computation on plain records; `camploc replay report` decodes the
// candump log and reads the recording into them.
//
// Matching: the daemon stamps each candump line with its (in lock-step
// replay: simulated) clock, and LocalizationStatus carries EstimateAge, the
// send time minus the capture time of the frame the estimate came from. So
// an estimate's capture time is its send time minus its age, and it belongs
// to the recorded frame with the nearest capture time, if that is within the
// tolerance. SitePosition and SiteHeading sent with the same timestamp as a
// LocalizationStatus belong to the same estimate.
//
// Kidnappings: the simulator teleports the rover; the ground truth then jumps
// farther between two consecutive frames than the rover can drive, which is
// how they are found here (a jump of more than kidnapJumpM).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/core/time.h>

namespace camploc::replay {

/// One estimate as decoded from CAN.
struct Estimate {
    MonotonicNs sendNs = 0;
    std::optional<double> ageS;  ///< EstimateAge; capture = send - age
    /// TrackerStatus FixAge of the same tick: the time since the tracker's
    /// last fix, while it has a track.
    std::optional<double> fixAgeS;
    bool trackerSeen = false;  ///< a TrackerStatus of this tick was read
    /// TrackerStatus TrackState and OdometryState of the same tick, raw.
    std::optional<int> trackState;
    std::optional<int> odometryState;
    static constexpr int kTrackStateTracking = 2;  ///< a fix of this tick's frame
    static constexpr int kTrackStateDeadReckoning = 3;
    static constexpr int kTrackStateNoTrack = 1;
    static constexpr int kTrackStateRelocalizing = 4;  ///< the track challenged by stage 1
    static constexpr int kOdometryOk = 1;
    std::optional<int> mode;  ///< LocalizationMode, raw
    std::optional<int> placeId;
    std::optional<double> confidence;
    std::optional<double> xEastM;  ///< SitePosition (both or neither)
    std::optional<double> yNorthM;
    std::optional<double> yawRad;  ///< SiteHeading
    /// SiteHeading's published one-sigma uncertainties of the pose.
    std::optional<double> positionSigmaM;
    std::optional<double> headingSigmaRad;
    /// LocalizationStatus PoseSource, raw: 0 continuous pose, 1 cell answer.
    std::optional<int> poseSource;

    bool hasPosition() const { return xEastM && yNorthM; }
    /// How old the evidence of the pose is: FixAge while the tracker has a
    /// track, else EstimateAge.
    std::optional<double> evidenceAgeS() const { return fixAgeS ? fixAgeS : ageS; }
    bool continuousPose() const { return hasPosition() && poseSource == 0; }
    /// A continuous pose the daemon's tracker predicted, with no fix of its
    /// own frame (LocalizationStatus Mode 6, dead reckoning).
    bool deadReckoned() const { return continuousPose() && mode == kModeDeadReckoning; }
    static constexpr int kModeDeadReckoning = 6;
    std::optional<MonotonicNs> captureNs() const;
};

/// One recorded frame's ground truth.
struct TruthFrame {
    std::uint64_t sequence = 0;
    MonotonicNs captureNs = 0;
    SitePose pose;
    int placeId = -1;  ///< -1 outside every place
    /// Distance from the position to the edge of its place's extent polygon,
    /// when the site gives one (camploc replay report fills it).
    std::optional<double> borderDistanceM;
};

struct HeartbeatSample {
    MonotonicNs sendNs = 0;
    std::optional<double> frameRateHz;
    std::optional<int> deadlineMisses;
};

/// A stretch of the drive scored on its own (a whiteout, an odometry fault
/// the simulator put there): seconds from the first recorded frame's
/// capture, as `camploc sim drive` takes them.
struct WindowSpec {
    std::string label;
    double startS = 0.0;
    double endS = 0.0;
};

/// Parses LABEL:START_S:END_S (END_S > START_S >= 0).
Result<WindowSpec> parseWindowSpec(const std::string& text);

struct ReportOptions {
    /// An estimate matches a frame when its capture time is within this of
    /// the frame's; default: set from the recording (half the smallest frame
    /// interval) when 0.
    MonotonicNs toleranceNs = 0;
    double kidnapJumpM = 5.0;
    std::vector<WindowSpec> windows;
};

/// A recorded frame with the estimate matched to it (the first one sent for
/// that capture), if any.
struct MatchedFrame {
    TruthFrame truth;
    std::optional<Estimate> estimate;
    bool placeCorrect = false;
    std::optional<double> positionErrorM;
    std::optional<double> headingErrorDeg;  ///< absolute, [0, 180]
    /// The error in units of the published sigma (error / sigma), when both
    /// are known: the published uncertainty is honest when these are mostly
    /// below 3.
    std::optional<double> positionErrorSigmas;
    std::optional<double> headingErrorSigmas;
    /// The normalised estimation error squared, when the sigma is known.
    /// SiteHeading carries one position sigma (the root of the mean of the x
    /// and y variances), so the position's is distance^2 / sigma^2, chi-square
    /// with 2 degrees of freedom for a calibrated Gaussian; the heading's is
    /// (error / sigma)^2, 1 degree of freedom.
    std::optional<double> positionNees;
    std::optional<double> headingNees;
};

struct Kidnapping {
    std::size_t frame = 0;  ///< index of the first frame after the teleport
    int toPlaceId = -1;
    /// Frames from the teleport (inclusive) to the first with the correct
    /// place (inclusive): 1 = right on the first frame. Empty: not before the
    /// next kidnapping or the end of the drive.
    std::optional<int> framesToRelocalize;
    /// Frames from the teleport (inclusive) to the first whose tick says
    /// the track is in doubt (TrackState relocalizing or no track) or whose
    /// place is correct, whichever comes first.
    std::optional<int> framesToNotice;
    /// ... to the first with the correct place and a position within
    /// kPoseWithinM of the truth.
    std::optional<int> framesToPose;
    static constexpr double kPoseWithinM = 1.0;
    /// Frames from the teleport up to the one with the correct place (or the
    /// segment's end) whose published position was more than kWrongM off
    /// while claiming a sigma below kConfidentSigmaM: a confident wrong pose.
    int confidentlyWrong = 0;
    static constexpr double kWrongM = 3.0;
    static constexpr double kConfidentSigmaM = 1.0;
};

struct Distribution {
    std::size_t count = 0;
    double median = 0;
    double p90 = 0;
    double p99 = 0;
    double max = 0;
};

/// The 95 % quantiles of the chi-square distribution with 1 and 2 degrees
/// of freedom: a calibrated filter's NEES is below them 95 % of the time.
/// Written by hand (as tabulated, e.g. scipy.stats.chi2.ppf(0.95, k)): the
/// project does not depend on Boost.Math, and two fixed values do not
/// justify a new dependency.
inline constexpr double kChiSquare95Dof1 = 3.841;
inline constexpr double kChiSquare95Dof2 = 5.991;

/// The normalised estimation errors squared of a set of poses: a calibrated
/// filter's mean is about its degrees of freedom (2 for the position, 1 for
/// the heading); above it, the published sigma is too small.
struct Nees {
    int dof = 0;
    double bound = 0.0;  ///< the chi-square 95 % quantile for dof
    std::size_t count = 0;
    double mean = 0.0;
    std::size_t withinBound = 0;  ///< NEES <= bound

    double withinBoundFraction() const { return count ? double(withinBound) / double(count) : 0.0; }
};

/// How well the published uncertainty covers the real error: of the metric
/// poses that carry a sigma, how many err by at most 1 and at most 3 sigma (a
/// Gaussian: 68 % and 99.7 %; in the plane, for the position's distance
/// error: 39 % and 99 %).
struct Coverage {
    std::size_t count = 0;
    std::size_t within1 = 0;
    std::size_t within3 = 0;
    Distribution sigma;  ///< the published sigmas (m or deg)
    Nees nees;           ///< of the same poses

    double within1Fraction() const { return count ? double(within1) / double(count) : 0.0; }
    double within3Fraction() const { return count ? double(within3) / double(count) : 0.0; }
};

/// The errors of a set of published site positions, against the truth and
/// against their published sigmas.
struct PoseErrors {
    std::size_t count = 0;  ///< frames with a published site position
    Distribution positionErrorM;
    Distribution headingErrorDeg;
    Coverage positionCoverage;  ///< distance error against the position sigma
    Coverage headingCoverage;   ///< heading error against the heading sigma
};

/// Frames inside a place whose distance to the place's edge lies in
/// [fromM, toM): a view near the edge shows much of the neighbouring place.
struct BorderBand {
    double fromM = 0.0;
    double toM = 0.0;  ///< infinity for the last band
    std::size_t frames = 0;
    std::size_t placeCorrect = 0;
    double fraction() const { return frames ? double(placeCorrect) / double(frames) : 0.0; }
};

/// The bands of ReplayReport::byBorderDistance: 0-3, 3-6, 6-10 m and beyond.
std::vector<BorderBand> borderBands();

/// Site positions whose evidence is [fromS, toS) old (Estimate::
/// evidenceAgeS): the time since the tracker's last fix while it has a
/// track (TrackerStatus FixAge), else the EstimateAge of the estimate they
/// came with, the send time minus the capture time of the frame the pose is
/// from. A pose carried forward between fixes ages; its error should grow
/// no faster than its published sigma.
struct AgeBin {
    double fromS = 0.0;
    double toS = 0.0;  ///< infinity for the last bin
    Distribution positionErrorM;
};

/// The bins of ReplayReport::byEvidenceAge: < 0.2 s, 0.2-1 s, 1-3 s, >= 3 s.
std::vector<AgeBin> evidenceAgeBins();

/// A window's figures.
struct WindowScore {
    WindowSpec spec;
    std::size_t frames = 0;        ///< captured in [start, end)
    PoseErrors poses;              ///< their published site positions
    std::size_t deadReckoned = 0;  ///< of those, the tracker's predictions
    /// From the window's start to the first TrackerStatus in it (or within
    /// 2 s after) with the odometry not ok (stale, out of range, stuck): how
    /// soon the daemon noticed an odometry fault, s, and the state it said.
    std::optional<double> odometryNoticedAfterS;
    std::optional<int> odometryNoticedState;
    /// Frames from the window's end (the first frame at or after it counts
    /// 1) to the first whose tick had a fix of its own (TrackState tracking).
    std::optional<int> framesToTrackingAfter;
    /// The largest jump of the published continuous pose between
    /// consecutive frames beyond the truth's own motion, from the window's
    /// start to 2 s past its end (frames with a continuous pose on both
    /// sides: a cell answer's jumps come with its cell-sized sigma), m.
    std::optional<double> largestJumpM;
    /// The tracker had a track (TrackState tracking, dead reckoning or
    /// relocalizing) on
    /// the last frame before the window: what the window did to a track.
    bool trackedBefore = false;
};

struct ReplayReport {
    std::size_t frames = 0;        ///< recorded frames with ground truth
    std::size_t matched = 0;       ///< with an estimate
    std::size_t inPlace = 0;       ///< frames whose truth is inside a place
    std::size_t placeCorrect = 0;  ///< of inPlace
    std::size_t estimates = 0;     ///< LocalizationStatus messages
    std::size_t unmatchedEstimates = 0;
    PoseErrors poses;                   ///< every matched frame with a site position
    PoseErrors continuous;              ///< of those, the continuous poses (PoseSource 0)
    PoseErrors cellAnswers;             ///< the others: cell answers
    PoseErrors deadReckoned;            ///< of the continuous ones, the tracker's predictions
    Distribution latencyMs;             ///< EstimateAge of the matched estimates
    std::optional<double> frameRateHz;  ///< median heartbeat frame rate
    std::optional<int> deadlineMissesMax;
    std::vector<Kidnapping> kidnappings;
    /// Correct place by distance to the true place's edge (frames whose
    /// truth has borderDistanceM); empty when no frame has one.
    std::vector<BorderBand> byBorderDistance;
    /// Position error by the age of the pose's evidence (site positions that
    /// came with an EstimateAge); empty when none did.
    std::vector<AgeBin> byEvidenceAge;
    /// Frames from the first with a site position (inclusive) to the end of
    /// the drive, and how many of them have one: how often a pose is
    /// published once there has been one.
    std::vector<WindowScore> windows;  ///< one per ReportOptions::windows
    std::size_t framesFromFirstPose = 0;
    std::size_t framesWithPoseFromFirstPose = 0;
    std::vector<MatchedFrame> perFrame;

    double poseFractionFromFirstPose() const {
        return framesFromFirstPose ? static_cast<double>(framesWithPoseFromFirstPose) /
                                         static_cast<double>(framesFromFirstPose)
                                   : 0.0;
    }

    double placeCorrectFraction() const {
        return inPlace ? static_cast<double>(placeCorrect) / static_cast<double>(inPlace) : 0.0;
    }
};

/// Linear-interpolation percentile (as numpy's default) of unsorted values,
/// q in [0, 100]; 0 for an empty input.
double percentile(std::vector<double> values, double q);
Distribution distribution(const std::vector<double>& values);

/// Frame indices where the ground truth jumps by more than jumpM from the
/// previous frame.
std::vector<std::size_t> findKidnappings(const std::vector<TruthFrame>& truth, double jumpM);

/// For each truth frame, the first-sent estimate whose capture time is the
/// nearest to the frame's among the estimates within toleranceNs. When that
/// one has no site position and a later one with the same capture time has
/// (a late stage-2 pose, published with its frame's capture time), the
/// position, heading and sigmas are the later one's. When it has a site
/// position and a later one with the same capture time has another (a pose
/// carried forward between fixes, whose EstimateAge is the age of its
/// evidence), the later one goes to the frame captured nearest its send time
/// (within toleranceNs), the tick that published it, if that frame has no
/// estimate of its own. Returns one entry per truth frame; `unmatched` counts
/// estimates that matched no frame.
std::vector<std::optional<Estimate>> matchEstimates(const std::vector<TruthFrame>& truth,
                                                    const std::vector<Estimate>& estimates,
                                                    MonotonicNs toleranceNs,
                                                    std::size_t* unmatched = nullptr);

/// The truth as a V4L2 output device showed it when `camploc camera play`
/// played the recording (looped) from `startNs` on, on the clock of the
/// machine that played it (CLOCK_MONOTONIC, the clock of V4L2 capture
/// timestamps and of camplocd's real-time CAN log): pass p shows frame i from
/// startNs + p * passNs + (capture_i - capture_0) until the next frame is due,
/// the last frame of a pass for `intervalNs`. Each returned frame is stamped at
/// the middle of the time it was shown, so matching an estimate's capture time
/// to the nearest frame within half the (uniform) frame interval picks the
/// frame on the device at that time. Passes are repeated while they start
/// before `untilNs`; the frames keep their recorded sequence numbers.
/// Empty when `truth` is empty or `intervalNs` is not positive.
std::vector<TruthFrame> playedTimeline(const std::vector<TruthFrame>& truth, MonotonicNs startNs,
                                       MonotonicNs intervalNs, MonotonicNs untilNs);

ReplayReport computeReport(const std::vector<TruthFrame>& truth,
                           const std::vector<Estimate>& estimates,
                           const std::vector<HeartbeatSample>& heartbeats,
                           const ReportOptions& options);

/// The summary as text lines (what the command prints), Markdown table and
/// per-frame CSV.
std::string formatReportText(const ReplayReport& report);
std::string formatReportMarkdown(const ReplayReport& report);
std::string formatReportCsv(const ReplayReport& report);

}  // namespace camploc::replay
