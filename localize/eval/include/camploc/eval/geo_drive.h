// Stage 2 alone on a drive with ground truth: each frame localized in the
// geometric model of its true place (stage 1 assumed right), with the
// daemon's stage-2 options. It isolates the continuous pose and its
// published sigma from the place recognition: per position source, how far
// the poses are off and how often the published sigma covers the error.
// The frames come through a loader, so this runs on any recording format
// (`camploc eval geo-drive` reads camploc recordings).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/core/frame.h>
#include <camploc/core/pose.h>
#include <camploc/core/progress.h>
#include <camploc/core/result.h>
#include <camploc/geometric/geometric.h>
#include <camploc/localizer/site_map.h>

namespace camploc::localize {

/// The drive: ground truth per frame (empty where there is none) and how to
/// load frame i's image.
struct GeoDriveInput {
    std::vector<std::optional<GroundTruth>> truth;
    std::function<Result<cv::Mat>(std::size_t frame)> load;
};

/// One frame localized in its true place's model.
struct GeoDriveSample {
    std::size_t frame = 0;
    int placeId = -1;
    bool fix = false;
    PositionSource source = PositionSource::kNone;
    int verified = 0;
    int rotationOnly = 0;
    int bestInliers = 0;
    double positionErrorM = 0;
    double headingErrorDeg = 0;
    double positionSigmaM = 0;  ///< sqrt of the larger eigenvalue of the xy covariance
    double headingSigmaDeg = 0;
    double nearestViewM = 0;  ///< truth to the nearest reference view of the place
    SitePose truth;
    SitePose estimate;
    std::string views;  ///< verified views: "view@x;y;yaw_deg:inliers[r]" joined by spaces
    std::string refusal;
};

struct GeoDriveReport {
    std::vector<GeoDriveSample> samples;
    /// Frames left out: no truth, outside every place, or in a place without
    /// a geometric model.
    std::size_t skipped = 0;
};

/// Localizes every `every`-th frame of `input` in the model of its true
/// place with `features` and `options` (no deadline). The error is the
/// loader's, naming the frame.
Result<GeoDriveReport> evaluateGeoDrive(const SiteMap& map, const GeoDriveInput& input,
                                        const FeatureOptions& features,
                                        const LocalizeOptions& options, int every = 1,
                                        const ProgressFn& progress = {});

/// "triangulated", "reference", "standpoint", "resected" or "none".
const char* toString(PositionSource source);

/// The summary table's header (two lines, Markdown) and one row over `rows`
/// (all fixes).
std::string geoDriveTableHeader();
std::string geoDriveTableRow(const std::string& name,
                             const std::vector<const GeoDriveSample*>& rows);
/// The per-frame CSV (header and one line per sample).
std::string geoDriveCsv(const std::vector<GeoDriveSample>& samples);

}  // namespace camploc::localize
