// Return-to-camp guidance on the sample camp (config/sites/sample-camp.scene.yaml):
// routes never cross a restricted place, a drive from the far end of the camp
// to the fuel station through the GuidancePublisher and its CAN frames, a
// kidnapping mid-route, the restricted alert, and bad goals.
//
// The drives feed the publisher ground-truth beliefs and poses sampled along
// the planned route by the simulator's drive planner (sim::planDrive: the
// rover turns on the spot and drives straight between place centroids at
// 1.5 m/s, 10 Hz), not rendered images: rendering and localizing every frame
// belongs in the daemon's lock-step replay test, not a unit test.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>
#include <camploc/can/goal_tags.h>
#include <camploc/daemon/guidance_publisher.h>
#include <camploc/sim/drive.h>
#include <camploc/sim/scene.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/route.h>

namespace camploc::daemon {
namespace {

namespace can = camploc::can;
using localize::GuidanceInput;
using localize::RouteGoal;

const sim::Scene& sampleCamp() {
    static const std::unique_ptr<sim::Scene> scene = sim::loadScene(
        std::filesystem::path(CAMPLOC_SOURCE_DIR) / "config/sites/sample-camp.scene.yaml");
    return *scene;
}

const localize::SiteDescription& sampleSite() {
    static const localize::SiteDescription site = sampleCamp().siteDescription();
    return site;
}

/// The decoded frames of one tick.
struct Tick {
    can::GuidanceStatus status;
    can::GuidanceWaypoint waypoint;
};

Tick decode(const std::vector<hal::CanFrame>& frames) {
    EXPECT_EQ(frames.size(), 2u) << "GuidanceStatus and GuidanceWaypoint every tick";
    Tick t;
    if (frames.size() == 2) {
        const Result<can::GuidanceStatus> s = can::decodeGuidanceStatus(frames[0]);
        const Result<can::GuidanceWaypoint> w = can::decodeGuidanceWaypoint(frames[1]);
        EXPECT_TRUE(s.ok() && w.ok()) << "the publisher's frames must decode";
        if (s.ok() && w.ok()) {
            t = {*s, *w};
        }
    }
    return t;
}

GuidanceInput truthAt(const localize::SiteDescription& site, const sim::DriveFrame& f,
                      double confidence = 0.95) {
    GuidanceInput in;
    in.lost = f.placeId < 0;
    in.placeIndex = f.placeId < 0 ? 0 : *site.indexOfId(f.placeId);
    in.confidence = confidence;
    in.pose = f.pose;
    return in;
}

std::vector<std::string> names(const localize::SiteDescription& site,
                               const std::vector<std::size_t>& places) {
    std::vector<std::string> out;
    for (std::size_t i : places) {
        out.push_back(site.places()[i].name);
    }
    return out;
}

std::vector<sim::DriveFrame> driveAlong(const std::vector<std::string>& route) {
    sim::DriveOptions o;
    o.route = route;
    o.dwellS = 0.5;
    const Result<std::vector<sim::DriveFrame>> frames =
        sim::planDrive(sampleCamp(), sim::CameraModel::withFieldOfView(640, 240, 90.0), o);
    EXPECT_TRUE(frames.ok()) << (frames.ok() ? "" : frames.error().message);
    return frames.ok() ? *frames : std::vector<sim::DriveFrame>{};
}

/// The far end of the camp seen from a goal: the place with the longest route.
std::size_t farEnd(const localize::RoutePlanner& planner, const RouteGoal& goal) {
    std::size_t best = 0;
    double worst = -1.0;
    for (std::size_t i = 0; i < planner.site().placeCount(); ++i) {
        if (const auto r = planner.plan(i, goal); r && r->costM > worst) {
            worst = r->costM;
            best = i;
        }
    }
    return best;
}

can::Command setGoalTag(std::string_view tag) {
    return can::Command{
        0, static_cast<std::uint8_t>(can::CommandCode::kSetGoal),
        can::encodeGoalArgument({can::GoalArgument::Kind::kTag, *can::goalTagCode(tag)})};
}

can::Command setGoalPlace(int id) {
    return can::Command{
        0, static_cast<std::uint8_t>(can::CommandCode::kSetGoal),
        can::encodeGoalArgument({can::GoalArgument::Kind::kPlace, static_cast<std::uint8_t>(id)})};
}

/// Breadth-first search through places that are not restricted (the start
/// may be): an independent check of which goals have a route at all.
bool reachableSafely(const localize::SiteDescription& site, const localize::RoutePlanner& planner,
                     std::size_t from, std::size_t to) {
    std::vector<bool> seen(site.placeCount(), false);
    std::vector<std::size_t> queue{from};
    seen[from] = true;
    for (std::size_t q = 0; q < queue.size(); ++q) {
        if (queue[q] == to) {
            return true;
        }
        for (std::size_t n : site.neighbours(queue[q])) {
            if (!seen[n] && !planner.restricted(n)) {
                seen[n] = true;
                queue.push_back(n);
            }
        }
    }
    return false;
}

TEST(SampleCampRoutes, NeverCrossARestrictedPlaceForAnyStartAndGoal) {
    const localize::SiteDescription& site = sampleSite();
    const localize::RoutePlanner planner(site);
    std::size_t routes = 0, unreachable = 0, restrictedPlaces = 0;
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        restrictedPlaces += planner.restricted(i) ? 1 : 0;
    }
    ASSERT_EQ(restrictedPlaces, 3u) << "tent city, snow gathering and the drill trench";
    for (std::size_t from = 0; from < site.placeCount(); ++from) {
        for (std::size_t to = 0; to < site.placeCount(); ++to) {
            const localize::Place& goal = site.places()[to];
            const auto route = planner.plan(from, RouteGoal::place(goal.id));
            const std::string what = site.places()[from].name + " -> " + goal.name;
            if (planner.restricted(to)) {
                EXPECT_FALSE(route.has_value()) << what << ": a restricted goal has no route";
                continue;
            }
            const bool reachable = reachableSafely(site, planner, from, to);
            ASSERT_EQ(route.has_value(), reachable) << what;
            if (!route) {
                // Only the science trench is cut off: all its neighbours are restricted.
                EXPECT_TRUE(site.places()[from].name == "science-trench" ||
                            goal.name == "science-trench")
                    << what;
                ++unreachable;
                continue;
            }
            ++routes;
            for (std::size_t k = 1; k < route->places.size(); ++k) {
                EXPECT_FALSE(planner.restricted(route->places[k]))
                    << what << " enters restricted place " << site.places()[route->places[k]].name;
            }
            // Geometrically too: the driven polyline stays out of every
            // restricted extent (but for the start place, which it leaves).
            Eigen::Vector2d at = *site.places()[from].centroidM;
            for (const Eigen::Vector2d& w : route->waypointsM) {
                const double len = (w - at).norm();
                for (double s = 0.0; s <= len; s += 0.5) {
                    const Eigen::Vector2d p = at + (len > 0 ? s / len : 0.0) * (w - at);
                    for (std::size_t r = 0; r < site.placeCount(); ++r) {
                        if (r == from || !planner.restricted(r)) {
                            continue;
                        }
                        EXPECT_FALSE(sim::polygonContains(site.places()[r].extentM, p))
                            << what << " passes (" << p.x() << ", " << p.y() << ") inside "
                            << site.places()[r].name;
                    }
                }
                at = w;
            }
        }
    }
    EXPECT_EQ(routes + unreachable, 26u * 23u) << "every start to each of the 23 safe places";
    EXPECT_EQ(unreachable, 2u * 22u + 1u)
        << "science trench -> the 22 other safe places, those 22 -> science trench, and tent "
           "city -> science trench (a restricted start may only leave, not cross, restricted "
           "places)";
    // Tag goals from the table: the nearest place with the tag, never restricted.
    for (const can::GoalTagCode& t : can::goalTagCodes()) {
        for (std::size_t from = 0; from < site.placeCount(); ++from) {
            const auto route = planner.plan(from, RouteGoal::withTag(std::string(t.tag)));
            if (!route) {
                EXPECT_EQ(site.places()[from].name, "science-trench") << "tag " << t.tag;
                continue;
            }
            EXPECT_TRUE(site.places()[route->places.back()].hasTag(t.tag));
            EXPECT_FALSE(planner.restricted(route->places.back()));
        }
    }
}

TEST(SampleCampDrive, FarEndToFuelStaysOnRouteAndReachesTheGoal) {
    const localize::SiteDescription& site = sampleSite();
    GuidancePublisher pub(site, can::ProtocolConfig{});
    const can::CommandReceiver::CheckResult ack = pub.apply(setGoalTag("fuel"));
    EXPECT_EQ(ack.result, can::AckResult::kAccepted) << ack.reason;
    const std::size_t start = farEnd(pub.planner(), RouteGoal::withTag("fuel"));
    const auto route = pub.planner().plan(start, RouteGoal::withTag("fuel"));
    ASSERT_TRUE(route.has_value());
    EXPECT_EQ(site.places()[start].name, "route-runway-tents")
        << "the far end: its only safe way out is north to the runway";
    EXPECT_NEAR(route->costM, 9 * 40.0, 1e-9) << "nine 40 m legs around tent city";
    const std::vector<sim::DriveFrame> drive = driveAlong(names(site, route->places));
    ASSERT_GT(drive.size(), 1000u) << "about 280 m at 1.5 m/s, 10 Hz";

    const int fuelId = site.places()[route->places.back()].id;
    const localize::SiteGeodesy geodesy(site.origin());
    double lastRemaining = 1e9;
    std::size_t onRoute = 0, uncertainTicks = 0;
    Tick t;
    for (std::size_t k = 0; k < drive.size(); ++k) {
        // A split belief on a stretch of the drive: planned from the most
        // likely place and flagged uncertain.
        const double confidence = (k >= 200 && k < 260) ? 0.55 : 0.95;
        const GuidanceInput in = truthAt(site, drive[k], confidence);
        ASSERT_FALSE(in.lost) << "frame " << k << " lies in no place";
        t = decode(pub.tick(in, drive[k].captureNs));
        ASSERT_TRUE(t.status.status.has_value());
        const bool atGoal = drive[k].placeId == fuelId;
        if (!atGoal) {
            ASSERT_EQ(*t.status.status, can::RouteStatus::kOnRoute)
                << "frame " << k << " in place " << drive[k].placeId << ": "
                << toString(*t.status.status);
            ++onRoute;
            EXPECT_EQ(t.status.goalPlaceId, fuelId);
            EXPECT_EQ(t.status.currentPlaceId, drive[k].placeId);
            ASSERT_TRUE(t.status.nextPlaceId.has_value()) << "frame " << k;
            EXPECT_EQ(t.status.restricted, false)
                << "frame " << k << ": the route keeps clear of restricted places";
            ASSERT_TRUE(t.status.remainingM.has_value());
            EXPECT_LE(*t.status.remainingM, lastRemaining + 1.0)
                << "frame " << k << ": the remaining length only shrinks (1 m steps)";
            lastRemaining = *t.status.remainingM;
            ASSERT_TRUE(t.waypoint.bearingSiteRad && t.waypoint.distanceM &&
                        t.waypoint.bearingTrueRad)
                << "frame " << k;
            EXPECT_EQ(t.waypoint.source, can::BearingSource::kPose);
            const GuidanceReport& rep = pub.last();
            ASSERT_TRUE(rep.output.nextWaypointM.has_value());
            const Eigen::Vector2d d = *rep.output.nextWaypointM -
                                      Eigen::Vector2d(drive[k].pose.xEastM, drive[k].pose.yNorthM);
            EXPECT_NEAR(*t.waypoint.distanceM, d.norm(), 0.05 + 1e-9) << "frame " << k;
            EXPECT_NEAR(
                std::abs(wrapAngleRad(*t.waypoint.bearingSiteRad - std::atan2(d.y(), d.x()))), 0.0,
                1e-4)
                << "frame " << k;
            // True bearing: the site bearing through the site's geodesy.
            const Result<localize::GeodeticFix> fix = geodesy.toGeodetic(
                drive[k].pose.xEastM, drive[k].pose.yNorthM, rep.output.bearingSiteRad);
            ASSERT_TRUE(fix.ok());
            EXPECT_NEAR(
                std::abs(wrapAngleRad(*t.waypoint.bearingTrueRad - degToRad(fix->headingDeg))), 0.0,
                1e-4)
                << "frame " << k;
            uncertainTicks += t.status.uncertain == true ? 1 : 0;
        }
    }
    EXPECT_EQ(uncertainTicks, 60u) << "the 60 split-belief ticks are flagged uncertain";
    EXPECT_GT(onRoute, 1000u);
    ASSERT_TRUE(t.status.status.has_value());
    EXPECT_EQ(*t.status.status, can::RouteStatus::kGoalReached)
        << "the drive ends at the fuel station";
    EXPECT_EQ(t.status.currentPlaceId, fuelId);
    EXPECT_EQ(t.status.remainingM, 0.0);
    EXPECT_FALSE(t.status.nextPlaceId.has_value()) << "no next place at the goal";
    EXPECT_EQ(pub.last().output.replans, 1u) << "planned once, never re-planned";
}

TEST(SampleCampDrive, KidnappedMidRouteReplansInTheFirstLocalizedTick) {
    const localize::SiteDescription& site = sampleSite();
    GuidancePublisher pub(site, can::ProtocolConfig{});
    pub.apply(setGoalTag("fuel"));
    const std::size_t start = *site.indexOfName("runway-west");
    const auto route = pub.planner().plan(start, RouteGoal::withTag("fuel"));
    ASSERT_TRUE(route.has_value());
    // Drive the first half of the route, then the rover is carried to the
    // met station (not on the route) and is lost while it relocalizes.
    std::vector<std::string> firstHalf = names(site, route->places);
    firstHalf.resize(firstHalf.size() / 2 + 1);
    std::size_t ticks = 0;
    for (const sim::DriveFrame& f : driveAlong(firstHalf)) {
        const Tick t = decode(pub.tick(truthAt(site, f), f.captureNs));
        ASSERT_EQ(t.status.status, can::RouteStatus::kOnRoute) << "tick " << ticks;
        ++ticks;
    }
    const std::uint32_t replansBefore = pub.last().output.replans;
    for (int k = 0; k < 15; ++k) {  // 1.5 s lost
        GuidanceInput lost;
        lost.lost = true;
        const Tick t = decode(pub.tick(lost, 0));
        EXPECT_EQ(t.status.status, can::RouteStatus::kLost);
        EXPECT_FALSE(t.status.currentPlaceId || t.status.nextPlaceId || t.status.remainingM ||
                     t.status.restricted || t.status.uncertain)
            << "while lost the route fields are not available";
        EXPECT_FALSE(t.waypoint.bearingSiteRad || t.waypoint.bearingTrueRad ||
                     t.waypoint.distanceM || t.waypoint.source)
            << "while lost the waypoint is not available";
        EXPECT_TRUE(t.status.goalPlaceId.has_value()) << "the goal is still known";
    }
    const std::vector<sim::DriveFrame> rest =
        driveAlong(std::vector<std::string>{"met-station"});  // where it woke up
    ASSERT_FALSE(rest.empty());
    Tick t = decode(pub.tick(truthAt(site, rest.front()), rest.front().captureNs));
    const int metId = site.places()[*site.indexOfName("met-station")].id;
    EXPECT_EQ(t.status.status, can::RouteStatus::kOffRoute)
        << "the first localized tick after the kidnapping reports off route";
    EXPECT_EQ(pub.last().output.replans, replansBefore + 1) << "and has re-planned";
    ASSERT_FALSE(pub.last().output.routePlaceIds.empty());
    EXPECT_EQ(pub.last().output.routePlaceIds.front(), metId) << "from the met station";
    ASSERT_TRUE(t.waypoint.bearingSiteRad.has_value()) << "with a new waypoint at once";
    // Drive the new route to the end.
    const auto replanned = pub.planner().plan(*site.indexOfId(metId), RouteGoal::withTag("fuel"));
    ASSERT_TRUE(replanned.has_value());
    std::size_t offRoute = 0;
    for (const sim::DriveFrame& f : driveAlong(names(site, replanned->places))) {
        t = decode(pub.tick(truthAt(site, f), f.captureNs));
        ASSERT_TRUE(t.status.status == can::RouteStatus::kOnRoute ||
                    t.status.status == can::RouteStatus::kOffRoute ||
                    t.status.status == can::RouteStatus::kGoalReached);
        offRoute += t.status.status == can::RouteStatus::kOffRoute ? 1 : 0;
    }
    EXPECT_EQ(offRoute, 9u) << "off route is held for offRouteHoldTicks: 10 ticks with the first";
    EXPECT_EQ(t.status.status, can::RouteStatus::kGoalReached);
    EXPECT_EQ(pub.last().output.replans, replansBefore + 1) << "one re-plan for one kidnapping";
}

TEST(RestrictedAlert, RisesInTheSameTickWithinTheMarginOrOnTheHeading) {
    const localize::SiteDescription& site = sampleSite();
    GuidancePublisherSettings settings;  // warn 5 m, heading look-ahead 15 m, cone 30 deg
    GuidancePublisher pub(site, can::ProtocolConfig{}, settings);
    const int tentCity = site.places()[*site.indexOfName("tent-city")].id;
    // Driving west from route-tents-dome (centroid -40, 0) towards tent city
    // (x < -60): no goal is needed for the alert.
    std::optional<double> firstAlertX;
    for (double x = -40.0; x >= -64.0; x -= 0.5) {
        GuidanceInput in;
        in.lost = false;
        in.pose = SitePose{x, 0.0, std::numbers::pi};
        in.placeIndex = *site.indexOfId(sampleCamp().placeIdAt({x, 0.0}));
        const Tick t = decode(pub.tick(in, 0));
        ASSERT_TRUE(t.status.restricted.has_value());
        EXPECT_EQ(t.status.status, can::RouteStatus::kNoGoal);
        const double distToExtentM = std::max(0.0, x - (-60.0));
        const bool expected = distToExtentM <= settings.headingLookAheadM;
        ASSERT_EQ(*t.status.restricted, expected) << "x = " << x;
        if (expected) {
            EXPECT_EQ(t.status.restrictedPlaceId, tentCity) << "x = " << x;
            const RestrictedReason why = pub.last().restrictedReason;
            const RestrictedReason want = x <= -60.0             ? RestrictedReason::kInside
                                          : distToExtentM <= 5.0 ? RestrictedReason::kNear
                                                                 : RestrictedReason::kHeading;
            EXPECT_EQ(why, want) << "x = " << x << ": " << toString(why);
            if (!firstAlertX) {
                firstAlertX = x;
            }
        } else {
            EXPECT_FALSE(t.status.restrictedPlaceId.has_value());
        }
    }
    ASSERT_TRUE(firstAlertX.has_value());
    EXPECT_DOUBLE_EQ(*firstAlertX, -45.0) << "the first tick within 15 m on the heading";

    // Heading away: only the 5 m margin counts.
    GuidanceInput away;
    away.lost = false;
    away.placeIndex = *site.indexOfName("route-tents-dome");
    away.pose = SitePose{-50.0, 0.0, 0.0};
    EXPECT_EQ(decode(pub.tick(away, 0)).status.restricted, false) << "10 m away, heading east";
    away.pose = SitePose{-56.0, 0.0, 0.0};
    EXPECT_EQ(decode(pub.tick(away, 0)).status.restricted, true) << "4 m away, heading east";
    EXPECT_EQ(pub.last().restrictedReason, RestrictedReason::kNear);
    // Heading for a safe neighbour (route-dome-trench, south) at 10 m from tent city: no alert.
    away.pose = SitePose{-50.0, 0.0, -std::numbers::pi / 2};
    EXPECT_EQ(decode(pub.tick(away, 0)).status.restricted, false);
}

TEST(BadGoals, GiveAClearAckAndNoSafeRouteOnCan) {
    const localize::SiteDescription& site = sampleSite();
    GuidancePublisher pub(site, can::ProtocolConfig{});
    can::CommandReceiver rx(can::ProtocolConfig{}, LogLevel::kError);
    rx.setCommandCheck([&pub](const can::Command& c) { return pub.check(c); });
    std::uint8_t counter = 0;
    auto send = [&](can::Command c) {
        c.counter = counter++;
        const std::optional<can::CommandOutcome> o =
            rx.handle(*can::encode(c, can::ProtocolConfig{}));
        EXPECT_TRUE(o.has_value());
        if (o && o->command) {
            pub.apply(*o->command);
        }
        return o ? *o : can::CommandOutcome{};
    };
    GuidanceInput here;
    here.lost = false;
    here.placeIndex = *site.indexOfName("main-dome");
    here.pose = SitePose{0.0, 0.0, 0.0};
    pub.tick(here, 0);

    // A place the site does not have.
    can::CommandOutcome o = send(setGoalPlace(99));
    EXPECT_EQ(o.result, can::AckResult::kUnknownGoal) << o.reason;
    EXPECT_NE(o.reason.find("no place 99"), std::string::npos) << o.reason;
    Tick t = decode(pub.tick(here, 0));
    EXPECT_EQ(t.status.status, can::RouteStatus::kNoSafeRoute);
    EXPECT_FALSE(t.status.goalPlaceId.has_value()) << "no such place: goal id not available";
    EXPECT_FALSE(t.waypoint.bearingSiteRad.has_value());
    EXPECT_EQ(t.status.currentPlaceId, site.places()[here.placeIndex].id);

    // A restricted place.
    const int tentCity = site.places()[*site.indexOfName("tent-city")].id;
    o = send(setGoalPlace(tentCity));
    EXPECT_EQ(o.result, can::AckResult::kGoalUnreachable) << o.reason;
    t = decode(pub.tick(here, 0));
    EXPECT_EQ(t.status.status, can::RouteStatus::kNoSafeRoute);
    EXPECT_EQ(t.status.goalPlaceId, tentCity);

    // An unknown tag code is rejected by the receiver and changes nothing.
    can::Command badTag = setGoalTag("fuel");
    badTag.argument = 0x0163;
    o = send(badTag);
    EXPECT_EQ(o.result, can::AckResult::kInvalidArgument);
    EXPECT_EQ(decode(pub.tick(here, 0)).status.goalPlaceId, tentCity) << "the goal is unchanged";

    // A good goal, then clear it.
    o = send(setGoalTag("unload"));
    EXPECT_EQ(o.result, can::AckResult::kAccepted) << o.reason;
    t = decode(pub.tick(here, 0));
    EXPECT_EQ(t.status.status, can::RouteStatus::kOnRoute);
    EXPECT_EQ(t.status.goalPlaceId, site.places()[*site.indexOfName("unload-station")].id);
    o = send(can::Command{0, static_cast<std::uint8_t>(can::CommandCode::kClearGoal), {}});
    EXPECT_EQ(o.result, can::AckResult::kAccepted);
    EXPECT_EQ(decode(pub.tick(here, 0)).status.status, can::RouteStatus::kNoGoal);
    EXPECT_EQ(rx.stats().goalWithoutRoute, 2u);
}

TEST(BadGoals, UnknownTagAndUnreachablePlaceOnASmallSite) {
    // 0 - 1(restricted) - 2(fuel); 3 is an island. No unload station.
    std::vector<localize::Place> places(4);
    for (int i = 0; i < 4; ++i) {
        places[i].id = i;
        places[i].name = "q" + std::to_string(i);
        places[i].centroidM = Eigen::Vector2d(10.0 * i, 0.0);
    }
    places[1].tags = {"restricted"};
    places[2].tags = {"fuel"};
    const localize::SiteDescription site("cut", localize::GeodeticOrigin{75.1, -42.32, 2900},
                                         places, {{0, 1}, {1, 2}});
    GuidancePublisher pub(site, can::ProtocolConfig{});
    GuidanceInput at0;
    at0.lost = false;
    at0.placeIndex = 0;
    EXPECT_EQ(pub.check(setGoalTag("fuel")).result, can::AckResult::kAccepted)
        << "before any localization only existence is checked";
    pub.tick(at0, 0);
    can::CommandReceiver::CheckResult r = pub.apply(setGoalTag("unload"));
    EXPECT_EQ(r.result, can::AckResult::kUnknownGoal);
    EXPECT_NE(r.reason.find("tag 'unload'"), std::string::npos) << r.reason;
    EXPECT_EQ(decode(pub.tick(at0, 0)).status.status, can::RouteStatus::kNoSafeRoute);
    r = pub.apply(setGoalTag("fuel"));
    EXPECT_EQ(r.result, can::AckResult::kGoalUnreachable) << "only through the restricted place";
    EXPECT_NE(r.reason.find("no safe route"), std::string::npos) << r.reason;
    EXPECT_EQ(decode(pub.tick(at0, 0)).status.status, can::RouteStatus::kNoSafeRoute);
    r = pub.apply(setGoalPlace(3));
    EXPECT_EQ(r.result, can::AckResult::kGoalUnreachable) << "an island";
    const Tick t = decode(pub.tick(at0, 0));
    EXPECT_EQ(t.status.status, can::RouteStatus::kNoSafeRoute);
    EXPECT_EQ(t.status.goalPlaceId, 3);
    // Standing in the restricted place: driving out of it is allowed.
    GuidanceInput at1 = at0;
    at1.placeIndex = 1;
    pub.apply(setGoalTag("fuel"));
    const Tick out = decode(pub.tick(at1, 0));
    EXPECT_EQ(out.status.status, can::RouteStatus::kOnRoute);
    EXPECT_EQ(out.status.restricted, true) << "inside a restricted place";
    EXPECT_EQ(out.status.restrictedPlaceId, 1);
    EXPECT_EQ(out.waypoint.source, can::BearingSource::kCentroid) << "no pose: from the centroid";
}

TEST(TrueBearing, FollowsTheMeridianConvergenceNearThePole) {
    // 100 m east of an origin 0.01 degree from the North Pole the local
    // meridian is turned by about 5 degrees against the site's +y axis.
    std::vector<localize::Place> places(2);
    places[0] = {1, "a", {}, Eigen::Vector2d(100.0, 0.0), {}, {}};
    places[1] = {2, "b", {"fuel"}, Eigen::Vector2d(100.0, 50.0), {}, {}};
    const localize::SiteDescription site("pole", localize::GeodeticOrigin{89.99, 0.0, 2800}, places,
                                         {{1, 2}});
    GuidancePublisher pub(site, can::ProtocolConfig{});
    pub.setGoal(RouteGoal::withTag("fuel"));
    GuidanceInput in;
    in.lost = false;
    in.placeIndex = 0;
    in.pose = SitePose{100.0, 0.0, 0.0};
    const Tick t = decode(pub.tick(in, 0));
    ASSERT_TRUE(t.waypoint.bearingSiteRad && t.waypoint.bearingTrueRad);
    EXPECT_NEAR(*t.waypoint.bearingSiteRad, std::numbers::pi / 2, 1e-4) << "due site +y";
    const Result<localize::GeodeticFix> fix =
        localize::SiteGeodesy(site.origin()).toGeodetic(100.0, 0.0, std::numbers::pi / 2);
    ASSERT_TRUE(fix.ok());
    EXPECT_NEAR(*t.waypoint.bearingTrueRad, degToRad(fix->headingDeg), 1e-4);
    const double offDeg = radToDeg(std::abs(wrapAngleRad(*t.waypoint.bearingTrueRad)));
    EXPECT_GT(offDeg, 4.0) << "true north is not the site's +y here";
    EXPECT_LT(offDeg, 7.0);
}

}  // namespace
}  // namespace camploc::daemon
