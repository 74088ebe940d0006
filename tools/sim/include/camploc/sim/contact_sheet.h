// Contact sheets: a grid of labelled sample renders, for docs and for eyeballing.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/sim/renderer.h>

namespace camploc::sim {

struct ContactTile {
    std::string placeName;
    std::string conditions = "overcast";  ///< preset(s) or key=value list
};

/// Renders each tile at its place's centroid, looking the way that shows
/// the most faces (ties: the first of 16 headings), labels it with the place
/// and conditions, and arranges the tiles `columns` wide at `scale`.
/// Errors name an unknown place or bad conditions.
Result<cv::Mat> makeContactSheet(const Renderer& renderer, const std::vector<ContactTile>& tiles,
                                 int columns, double scale, std::uint64_t seed);

/// The heading (radians) of the 16 tried at a point that shows the most faces.
double bestViewYawRad(const Renderer& renderer, const Eigen::Vector2d& atM);

}  // namespace camploc::sim
