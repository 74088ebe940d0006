// Stage 2, geometric localization inside one place (dissertation chapter 5),
// made real time and continuous.
//
// A place's GeometricModel holds posed reference views (SIFT keypoints and
// descriptors of images whose camera pose in the site frame is known), split
// into the dissertation's two databases: the location database (all views of
// a cell) and the orientation database (the views of one heading within a
// cell). A query image is matched against the location database (ratio test),
// matches are grouped by 4-D Hough voting (Lowe 2004: x, y, orientation,
// scale; each match votes into its neighbouring bins too) and only clusters of
// >= 3 agreeing matches count. The cell with most cluster-supported matches
// wins, then the heading with most such matches inside it (the 45-degree bin
// answer). Past the dissertation, the best reference views are then verified
// geometrically (RANSAC on the essential matrix, or a pure-rotation homography
// when the query stands where the reference stood), the heading comes from
// the relative rotation and the position from two or more posed references,
// with a covariance. Too few keypoints or inliers is a refusal ("no
// geometric fix" with the reason), and a time budget stops the stage at its
// deadline with the best answer so far.
//
// Search: the linear scan (one 2-NN search per cell database, as the
// dissertation did) or one FLANN kd-tree index over every reference
// descriptor of the place, labelled with its view; per-cell first and second
// neighbours are read off one k-nearest-neighbour query (see
// docs/geometric.md for why this matches the linear scan).
//
// Pure computation: no device I/O, no exceptions on the localization path.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/core/time.h>

namespace camploc::localize {

/// Shared with hal (recordings carry them) through core.
using camploc::CameraIntrinsics;

/// SIFT extraction settings.
struct FeatureOptions {
    int maxFeatures = 500;            ///< cv::SIFT nfeatures; 0 = unlimited
    double contrastThreshold = 0.04;  ///< cv::SIFT contrastThreshold
    double preSmoothSigmaPx = 0.0;    ///< Gaussian blur before detection (noise remedy); 0 = off
    double downscale = 1.0;           ///< detect on an image resized by this (<= 1)
    /// cv::SIFT nOctaveLayers (Lowe: 3). cv::SIFT always doubles the image
    /// first, so downscale 0.5 detects on a base of the frame's own size.
    int octaveLayers = 3;
};

/// Keypoints (in the caller's image pixels) and their SIFT descriptors
/// (CV_32F, one 128-element row per keypoint).
struct ImageFeatures {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    int widthPx = 0;
    int heightPx = 0;
};

/// SIFT keypoints and descriptors of an 8-bit grey or BGR image. Errors: an
/// empty image or an unsupported type (kInvalidArgument).
Result<ImageFeatures> extractFeatures(const cv::Mat& image, const FeatureOptions& options);

// ---------------------------------------------------------------------------
// Hough clustering (section 5.1.1, Lowe 2004 section 7.3)

/// One tentative match between a query keypoint and a reference keypoint.
struct VoteMatch {
    cv::KeyPoint query;
    cv::KeyPoint reference;
    int referenceView = 0;         ///< clusters never span reference views
    int queryIndex = 0;            ///< distinct query keypoints are counted
    double referenceMaxDimPx = 0;  ///< larger side of the reference image
    double queryCentreXPx = 0;     ///< centre of the query image
    double queryCentreYPx = 0;
};

struct ClusterOptions {
    double orientationBinDeg = 30.0;    ///< Lowe: 30 degrees
    double scaleBinLog2 = 1.0;          ///< Lowe: a factor of 2
    double locationBinFraction = 0.25;  ///< Lowe: 0.25 x the reference image's larger side
    int minClusterSize = 3;             ///< distinct query keypoints in one bin
};

/// For each match, whether it belongs to at least one bin (of the 16 it votes
/// into: the two nearest bins in each of the four dimensions) that holds
/// matches of at least minClusterSize distinct query keypoints of the same
/// reference view. Each match predicts the similarity transform from query to
/// reference (rotation, scale and where the query image centre lands).
std::vector<bool> clusterSupportedMatches(const std::vector<VoteMatch>& matches,
                                          const ClusterOptions& options);

// ---------------------------------------------------------------------------
// The model of one place

/// A posed reference view. `cell` groups views taken at one position (a grid
/// cell, or the view's own index for free posed views); `headingBin` groups
/// the views of one heading inside a cell.
struct ReferenceView {
    SitePose pose;
    int cell = 0;
    int headingBin = 0;
    ImageFeatures features;       ///< in a GeometricModel: descriptors CV_8U (see there)
    bool inLocationDb = true;     ///< set by the selection rule
    bool inOrientationDb = true;  ///< set by the selection rule
};

struct ModelOptions {
    /// The dissertation's keypoint selection rule: a view's keypoints enter
    /// the location (orientation) database only when less than
    /// locationMatchFraction (orientationMatchFraction) of them already match
    /// it. Off: every view enters both databases.
    bool selectionRule = false;
    double locationMatchFraction = 0.20;
    double orientationMatchFraction = 0.80;
    double ratio = 0.8;  ///< ratio test used by the selection rule
    /// Map building caps (buildGeometricModels in mapping/geo_build.h; not stored in the
    /// model): reference views kept per place and keypoints per place. 0 = no cap.
    int maxViewsPerPlace = 0;
    int maxKeypointsPerPlace = 0;
};

/// How a heading bin maps to a yaw, for the 45-degree answer: yaw of bin k =
/// binZeroYawRad + k * binWidthRad.
struct HeadingBins {
    double binZeroYawRad = 0.0;
    double binWidthRad = 0.0;  ///< 0: bins carry no yaw meaning (free posed views)
};

class GeometricModel {
public:
    /// Builds the databases and the search index. Throws std::invalid_argument
    /// (start-up path) on views without descriptors of 128 columns (CV_32F as
    /// extractFeatures gives them, or CV_8U) or invalid intrinsics.
    ///
    /// The model keeps its views' descriptors as bytes (CV_8U): cv::SIFT's
    /// values are integers in [0, 255] stored as floats, so nothing is lost,
    /// and squared distances of 128 such values stay below 2^24, where floats
    /// are exact, so every match is the same as on the floats (other values
    /// are rounded and saturated). A quarter of the memory, and the kd-trees'
    /// nearest-neighbour query is about a quarter faster (docs/geometric.md).
    /// kKeep trusts the views' inLocationDb/inOrientationDb flags (a model
    /// read back from a map file) instead of applying the selection rule.
    enum class DatabaseFlags { kCompute, kKeep };
    GeometricModel(std::vector<ReferenceView> views, CameraIntrinsics intrinsics,
                   ModelOptions options, HeadingBins headingBins = {},
                   DatabaseFlags flags = DatabaseFlags::kCompute);
    ~GeometricModel();
    GeometricModel(GeometricModel&&) noexcept;
    GeometricModel& operator=(GeometricModel&&) noexcept;

    const std::vector<ReferenceView>& views() const { return views_; }
    const CameraIntrinsics& intrinsics() const { return intrinsics_; }
    const ModelOptions& options() const { return options_; }
    const HeadingBins& headingBins() const { return headingBins_; }
    /// Distinct cell labels, ascending; results name cells by label.
    const std::vector<int>& cells() const { return cells_; }
    std::size_t locationDbKeypoints() const;
    std::size_t orientationDbKeypoints() const;

    struct Impl;
    const Impl& impl() const { return *impl_; }

private:
    std::vector<ReferenceView> views_;
    CameraIntrinsics intrinsics_;
    ModelOptions options_;
    HeadingBins headingBins_;
    std::vector<int> cells_;
    std::unique_ptr<Impl> impl_;
};

/// Serialises a model (views with poses, labels, database flags, keypoints
/// and descriptors; intrinsics; options) to a versioned byte string with a
/// CRC-32 trailer, for the map file's "geo.<place id>" sections (geo_map.h).
std::string serializeGeometricModel(const GeometricModel& model);
/// Parses serializeGeometricModel's output and rebuilds the index. Errors:
/// kCorrupt naming what is wrong (magic, version, truncation, checksum,
/// out-of-range value); never crashes on arbitrary input.
Result<GeometricModel> deserializeGeometricModel(const std::string& bytes);

// ---------------------------------------------------------------------------
// Localization

enum class SearchMode { kIndexed, kLinear };

/// The robust estimator of the verification step (cv::findEssentialMat and
/// cv::findHomography). kUsacFast is the default: measured (geometric_benchmark
/// BM_RelativePose) it is the fastest of the three, and plain kRansac, which
/// has no local optimisation, misses the half-degree rotation accuracy on the
/// synthetic two-view test (0.7-0.9 degrees).
enum class RansacMethod { kRansac, kUsacFast, kUsacAccurate };

/// How GeometricFix::cell is chosen. kVote is the dissertation's answer: the
/// cell with most cluster-supported matches. kPose: the cell whose centre is
/// nearest the verified continuous position, when there is one (else the
/// vote). On a 1 ft grid the neighbouring cells see nearly the same scene, so
/// the vote often picks a neighbour while the verification, which measures
/// parallax, tells them apart (docs/geometric.md, grid section).
enum class CellDecision { kVote, kPose };

struct RelativePoseOptions {
    double thresholdPx = 2.0;  ///< inlier threshold in the second image's pixels
    int minInliers = 12;
    RansacMethod method = RansacMethod::kUsacFast;
    int maxIterations = 1000;
    double confidence = 0.999;
    /// Also fit a pure rotation (RelativePose::rotationInliers, pureRotation).
    bool pureRotation = false;
};

/// Resection of the query from points triangulated between posed references
/// (resectFromPosedViews).
struct ResectionOptions {
    double minBaselineM = 0.5;  ///< reference pairs closer than this are skipped
    /// Ratio test of the reference-to-reference matches (looser than the
    /// query's: the known poses reject wrong ones by reprojection).
    double ratio = 0.9;
    /// Each verified view is also paired with up to `partners` other views of
    /// the place within maxPartnerDistanceM whose yaw differs by at most
    /// maxPartnerYawDeg, nearest first (survey neighbours).
    int partners = 4;
    /// A matched reference is triangulated against its pairedWith nearest
    /// other references (verified or partners) at least minBaselineM away.
    int pairedWith = 4;
    double maxPartnerDistanceM = 20.0;
    double maxPartnerYawDeg = 45.0;
    /// Angle between a point's rays from the two references. Small: the
    /// covariance already weighs a weakly triangulated point down, and on
    /// the demo drive 0.25 resected 132 frames (1.0: 83) with the error
    /// median 0.23 m (1.0: 0.42 m).
    double minParallaxDeg = 0.25;
    double thresholdPx = 2.0;  ///< reprojection error of a triangulated or resected point
    int minPoints = 6;         ///< resection inliers needed (at least 6)
    double maxTiltDeg = 15.0;  ///< the free (6-DoF) resection's tilt of the vertical
    /// Keypoint position noise (pixels, one sigma) in the references and the
    /// query: the triangulated points' uncertainty and the weights of the
    /// planar fit follow from it; the covariance is scaled up by the fit's
    /// chi-square per degree of freedom when that exceeds one.
    double pixelSigmaPx = 1.0;
};

struct LocalizeOptions {
    SearchMode search = SearchMode::kIndexed;
    CellDecision cellDecision = CellDecision::kPose;
    double ratio = 0.8;  ///< nearest clearly closer than the second
    ClusterOptions cluster;
    int indexNeighbours = 24;      ///< k of the one kNN query (indexed mode)
    int indexChecks = 64;          ///< FLANN leaves visited per query (32: see docs/geometric.md)
    int minQueryKeypoints = 20;    ///< fewer: refusal
    int minClusteredMatches = 10;  ///< winning cell needs this many: else refusal
    bool continuous = true;        ///< verify views and estimate a continuous pose
    int maxVerifyViews = 4;        ///< best views verified geometrically
    int minInliers = 12;           ///< a view's RANSAC inliers to count
    double ransacThresholdPx = 2.0;
    RansacMethod ransac = RansacMethod::kUsacFast;
    int ransacMaxIterations = 1000;
    double ransacConfidence = 0.999;
    /// Plausibility of a verified view's relative rotation for a camera level
    /// on the vehicle, as in the survey (negative: off). A rotation that tilts
    /// the vertical axis by more than this is refused: the matches that
    /// support it are wrong (repeated structures; docs/geometric.md).
    double maxTiltDeg = 15.0;
    /// Refuse a rotation-only verified view whose relative yaw leaves the two
    /// fields of view without overlap (|yaw change| at least half the sum of
    /// both horizontal fields of view): from one standpoint the views cannot
    /// have seen the same points. (With a baseline they can: cameras around
    /// an object, as on the Strecha fountain.)
    bool requireFieldOverlap = true;
    /// Heading consensus: of the verified views, only the largest set whose
    /// implied query yaws agree within consensusYawDeg (ties: more inliers)
    /// gives the continuous pose; views outside it are dropped. Repeated
    /// structures (a striped fence, a row of flags) let wrong views pass the
    /// RANSAC test with a wrong rotation, and they rarely agree with each
    /// other (docs/geometric.md, survey drives).
    double consensusYawDeg = 10.0;
    /// A continuous pose needs at least this many verified views in that
    /// consensus (1: one verified view suffices). The daemon asks for 2.
    int minAgreeingViews = 1;
    /// Early exit: stop verifying once this many verified rotation-only views
    /// agree on the heading within agreeYawDeg (0: always verify
    /// maxVerifyViews). Views with a baseline never stop it: the position
    /// needs their bearings.
    int agreeingViews = 2;
    double agreeYawDeg = 2.0;
    /// Standpoint search (0: off, the default): verify the best-supported view
    /// of each of this many cells (ranked by that view's cluster support; no
    /// early exit), fit a pure rotation to each, and take the view a rotation
    /// explains best (at least minInliers) as the query's standpoint: the
    /// continuous position is that reference's position and the heading its
    /// rotation's (PositionSource::kStandpoint). For grid maps, where a cell's
    /// views share one position and the neighbouring cells look alike.
    int standpointCells = 0;
    /// Weight of the "near the verified references" prior relative to the
    /// bearing constraints (resolves the position along a line of references).
    double interpolationPriorWeight = 0.005;
    /// How the continuous position is solved (not used by the standpoint
    /// search). Resection (PositionSource::kResected, resectFromPosedViews):
    /// the agreeing verified views and their survey neighbours triangulate
    /// scene points from the references' known poses, and the query is
    /// resected from its matches to them; its own check (resection inliers)
    /// replaces minAgreeingViews. Only for maps whose reference cameras are
    /// level at one height (a survey from the vehicle, KITTI), not hand-held
    /// ones (Strecha), so off by default.
    enum class PositionSolve {
        kBearings,  ///< the verified views' bearings (kTriangulated, kReference)
        /// Resection; when it fails, the bearings' solve.
        kResectionOrBearings,
        /// Resection; when it fails, no continuous pose (the daemon's choice:
        /// on the demo drive the bearings' answers left after resection were
        /// 9.2 m median off with a 1.1 m sigma).
        kResectionOnly,
    };
    PositionSolve positionSolve = PositionSolve::kBearings;
    ResectionOptions resect;
    /// Time budget: when set, the stage checks now() between steps and stops
    /// once now() >= deadlineNs, returning the best answer so far.
    std::optional<MonotonicNs> deadlineNs;
    std::function<MonotonicNs()> now;
};

/// How the continuous position was obtained.
enum class PositionSource {
    kNone,          ///< no continuous position (bin answer only)
    kTriangulated,  ///< bearings and positions of two or more verified references
    kReference,     ///< one verified reference only: its position, wide covariance
    kStandpoint,    ///< the reference a pure rotation explains best (standpoint search)
    /// Resected from scene points triangulated between two or more verified
    /// references with known poses (resectFromPosedViews): metric along the
    /// line of the references, where bearings are not.
    kResected,
};

struct VerifiedView {
    int view = 0;
    int matches = 0;  ///< ratio-test matches the verification started from
    int inliers = 0;
    bool rotationOnly = false;  ///< a pure rotation explained the matches
    double yawRad = 0.0;        ///< the query's yaw implied by this view
    double tiltRad = 0.0;       ///< the relative rotation's tilt of the vertical axis
    int rotationInliers = 0;    ///< RelativePose::rotationInliers (standpoint search only)
};

struct GeometricFix {
    int cell = 0;      ///< the answer's cell label (LocalizeOptions::cellDecision)
    int voteCell = 0;  ///< the cell with most cluster-supported matches (dissertation)
    /// The cell whose centre is nearest the continuous position, if any.
    std::optional<int> poseCell;
    bool cellFromPose = false;     ///< cell == *poseCell by CellDecision::kPose
    int cellClusteredMatches = 0;  ///< the vote cell's cluster-supported matches
    int secondCellClusteredMatches = 0;
    std::optional<int> headingBin;  ///< winning heading bin in the vote cell
    int headingClusteredMatches = 0;
    /// The bin answer: the cell's position (mean of its views) and the bin's
    /// yaw (or the yaw of its best view when bins carry no yaw meaning).
    SitePose binPose;
    /// The continuous answer with covariance, when verification succeeded.
    std::optional<SitePose> pose;
    PositionSource positionSource = PositionSource::kNone;
    std::vector<VerifiedView> verified;
    int agreeingViews = 0;  ///< verified views in the heading consensus (used for the pose)
    int queryKeypoints = 0;
    bool budgetExhausted = false;  ///< stopped at the deadline: answer is partial
    std::string note;              ///< what was skipped and why (budget, too few inliers)
};

/// Localizes a query image's features inside the place. Errors
/// (kUnavailable, message starting "no geometric fix: "): too few query
/// keypoints or no cell with enough clustered matches; kTimeout when the
/// deadline passed before any answer existed; kInvalidArgument on bad input.
Result<GeometricFix> localizeGeometric(const GeometricModel& model, const ImageFeatures& query,
                                       const CameraIntrinsics& queryIntrinsics,
                                       const LocalizeOptions& options);

/// extractFeatures then localizeGeometric under the same time budget (the
/// whole stage for one frame).
Result<GeometricFix> localizeGeometricImage(const GeometricModel& model, const cv::Mat& image,
                                            const FeatureOptions& features,
                                            const CameraIntrinsics& queryIntrinsics,
                                            const LocalizeOptions& options);

/// Relative pose of a second camera with respect to a first from matched
/// pixels (RANSAC on the essential matrix after normalising each side with its
/// intrinsics). rotation maps first-camera coordinates to second-camera ones
/// (x2 = R x1 + t); translation has unit norm. Errors: fewer than 5 points,
/// or RANSAC found fewer than minInliers inliers (kUnavailable).
struct RelativePose {
    cv::Matx33d rotation;
    cv::Vec3d translation;
    int inliers = 0;
    bool rotationOnly = false;
    /// With RelativePoseOptions::pureRotation: the matches a pure rotation
    /// (no translation, fitted robustly) explains within the threshold:
    /// nearly all of them when the second camera stands where the first
    /// stood, fewer the farther it stands (parallax); and that rotation.
    int rotationInliers = 0;
    cv::Matx33d pureRotation = cv::Matx33d::eye();
    /// Per input match: nonzero when it is an inlier of the returned model
    /// (the essential matrix after the cheirality check, or the rotation's
    /// homography when rotationOnly).
    std::vector<unsigned char> inlierMask;
};
Result<RelativePose> estimateRelativePose(const std::vector<cv::Point2f>& firstPx,
                                          const CameraIntrinsics& first,
                                          const std::vector<cv::Point2f>& secondPx,
                                          const CameraIntrinsics& second,
                                          const RelativePoseOptions& options);
/// The same with the default estimator settings.
Result<RelativePose> estimateRelativePose(const std::vector<cv::Point2f>& firstPx,
                                          const CameraIntrinsics& first,
                                          const std::vector<cv::Point2f>& secondPx,
                                          const CameraIntrinsics& second, double thresholdPx,
                                          int minInliers);

/// One verified reference view as resection input: its pose in the site
/// frame (the camera level at the height of every other reference), its
/// features (not owned; they outlive the call) and the query's matches to it
/// as (query keypoint index, reference keypoint index).
struct PosedMatches {
    SitePose pose;
    const ImageFeatures* features = nullptr;
    std::vector<std::pair<int, int>> matches;
};

/// The query's planar pose (x, y, yaw; level camera at the references'
/// height) from scene points triangulated between posed references: every
/// pair of references at least minBaselineM apart is matched (ratio test)
/// and its matches triangulated from the known poses, kept when in front of
/// both, within thresholdPx of both and with at least minParallaxDeg between
/// the rays. A query match to a reference keypoint with a point gives a 2D-3D
/// correspondence; RANSAC resection (cv::solvePnPRansac) finds the consistent
/// ones, and a Levenberg-Marquardt fit of x, y and yaw on them, each point
/// weighted by its pixel covariance (keypoint noise plus the point's
/// triangulation uncertainty seen from the query), gives the pose and its
/// covariance.
/// Errors (kUnavailable): no pair with a baseline, too few correspondences or
/// resection inliers, a tilted free resection.
struct Resection {
    SitePose pose;
    int points = 0;   ///< 2D-3D correspondences offered to the resection
    int inliers = 0;  ///< of them, consistent with the pose
    double rmsPx = 0.0;
};
Result<Resection> resectFromPosedViews(const std::vector<PosedMatches>& references,
                                       const CameraIntrinsics& referenceIntrinsics,
                                       const std::vector<cv::Point2f>& queryPx,
                                       const CameraIntrinsics& queryIntrinsics,
                                       const ResectionOptions& options);

/// The yaw change (radians, CCW positive seen from above) of the second camera
/// relative to the first for a camera with x right, y down, z forward.
double yawChangeRad(const cv::Matx33d& rotationFirstToSecond);

}  // namespace camploc::localize
