// Evaluation of stage 2 on posed image sets (docs/geometric.md): public
// datasets with metric camera poses are reduced to the site frame's planar
// pose (x, y, yaw about the vertical), reference views are built from some
// images and the others are localized against them.
//
// Offline tooling shared by `camploc eval geo` and the regression tests: it
// reads dataset files and decodes images (no devices). Loaders throw
// std::runtime_error naming the file on bad input.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/geometric/geometric.h>

namespace camploc::localize {

struct PosedImage {
    std::filesystem::path image;
    SitePose pose;  ///< planar ground truth in the dataset's levelled frame
};

struct PosedDataset {
    std::string name;
    std::vector<PosedImage> images;
    CameraIntrinsics intrinsics;  ///< of the images after `downscale`
    double downscale = 1.0;       ///< images are resized by this before extraction
    /// Every camera level at one height (a vehicle's), so resection applies
    /// (LocalizeOptions::positionSolve): KITTI yes, Strecha's hand-held no.
    bool levelCameras = false;
};

/// Strecha fountain-P11: images/NNNN.jpg and gt_dense_cameras/NNNN.jpg.camera
/// (K, distortion, R camera-to-world, centre, size). The vertical is the mean
/// camera up axis; yaw is the optical axis's direction in the levelled plane.
Result<PosedDataset> loadStrechaFountain(const std::filesystem::path& folder, double downscale);

/// KITTI odometry sequence: image_l/NNNNNN.png, poses.txt (3x4 camera-to-world
/// per frame), calib.txt (first line P0: fx, cx, fy, cy). Vertical as above.
Result<PosedDataset> loadKittiSequence(const std::filesystem::path& folder);

/// Converts camera-to-world rotations and centres (camera x right, y down,
/// z forward) to planar poses: up = normalised mean of the cameras' -y axes,
/// x axis = the world x axis projected onto the horizontal plane.
std::vector<SitePose> levelPoses(const std::vector<cv::Matx33d>& cameraToWorld,
                                 const std::vector<cv::Vec3d>& centres);

struct EvalSample {
    int image = 0;
    SitePose truth;
    SitePose estimate;           ///< continuous pose if any, else the cell answer
    bool fix = false;            ///< a geometric fix (cell answer) was given
    bool continuous = false;     ///< with a continuous pose
    std::string refusal;         ///< why not, when !fix
    int nearestReference = -1;   ///< the reference nearest to the truth (dataset index)
    int answeredReference = -1;  ///< the winning cell's view (dataset index)
    double positionErrorM = 0;   ///< continuous pose if any, else the cell answer
    double headingErrorDeg = 0;
    double positionSigmaM = 0;  ///< from the published covariance
    double headingSigmaDeg = 0;
    double stageMs = 0;  ///< localizeGeometric wall time (single thread)
};

struct EvalSummary {
    int queries = 0;
    int fixes = 0;
    int continuous = 0;
    int nearestReferenceChosen = 0;
    double medianPositionErrorM = 0;
    double p90PositionErrorM = 0;
    double medianHeadingErrorDeg = 0;
    double p90HeadingErrorDeg = 0;
    double medianStageMs = 0;
};

using EvalProgress = std::function<void(int done, int total)>;

/// Extracts features of every image once, then for each query set builds a
/// model from its reference set (each reference view its own cell) and
/// localizes the queries. `folds` pairs (references, queries) by dataset index.
std::vector<EvalSample> evaluatePosedDataset(
    const PosedDataset& data,
    const std::vector<std::pair<std::vector<int>, std::vector<int>>>& folds,
    const FeatureOptions& features, const LocalizeOptions& options,
    const EvalProgress& progress = {});

/// Leave-one-out folds over n images.
std::vector<std::pair<std::vector<int>, std::vector<int>>> leaveOneOutFolds(int n);
/// Even indices as references, odd as queries.
std::vector<std::pair<std::vector<int>, std::vector<int>>> alternateFolds(int n);

EvalSummary summarize(const std::vector<EvalSample>& samples);

// ---------------------------------------------------------------------------
// Grid evaluation (dissertation section 5.2, Table B.1)

/// The images of one geometric survey grid of a survey folder (manifest.csv
/// and camera.yaml as written by `camploc sim survey`), with their cell and
/// heading-bin labels.
struct GridDataset {
    std::string name;
    std::vector<PosedImage> images;  ///< pose = the rendered (jittered) pose
    std::vector<int> cells;          ///< per image: row-major cell index
    std::vector<int> headingBins;    ///< per image: heading bin
    CameraIntrinsics intrinsics;
    HeadingBins bins;  ///< bin k's yaw, from the labelled poses
};

/// Reads grid `grid` from `surveyFolder`/manifest.csv and the intrinsics from
/// `surveyFolder`/camera.yaml. Throws std::runtime_error naming the file (and
/// the grid names present when `grid` is not).
Result<GridDataset> loadSurveyGrid(const std::filesystem::path& surveyFolder,
                                   const std::string& grid);

/// k folds stratified like the dissertation's ten-fold procedure: the images
/// of each (cell, heading bin) are shuffled (seeded) and dealt round robin, so
/// every fold holds images of every cell (and of every heading when there
/// are at least k images per cell and heading). Fold i's queries are its
/// images, its references all other images.
std::vector<std::pair<std::vector<int>, std::vector<int>>> stratifiedFolds(
    const std::vector<int>& cells, const std::vector<int>& headingBins, int k, std::uint64_t seed);

/// Adds zero-mean Gaussian noise of `variance` on [0, 1] intensities (the
/// dissertation's 0.003 is a standard deviation of 14 grey levels) to an
/// 8-bit image, clipped; deterministic for a seed.
cv::Mat addGaussianNoise(const cv::Mat& image, double variance, std::uint64_t seed);

struct GridEvalOptions {
    int folds = 10;
    std::uint64_t seed = 1;
    double noiseVariance = 0.0;  ///< added to every image (references and queries)
    ModelOptions model;          ///< e.g. the selection rule
};

struct GridSample {
    int image = 0;
    int fold = 0;
    int cell = 0;        ///< truth
    int headingBin = 0;  ///< truth
    SitePose truth;
    bool fix = false;
    int estimatedCell = -1;
    int estimatedHeadingBin = -1;  ///< -1: no heading answer
    bool continuous = false;
    SitePose estimate;  ///< continuous pose if any, else the bin answer
    double positionErrorM = 0;
    double headingErrorDeg = 0;
    double stageMs = 0;  ///< localizeGeometric wall time (single thread)
    std::string refusal;
    // Diagnostics of the cell decision.
    int voteCell = -1;  ///< the cell with most cluster-supported matches (dissertation)
    int poseCell = -1;  ///< the cell nearest the continuous position (-1: none)
    int cellClusteredMatches = 0;
    int secondCellClusteredMatches = 0;
    /// The verified views, "cell:inliers:rotationInliers:r" (rotation only) or
    /// ":t" (with a baseline), separated by spaces, in verification order.
    std::string verifiedViews;
};

struct GridSummary {
    int queries = 0;
    int fixes = 0;
    int continuous = 0;
    double locationAccuracy = 0;      ///< cell right, over all queries (a refusal is wrong)
    double voteLocationAccuracy = 0;  ///< the same for the vote's cell (dissertation)
    double orientationAccuracy = 0;   ///< heading bin right, over all queries
    double medianPositionErrorM = 0;  ///< over fixes (continuous pose, else bin answer)
    double p90PositionErrorM = 0;
    double medianHeadingErrorDeg = 0;
    double p90HeadingErrorDeg = 0;
    double medianStageMs = 0;
};

/// Extracts features of every image once (after the noise, if any), then per
/// fold builds a grid model from the other folds and localizes the fold's
/// images.
std::vector<GridSample> evaluateGrid(const GridDataset& data, const GridEvalOptions& grid,
                                     const FeatureOptions& features, const LocalizeOptions& options,
                                     const EvalProgress& progress = {});

GridSummary summarizeGrid(const std::vector<GridSample>& samples);

}  // namespace camploc::localize
