// Building the geometric stage's per-place models from a survey (see
// docs/formats.md "Survey camera").
//
// Reference views come from the survey's posed images: an image with a grid
// label becomes a view of that grid cell and heading bin (the dissertation's
// lattice); any other posed image becomes a free posed view (its own cell).
// Images without a pose are not used by this stage.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <camploc/core/progress.h>
#include <camploc/core/result.h>
#include <camploc/geometric/geometric.h>
#include <camploc/mapping/survey.h>
#include <camploc/site/site.h>

namespace camploc::localize {

/// Builds per-place models from the survey's posed images (grid images: cell
/// and heading bin from their label; other posed images: free posed views),
/// extracting SIFT on both cores, with progress. Per place, at most
/// model.maxViewsPerPlace views are kept (farthest-point sampling over
/// position and heading, deterministic) and each view's keypoints are capped
/// so the place holds at most model.maxKeypointsPerPlace. Places without
/// posed images get a null entry. Errors name the image that failed to load.
Result<std::vector<std::unique_ptr<GeometricModel>>> buildGeometricModels(
    const SurveyManifest& survey, const SiteDescription& site, const CameraIntrinsics& intrinsics,
    const FeatureOptions& features, const ModelOptions& model, const ProgressFn& progress = {});

/// The survey camera, as the simulator writes it next to a survey
/// (camera.yaml, docs/formats.md "Survey camera").
struct SurveyCamera {
    CameraIntrinsics intrinsics;
    int widthPx = 0;
    int heightPx = 0;
};

/// Reads camera.yaml: a top-level `camera:` map with fx_px, fy_px, cx_px,
/// cy_px, width_px, height_px (required) and model (pinhole), height_m,
/// pitch_deg (optional). Throws ConfigError naming file, line and key
/// (start-up path).
SurveyCamera loadSurveyCamera(const std::filesystem::path& path);

/// Farthest-point sampling of at most `count` of `poses` (indices, in the
/// order picked; all of them when count <= 0 or count >= poses.size()). The
/// distance is the planar distance in metres plus yawWeightMPerRad times the
/// absolute heading difference; the first pose is always picked first and
/// ties go to the lower index, so the result is deterministic.
std::vector<std::size_t> samplePosesFarthest(const std::vector<SitePose>& poses, int count,
                                             double yawWeightMPerRad = 1.0);

}  // namespace camploc::localize
