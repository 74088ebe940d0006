#include <cmath>
#include <stdexcept>
#include <vector>

#include <GeographicLib/UTMUPS.hpp>
#include <fmt/format.h>

#include <camploc/site/geodesy.h>

namespace camploc::localize {

namespace {

double wrapDegrees360(double deg) {
    double d = std::fmod(deg, 360.0);
    if (d < 0) {
        d += 360.0;
    }
    return d >= 360.0 ? 0.0 : d;
}

void requireRange(double v, double lo, double hi, const char* field) {
    if (!std::isfinite(v) || v < lo || v > hi) {
        throw std::invalid_argument(
            fmt::format("site origin: {} = {} is outside [{}, {}]", field, v, lo, hi));
    }
}

}  // namespace

std::string GeodeticFix::zoneName() const {
    return GeographicLib::UTMUPS::EncodeZone(zone, northernHemisphere);
}

SiteGeodesy::SiteGeodesy(const GeodeticOrigin& origin) : origin_(origin) {
    requireRange(origin.latitudeDeg, -90.0, 90.0, "latitude_deg");
    requireRange(origin.longitudeDeg, -180.0, 180.0, "longitude_deg");
    requireRange(origin.heightM, -12000.0, 10000.0, "height_m");
    requireRange(origin.gridAngleDeg, -360.0, 360.0, "grid_angle_deg");
    local_ = GeographicLib::LocalCartesian(origin.latitudeDeg, origin.longitudeDeg, origin.heightM);
    cosGrid_ = std::cos(degToRad(origin.gridAngleDeg));
    sinGrid_ = std::sin(degToRad(origin.gridAngleDeg));
}

Result<GeodeticFix> SiteGeodesy::toGeodetic(double xEastM, double yNorthM, double yawRad) const {
    if (!std::isfinite(xEastM) || !std::isfinite(yNorthM) || !std::isfinite(yawRad)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("site pose is not finite (x {} m, y {} m, yaw {} rad)", xEastM,
                                yNorthM, yawRad));
    }
    if (std::abs(xEastM) > kMaxSiteOffsetM || std::abs(yNorthM) > kMaxSiteOffsetM) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("site pose ({} m, {} m) is more than {} m from the origin", xEastM,
                                yNorthM, kMaxSiteOffsetM));
    }
    // Site frame -> east/north at the origin. The site's +y axis points
    // gridAngle clockwise from north, its +x axis 90 degrees further.
    const double east = xEastM * cosGrid_ + yNorthM * sinGrid_;
    const double north = -xEastM * sinGrid_ + yNorthM * cosGrid_;
    const double dirX = std::cos(yawRad);
    const double dirY = std::sin(yawRad);
    const double dirEast = dirX * cosGrid_ + dirY * sinGrid_;
    const double dirNorth = -dirX * sinGrid_ + dirY * cosGrid_;

    GeodeticFix fix;
    std::vector<double> m(9);
    try {
        local_.Reverse(east, north, 0.0, fix.latitudeDeg, fix.longitudeDeg, fix.heightM, m);
        // M maps a vector in the fix's east-north-up frame to the origin's:
        // v0 = M v1, so v1 = M^T v0 (M is row-major).
        const double v1East = m[0] * dirEast + m[3] * dirNorth;
        const double v1North = m[1] * dirEast + m[4] * dirNorth;
        const double trueHeadingDeg = wrapDegrees360(radToDeg(std::atan2(v1East, v1North)));
        GeographicLib::UTMUPS::Forward(fix.latitudeDeg, fix.longitudeDeg, fix.zone,
                                       fix.northernHemisphere, fix.eastingM, fix.northingM,
                                       fix.convergenceDeg, fix.scale);
        fix.gridHeadingDeg = wrapDegrees360(trueHeadingDeg - fix.convergenceDeg);
        if (90.0 - std::abs(fix.latitudeDeg) < kPoleCapDeg) {
            fix.headingDeg = fix.gridHeadingDeg;
            fix.headingReference = HeadingReference::kGridNorth;
        } else {
            fix.headingDeg = trueHeadingDeg;
            fix.headingReference = HeadingReference::kTrueNorth;
        }
    } catch (const GeographicLib::GeographicErr& e) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("geodetic conversion of ({} m, {} m) failed: {}", xEastM, yNorthM,
                                e.what()));
    }
    return fix;
}

Result<Eigen::Vector2d> SiteGeodesy::toSite(double latitudeDeg, double longitudeDeg,
                                            double heightM) const {
    if (!std::isfinite(latitudeDeg) || !std::isfinite(longitudeDeg) || !std::isfinite(heightM) ||
        std::abs(latitudeDeg) > 90.0 || std::abs(longitudeDeg) > 180.0) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("latitude {} / longitude {} out of range", latitudeDeg, longitudeDeg));
    }
    double east = 0;
    double north = 0;
    double up = 0;
    local_.Forward(latitudeDeg, longitudeDeg, heightM, east, north, up);
    const Eigen::Vector2d site(east * cosGrid_ - north * sinGrid_,
                               east * sinGrid_ + north * cosGrid_);
    if (std::abs(site.x()) > kMaxSiteOffsetM || std::abs(site.y()) > kMaxSiteOffsetM) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("latitude {} / longitude {} is more than {} m from the site origin",
                                latitudeDeg, longitudeDeg, kMaxSiteOffsetM));
    }
    return site;
}

}  // namespace camploc::localize
