// The survey manifest: the images a map is built from, with their labels.
//
// CSV with this exact header (docs/formats.md):
//   image,place_id,x_m,y_m,yaw_deg,grid,cell,heading_bin,conditions
// - image: path relative to the manifest's folder
// - place_id: the site place the image was taken in
// - x_m, y_m, yaw_deg: the camera pose in the site frame (yaw CCW from east,
//   degrees), or all three empty when unknown
// - grid, cell, heading_bin: for images of a geometric survey grid (see
//   SurveyGrid), the grid's name, the row-major cell index and the heading
//   bin; all three empty otherwise
// - conditions: free text without commas, e.g. "overcast;noise"
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <camploc/core/pose.h>

namespace camploc::localize {

struct SurveyGridLabel {
    std::string grid;
    int cell = 0;
    int headingBin = 0;
};

struct SurveyImage {
    std::filesystem::path image;  ///< relative to the manifest's folder
    int placeId = 0;
    std::optional<SitePose> pose;  ///< covariance unused
    std::optional<SurveyGridLabel> gridLabel;
    std::string conditions;
};

struct SurveyManifest {
    std::filesystem::path folder;  ///< the manifest's folder; images are relative to it
    std::vector<SurveyImage> images;

    std::filesystem::path imagePath(const SurveyImage& img) const { return folder / img.image; }
};

inline constexpr const char* kSurveyManifestHeader =
    "image,place_id,x_m,y_m,yaw_deg,grid,cell,heading_bin,conditions";

/// Reads a manifest; a bad header, field or line is a std::runtime_error
/// "manifest.csv:12: yaw_deg: expected a number, found 'abc'".
SurveyManifest loadSurveyManifest(const std::filesystem::path& path);
/// Formats a manifest as CSV text; throws std::invalid_argument if a field
/// would need quoting (a comma or newline in a path or conditions).
std::string formatSurveyManifest(const std::vector<SurveyImage>& images);
/// Writes atomically. Throws std::runtime_error.
void saveSurveyManifest(const std::vector<SurveyImage>& images, const std::filesystem::path& path);

}  // namespace camploc::localize
