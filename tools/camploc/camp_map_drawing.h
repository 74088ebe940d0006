// Top-down drawing of a camp for the PNGs of `camploc route` and `camploc
// replay report`: the site's bounds, a site-to-pixel projection, place
// extents (restricted ones shaded, optionally hatched), edges, place labels
// and a scale. Each command keeps its own look through the style structs;
// presentation only, so it lives with the tools.
#pragma once

#include <functional>
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <camploc/site/site.h>

namespace camploc::tools {

/// A place's drawing anchor: its centroid, else the mean of its extent.
std::optional<Eigen::Vector2d> placeCentre(const localize::Place& place);

/// Bounds of the site's extents and centroids, in metres.
struct SiteBounds {
    double minX, minY, maxX, maxY;
    void grow(double x, double y);
    bool empty() const;  ///< nothing was added
};
SiteBounds siteBounds(const localize::SiteDescription& site);

/// Site metres (x east, y north) to image pixels.
using CampProjection = std::function<cv::Point(double xM, double yM)>;

struct PlaceStyle {
    std::optional<cv::Scalar> fill;  ///< every place; none: only restricted ones are filled
    cv::Scalar restrictedFill;
    std::optional<cv::Scalar> hatch;  ///< hatch lines over restricted places
    cv::Scalar outline;
    int outlineWidth = 1;
    cv::Scalar restrictedOutline;
    int restrictedOutlineWidth = 1;
};
/// Extents (three corners or more) of every place.
void drawPlaces(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
                const PlaceStyle& style);

struct EdgeStyle {
    bool viaWaypoints = false;  ///< through the edge's waypoints (else straight)
    cv::Scalar colour;
    std::optional<cv::Scalar> restrictedColour;  ///< for edges to a restricted place
};
/// Edges between the places' centres.
void drawEdges(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
               const EdgeStyle& style);

struct LabelStyle {
    /// true: "ID NAME" on one line beside the centre; false: the id beside,
    /// the name centred below.
    bool oneLine = true;
    int dotRadiusPx = 3;
    cv::Scalar dot;
    bool dotAntialiased = false;
    cv::Scalar ink;
    std::optional<cv::Scalar> restrictedInk;
};
void drawPlaceLabels(cv::Mat& img, const localize::SiteDescription& site, const CampProjection& px,
                     const LabelStyle& style);

/// A scale: a `lengthM` bar with its length written beside it, at the
/// bottom left.
void drawScaleBar(cv::Mat& img, double pxPerM, double lengthM);
/// A scale written as text, "scale: 10 m = N px", at the bottom left.
void drawScaleText(cv::Mat& img, double pxPerM);

}  // namespace camploc::tools
