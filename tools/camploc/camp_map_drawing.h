// Top-down drawing of a camp for the PNGs of `camploc route` and `camploc
// replay report`: the site's bounds, a site-to-pixel projection, place
// extents (restricted ones shaded, optionally hatched), edges, place labels
// and a scale. Each command keeps its own look through the style structs;
// presentation only, so it lives with the tools.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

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

/// A map's image size and projection.
struct CampCanvas {
    cv::Size size;
    double pxPerM = 1.0;
    CampProjection px;
};
/// `camploc replay report --png`: the bounds fitted into a sizePx square with
/// marginPx around them, below a headerPx title band.
CampCanvas fittedCanvas(const SiteBounds& bounds, int sizePx, int marginPx, int headerPx);
/// `camploc route --png`: pxPerM, marginM around the bounds, headerPx above
/// and footerPx below.
CampCanvas scaledCanvas(const SiteBounds& bounds, double pxPerM, double marginM, int headerPx,
                        int footerPx);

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

/// One line of a place label, as cv::putText draws it.
struct LabelText {
    std::string text;
    cv::Point origin;  ///< bottom left of the text (cv::putText's org)
    int font = 0;
    double scale = 1.0;
};
/// A place's label: its text lines and the box that holds them.
struct PlaceLabel {
    int placeId = 0;
    cv::Point anchor;  ///< the place's centre
    std::vector<LabelText> texts;
    cv::Rect box;        ///< the lines' cv::getTextSize boxes (baseline included), 1 px around
    bool moved = false;  ///< not at the style's usual position (drawn with a leader line)
};
/// Where drawPlaceLabels writes each place's label on a `canvas`-sized
/// image, so that no two overlap: each in turn takes the style's usual
/// position beside its centre or, when that box meets a label placed before
/// or another place's dot or leaves the canvas, the first free one of a few alternatives (mirrored
/// to the other side of the centre or centred on it, then one to three text
/// heights above or below, each of those three ways); when none is free, the one that overlaps the
/// placed labels and the dots least. No label covers another place's
/// dot (centreDot), nor a moved one its own, where a free position exists. Places without a centre
/// have no label.
std::vector<PlaceLabel> placeLabels(const localize::SiteDescription& site, const CampProjection& px,
                                    const LabelStyle& style, cv::Size canvas);
/// The box of the dot drawPlaceLabels draws at a place's centre.
cv::Rect centreDot(cv::Point anchor, const LabelStyle& style);
/// Draws the centre dots and the labels of placeLabels and returns them.
std::vector<PlaceLabel> drawPlaceLabels(cv::Mat& img, const localize::SiteDescription& site,
                                        const CampProjection& px, const LabelStyle& style);

/// A scale: a `lengthM` bar with its length written beside it, at the
/// bottom left.
void drawScaleBar(cv::Mat& img, double pxPerM, double lengthM);
/// A scale written as text, "scale: 10 m = N px", at the bottom left.
void drawScaleText(cv::Mat& img, double pxPerM);

}  // namespace camploc::tools
