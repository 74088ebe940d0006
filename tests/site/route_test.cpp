#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <camploc/core/yaml.h>
#include <camploc/site/route.h>

namespace camploc::localize {
namespace {

// A line of places 0-1-2-3-4 along x (centroids 10 m apart), with a detour
// 1-5-3 around place 2, and place 6 (restricted) hanging off 4.
SiteDescription lineSite(bool restrictMiddle) {
    std::vector<Place> places;
    for (int i = 0; i < 7; ++i) {
        Place p;
        p.id = 10 + i;
        p.name = "p" + std::to_string(i);
        p.centroidM = Eigen::Vector2d(10.0 * (i < 5 ? i : (i == 5 ? 2 : 4)),
                                      i == 5 ? 15.0 : (i == 6 ? -10.0 : 0.0));
        if (i == 4)
            p.tags = {"fuel"};
        if (i == 6 || (restrictMiddle && i == 2))
            p.tags = {"restricted"};
        if (i == 6) {
            p.extentM = {{35, -15}, {45, -15}, {45, -5}, {35, -5}};
        }
        places.push_back(p);
    }
    std::vector<std::pair<int, int>> edges = {{10, 11}, {11, 12}, {12, 13}, {13, 14},
                                              {11, 15}, {15, 13}, {14, 16}};
    return SiteDescription("line", GeodeticOrigin{75.1, -42.32, 2900}, places, edges);
}

std::vector<int> ids(const SiteDescription& s, const std::vector<std::size_t>& idx) {
    std::vector<int> out;
    for (std::size_t i : idx)
        out.push_back(s.places()[i].id);
    return out;
}

TEST(RoutePlanner, TakesTheShortestPathAndAvoidsRestrictedPlaces) {
    const SiteDescription open = lineSite(false);
    const RoutePlanner p1(open);
    const auto r1 = p1.plan(0, RouteGoal::withTag("fuel"));
    ASSERT_TRUE(r1.has_value());
    EXPECT_EQ(ids(open, r1->places), (std::vector<int>{10, 11, 12, 13, 14}));
    EXPECT_NEAR(r1->costM, 40.0, 1e-9) << "four 10 m edges";

    const SiteDescription blocked = lineSite(true);
    const RoutePlanner p2(blocked);
    const auto r2 = p2.plan(0, RouteGoal::withTag("fuel"));
    ASSERT_TRUE(r2.has_value());
    EXPECT_EQ(ids(blocked, r2->places), (std::vector<int>{10, 11, 15, 13, 14}))
        << "the route must detour around the restricted place 12";
    EXPECT_TRUE(p2.nextToRestricted(1));
    EXPECT_TRUE(p2.nextToRestricted(4)) << "place 14 borders restricted place 16";
    EXPECT_FALSE(p2.nextToRestricted(0));
}

TEST(RoutePlanner, BadGoalsSayWhy) {
    const SiteDescription s = lineSite(true);
    const RoutePlanner p(s);
    RouteError e{};
    EXPECT_FALSE(p.plan(0, RouteGoal::withTag("unload"), &e).has_value());
    EXPECT_EQ(e, RouteError::kUnknownGoal);
    EXPECT_FALSE(p.plan(0, RouteGoal::place(16), &e).has_value());
    EXPECT_EQ(e, RouteError::kGoalRestricted);
    EXPECT_FALSE(p.plan(0, RouteGoal::place(99), &e).has_value());
    EXPECT_EQ(e, RouteError::kUnknownGoal);
    // Start inside the restricted place: driving out of it is allowed.
    const auto out = p.plan(6, RouteGoal::place(10), &e);
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->places.front(), 6u);
}

TEST(RoutePlanner, UnreachableGoalIsNoSafeRoute) {
    std::vector<Place> places(3);
    for (int i = 0; i < 3; ++i) {
        places[i].id = i;
        places[i].name = "q" + std::to_string(i);
    }
    places[1].tags = {"restricted"};
    places[2].tags = {"fuel"};
    const SiteDescription s("cut", GeodeticOrigin{}, places, {{0, 1}, {1, 2}});
    const RoutePlanner p(s);
    RouteError e{};
    EXPECT_FALSE(p.plan(0, RouteGoal::withTag("fuel"), &e).has_value());
    EXPECT_EQ(e, RouteError::kNoSafeRoute) << "the only way to fuel is through a restricted place";
}

// Exhaustive search over simple paths, for comparison.
double bruteForce(const SiteDescription& s, const RoutePlanner& p, std::size_t from,
                  std::size_t goal) {
    double best = std::numeric_limits<double>::infinity();
    std::vector<bool> used(s.placeCount(), false);
    std::function<void(std::size_t, double)> dfs = [&](std::size_t i, double cost) {
        if (i == goal) {
            best = std::min(best, cost);
            return;
        }
        used[i] = true;
        for (std::size_t j : s.neighbours(i)) {
            if (!used[j] && !p.restricted(j)) {
                dfs(j, cost + p.edgeCostM(i, j));
            }
        }
        used[i] = false;
    };
    dfs(from, 0.0);
    return best;
}

TEST(RoutePlanner, AgreesWithBruteForceOnRandomGraphs) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 3 + static_cast<int>(rng() % 6);
        std::vector<Place> places(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            places[i].id = i;
            places[i].name = "n" + std::to_string(i);
            places[i].centroidM = Eigen::Vector2d(std::uniform_real_distribution<>(0, 100)(rng),
                                                  std::uniform_real_distribution<>(0, 100)(rng));
            if (i > 0 && i < n - 1 && rng() % 4 == 0)
                places[i].tags = {"restricted"};
        }
        std::vector<std::pair<int, int>> edges;
        for (int a = 0; a < n; ++a) {
            for (int b = a + 1; b < n; ++b) {
                if (rng() % 3 == 0)
                    edges.emplace_back(a, b);
            }
        }
        const SiteDescription s("rand", GeodeticOrigin{}, places, edges);
        const RoutePlanner p(s);
        const auto goal = static_cast<std::size_t>(n - 1);
        const double expected = bruteForce(s, p, 0, goal);
        const auto route = p.plan(0, RouteGoal::place(n - 1));
        if (std::isinf(expected)) {
            EXPECT_FALSE(route.has_value()) << "trial " << trial << ": no safe path exists";
            continue;
        }
        ASSERT_TRUE(route.has_value())
            << "trial " << trial << ": a safe path of cost " << expected << " exists";
        EXPECT_NEAR(route->costM, expected, 1e-9) << "trial " << trial;
        for (std::size_t k = 1; k < route->places.size(); ++k) {
            EXPECT_FALSE(p.restricted(route->places[k])) << "trial " << trial;
        }
    }
}

TEST(RoutePlanner, TagGoalsAndEdgeCostsAgreeWithBruteForce) {
    // Random graphs with explicit edge costs (some far from the geometry),
    // several places tagged "fuel" (some restricted), any start (restricted
    // ones too): the cheapest route to any safe fuel place.
    std::mt19937 rng(11);
    int withRoute = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const int n = 3 + static_cast<int>(rng() % 7);
        std::vector<Place> places(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
            places[i].id = 3 * i + 1;
            places[i].name = "t" + std::to_string(i);
            places[i].centroidM = Eigen::Vector2d(std::uniform_real_distribution<>(0, 80)(rng),
                                                  std::uniform_real_distribution<>(0, 80)(rng));
            if (rng() % 3 == 0)
                places[i].tags.push_back("fuel");
            if (rng() % 4 == 0)
                places[i].tags.push_back("restricted");
        }
        std::vector<std::pair<int, int>> edges;
        std::vector<EdgeDetail> details;
        for (int a = 0; a < n; ++a) {
            for (int b = a + 1; b < n; ++b) {
                if (rng() % 2 == 0) {
                    edges.emplace_back(3 * a + 1, 3 * b + 1);
                    EdgeDetail d;
                    if (rng() % 2 == 0)
                        d.costM = std::uniform_real_distribution<>(0.5, 200)(rng);
                    details.push_back(d);
                }
            }
        }
        const SiteDescription s("tags", GeodeticOrigin{}, places, edges, details);
        const RoutePlanner p(s);
        const auto from = static_cast<std::size_t>(rng() % static_cast<unsigned>(n));
        double expected = std::numeric_limits<double>::infinity();
        bool anyFuel = false, anySafeFuel = false;
        for (std::size_t g = 0; g < s.placeCount(); ++g) {
            if (!s.places()[g].hasTag("fuel"))
                continue;
            anyFuel = true;
            if (p.restricted(g))
                continue;
            anySafeFuel = true;
            expected = std::min(expected, g == from ? 0.0 : bruteForce(s, p, from, g));
        }
        RouteError e{};
        const auto route = p.plan(from, RouteGoal::withTag("fuel"), &e);
        if (std::isinf(expected)) {
            ASSERT_FALSE(route.has_value()) << "trial " << trial;
            const RouteError want = !anyFuel       ? RouteError::kUnknownGoal
                                    : !anySafeFuel ? RouteError::kGoalRestricted
                                                   : RouteError::kNoSafeRoute;
            EXPECT_EQ(e, want) << "trial " << trial << ": " << toString(e);
            continue;
        }
        ++withRoute;
        ASSERT_TRUE(route.has_value()) << "trial " << trial << ": cost " << expected << " exists";
        EXPECT_NEAR(route->costM, expected, 1e-9) << "trial " << trial;
        EXPECT_TRUE(s.places()[route->places.back()].hasTag("fuel")) << "trial " << trial;
        EXPECT_EQ(route->places.front(), from) << "trial " << trial;
        double summed = 0.0;
        for (std::size_t k = 1; k < route->places.size(); ++k) {
            EXPECT_FALSE(p.restricted(route->places[k])) << "trial " << trial;
            summed += p.edgeCostM(route->places[k - 1], route->places[k]);
        }
        EXPECT_NEAR(summed, route->costM, 1e-9) << "trial " << trial << ": cost is the edge sum";
    }
    EXPECT_GT(withRoute, 100) << "enough trials have a route to test anything";
}

TEST(Guidance, DrivesOnRouteToTheGoal) {
    const SiteDescription s = lineSite(true);
    const RoutePlanner p(s);
    Guidance g(p);
    EXPECT_EQ(g.update(GuidanceInput{0, 1.0, false, {}}).status, GuidanceStatus::kNoGoal);
    g.setGoal(RouteGoal::withTag("fuel"));
    GuidanceOutput o = g.update(GuidanceInput{0, 0.95, false, SitePose{0.0, 0.0, 0.0}});
    EXPECT_EQ(o.status, GuidanceStatus::kOnRoute);
    EXPECT_EQ(o.goalPlaceId, 14);
    ASSERT_TRUE(o.nextWaypointM.has_value());
    EXPECT_EQ(o.nextWaypointPlaceId, 11);
    EXPECT_NEAR(o.distanceM, 10.0, 1e-9);
    EXPECT_NEAR(o.bearingSiteRad, 0.0, 1e-9) << "place 11 lies due east";
    const double detour = 10.0 + 2 * std::hypot(10.0, 15.0) + 10.0;
    EXPECT_NEAR(o.remainingM, detour, 1e-9);
    EXPECT_FALSE(o.uncertain);
    o = g.update(GuidanceInput{1, 0.6, false, SitePose{10.0, 0.0, 0.0}});
    EXPECT_EQ(o.status, GuidanceStatus::kOnRoute);
    EXPECT_TRUE(o.uncertain) << "confidence 0.6 is a split belief";
    EXPECT_EQ(o.nextWaypointPlaceId, 15);
    EXPECT_NEAR(o.bearingSiteRad, std::atan2(15.0, 10.0), 1e-9);
    o = g.update(GuidanceInput{4, 0.9, false, SitePose{40.0, 0.0, 0.0}});
    EXPECT_EQ(o.status, GuidanceStatus::kGoalReached);
    EXPECT_EQ(g.update(GuidanceInput{4, 0.9, true, {}}).status, GuidanceStatus::kLost);
}

TEST(Guidance, OffRouteReplansAndHoldsTheStatus) {
    const SiteDescription s = lineSite(false);
    const RoutePlanner p(s);
    GuidanceSettings settings;
    settings.offRouteHoldTicks = 2;
    Guidance g(p, settings);
    g.setGoal(RouteGoal::withTag("fuel"));
    EXPECT_EQ(g.update(GuidanceInput{1, 1.0, false, {}}).status, GuidanceStatus::kOnRoute);
    GuidanceOutput o = g.update(GuidanceInput{5, 1.0, false, {}});  // took the detour
    EXPECT_EQ(o.status, GuidanceStatus::kOffRoute);
    EXPECT_EQ(o.routePlaceIds, (std::vector<int>{15, 13, 14})) << "re-planned from place 15";
    EXPECT_EQ(o.replans, 2u);
    EXPECT_EQ(g.update(GuidanceInput{5, 1.0, false, {}}).status, GuidanceStatus::kOffRoute);
    EXPECT_EQ(g.update(GuidanceInput{5, 1.0, false, {}}).status, GuidanceStatus::kOnRoute);
}

TEST(Guidance, RestrictedAlertInsideNearAndTopological) {
    const SiteDescription s = lineSite(true);
    const RoutePlanner p(s);
    Guidance g(p);
    RestrictedAlert a =
        g.update(GuidanceInput{4, 1.0, false, SitePose{40.0, -10.0, 0.0}}).restricted;
    EXPECT_TRUE(a.active);
    EXPECT_TRUE(a.inside) << "(40, -10) is inside place 16's extent";
    EXPECT_EQ(a.placeId, 16);
    a = g.update(GuidanceInput{4, 1.0, false, SitePose{40.0, -2.0, 0.0}}).restricted;
    EXPECT_TRUE(a.active) << "3 m from the extent is within the 5 m warning distance";
    EXPECT_FALSE(a.inside);
    EXPECT_NEAR(a.distanceM, 3.0, 1e-3);
    a = g.update(GuidanceInput{4, 1.0, false, SitePose{40.0, 5.0, 0.0}}).restricted;
    EXPECT_FALSE(a.active) << "10 m away is no alert";
    a = g.update(GuidanceInput{2, 1.0, false, {}}).restricted;
    EXPECT_TRUE(a.active && a.inside) << "belief in restricted place 12, no pose";
    EXPECT_EQ(a.placeId, 12);
}

TEST(SiteEdgeDetail, RoundTripsCostAndWaypoints) {
    const char* text = R"(site:
  name: e
  origin: {latitude_deg: 0, longitude_deg: 0, height_m: 0}
places:
  - {id: 1, name: a, centroid_m: [0, 0]}
  - {id: 2, name: b, centroid_m: [10, 0]}
  - {id: 3, name: c, centroid_m: [10, 10]}
edges:
  - [1, 2]
  - {places: [2, 3], cost_m: 40, waypoints_m: [[12, 3], [12, 7]]}
)";
    const SiteDescription s = parseSiteDescription(text, "e.yaml");
    ASSERT_EQ(s.edgeDetails().size(), 2u);
    EXPECT_FALSE(s.edgeDetails()[0].costM.has_value());
    EXPECT_DOUBLE_EQ(*s.edgeDetails()[1].costM, 40.0);
    const SiteDescription again = parseSiteDescription(formatSiteDescription(s), "again.yaml");
    EXPECT_EQ(again.edgeDetails()[1].waypointsM.size(), 2u);
    const RoutePlanner p(again);
    EXPECT_DOUBLE_EQ(p.edgeCostM(1, 2), 40.0) << "an explicit cost wins over geometry";
    EXPECT_DOUBLE_EQ(p.edgeCostM(0, 1), 10.0) << "without a cost: the centroid distance";
    const auto r = p.plan(0, RouteGoal::place(3));
    ASSERT_TRUE(r.has_value());
    ASSERT_EQ(r->waypointsM.size(), 4u) << "centroid b, two edge waypoints, centroid c";
    EXPECT_NEAR(r->waypointsM[1].x(), 12.0, 1e-12);
    std::string badText = text;
    badText.replace(badText.find("cost_m: 40"), 10, "cost_m: -4");
    EXPECT_THROW(parseSiteDescription(badText, "b.yaml"), ConfigError)
        << "a negative edge cost must be rejected";
}

}  // namespace
}  // namespace camploc::localize
