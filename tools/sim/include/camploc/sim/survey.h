// Survey generation: the images a map is built from.
//
// Per place, N images sampled in one of two ways:
//  - random (the default): random positions inside the place's extent, clear
//    of structures, random headings, each image under its own conditions;
//  - drive: as a rover driving the place graph would see the place (the
//    dissertation's survey: images captured while driving through each
//    place): positions on the straight tracks between the place's centroid
//    and its neighbours' centroids (the tracks `sim drive` follows), headings
//    along the track either way within a spread, and a few drives each under
//    one weather drawn from the mix (shared by every place, as one drive
//    passes through all of them).
// For every survey grid
// of a place, the dissertation's lattice: each cell x each heading bin x M
// images with small pose jitter. Output folder:
//   site.yaml      site description (localize::saveSiteDescription)
//   manifest.csv   survey manifest (localize::saveSurveyManifest)
//   camera.yaml    the camera's intrinsics, size, height and pitch
//   images/<place>/NNNNN.png, images/<grid>/cCC_hH_NN.png
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <camploc/mapping/survey.h>
#include <camploc/sim/conditions.h>
#include <camploc/sim/renderer.h>

namespace camploc::sim {

/// How the place images of a survey are posed (see above).
enum class PlaceSampling { kRandom, kDrive };

struct SurveyOptions {
    int imagesPerPlace = 300;
    PlaceSampling sampling = PlaceSampling::kRandom;
    int drives = 2;                     ///< drive sampling: passes, each under one weather
    double driveHeadingSpreadDeg = 10;  ///< drive sampling: uniform +- about the track heading
    double driveLateralSpreadM = 1.0;   ///< drive sampling: uniform +- across the track
    int imagesPerGridCellHeading = 20;
    double gridJitterM = 0.01;      ///< uniform +- jitter of grid positions
    double gridJitterYawDeg = 1.0;  ///< uniform +- jitter of grid headings
    double clearanceM = 0.6;        ///< keep the camera this far from solid structures
    /// Place images: keep the camera this far inside the place's extent
    /// polygon (0: anywhere in it). Views from near an edge look like the
    /// neighbour's views from the other side; a margin leaves them out.
    double edgeMarginM = 0.0;
    std::uint64_t seed = 1;
    std::vector<std::string> places;  ///< place names to survey; empty = all
    bool placeImages = true;
    bool gridImages = true;
    ConditionMix outdoorMix;
    ConditionMix indoorMix{.indoor = true};
    std::string imageExtension = "png";  ///< png (lossless) or jpg
    int jobs = 1;                        ///< rendering threads; output does not depend on it

    /// Both mixes vary nothing: overcast, no noise, blur, blowing snow, flat
    /// light, low sun or exposure spread (the indoor mix stays indoor).
    void varyNothing();
};

/// One image to render: its manifest row, its conditions and its seed.
struct SurveyTask {
    localize::SurveyImage image;
    Conditions conditions;
    std::uint64_t seed = 0;
};

/// Plans the survey (poses, conditions, seeds, file names) deterministically
/// from the options. Throws std::runtime_error when a place has no free
/// position or a named place does not exist.
std::vector<SurveyTask> planSurvey(const Scene& scene, const SurveyOptions& options);

struct SurveySummary {
    std::size_t placeImages = 0;
    std::size_t gridImages = 0;
    std::filesystem::path manifest;
    std::filesystem::path site;
    std::filesystem::path camera;
};

/// Called from the calling thread with (images done, images total).
using ProgressFn = std::function<void(std::size_t, std::size_t)>;

/// Renders and writes the survey into `folder` (created if needed). Throws
/// std::runtime_error naming the file on a write failure.
SurveySummary writeSurvey(const Renderer& renderer, const SurveyOptions& options,
                          const std::filesystem::path& folder, const ProgressFn& progress = {});

/// camera.yaml text for a camera model.
std::string formatCameraYaml(const CameraModel& camera);

/// Writes an image file (png or jpg by extension), atomically. Throws
/// std::runtime_error naming the file.
void writeImageFile(const cv::Mat& image, const std::filesystem::path& path);

}  // namespace camploc::sim
