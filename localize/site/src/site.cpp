#include <algorithm>
#include <cmath>
#include <deque>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <camploc/core/files.h>
#include <camploc/core/yaml.h>
#include <camploc/site/site.h>

namespace camploc::localize {

bool Place::hasTag(std::string_view tag) const {
    return std::find(tags.begin(), tags.end(), tag) != tags.end();
}

std::optional<double> Place::signedEdgeDistanceM(const Eigen::Vector2d& p) const {
    if (extentM.size() < 3) {
        return std::nullopt;
    }
    std::vector<cv::Point2f> poly;  // cv::pointPolygonTest takes int or float contours
    poly.reserve(extentM.size());
    for (const Eigen::Vector2d& c : extentM) {
        poly.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    }
    return cv::pointPolygonTest(
        poly, cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())), true);
}

namespace {

std::vector<cv::Point2f> cvPolygon(const std::vector<Eigen::Vector2d>& corners) {
    std::vector<cv::Point2f> poly;  // the OpenCV polygon functions take float contours
    poly.reserve(corners.size());
    for (const Eigen::Vector2d& c : corners) {
        poly.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    }
    return poly;
}

// Twice the signed area of triangle (a, b, c): > 0 when c is left of a->b.
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Signed distance (m) of r from the line p->q, positive on its left.
double sideDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    const double len = (q - p).norm();
    return len > 0.0 ? cross(p, q, r) / len : 0.0;
}

// Whether segments ab and cd cross properly: the ends of each lie more than
// `tolM` away on either side of the other's line (edges that only touch, or
// run along each other, do not cross).
bool segmentsCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d, double tolM) {
    const auto opposite = [tolM](double u, double v) {
        return (u > tolM && v < -tolM) || (u < -tolM && v > tolM);
    };
    return opposite(sideDistance(a, b, c), sideDistance(a, b, d)) &&
           opposite(sideDistance(c, d, a), sideDistance(c, d, b));
}

// Whether segments ab and cd cross or touch: each one's ends are not
// strictly on one side of the other's line. Ends within `tolM` of the other
// line count as on it.
bool segmentsMeet(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                  const Eigen::Vector2d& d, double tolM) {
    const auto side = [tolM](const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                             const Eigen::Vector2d& r) {
        const double v = sideDistance(p, q, r);
        return v > tolM ? 1 : (v < -tolM ? -1 : 0);
    };
    const int s1 = side(a, b, c);
    const int s2 = side(a, b, d);
    const int s3 = side(c, d, a);
    const int s4 = side(c, d, b);
    if (s1 * s2 > 0 || s3 * s4 > 0) {
        return false;
    }
    if (s1 != 0 || s2 != 0 || s3 != 0 || s4 != 0) {
        return true;  // a proper crossing, or one end on the other segment
    }
    // Collinear: meeting when their projections on the line overlap.
    const Eigen::Vector2d u = (b - a).normalized();
    const double c0 = (c - a).dot(u);
    const double d0 = (d - a).dot(u);
    const double len = (b - a).norm();
    return std::max(c0, d0) >= -tolM && std::min(c0, d0) <= len + tolM;
}

// The index of a pair of non-adjacent edges of `poly` that meet (a bow-tie
// or a polygon that touches itself), or nullopt for a simple polygon.
// OpenCV has no simplicity test (cv::isContourConvex answers only for convex
// ones), hence this pairwise check; extents have a handful of corners.
std::optional<std::pair<std::size_t, std::size_t>> selfIntersection(
    const std::vector<Eigen::Vector2d>& poly, double tolM) {
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            if (j == i + 1 || (i == 0 && j == n - 1)) {
                continue;  // neighbours share a corner
            }
            if (segmentsMeet(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n], tolM)) {
                return std::make_pair(i, j);
            }
        }
    }
    return std::nullopt;
}

// The area (m^2) shared by two simple extents, or, when one is not convex
// (cv::intersectConvexConvex needs both convex), a positive value when they
// overlap by more than `tolM` (an edge of one crosses an edge of the other,
// or a corner of one lies inside the other) and 0 otherwise.
double overlapAreaM2(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                     double tolM) {
    const std::vector<cv::Point2f> pa = cvPolygon(a);
    const std::vector<cv::Point2f> pb = cvPolygon(b);
    if (cv::isContourConvex(pa) && cv::isContourConvex(pb)) {
        std::vector<cv::Point2f> shared;
        return static_cast<double>(cv::intersectConvexConvex(pa, pb, shared, true));
    }
    const auto inside = [tolM](const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p) {
        return cv::pointPolygonTest(
                   poly, cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y())), true) >
               tolM;
    };
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Eigen::Vector2d mid = 0.5 * (a[i] + a[(i + 1) % a.size()]);
        if (inside(pb, a[i]) || inside(pb, mid)) {
            return 1.0;
        }
    }
    for (std::size_t i = 0; i < b.size(); ++i) {
        const Eigen::Vector2d mid = 0.5 * (b[i] + b[(i + 1) % b.size()]);
        if (inside(pa, b[i]) || inside(pa, mid)) {
            return 1.0;
        }
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        for (std::size_t j = 0; j < b.size(); ++j) {
            if (segmentsCross(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()], tolM)) {
                return 1.0;
            }
        }
    }
    return 0.0;
}

}  // namespace

SiteDescription::SiteDescription(std::string name, GeodeticOrigin origin, std::vector<Place> places,
                                 std::vector<std::pair<int, int>> edgesById,
                                 std::vector<EdgeDetail> details)
    : name_(std::move(name)),
      origin_(origin),
      places_(std::move(places)),
      edges_(std::move(edgesById)),
      details_(std::move(details)) {
    auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
    if (name_.empty()) {
        bad("site name is empty");
    }
    if (!(origin_.latitudeDeg >= -90.0 && origin_.latitudeDeg <= 90.0)) {
        bad(fmt::format("origin latitude {} deg is outside [-90, 90]", origin_.latitudeDeg));
    }
    if (!(origin_.longitudeDeg >= -180.0 && origin_.longitudeDeg <= 180.0)) {
        bad(fmt::format("origin longitude {} deg is outside [-180, 180]", origin_.longitudeDeg));
    }
    if (!(origin_.heightM >= -1000.0 && origin_.heightM <= 10000.0)) {
        bad(fmt::format("origin height {} m is outside [-1000, 10000]", origin_.heightM));
    }
    if (!(origin_.gridAngleDeg >= -360.0 && origin_.gridAngleDeg <= 360.0)) {
        bad(fmt::format("grid angle {} deg is outside [-360, 360]", origin_.gridAngleDeg));
    }
    if (places_.empty()) {
        bad("site has no places");
    }
    std::set<int> ids;
    std::set<std::string> names;
    for (const Place& p : places_) {
        if (p.id < 0 || p.id > 250) {
            bad(fmt::format("place '{}': id {} is outside [0, 250]", p.name, p.id));
        }
        if (p.name.empty()) {
            bad(fmt::format("place {}: name is empty", p.id));
        }
        if (!ids.insert(p.id).second) {
            bad(fmt::format("place '{}': id {} is used twice", p.name, p.id));
        }
        if (!names.insert(p.name).second) {
            bad(fmt::format("place {}: name '{}' is used twice", p.id, p.name));
        }
        if (!p.extentM.empty() && p.extentM.size() < 3) {
            bad(fmt::format("place '{}': extent needs at least 3 corners, has {}", p.name,
                            p.extentM.size()));
        }
        if (p.extentM.size() >= 3) {
            if (const auto crossing = selfIntersection(p.extentM, kExtentToleranceM)) {
                bad(fmt::format(
                    "place '{}': extent crosses itself (edges {} and {}, counted from 1, meet); "
                    "list its corners in order around it",
                    p.name, crossing->first + 1, crossing->second + 1));
            }
            const double area = std::abs(cv::contourArea(cvPolygon(p.extentM)));
            if (area <= kMinExtentAreaM2) {
                bad(fmt::format("place '{}': extent has zero area ({:.3g} m^2, at most {} m^2)",
                                p.name, area, kMinExtentAreaM2));
            }
            if (p.centroidM) {
                const double d = *p.signedEdgeDistanceM(*p.centroidM);
                if (d < -kExtentToleranceM) {
                    bad(
                        fmt::format("place '{}': centroid [{}, {}] is outside its extent ({:.3g} m "
                                    "from its edge)",
                                    p.name, p.centroidM->x(), p.centroidM->y(), -d));
                }
            }
        }
        std::set<std::string> gridNames;
        for (const SurveyGrid& g : p.grids) {
            if (g.name.empty() || !gridNames.insert(g.name).second) {
                bad(fmt::format("place '{}': grid names must be unique and non-empty", p.name));
            }
            if (!(g.spacingM > 0.0) || g.rows < 1 || g.cols < 1 || g.headings < 1) {
                bad(
                    fmt::format("place '{}', grid '{}': spacing, rows, cols and headings must be "
                                "positive",
                                p.name, g.name));
            }
        }
    }
    // Extents may touch (garage bays side by side share an edge) but not
    // overlap: a point would then be in two places.
    for (std::size_t i = 0; i < places_.size(); ++i) {
        for (std::size_t j = i + 1; j < places_.size(); ++j) {
            const Place& a = places_[i];
            const Place& b = places_[j];
            if (a.extentM.size() < 3 || b.extentM.size() < 3) {
                continue;
            }
            const double shared = overlapAreaM2(a.extentM, b.extentM, kExtentToleranceM);
            if (shared > kMaxExtentOverlapM2) {
                bad(
                    fmt::format("places '{}' and '{}': extents overlap ({:.3g} m^2 shared; they "
                                "may touch but not overlap)",
                                a.name, b.name, shared));
            }
        }
    }
    if (details_.empty()) {
        details_.resize(edges_.size());
    }
    if (details_.size() != edges_.size()) {
        bad(fmt::format("{} edge details given for {} edges", details_.size(), edges_.size()));
    }
    for (std::size_t e = 0; e < edges_.size(); ++e) {
        if (details_[e].costM && !(*details_[e].costM > 0.0 && std::isfinite(*details_[e].costM))) {
            bad(fmt::format("edge [{}, {}]: cost must be a positive number", edges_[e].first,
                            edges_[e].second));
        }
    }
    adjacency_.assign(places_.size(), {});
    std::set<std::pair<int, int>> seen;
    for (const auto& [a, b] : edges_) {
        const auto ia = indexOfId(a);
        const auto ib = indexOfId(b);
        if (!ia || !ib) {
            bad(fmt::format("edge [{}, {}] names a place id that does not exist", a, b));
        }
        if (a == b) {
            bad(fmt::format("edge [{}, {}] joins a place to itself", a, b));
        }
        if (!seen.insert({std::min(a, b), std::max(a, b)}).second) {
            bad(fmt::format("edge [{}, {}] is listed twice", a, b));
        }
        adjacency_[*ia].push_back(*ib);
        adjacency_[*ib].push_back(*ia);
    }
    for (auto& n : adjacency_) {
        std::sort(n.begin(), n.end());
    }
}

std::optional<std::size_t> SiteDescription::indexOfId(int id) const {
    for (std::size_t i = 0; i < places_.size(); ++i) {
        if (places_[i].id == id) {
            return i;
        }
    }
    return std::nullopt;
}

std::optional<std::size_t> SiteDescription::indexOfName(std::string_view name) const {
    for (std::size_t i = 0; i < places_.size(); ++i) {
        if (places_[i].name == name) {
            return i;
        }
    }
    return std::nullopt;
}

std::optional<std::size_t> SiteDescription::placeAt(const Eigen::Vector2d& p,
                                                    std::optional<std::size_t> current,
                                                    double hysteresisM) const {
    if (current && *current < places_.size()) {
        const std::optional<double> d = places_[*current].signedEdgeDistanceM(p);
        if (d && *d >= -hysteresisM) {
            return current;
        }
    }
    std::optional<std::size_t> best;
    double bestD = 0.0;
    for (std::size_t i = 0; i < places_.size(); ++i) {
        const std::optional<double> d = places_[i].signedEdgeDistanceM(p);
        if (d && *d >= 0.0 && (!best || *d > bestD)) {
            best = i;
            bestD = *d;
        }
    }
    return best;
}

std::vector<int> SiteDescription::hopDistances(std::size_t from) const {
    std::vector<int> dist(places_.size(), -1);
    std::deque<std::size_t> queue{from};
    dist.at(from) = 0;
    while (!queue.empty()) {
        const std::size_t i = queue.front();
        queue.pop_front();
        for (std::size_t j : adjacency_[i]) {
            if (dist[j] < 0) {
                dist[j] = dist[i] + 1;
                queue.push_back(j);
            }
        }
    }
    return dist;
}

namespace {

Eigen::Vector2d readPoint(const YamlValue& v) {
    const std::vector<YamlValue> xy = v.items();
    if (xy.size() != 2) {
        v.fail("a point [x, y] in metres");
    }
    return {xy[0].asDouble(-1e6, 1e6), xy[1].asDouble(-1e6, 1e6)};
}

SurveyGrid readGrid(const YamlValue& v) {
    YamlMap m = v.asMap();
    SurveyGrid g;
    g.name = m.required("name").asNonEmptyString();
    g.originM = readPoint(m.required("origin_m"));
    g.spacingM = m.required("spacing_m").asDouble(0.01, 100.0);
    if (auto r = m.optional("rows"))
        g.rows = static_cast<int>(r->asInt(1, 100));
    if (auto c = m.optional("cols"))
        g.cols = static_cast<int>(c->asInt(1, 100));
    if (auto h = m.optional("headings"))
        g.headings = static_cast<int>(h->asInt(1, 360));
    m.finish();
    return g;
}

}  // namespace

SiteDescription parseSiteDescription(const std::string& yamlText, const std::string& name) {
    YamlMap root = loadYamlString(yamlText, name);
    YamlMap site = root.required("site").asMap();
    const std::string siteName = site.required("name").asNonEmptyString();
    YamlMap o = site.required("origin").asMap();
    GeodeticOrigin origin;
    origin.latitudeDeg = o.required("latitude_deg").asDouble(-90.0, 90.0);
    origin.longitudeDeg = o.required("longitude_deg").asDouble(-180.0, 180.0);
    origin.heightM = o.required("height_m").asDouble(-1000.0, 10000.0);
    o.finish();
    if (auto g = site.optional("grid_angle_deg")) {
        origin.gridAngleDeg = g->asDouble(-360.0, 360.0);
    }
    site.finish();

    std::vector<Place> places;
    const YamlValue placesValue = root.required("places");
    for (const YamlValue& pv : placesValue.items()) {
        YamlMap pm = pv.asMap();
        Place p;
        p.id = static_cast<int>(pm.required("id").asInt(0, 250));
        p.name = pm.required("name").asNonEmptyString();
        if (auto t = pm.optional("tags")) {
            for (const YamlValue& tv : t->items()) {
                p.tags.push_back(tv.asNonEmptyString());
            }
        }
        if (auto c = pm.optional("centroid_m")) {
            p.centroidM = readPoint(*c);
        }
        if (auto e = pm.optional("extent_m")) {
            for (const YamlValue& cv : e->items()) {
                p.extentM.push_back(readPoint(cv));
            }
        }
        if (auto gs = pm.optional("grids")) {
            for (const YamlValue& gv : gs->items()) {
                p.grids.push_back(readGrid(gv));
            }
        }
        pm.finish();
        places.push_back(std::move(p));
    }
    std::vector<std::pair<int, int>> edges;
    std::vector<EdgeDetail> details;
    if (auto ev = root.optional("edges")) {
        for (const YamlValue& e : ev->items()) {
            EdgeDetail detail;
            std::optional<YamlMap> em;
            YamlValue pair = e;
            if (e.isMap()) {
                em.emplace(e.asMap());
                pair = em->required("places");
                if (auto c = em->optional("cost_m")) {
                    detail.costM = c->asDouble(1e-6, 1e7);
                }
                if (auto w = em->optional("waypoints_m")) {
                    for (const YamlValue& wv : w->items()) {
                        detail.waypointsM.push_back(readPoint(wv));
                    }
                }
                em->finish();
            }
            const std::vector<YamlValue> ab = pair.items();
            if (ab.size() != 2) {
                pair.fail("an edge [place id, place id]");
            }
            edges.emplace_back(static_cast<int>(ab[0].asInt(0, 250)),
                               static_cast<int>(ab[1].asInt(0, 250)));
            details.push_back(std::move(detail));
        }
    }
    root.finish();
    try {
        return SiteDescription(siteName, origin, std::move(places), std::move(edges),
                               std::move(details));
    } catch (const std::invalid_argument& e) {
        throw ConfigError(fmt::format("{}: {}", name, e.what()));
    }
}

SiteDescription loadSiteDescription(const std::filesystem::path& path) {
    Result<std::string> text = readFile(path);
    if (!text) {
        throw ConfigError(text.error().message);
    }
    return parseSiteDescription(*text, path.string());
}

std::string formatSiteDescription(const SiteDescription& site) {
    YAML::Emitter out;
    out.SetDoublePrecision(12);
    auto point = [&out](const Eigen::Vector2d& p) {
        out << YAML::Flow << YAML::BeginSeq << p.x() << p.y() << YAML::EndSeq;
    };
    out << YAML::BeginMap;
    out << YAML::Key << "site" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << site.name();
    out << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "latitude_deg" << YAML::Value << site.origin().latitudeDeg;
    out << YAML::Key << "longitude_deg" << YAML::Value << site.origin().longitudeDeg;
    out << YAML::Key << "height_m" << YAML::Value << site.origin().heightM;
    out << YAML::EndMap;
    out << YAML::Key << "grid_angle_deg" << YAML::Value << site.origin().gridAngleDeg;
    out << YAML::EndMap;
    out << YAML::Key << "places" << YAML::Value << YAML::BeginSeq;
    for (const Place& p : site.places()) {
        out << YAML::BeginMap;
        out << YAML::Key << "id" << YAML::Value << p.id;
        out << YAML::Key << "name" << YAML::Value << p.name;
        out << YAML::Key << "tags" << YAML::Value << YAML::Flow << p.tags;
        if (p.centroidM) {
            out << YAML::Key << "centroid_m" << YAML::Value;
            point(*p.centroidM);
        }
        if (!p.extentM.empty()) {
            out << YAML::Key << "extent_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
            for (const Eigen::Vector2d& c : p.extentM) {
                point(c);
            }
            out << YAML::EndSeq;
        }
        if (!p.grids.empty()) {
            out << YAML::Key << "grids" << YAML::Value << YAML::BeginSeq;
            for (const SurveyGrid& g : p.grids) {
                out << YAML::Flow << YAML::BeginMap;
                out << YAML::Key << "name" << YAML::Value << g.name;
                out << YAML::Key << "origin_m" << YAML::Value;
                point(g.originM);
                out << YAML::Key << "spacing_m" << YAML::Value << g.spacingM;
                out << YAML::Key << "rows" << YAML::Value << g.rows;
                out << YAML::Key << "cols" << YAML::Value << g.cols;
                out << YAML::Key << "headings" << YAML::Value << g.headings;
                out << YAML::EndMap;
            }
            out << YAML::EndSeq;
        }
        out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "edges" << YAML::Value << YAML::BeginSeq;
    for (std::size_t e = 0; e < site.edges().size(); ++e) {
        const auto& [a, b] = site.edges()[e];
        const EdgeDetail& d = site.edgeDetails()[e];
        if (!d.costM && d.waypointsM.empty()) {
            out << YAML::Flow << YAML::BeginSeq << a << b << YAML::EndSeq;
            continue;
        }
        out << YAML::Flow << YAML::BeginMap;
        out << YAML::Key << "places" << YAML::Value << YAML::Flow << YAML::BeginSeq << a << b
            << YAML::EndSeq;
        if (d.costM) {
            out << YAML::Key << "cost_m" << YAML::Value << *d.costM;
        }
        if (!d.waypointsM.empty()) {
            out << YAML::Key << "waypoints_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
            for (const Eigen::Vector2d& w : d.waypointsM) {
                point(w);
            }
            out << YAML::EndSeq;
        }
        out << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

void saveSiteDescription(const SiteDescription& site, const std::filesystem::path& path) {
    if (Status s = writeFileAtomically(path, formatSiteDescription(site)); !s) {
        throw std::runtime_error(s.error().message);
    }
}

std::vector<std::vector<std::size_t>> placeGraph(const SiteDescription& site) {
    std::vector<std::vector<std::size_t>> g(site.placeCount());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        g[i] = site.neighbours(i);
    }
    return g;
}

}  // namespace camploc::localize
