// Site frame <-> geodetic coordinates, polar-safe, with GeographicLib.
//
// The site frame is the tangent plane at the site's geodetic origin
// (GeographicLib::LocalCartesian), x and y in metres, turned by the origin's
// grid angle: the site's +y axis points gridAngleDeg clockwise from true
// north at the origin (0: x east, y north). A site pose lies in that plane
// (local up = 0), so its height is the ellipsoidal height of the plane
// there (slightly above the origin's height away from the origin).
//
// Per fix (never once at the origin, which is wrong near the poles, where
// meridians converge fast):
// - latitude, longitude, height (WGS84);
// - UTM, or UPS poleward of 84 N / 80 S (GeographicLib::UTMUPS standard
//   zones), with the grid convergence and scale at the fix;
// - true heading: the yaw direction (CCW from the site's +x) carried from
//   the origin's tangent plane to the fix's local east-north frame, then
//   measured clockwise from true north;
// - grid heading: clockwise from the UTM/UPS grid north at the fix
//   (= true heading - convergence).
// At a pole true north is degenerate: within kPoleCapDeg of 90 N or 90 S the
// heading is defined against UPS grid north (headingReference kGridNorth);
// at the South Pole UPS grid north is the direction of the 0 degree meridian,
// at the North Pole that of the 180 degree meridian. Near (not at) a pole the
// true heading is still well defined and reported as such.
#pragma once

#include <string>

#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>

#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/site/site.h>

namespace camploc::localize {

enum class HeadingReference { kTrueNorth, kGridNorth };

struct GeodeticFix {
    double latitudeDeg = 0.0;   ///< WGS84, [-90, 90]
    double longitudeDeg = 0.0;  ///< WGS84, [-180, 180]
    double heightM = 0.0;       ///< above the WGS84 ellipsoid
    int zone = 0;               ///< UTM zone 1..60, or 0 for UPS
    bool northernHemisphere = true;
    double eastingM = 0.0;   ///< UTM/UPS, false easting included
    double northingM = 0.0;  ///< UTM/UPS, false northing included
    /// Meridian convergence at the fix: the bearing of grid north clockwise
    /// from true north, degrees (GeographicLib's gamma).
    double convergenceDeg = 0.0;
    double scale = 1.0;  ///< UTM/UPS point scale at the fix
    /// Heading clockwise from true north (or grid north inside the pole cap,
    /// see headingReference), degrees in [0, 360).
    double headingDeg = 0.0;
    HeadingReference headingReference = HeadingReference::kTrueNorth;
    /// Heading clockwise from UTM/UPS grid north at the fix, [0, 360).
    double gridHeadingDeg = 0.0;

    /// "23n", "58s", "s" (UPS south), as GeographicLib::UTMUPS::EncodeZone.
    std::string zoneName() const;
};

/// Immutable converter for one site origin; const methods are thread-safe.
class SiteGeodesy {
public:
    /// Largest |x| and |y| accepted, metres: the tangent plane is a site
    /// frame, not a map projection.
    static constexpr double kMaxSiteOffsetM = 100'000.0;
    /// Within this many degrees of a pole the heading is against grid north
    /// (1e-7 degree of latitude is about 1.1 cm).
    static constexpr double kPoleCapDeg = 1e-7;

    /// Validates the origin: finite latitude in [-90, 90], longitude in
    /// [-180, 180], height in [-12000, 10000] m, grid angle in [-360, 360]
    /// degrees. Throws std::invalid_argument naming the field.
    explicit SiteGeodesy(const GeodeticOrigin& origin);

    const GeodeticOrigin& origin() const { return origin_; }

    /// A site-frame position and yaw (CCW from the site's +x, radians) to a
    /// geodetic fix. kInvalidArgument for non-finite or out-of-range input.
    Result<GeodeticFix> toGeodetic(double xEastM, double yNorthM, double yawRad) const;
    Result<GeodeticFix> toGeodetic(const SitePose& pose) const {
        return toGeodetic(pose.xEastM, pose.yNorthM, pose.yawRad);
    }
    /// A geodetic position to the site frame (projected along the origin's
    /// up axis onto the tangent plane); inverts toGeodetic when given its
    /// height. kInvalidArgument for out-of-range input or a point further
    /// than kMaxSiteOffsetM from the origin.
    Result<Eigen::Vector2d> toSite(double latitudeDeg, double longitudeDeg, double heightM) const;

private:
    GeodeticOrigin origin_;
    GeographicLib::LocalCartesian local_;
    double cosGrid_ = 1.0;
    double sinGrid_ = 0.0;
};

}  // namespace camploc::localize
