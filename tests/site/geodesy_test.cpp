// Geodesy against GeographicLib's own command-line tools (CartConvert,
// GeoConvert, GeodSolve from Debian's geographiclib-tools), run by the test,
// at five real polar camps.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/site/geodesy.h>

namespace camploc::localize {
namespace {

constexpr double kDegTol = 1e-9;      // degrees, latitude / longitude / convergence
constexpr double kMetreTol = 0.001;   // metres, height / easting / northing
constexpr double kHeadingTol = 2e-5;  // degrees, finite-difference reference

bool haveTool(const char* name) {
    return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0;
}

std::string run(const std::string& command) {
    std::string out;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) {
        return out;
    }
    std::array<char, 512> buffer{};
    while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) {
        out += buffer.data();
    }
    ::pclose(pipe);
    return out;
}

std::vector<std::string> words(const std::string& text) {
    std::istringstream in(text);
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

std::string num(double v) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return buffer;
}

struct Camp {
    const char* name;
    double latDeg;
    double lonDeg;
    double heightM;
};

constexpr std::array kCamps = {
    Camp{"NorthGRIP", 75.10, -42.32, 2917},     Camp{"Summit", 72.58, -38.46, 3216},
    Camp{"WAIS Divide", -79.47, -112.09, 1766}, Camp{"McMurdo", -77.85, 166.67, 24},
    Camp{"South Pole", -90.0, 0.0, 2835},
};

struct SitePoint {
    double x;
    double y;
    double yawDeg;
};

constexpr std::array kPoints = {
    SitePoint{0, 0, 0},         SitePoint{123.456, -78.9, 37},  SitePoint{-2500, 1800, 200},
    SitePoint{5000, 5000, -91}, SitePoint{-40000, -25000, 123},
};

class GeodesyTools : public ::testing::Test {
protected:
    void SetUp() override {
        for (const char* tool : {"CartConvert", "GeoConvert", "GeodSolve"}) {
            if (!haveTool(tool)) {
                GTEST_SKIP() << tool << " not installed (Debian package geographiclib-tools)";
            }
        }
    }

    // East/north at the origin of a site point, by the grid-angle definition
    // (site +y is gridAngle clockwise from north), written out independently.
    static void siteToEnu(double x, double y, double gridDeg, double* e, double* n) {
        const double g = gridDeg * std::numbers::pi / 180.0;
        *e = x * std::cos(g) + y * std::sin(g);
        *n = -x * std::sin(g) + y * std::cos(g);
    }

    static std::vector<std::string> cartReverse(const Camp& c, double e, double n) {
        return words(run("echo '" + num(e) + " " + num(n) + " 0' | CartConvert -r -l " +
                         num(c.latDeg) + " " + num(c.lonDeg) + " " + num(c.heightM) + " -p 9"));
    }

    void checkCamp(const Camp& camp, double gridDeg) {
        SCOPED_TRACE(std::string(camp.name) + ", grid angle " + num(gridDeg));
        const SiteGeodesy geo(GeodeticOrigin{camp.latDeg, camp.lonDeg, camp.heightM, gridDeg});
        for (const SitePoint& p : kPoints) {
            SCOPED_TRACE("site point " + num(p.x) + " " + num(p.y) + " yaw " + num(p.yawDeg));
            const double yawRad = p.yawDeg * std::numbers::pi / 180.0;
            const Result<GeodeticFix> fix = geo.toGeodetic(p.x, p.y, yawRad);
            ASSERT_TRUE(fix.ok()) << fix.error().message;

            double e = 0;
            double n = 0;
            siteToEnu(p.x, p.y, gridDeg, &e, &n);
            const std::vector<std::string> cart = cartReverse(camp, e, n);
            ASSERT_EQ(cart.size(), 3u) << "CartConvert output";
            EXPECT_NEAR(fix->latitudeDeg, std::stod(cart[0]), kDegTol) << "latitude vs CartConvert";
            if (std::abs(fix->latitudeDeg) < 90.0 - 1e-9) {
                EXPECT_NEAR(fix->longitudeDeg, std::stod(cart[1]), kDegTol)
                    << "longitude vs CartConvert";
            }
            EXPECT_NEAR(fix->heightM, std::stod(cart[2]), kMetreTol) << "height vs CartConvert";

            const std::string latlon = num(fix->latitudeDeg) + " " + num(fix->longitudeDeg);
            const std::vector<std::string> utm =
                words(run("echo '" + latlon + "' | GeoConvert -u -p 9"));
            ASSERT_EQ(utm.size(), 3u) << "GeoConvert -u output";
            EXPECT_EQ(fix->zoneName(), utm[0]) << "UTM/UPS zone vs GeoConvert";
            EXPECT_NEAR(fix->eastingM, std::stod(utm[1]), kMetreTol) << "easting vs GeoConvert";
            EXPECT_NEAR(fix->northingM, std::stod(utm[2]), kMetreTol) << "northing vs GeoConvert";
            const bool ups = std::abs(fix->latitudeDeg) > (fix->latitudeDeg > 0 ? 84.0 : 80.0);
            EXPECT_EQ(fix->zone == 0, ups) << "UPS exactly poleward of 84 N / 80 S";

            const std::vector<std::string> conv =
                words(run("echo '" + latlon + "' | GeoConvert -c -p 9"));
            ASSERT_EQ(conv.size(), 2u) << "GeoConvert -c output";
            EXPECT_NEAR(fix->convergenceDeg, std::stod(conv[0]), kDegTol)
                << "convergence at the fix vs GeoConvert -c";
            EXPECT_NEAR(fix->scale, std::stod(conv[1]), 1e-12) << "scale vs GeoConvert -c";

            if (fix->headingReference == HeadingReference::kGridNorth) {
                continue;  // the pole itself: checked in SouthPoleHeadingIsAgainstGridNorth
            }
            // True heading by finite differences: the geodesic through two
            // points 1 cm either side along the yaw direction, its azimuth at
            // the midpoint taken as the mean of its end azimuths.
            const double h = 0.01;
            const double dx = h * std::cos(yawRad);
            const double dy = h * std::sin(yawRad);
            double e1 = 0;
            double n1 = 0;
            double e2 = 0;
            double n2 = 0;
            siteToEnu(p.x - dx, p.y - dy, gridDeg, &e1, &n1);
            siteToEnu(p.x + dx, p.y + dy, gridDeg, &e2, &n2);
            const std::vector<std::string> a = cartReverse(camp, e1, n1);
            const std::vector<std::string> b = cartReverse(camp, e2, n2);
            ASSERT_EQ(a.size(), 3u);
            ASSERT_EQ(b.size(), 3u);
            const std::vector<std::string> inv = words(
                run("echo '" + a[0] + " " + a[1] + " " + b[0] + " " + b[1] + "' | GeodSolve -i"));
            ASSERT_EQ(inv.size(), 3u) << "GeodSolve -i output";
            const double azi1 = std::stod(inv[0]);
            const double azi2 = std::stod(inv[1]);
            const double mid = azi1 + std::remainder(azi2 - azi1, 360.0) / 2.0;
            EXPECT_NEAR(std::remainder(fix->headingDeg - mid, 360.0), 0.0, kHeadingTol)
                << "true heading vs GeodSolve azimuth, got " << fix->headingDeg;
            EXPECT_NEAR(std::remainder(fix->gridHeadingDeg - (mid - std::stod(conv[0])), 360.0),
                        0.0, kHeadingTol)
                << "grid heading = true heading - convergence";
            EXPECT_GE(fix->headingDeg, 0.0);
            EXPECT_LT(fix->headingDeg, 360.0);
        }
    }
};

TEST_F(GeodesyTools, NorthGripMatchesGeographicLibTools) {
    checkCamp(kCamps[0], 0.0);
}
TEST_F(GeodesyTools, SummitMatchesGeographicLibTools) {
    checkCamp(kCamps[1], 0.0);
}
TEST_F(GeodesyTools, WaisDivideMatchesGeographicLibTools) {
    checkCamp(kCamps[2], 0.0);
}
TEST_F(GeodesyTools, McMurdoMatchesGeographicLibTools) {
    checkCamp(kCamps[3], 0.0);
}
TEST_F(GeodesyTools, SouthPoleMatchesGeographicLibTools) {
    checkCamp(kCamps[4], 0.0);
}
TEST_F(GeodesyTools, RotatedGridAtNorthGripAndSouthPole) {
    checkCamp(kCamps[0], 30.0);
    checkCamp(kCamps[4], -72.5);
}

TEST(Geodesy, SouthPoleHeadingIsAgainstGridNorth) {
    // Origin at 90 S with longitude 0: the site's +y is the 0 degree meridian,
    // which is UPS grid north there.
    const SiteGeodesy geo(GeodeticOrigin{-90.0, 0.0, 2835.0, 0.0});
    for (double yawDeg : {90.0, 0.0, -90.0, 180.0, 45.0}) {
        const Result<GeodeticFix> fix = geo.toGeodetic(0, 0, yawDeg * std::numbers::pi / 180.0);
        ASSERT_TRUE(fix.ok()) << fix.error().message;
        EXPECT_EQ(fix->headingReference, HeadingReference::kGridNorth)
            << "at the pole the heading must be against grid north";
        EXPECT_EQ(fix->zone, 0) << "UPS at the pole";
        EXPECT_FALSE(fix->northernHemisphere);
        const double expected = std::fmod(90.0 - yawDeg + 360.0, 360.0);
        EXPECT_NEAR(std::remainder(fix->headingDeg - expected, 360.0), 0.0, 1e-9)
            << "yaw " << yawDeg << " deg: grid heading " << expected << " expected";
        EXPECT_DOUBLE_EQ(fix->headingDeg, fix->gridHeadingDeg);
    }
    // One metre off the pole the true heading is defined again.
    const Result<GeodeticFix> near = geo.toGeodetic(0, 1.0, std::numbers::pi / 2);
    ASSERT_TRUE(near.ok());
    EXPECT_EQ(near->headingReference, HeadingReference::kTrueNorth);
}

TEST(Geodesy, GridAngleTurnsTheSiteFrame) {
    // Grid angle 90: the site's +y axis points east, so site (0, 100) is
    // 100 m east of the origin and yaw 90 deg (along +y) is true heading 90.
    const SiteGeodesy turned(GeodeticOrigin{75.10, -42.32, 2917, 90.0});
    const SiteGeodesy plain(GeodeticOrigin{75.10, -42.32, 2917, 0.0});
    const Result<GeodeticFix> a = turned.toGeodetic(0, 100, std::numbers::pi / 2);
    const Result<GeodeticFix> b = plain.toGeodetic(100, 0, 0);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(a->latitudeDeg, b->latitudeDeg, 1e-12);
    EXPECT_NEAR(a->longitudeDeg, b->longitudeDeg, 1e-12);
    EXPECT_NEAR(a->headingDeg, b->headingDeg, 1e-9);
    const Result<GeodeticFix> origin = turned.toGeodetic(0, 0, std::numbers::pi / 2);
    ASSERT_TRUE(origin.ok());
    EXPECT_NEAR(origin->headingDeg, 90.0, 1e-9) << "site +y is true east at the origin";
}

TEST(Geodesy, ToSiteInvertsToGeodetic) {
    for (const Camp& c : kCamps) {
        const SiteGeodesy geo(GeodeticOrigin{c.latDeg, c.lonDeg, c.heightM, 17.0});
        for (const SitePoint& p : kPoints) {
            const Result<GeodeticFix> fix = geo.toGeodetic(p.x, p.y, 0);
            ASSERT_TRUE(fix.ok());
            const Result<Eigen::Vector2d> back =
                geo.toSite(fix->latitudeDeg, fix->longitudeDeg, fix->heightM);
            ASSERT_TRUE(back.ok()) << back.error().message;
            EXPECT_NEAR(back->x(), p.x, 1e-3) << c.name;
            EXPECT_NEAR(back->y(), p.y, 1e-3) << c.name;
        }
    }
}

TEST(Geodesy, RejectsNonFiniteAndOutOfRangeInput) {
    const SiteGeodesy geo(GeodeticOrigin{72.58, -38.46, 3216, 0});
    const double inf = std::numeric_limits<double>::infinity();
    for (const auto& [x, y, yaw] : std::vector<std::array<double, 3>>{{std::nan(""), 0, 0},
                                                                      {0, inf, 0},
                                                                      {0, 0, std::nan("")},
                                                                      {100001, 0, 0},
                                                                      {0, -100001, 0}}) {
        const Result<GeodeticFix> fix = geo.toGeodetic(x, y, yaw);
        ASSERT_FALSE(fix.ok()) << "accepted " << x << " " << y << " " << yaw;
        EXPECT_EQ(fix.error().code, ErrorCode::kInvalidArgument);
        EXPECT_NE(fix.error().message.find("site pose"), std::string::npos) << fix.error().message;
    }
    EXPECT_FALSE(geo.toSite(91, 0, 0).ok());
    EXPECT_FALSE(geo.toSite(-72.58, -38.46, 3216).ok())
        << "the other hemisphere is not on this site";

    EXPECT_THROW(SiteGeodesy(GeodeticOrigin{90.5, 0, 0, 0}), std::invalid_argument);
    EXPECT_THROW(SiteGeodesy(GeodeticOrigin{0, 181, 0, 0}), std::invalid_argument);
    EXPECT_THROW(SiteGeodesy(GeodeticOrigin{0, 0, std::nan(""), 0}), std::invalid_argument);
    EXPECT_THROW(SiteGeodesy(GeodeticOrigin{0, 0, 0, 400}), std::invalid_argument);
    try {
        SiteGeodesy bad(GeodeticOrigin{-95, 0, 0, 0});
        FAIL() << "latitude -95 accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("latitude_deg"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace camploc::localize
