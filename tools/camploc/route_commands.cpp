// camploc route SITE --goal TAG|PLACE [--from PLACE] [--png OUT.png]
//
// The shortest safe route (localize::RoutePlanner) from a place to a goal:
// the places, legs and waypoints with lengths and bearings, and optionally
// a top-down drawing of the camp with the route. SITE is a site description
// (YAML) or a camp simulator scene (*.scene.yaml). The drawing is
// presentation only, so it lives here.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/yaml.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/survey.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/route.h>
#include <camploc/site/site.h>

#include "camp_map_drawing.h"
#include "commands.h"
#include "outputs.h"

namespace camploc::tools {

namespace {

struct RouteArgs {
    std::string site;
    std::string goal;
    std::string from;
    std::string png;
    double pxPerM = 4.0;
};

bool isScene(const std::filesystem::path& p) {
    const std::string name = p.filename().string();
    return name.size() > 11 && name.ends_with(".scene.yaml");
}

localize::SiteDescription loadSiteOrScene(const std::filesystem::path& path) {
    if (isScene(path)) {
        return sim::loadScene(path)->siteDescription();
    }
    return localize::loadSiteDescription(path);
}

/// A place by id or name.
std::optional<std::size_t> findPlace(const localize::SiteDescription& site, const std::string& s) {
    if (auto byName = site.indexOfName(s)) {
        return byName;
    }
    if (!s.empty() &&
        std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
        s.size() <= 3) {
        return site.indexOfId(std::stoi(s));
    }
    return std::nullopt;
}

std::string placeLabel(const localize::SiteDescription& site, std::size_t i) {
    return fmt::format("{} ({})", site.places()[i].name, site.places()[i].id);
}

/// Compass-style true bearing of a direction (site yaw) at a site point, degrees.
std::optional<double> trueBearingDeg(const localize::SiteGeodesy& geo, const Eigen::Vector2d& at,
                                     double yawRad) {
    const Result<localize::GeodeticFix> fix = geo.toGeodetic(at.x(), at.y(), yawRad);
    if (!fix || fix->headingReference != localize::HeadingReference::kTrueNorth) {
        return std::nullopt;
    }
    return fix->headingDeg;
}

struct Leg {
    Eigen::Vector2d fromM;
    Eigen::Vector2d toM;
    std::size_t intoPlace;
};

void drawMap(const localize::SiteDescription& site, const localize::Route& route,
             const std::vector<Leg>& legs, const localize::SiteGeodesy& geo,
             const std::string& title, double pxPerM, const std::string& path) {
    SiteBounds bounds = siteBounds(site);
    if (bounds.empty()) {
        throw std::runtime_error("--png: the site has no centroids or extents to draw");
    }
    const CampCanvas canvas = scaledCanvas(bounds, pxPerM, 12.0, 46, 40);
    const int widthPx = canvas.size.width, heightPx = canvas.size.height;
    if (widthPx > 8000 || heightPx > 8000) {
        throw std::runtime_error(
            fmt::format("--png: {}x{} px is too large; lower --px-per-m", widthPx, heightPx));
    }
    const CampProjection& toPx = canvas.px;
    auto px = [&](const Eigen::Vector2d& p) { return toPx(p.x(), p.y()); };
    cv::Mat img(heightPx, widthPx, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar red(40, 40, 210), routeBlue(200, 110, 20);
    // Places: filled extents; restricted ones red and hatched. Edges:
    // centroid -> waypoints -> centroid.
    PlaceStyle places;
    places.fill = cv::Scalar(238, 232, 226);
    places.restrictedFill = cv::Scalar(215, 215, 250);
    places.hatch = red;
    places.outline = cv::Scalar(150, 140, 130);
    places.restrictedOutline = red;
    places.restrictedOutlineWidth = 2;
    drawPlaces(img, site, toPx, places);
    drawEdges(img, site, toPx,
              EdgeStyle{true, cv::Scalar(175, 175, 175), cv::Scalar(150, 150, 230)});
    // The route.
    for (const Leg& leg : legs) {
        cv::arrowedLine(img, px(leg.fromM), px(leg.toM), routeBlue, 4, cv::LINE_AA, 0,
                        std::min(0.3, 14.0 / std::max(1.0, (leg.toM - leg.fromM).norm() * pxPerM)));
    }
    for (std::size_t k = 0; k < legs.size(); ++k) {
        cv::circle(img, px(legs[k].toM), 5, routeBlue, cv::FILLED, cv::LINE_AA);
    }
    // Place labels: id and name at the centroid.
    drawPlaceLabels(img, site, toPx,
                    LabelStyle{false, 2, cv::Scalar(90, 90, 90), true, cv::Scalar(50, 50, 50),
                               cv::Scalar(20, 20, 150)});
    // Start and goal.
    const std::size_t start = route.places.front();
    if (site.places()[start].centroidM) {
        cv::circle(img, px(*site.places()[start].centroidM), 9, cv::Scalar(40, 160, 40), 3,
                   cv::LINE_AA);
    }
    if (!legs.empty()) {
        cv::drawMarker(img, px(legs.back().toM), cv::Scalar(0, 0, 0), cv::MARKER_STAR, 22, 2,
                       cv::LINE_AA);
    }
    cv::putText(img, title, cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0),
                1, cv::LINE_AA);
    cv::putText(img,
                "blue: route (arrows to each waypoint), green ring: start, star: goal, "
                "red hatched: restricted",
                cv::Point(10, 38), cv::FONT_HERSHEY_PLAIN, 0.9, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
    // Scale bar (20 m) and true north at the site origin.
    drawScaleBar(img, pxPerM, 20.0);
    const Result<localize::GeodeticFix> up = geo.toGeodetic(0.0, 0.0, std::numbers::pi / 2);
    if (up && up->headingReference == localize::HeadingReference::kTrueNorth) {
        // The site's +y is up->headingDeg clockwise from true north, so true
        // north is that much counter-clockwise from +y on the drawing.
        const double northYaw = std::numbers::pi / 2 + degToRad(up->headingDeg);
        const cv::Point base(widthPx - 30, heightPx - 10);
        const cv::Point tip = base + cv::Point(static_cast<int>(22 * std::cos(northYaw)),
                                               -static_cast<int>(22 * std::sin(northYaw)));
        cv::arrowedLine(img, base, tip, cv::Scalar(0, 0, 0), 2, cv::LINE_AA, 0, 0.35);
        cv::putText(img, "N", tip + cv::Point(-16, 6), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                    cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    sim::writeImageFile(img, path);  // throws naming the file and the errno
}

void runRoute(const RouteArgs& a) {
    if (!a.png.empty()) {
        refuseOutputThatIsAnInput("--png", a.png, {{"site", a.site}});
    }
    const localize::SiteDescription site = loadSiteOrScene(a.site);
    const localize::RoutePlanner planner(site);
    const localize::SiteGeodesy geo(site.origin());

    localize::RouteGoal goal;
    if (const auto g = findPlace(site, a.goal)) {
        goal = localize::RouteGoal::place(site.places()[*g].id);
    } else {
        const bool tagged = std::any_of(site.places().begin(), site.places().end(),
                                        [&](const localize::Place& p) { return p.hasTag(a.goal); });
        if (!tagged) {
            throw std::runtime_error(fmt::format(
                "{}: --goal '{}' is neither a place (name or id) nor a tag of any place", a.site,
                a.goal));
        }
        goal = localize::RouteGoal::withTag(a.goal);
    }

    std::size_t from = 0;
    bool farEnd = false;
    if (!a.from.empty()) {
        const auto f = findPlace(site, a.from);
        if (!f) {
            throw std::runtime_error(
                fmt::format("{}: --from '{}' is not a place (name or id)", a.site, a.from));
        }
        from = *f;
    } else {
        // The far end: the place with the longest safe route to the goal.
        double worst = -1.0;
        for (std::size_t i = 0; i < site.placeCount(); ++i) {
            if (const auto r = planner.plan(i, goal); r && r->costM > worst) {
                worst = r->costM;
                from = i;
            }
        }
        farEnd = true;
    }

    localize::RouteError error = localize::RouteError::kNoSafeRoute;
    const std::optional<localize::Route> route = planner.plan(from, goal, &error);
    if (!route) {
        const std::optional<std::size_t> goalPlace =
            goal.placeId ? site.indexOfId(*goal.placeId) : std::nullopt;
        fmt::print("no route in site {} from {} to {}: {}\n", site.name(), placeLabel(site, from),
                   goalPlace ? placeLabel(site, *goalPlace) : goal.describe(),
                   localize::toString(error));
        exitCode() = 1;
        return;
    }
    const std::size_t goalIndex = route->places.back();
    fmt::print("route in site {} from {}{} to {} ({}): {} places, cost {:.1f} m\n", site.name(),
               placeLabel(site, from), farEnd ? " (the far end: longest route to the goal)" : "",
               placeLabel(site, goalIndex), goal.describe(), route->places.size(), route->costM);
    fmt::print("places: ");
    for (std::size_t k = 0; k < route->places.size(); ++k) {
        fmt::print("{}{}", k ? " -> " : "", placeLabel(site, route->places[k]));
    }
    fmt::print("\n");

    std::vector<Leg> legs;
    if (site.places()[from].centroidM) {
        Eigen::Vector2d at = *site.places()[from].centroidM;
        for (std::size_t k = 0; k < route->waypointsM.size(); ++k) {
            legs.push_back(Leg{at, route->waypointsM[k], route->waypointPlace[k]});
            at = route->waypointsM[k];
        }
    }
    if (legs.empty()) {
        fmt::print("(no centroids: the route has no waypoints; edge costs only)\n");
        for (std::size_t k = 1; k < route->places.size(); ++k) {
            fmt::print("  {} -> {}: cost {:.1f}\n", placeLabel(site, route->places[k - 1]),
                       placeLabel(site, route->places[k]),
                       planner.edgeCostM(route->places[k - 1], route->places[k]));
        }
    } else {
        fmt::print(
            "waypoints (bearing true: clockwise from true north at the leg's start; site "
            "yaw: counter-clockwise from the site +x):\n");
        fmt::print("  {:>3}  {:>9} {:>9}  {:>8}  {:>12}  {:>13}  {}\n", "#", "x m", "y m", "leg m",
                   "bearing true", "site yaw deg", "leads into");
        double total = 0.0;
        for (std::size_t k = 0; k < legs.size(); ++k) {
            const Eigen::Vector2d d = legs[k].toM - legs[k].fromM;
            const double yaw = std::atan2(d.y(), d.x());
            const std::optional<double> trueDeg = trueBearingDeg(geo, legs[k].fromM, yaw);
            total += d.norm();
            double yawDeg = radToDeg(yaw);
            yawDeg = yawDeg < 0 ? yawDeg + 360.0 : yawDeg;
            fmt::print("  {:>3}  {:>9.1f} {:>9.1f}  {:>8.1f}  {:>12}  {:>13.1f}  {}\n", k + 1,
                       legs[k].toM.x(), legs[k].toM.y(), d.norm(),
                       trueDeg ? fmt::format("{:.2f}", *trueDeg >= 359.995 ? 0.0 : *trueDeg)
                               : std::string("n/a (pole)"),
                       yawDeg, placeLabel(site, legs[k].intoPlace));
        }
        fmt::print("driven length {:.1f} m\n", total);
    }
    std::string avoided;
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        if (planner.restricted(i)) {
            avoided += (avoided.empty() ? "" : ", ") + placeLabel(site, i);
        }
    }
    fmt::print("restricted places (never on a route): {}\n", avoided.empty() ? "none" : avoided);

    if (!a.png.empty()) {
        const std::string title =
            fmt::format("{}: {} -> {} ({:.0f} m)", site.name(), placeLabel(site, from),
                        placeLabel(site, goalIndex), route->costM);
        drawMap(site, *route, legs, geo, title, a.pxPerM, a.png);
        fmt::print("wrote {}\n", a.png);
    }
}

}  // namespace

void registerRouteCommands(CLI::App& app) {
    auto a = std::make_shared<RouteArgs>();
    CLI::App* cmd = app.add_subcommand(
        "route", "the shortest safe route to a goal (place or tag), its waypoints and a map");
    cmd->add_option("site", a->site, "site description (YAML) or camp scene (*.scene.yaml)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-g,--goal", a->goal, "goal: a place name or id, or a tag (fuel, unload, ...)")
        ->required();
    cmd->add_option("-f,--from", a->from,
                    "start place name or id (default: the far end, the place with the longest "
                    "route to the goal)");
    cmd->add_option("--png", a->png, "draw the camp and the route into this PNG");
    cmd->add_option("--px-per-m", a->pxPerM, "drawing scale, pixels per metre")
        ->check(CLI::Range(0.5, 40.0))
        ->capture_default_str();
    cmd->callback([a] { runRoute(*a); });
}

}  // namespace camploc::tools
