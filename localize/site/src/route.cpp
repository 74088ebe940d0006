#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

#include <fmt/format.h>

#include <camploc/site/route.h>

namespace camploc::localize {

std::string RouteGoal::describe() const {
    return placeId ? fmt::format("place {}", *placeId) : fmt::format("tag '{}'", tag);
}

std::string_view toString(RouteError e) {
    switch (e) {
        case RouteError::kUnknownGoal:
            return "unknown goal";
        case RouteError::kGoalRestricted:
            return "goal is restricted";
        case RouteError::kNoSafeRoute:
            return "no safe route";
    }
    return "unknown";
}

std::string_view toString(GuidanceStatus s) {
    switch (s) {
        case GuidanceStatus::kNoGoal:
            return "no-goal";
        case GuidanceStatus::kOnRoute:
            return "on-route";
        case GuidanceStatus::kOffRoute:
            return "off-route";
        case GuidanceStatus::kGoalReached:
            return "goal-reached";
        case GuidanceStatus::kNoSafeRoute:
            return "no-safe-route";
        case GuidanceStatus::kLost:
            return "lost";
    }
    return "unknown";
}

namespace {

double polylineLength(const std::vector<Eigen::Vector2d>& pts) {
    double len = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        len += (pts[i] - pts[i - 1]).norm();
    }
    return len;
}

}  // namespace

RoutePlanner::RoutePlanner(const SiteDescription& site) : site_(site) {
    const std::size_t n = site.placeCount();
    arcs_.assign(n, {});
    restricted_.assign(n, false);
    nextToRestricted_.assign(n, false);
    for (std::size_t i = 0; i < n; ++i) {
        restricted_[i] = site.places()[i].hasTag(kRestrictedTag);
    }
    for (std::size_t e = 0; e < site.edges().size(); ++e) {
        const std::size_t a = *site.indexOfId(site.edges()[e].first);
        const std::size_t b = *site.indexOfId(site.edges()[e].second);
        const EdgeDetail& d = site.edgeDetails()[e];
        double cost = 1.0;
        if (d.costM) {
            cost = *d.costM;
        } else if (site.places()[a].centroidM && site.places()[b].centroidM) {
            std::vector<Eigen::Vector2d> line{*site.places()[a].centroidM};
            line.insert(line.end(), d.waypointsM.begin(), d.waypointsM.end());
            line.push_back(*site.places()[b].centroidM);
            cost = std::max(polylineLength(line), 1e-3);
        }
        std::vector<Eigen::Vector2d> back(d.waypointsM.rbegin(), d.waypointsM.rend());
        arcs_[a].push_back(Arc{b, cost, d.waypointsM});
        arcs_[b].push_back(Arc{a, cost, std::move(back)});
        if (restricted_[a])
            nextToRestricted_[b] = true;
        if (restricted_[b])
            nextToRestricted_[a] = true;
    }
    for (auto& arcs : arcs_) {
        std::sort(arcs.begin(), arcs.end(), [](const Arc& x, const Arc& y) { return x.to < y.to; });
    }
}

double RoutePlanner::edgeCostM(std::size_t a, std::size_t b) const {
    for (const Arc& arc : arcs_.at(a)) {
        if (arc.to == b) {
            return arc.costM;
        }
    }
    return std::numeric_limits<double>::infinity();
}

std::optional<Route> RoutePlanner::plan(std::size_t from, const RouteGoal& goal,
                                        RouteError* error) const {
    auto failWith = [error](RouteError e) -> std::optional<Route> {
        if (error != nullptr) {
            *error = e;
        }
        return std::nullopt;
    };
    const std::size_t n = site_.placeCount();
    if (from >= n) {
        return failWith(RouteError::kNoSafeRoute);
    }
    std::vector<bool> isGoal(n, false);
    bool anyGoal = false;
    bool anyRestrictedGoal = false;
    for (std::size_t i = 0; i < n; ++i) {
        const Place& p = site_.places()[i];
        const bool match = goal.placeId ? p.id == *goal.placeId : p.hasTag(goal.tag);
        if (!match) {
            continue;
        }
        if (restricted_[i]) {
            anyRestrictedGoal = true;
        } else {
            isGoal[i] = true;
            anyGoal = true;
        }
    }
    if (!anyGoal) {
        return failWith(anyRestrictedGoal ? RouteError::kGoalRestricted : RouteError::kUnknownGoal);
    }
    // Dijkstra; restricted places are never entered (the start may be one).
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> dist(n, kInf);
    std::vector<std::size_t> prev(n, n);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[from] = 0.0;
    queue.push({0.0, from});
    std::size_t reached = n;
    while (!queue.empty()) {
        const auto [d, i] = queue.top();
        queue.pop();
        if (d > dist[i]) {
            continue;
        }
        if (isGoal[i]) {
            reached = i;
            break;
        }
        for (const Arc& arc : arcs_[i]) {
            if (restricted_[arc.to]) {
                continue;
            }
            const double nd = d + arc.costM;
            if (nd < dist[arc.to]) {
                dist[arc.to] = nd;
                prev[arc.to] = i;
                queue.push({nd, arc.to});
            }
        }
    }
    if (reached == n) {
        return failWith(RouteError::kNoSafeRoute);
    }
    Route route;
    route.costM = dist[reached];
    for (std::size_t i = reached; i != n; i = prev[i]) {
        route.places.push_back(i);
        if (i == from) {
            break;
        }
    }
    std::reverse(route.places.begin(), route.places.end());
    for (std::size_t k = 1; k < route.places.size(); ++k) {
        const std::size_t a = route.places[k - 1];
        const std::size_t b = route.places[k];
        for (const Arc& arc : arcs_[a]) {
            if (arc.to == b) {
                for (const Eigen::Vector2d& w : arc.waypointsM) {
                    route.waypointsM.push_back(w);
                    route.waypointPlace.push_back(b);
                }
            }
        }
        if (site_.places()[b].centroidM) {
            route.waypointsM.push_back(*site_.places()[b].centroidM);
            route.waypointPlace.push_back(b);
        }
    }
    return route;
}

Guidance::Guidance(const RoutePlanner& planner, GuidanceSettings settings)
    : planner_(planner), settings_(settings) {}

void Guidance::setGoal(std::optional<RouteGoal> goal) {
    goal_ = std::move(goal);
    route_.reset();
    routeError_.reset();
    nextWaypoint_ = 0;
    offRouteTicks_ = 0;
}

void Guidance::replan(std::size_t from) {
    RouteError e = RouteError::kNoSafeRoute;
    route_ = planner_.plan(from, *goal_, &e);
    routeError_ = route_ ? std::nullopt : std::optional<RouteError>(e);
    nextWaypoint_ = 0;
    ++replans_;
}

RestrictedAlert Guidance::restrictedAlert(std::size_t placeIndex,
                                          const std::optional<SitePose>& pose) const {
    RestrictedAlert alert;
    const SiteDescription& site = planner_.site();
    if (placeIndex < site.placeCount() && planner_.restricted(placeIndex)) {
        alert = RestrictedAlert{true, true, site.places()[placeIndex].id, 0.0};
    }
    if (!pose) {
        return alert;
    }
    const Eigen::Vector2d p(pose->xEastM, pose->yNorthM);
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        const Place& place = site.places()[i];
        if (!planner_.restricted(i)) {
            continue;
        }
        const std::optional<double> signedM = place.signedEdgeDistanceM(p);
        if (!signedM) {
            continue;
        }
        const bool inside = *signedM >= 0.0;
        const double distM = inside ? 0.0 : -*signedM;
        if (inside || distM <= settings_.warnDistanceM) {
            const bool better = !alert.active || (inside && !alert.inside) ||
                                (inside == alert.inside && distM < alert.distanceM);
            if (better) {
                alert = RestrictedAlert{true, inside, place.id, distM};
            }
        }
    }
    return alert;
}

GuidanceOutput Guidance::update(const GuidanceInput& in) {
    GuidanceOutput out;
    const SiteDescription& site = planner_.site();
    if (!in.lost) {
        out.restricted = restrictedAlert(in.placeIndex, in.pose);
    }
    if (!goal_) {
        return out;
    }
    out.replans = replans_;
    if (in.lost || in.placeIndex >= site.placeCount()) {
        out.status = GuidanceStatus::kLost;
        return out;
    }
    out.uncertain = in.confidence < settings_.certainAbove;
    const bool onRoute = route_ && std::find(route_->places.begin(), route_->places.end(),
                                             in.placeIndex) != route_->places.end();
    if (!onRoute) {
        if (route_) {
            offRouteTicks_ = settings_.offRouteHoldTicks;  // the rover left the route
        }
        replan(in.placeIndex);
    }
    out.replans = replans_;
    if (!route_) {
        out.status = GuidanceStatus::kNoSafeRoute;
        return out;
    }
    const Route& r = *route_;
    out.goalPlaceId = site.places()[r.places.back()].id;
    for (std::size_t i : r.places) {
        out.routePlaceIds.push_back(site.places()[i].id);
    }
    const auto k = static_cast<std::size_t>(
        std::find(r.places.begin(), r.places.end(), in.placeIndex) - r.places.begin());
    if (k + 1 == r.places.size()) {
        out.status = GuidanceStatus::kGoalReached;
        return out;
    }
    // Waypoints leading into places the rover is already in (or past) are done.
    auto routeIndexOf = [&r](std::size_t place) {
        return static_cast<std::size_t>(std::find(r.places.begin(), r.places.end(), place) -
                                        r.places.begin());
    };
    while (nextWaypoint_ < r.waypointsM.size() &&
           routeIndexOf(r.waypointPlace[nextWaypoint_]) <= k) {
        ++nextWaypoint_;
    }
    std::optional<Eigen::Vector2d> from;
    if (in.pose) {
        from = Eigen::Vector2d(in.pose->xEastM, in.pose->yNorthM);
        while (nextWaypoint_ + 1 < r.waypointsM.size() &&
               (r.waypointsM[nextWaypoint_] - *from).norm() < settings_.arrivalRadiusM) {
            ++nextWaypoint_;
        }
    } else if (site.places()[in.placeIndex].centroidM) {
        from = *site.places()[in.placeIndex].centroidM;
    }
    if (nextWaypoint_ < r.waypointsM.size() && from) {
        const Eigen::Vector2d w = r.waypointsM[nextWaypoint_];
        out.nextWaypointM = w;
        out.nextWaypointPlaceId = site.places()[r.waypointPlace[nextWaypoint_]].id;
        const Eigen::Vector2d d = w - *from;
        out.distanceM = d.norm();
        out.bearingSiteRad = std::atan2(d.y(), d.x());
        out.remainingM = out.distanceM;
        for (std::size_t j = nextWaypoint_ + 1; j < r.waypointsM.size(); ++j) {
            out.remainingM += (r.waypointsM[j] - r.waypointsM[j - 1]).norm();
        }
    } else {
        for (std::size_t j = k + 1; j < r.places.size(); ++j) {
            out.remainingM += planner_.edgeCostM(r.places[j - 1], r.places[j]);
        }
    }
    if (offRouteTicks_ > 0) {
        --offRouteTicks_;
        out.status = GuidanceStatus::kOffRoute;
    } else {
        out.status = GuidanceStatus::kOnRoute;
    }
    return out;
}

std::optional<RestrictedAlert> headingAlert(const SiteDescription& site,
                                            const RoutePlanner& planner, std::size_t placeIndex,
                                            const SitePose& pose, double lookAheadM,
                                            double coneRad) {
    if (placeIndex >= site.placeCount()) {
        return std::nullopt;
    }
    const Eigen::Vector2d p(pose.xEastM, pose.yNorthM);
    // The neighbour whose centroid lies closest to the heading, within the cone.
    std::optional<std::size_t> best;
    double bestOffRad = coneRad;
    for (std::size_t n : site.neighbours(placeIndex)) {
        const Place& place = site.places()[n];
        if (!place.centroidM) {
            continue;
        }
        const Eigen::Vector2d d = *place.centroidM - p;
        if (d.norm() < 1e-9) {
            continue;
        }
        const double off = std::abs(wrapAngleRad(std::atan2(d.y(), d.x()) - pose.yawRad));
        if (off <= bestOffRad) {
            bestOffRad = off;
            best = n;
        }
    }
    if (!best || !planner.restricted(*best)) {
        return std::nullopt;
    }
    const Place& place = site.places()[*best];
    const std::optional<double> signedM = place.signedEdgeDistanceM(p);
    const double distM =
        signedM ? std::max(0.0, -*signedM) : (*place.centroidM - p).norm();  // 0 inside
    if (distM > lookAheadM) {
        return std::nullopt;
    }
    return RestrictedAlert{true, distM == 0.0, place.id, distM};
}

}  // namespace camploc::localize
