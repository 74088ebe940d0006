// Return-to-camp guidance: the shortest safe route through the place graph to
// a goal (a place or a tag such as "fuel"), never through a place tagged
// "restricted", and the next waypoint, bearing and distance along it.
//
// Edge cost: the edge's cost_m when the site gives one, otherwise the length
// of the polyline centroid -> waypoints -> centroid, otherwise 1 (a hop).
// Pure computation on a SiteDescription; the daemon feeds it the belief and
// pose each tick.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <camploc/core/pose.h>
#include <camploc/site/site.h>

namespace camploc::localize {

inline constexpr std::string_view kRestrictedTag = "restricted";

/// What to drive to: a place id, or the nearest place with a tag.
struct RouteGoal {
    std::optional<int> placeId;
    std::string tag;

    static RouteGoal place(int id) { return RouteGoal{id, {}}; }
    static RouteGoal withTag(std::string t) { return RouteGoal{std::nullopt, std::move(t)}; }
    std::string describe() const;
};

struct Route {
    std::vector<std::size_t> places;          ///< place indices, start first, goal last
    std::vector<Eigen::Vector2d> waypointsM;  ///< centroids and edge waypoints after the start
    std::vector<std::size_t> waypointPlace;   ///< for each waypoint, the place it leads into
    double costM = 0.0;                       ///< summed edge costs
};

enum class RouteError { kUnknownGoal, kGoalRestricted, kNoSafeRoute };
std::string_view toString(RouteError e);

/// Plans on one site; immutable after construction.
class RoutePlanner {
public:
    explicit RoutePlanner(const SiteDescription& site);

    /// Shortest safe route from place `fromIndex`. The start may itself be
    /// restricted (the rover drives out of it); no later place may be.
    /// A tag goal picks the cheapest reachable place with that tag.
    std::optional<Route> plan(std::size_t fromIndex, const RouteGoal& goal,
                              RouteError* error = nullptr) const;

    bool restricted(std::size_t index) const { return restricted_.at(index); }
    /// True for places adjacent to a restricted place.
    bool nextToRestricted(std::size_t index) const { return nextToRestricted_.at(index); }
    double edgeCostM(std::size_t a, std::size_t b) const;
    const SiteDescription& site() const { return site_; }

private:
    struct Arc {
        std::size_t to;
        double costM;
        std::vector<Eigen::Vector2d> waypointsM;  ///< oriented from -> to
    };
    const SiteDescription& site_;
    std::vector<std::vector<Arc>> arcs_;
    std::vector<bool> restricted_;
    std::vector<bool> nextToRestricted_;
};

enum class GuidanceStatus : std::uint8_t {
    kNoGoal = 0,
    kOnRoute = 1,
    kOffRoute = 2,
    kGoalReached = 3,
    kNoSafeRoute = 4,
    kLost = 5,
};
std::string_view toString(GuidanceStatus s);

/// Whether the rover is in, or about to enter, a restricted place.
struct RestrictedAlert {
    bool active = false;
    bool inside = false;  ///< in it (false: within the warning distance of it)
    int placeId = -1;
    double distanceM = 0.0;  ///< to the place's boundary, 0 inside
};

/// "About to enter" by heading: among the neighbours of place `placeIndex`
/// that have a centroid, the one whose centroid lies closest to the pose's
/// heading, within `coneRad` either side; an alert when that place is
/// restricted (planner.restricted) and the pose is within `lookAheadM` of
/// its extent (of its centroid when it has no extent). None otherwise, or
/// for a place index the site does not have.
std::optional<RestrictedAlert> headingAlert(const SiteDescription& site,
                                            const RoutePlanner& planner, std::size_t placeIndex,
                                            const SitePose& pose, double lookAheadM,
                                            double coneRad);

struct GuidanceOutput {
    GuidanceStatus status = GuidanceStatus::kNoGoal;
    bool uncertain = false;  ///< planned from the most likely place of a split belief
    std::optional<Eigen::Vector2d> nextWaypointM;
    int nextWaypointPlaceId = -1;
    double bearingSiteRad = 0.0;  ///< direction to the next waypoint, CCW from site +x
    double distanceM = 0.0;       ///< to the next waypoint
    double remainingM = 0.0;      ///< along the route from the rover to the goal
    int goalPlaceId = -1;
    std::vector<int> routePlaceIds;
    std::uint32_t replans = 0;
    RestrictedAlert restricted;
};

struct GuidanceInput {
    std::size_t placeIndex = 0;    ///< best place of the belief
    double confidence = 1.0;       ///< its posterior
    bool lost = true;              ///< no usable belief
    std::optional<SitePose> pose;  ///< stage 2 pose when there is one
};

struct GuidanceSettings {
    double arrivalRadiusM = 3.0;  ///< a waypoint this close is reached
    double warnDistanceM = 5.0;   ///< restricted alert this close to a restricted extent
    double certainAbove = 0.8;    ///< below: "uncertain" (belief split)
    int offRouteHoldTicks = 10;   ///< keep reporting off-route this long after a re-plan
};

/// Per-tick guidance state: the goal, the current route, re-planning.
class Guidance {
public:
    Guidance(const RoutePlanner& planner, GuidanceSettings settings = {});

    void setGoal(std::optional<RouteGoal> goal);
    const std::optional<RouteGoal>& goal() const { return goal_; }
    /// Updates from this tick's localization; the restricted alert is
    /// computed from the same input, in the same call.
    GuidanceOutput update(const GuidanceInput& in);

    /// Restricted alert for a place and optional pose (used by update()).
    RestrictedAlert restrictedAlert(std::size_t placeIndex,
                                    const std::optional<SitePose>& pose) const;

private:
    void replan(std::size_t from);

    const RoutePlanner& planner_;
    GuidanceSettings settings_;
    std::optional<RouteGoal> goal_;
    std::optional<Route> route_;
    std::optional<RouteError> routeError_;
    std::size_t nextWaypoint_ = 0;
    std::uint32_t replans_ = 0;
    int offRouteTicks_ = 0;
};

}  // namespace camploc::localize
