// The site description: the places of a camp, their adjacency, and where the
// site frame sits on the Earth.
//
// File format (YAML), written by the camp simulator and read by the map
// builder; see docs/formats.md:
//
//   site:
//     name: northgrip-sample
//     origin: {latitude_deg: 75.10, longitude_deg: -42.32, height_m: 2900}
//     grid_angle_deg: 0        # optional, see GeodeticOrigin
//   places:
//     - id: 1
//       name: fuel-station
//       tags: [fuel]
//       centroid_m: [12.0, -3.5]                 # optional
//       extent_m: [[0, 0], [20, 0], [20, 10]]    # optional polygon, >= 3 corners
//       grids:                                   # optional geometric survey grids
//         - {name: garage-1ft, origin_m: [1, 2], spacing_m: 0.3048,
//            rows: 4, cols: 5, headings: 8}
//   edges:
//     - [1, 2]
//     - {places: [2, 3], cost_m: 40, waypoints_m: [[5, 0], [9, 2]]}   # optional detail
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace camploc::localize {

/// Where the site frame's origin is, and how the frame is turned.
struct GeodeticOrigin {
    double latitudeDeg = 0.0;   ///< WGS84 latitude of the origin, [-90, 90]
    double longitudeDeg = 0.0;  ///< WGS84 longitude of the origin, [-180, 180]
    double heightM = 0.0;       ///< height above the WGS84 ellipsoid, metres
    /// Angle from the local true north at the origin to the site frame's +y
    /// axis, degrees, clockwise positive. 0 means x east, y north.
    double gridAngleDeg = 0.0;
};

/// A geometric survey grid inside a place (the dissertation's 4x5 lattice x 8
/// headings). Cell (row, col) sits at origin + (col, row) * spacing in the site
/// frame; its index is row * cols + col. Heading bin k looks at yaw
/// k * 360 / headings degrees (CCW from east).
struct SurveyGrid {
    std::string name;
    Eigen::Vector2d originM = Eigen::Vector2d::Zero();
    double spacingM = 0.3048;
    int rows = 4;
    int cols = 5;
    int headings = 8;

    int cellCount() const { return rows * cols; }
    Eigen::Vector2d cellCentreM(int cell) const {
        return originM + spacingM * Eigen::Vector2d(cell % cols, cell / cols);
    }
    double headingYawDeg(int bin) const { return 360.0 * bin / headings; }
};

struct Place {
    int id = 0;  ///< stable id, published on CAN; [0, 250]
    std::string name;
    std::vector<std::string> tags;  ///< e.g. "fuel", "unload", "garage", "restricted"
    std::optional<Eigen::Vector2d> centroidM;
    std::vector<Eigen::Vector2d> extentM;  ///< polygon corners in the site frame, or empty
    std::vector<SurveyGrid> grids;

    bool hasTag(std::string_view tag) const;
    /// Distance from p to the edge of extentM, positive inside and negative
    /// outside (cv::pointPolygonTest); nullopt when the extent has fewer than
    /// three corners.
    std::optional<double> signedEdgeDistanceM(const Eigen::Vector2d& p) const;
};

/// Optional guidance detail of an edge: its traversal cost and the waypoints
/// (site frame) a route follows between the two places' centroids.
struct EdgeDetail {
    std::optional<double> costM;              ///< traversal cost in metres-equivalent, > 0
    std::vector<Eigen::Vector2d> waypointsM;  ///< in order from the first place to the second
};

/// Tolerances of the extent checks. Extents that share an edge (garage bays
/// side by side) touch, they do not overlap: corners within 1 cm of another
/// extent's edge count as on it, and a shared area up to 0.01 m^2 (a strip 1
/// cm wide along a 1 m edge: rounding, not a second place) is allowed.
inline constexpr double kExtentToleranceM = 0.01;
inline constexpr double kMaxExtentOverlapM2 = 0.01;
/// An extent of this area or less is degenerate (corners on one line).
inline constexpr double kMinExtentAreaM2 = 0.01;

/// An immutable, validated site description. Places are addressed by index
/// (their position in places()) inside the localizer and by id outside it.
class SiteDescription {
public:
    /// Validates: unique ids in [0, 250] and unique non-empty names, edges
    /// between distinct existing places without duplicates, origin in range,
    /// grids with positive sizes; extents that do not cross themselves, have
    /// an area, hold their place's centroid and do not overlap each other
    /// (touching is fine; see kExtentToleranceM). Throws
    /// std::invalid_argument naming the offending place(s) or edge.
    /// `details`, when given, has one entry per edge (same order).
    SiteDescription(std::string name, GeodeticOrigin origin, std::vector<Place> places,
                    std::vector<std::pair<int, int>> edgesById,
                    std::vector<EdgeDetail> details = {});

    const std::string& name() const { return name_; }
    const GeodeticOrigin& origin() const { return origin_; }
    const std::vector<Place>& places() const { return places_; }
    std::size_t placeCount() const { return places_.size(); }
    /// Edges as pairs of place ids, as given.
    const std::vector<std::pair<int, int>>& edges() const { return edges_; }
    /// One entry per edge, parallel to edges().
    const std::vector<EdgeDetail>& edgeDetails() const { return details_; }

    std::optional<std::size_t> indexOfId(int id) const;
    std::optional<std::size_t> indexOfName(std::string_view name) const;
    /// Indices of the places adjacent to place `index`, ascending.
    const std::vector<std::size_t>& neighbours(std::size_t index) const {
        return adjacency_.at(index);
    }
    /// Fewest edges from place `from` to every place (breadth-first search);
    /// -1 for places that cannot be reached.
    std::vector<int> hopDistances(std::size_t from) const;
    /// The place whose extent holds `p`: `current` while p is inside it or
    /// within `hysteresisM` outside its edge (so a position jittering on a
    /// shared edge does not flip the place every frame), else the place p
    /// is deepest inside; nullopt when no extent holds p (between places,
    /// or places without extents).
    std::optional<std::size_t> placeAt(const Eigen::Vector2d& p, std::optional<std::size_t> current,
                                       double hysteresisM) const;

private:
    std::string name_;
    GeodeticOrigin origin_;
    std::vector<Place> places_;
    std::vector<std::pair<int, int>> edges_;
    std::vector<EdgeDetail> details_;
    std::vector<std::vector<std::size_t>> adjacency_;
};

/// Reads a site description file; errors are ConfigError naming file, line and key.
/// The place graph of a site as index-based adjacency lists.
std::vector<std::vector<std::size_t>> placeGraph(const SiteDescription& site);

SiteDescription loadSiteDescription(const std::filesystem::path& path);
/// Parses site description YAML text; `name` stands for the file in messages.
SiteDescription parseSiteDescription(const std::string& yamlText, const std::string& name);
/// Serialises to the YAML format above (round-trips through parseSiteDescription).
std::string formatSiteDescription(const SiteDescription& site);
/// Writes atomically (temporary file, then rename). Throws std::runtime_error.
void saveSiteDescription(const SiteDescription& site, const std::filesystem::path& path);

}  // namespace camploc::localize
