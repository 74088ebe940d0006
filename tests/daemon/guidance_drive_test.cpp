// Return-to-camp guidance through the daemon's real pipeline: the
// simulated sample camp rendered and localized frame by frame in lock-step
// replay (the recording driver, DaemonRunner, stage 1 on the whole camp's
// map), the goal from the configuration (`guidance: {goal: fuel}`), and the
// GuidanceStatus frames decoded from the candump log it writes.
//
// The data (tests/daemon/make-guidance-drive.sh, the ctest fixture
// daemon.guidance_drive_data) is the demo's survey, the map the demo built
// before BIC (the script says why not the current one) and two drives:
// from the far end of the camp to the fuel station, and the same start with
// a kidnapping to the main dome after two legs. Stage 1 is imperfect (about
// 78 % correct place on the demo's drive), so the bounds below are the
// measured figures with a margin, as printed by each test.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <camploc/can/can_protocol.h>
#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/daemon_runner.h>
#include <camploc/daemon/pipeline.h>
#include <camploc/daemon/systemd_notifier.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/can_config.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/recording.h>
#include <camploc/site/route.h>

#include "replay_fixture.h"

namespace camploc::daemon {
namespace {

/// The rendered data (read only: it may be another build tree's, see
/// tests/daemon.cmake) and where the replays write their CAN logs.
const std::filesystem::path kData = CAMPLOC_GUIDANCE_DRIVE_DIR;
const std::filesystem::path kReplayDir = CAMPLOC_GUIDANCE_REPLAY_DIR;

/// The frames one tick published: LocalizationStatus, then guidance.
struct TickFrames {
    std::optional<can::LocalizationStatus> localization;
    std::optional<can::GuidanceStatus> guidance;
};

struct Replay {
    std::vector<TickFrames> ticks;  ///< one per LocalizationStatus, in order
    int undecodable = 0;
    int guidanceFrames = 0;
    RunSummary summary;
    PipelineStats stats;
    double wallS = 0.0;
};

/// Whether the data is there; the fixture test makes it.
bool haveData() {
    return std::filesystem::exists(kData / "stamp");
}

/// camplocd's lock-step replay of `drive`, configured from YAML like the
/// daemon (so the goal comes from the configuration file's guidance section).
/// The data is read in place; the CAN log is written to kReplayDir.
Replay replay(const std::string& drive) {
    std::filesystem::create_directories(kReplayDir);
    const std::string yaml = fmt::format(
        "map: '{}'\n"
        "camera: {{driver: recording, recording: {{path: '{}', mode: lockstep}}}}\n"
        "can: {{transport: candump, log: {{output: {}}}}}\n"
        "localizer: {{stage2: false}}\n"
        "guidance: {{goal: fuel}}\n",
        (kData / "site.map").string(), (kData / drive).string(), drive + ".log");
    const DaemonConfig config = parseDaemonConfig(yaml, (kReplayDir / (drive + ".yaml")).string());
    Replay r;
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(config.mapPath);
    if (!map) {
        ADD_FAILURE() << map.error().message;
        return r;
    }
    const testing::LockStepReplay run = testing::runLockStepReplay(config, *map);
    r.summary = run.summary;
    r.stats = run.stats;
    r.wallS = run.wallS;

    std::istringstream in(run.log);
    std::string line;
    while (std::getline(in, line)) {
        Result<hal::CandumpRecord> rec = hal::parseCandumpLine(line);
        if (!rec) {
            ++r.undecodable;
            continue;
        }
        const std::uint32_t pgn = can::parseJ1939Id(rec->frame.id).pgn;
        if (pgn == can::kPgnLocalizationStatus) {
            Result<can::LocalizationStatus> m = can::decodeLocalizationStatus(rec->frame);
            m ? r.ticks.push_back({*m, std::nullopt}) : void(++r.undecodable);
        } else if (pgn == can::kPgnGuidanceStatus) {
            Result<can::GuidanceStatus> m = can::decodeGuidanceStatus(rec->frame);
            if (!m || r.ticks.empty() || r.ticks.back().guidance) {
                ++r.undecodable;  // one GuidanceStatus after each LocalizationStatus
                continue;
            }
            r.ticks.back().guidance = *m;
            ++r.guidanceFrames;
        }
    }
    return r;
}

std::vector<GroundTruth> truthOf(const std::string& drive) {
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(kData / drive);
    EXPECT_TRUE(rec.ok()) << rec.error().message;
    std::vector<GroundTruth> out;
    if (rec) {
        for (const hal::RecordingEntry& e : rec->entries()) {
            out.push_back(e.truth.value_or(GroundTruth{}));
        }
    }
    return out;
}

struct Camp {
    std::shared_ptr<const SiteMap> map;
    std::unique_ptr<localize::RoutePlanner> planner;
    std::set<int> restrictedIds;
    int fuelId = -1;

    int idOf(const std::string& name) const {
        return map->site->places()[*map->site->indexOfName(name)].id;
    }
    /// The planner's route to the fuel station, as place ids.
    std::vector<int> routeToFuel(const std::string& from) const {
        std::vector<int> ids;
        if (const auto r = planner->plan(*map->site->indexOfName(from),
                                         localize::RouteGoal::withTag("fuel"))) {
            for (std::size_t i : r->places) {
                ids.push_back(map->site->places()[i].id);
            }
        }
        return ids;
    }
};

const Camp& camp() {
    static const Camp c = [] {
        Camp x;
        Result<std::shared_ptr<const SiteMap>> m = loadSiteMap(kData / "site.map");
        if (!m) {
            throw std::runtime_error(m.error().message);
        }
        x.map = *m;
        x.planner = std::make_unique<localize::RoutePlanner>(*x.map->site);
        for (std::size_t i = 0; i < x.map->site->placeCount(); ++i) {
            if (x.planner->restricted(i)) {
                x.restrictedIds.insert(x.map->site->places()[i].id);
            }
        }
        x.fuelId = x.idOf("fuel-station");
        return x;
    }();
    return c;
}

std::string statusName(const std::optional<can::GuidanceStatus>& g) {
    if (!g) {
        return "none";
    }
    return g->status ? std::string(toString(*g->status)) : std::string("n/a");
}

/// Checks that hold on every tick of a drive to the fuel station: the goal
/// from the configuration from the first tick, a current place equal to the
/// localization's, and never a next place that is restricted.
void expectEveryTickConsistent(const Replay& r, std::size_t frames) {
    const Camp& c = camp();
    EXPECT_EQ(r.undecodable, 0) << "every frame of the log decodes, one guidance status a tick";
    ASSERT_EQ(r.ticks.size(), frames + 1) << "one tick per frame and the final status";
    EXPECT_EQ(r.guidanceFrames, static_cast<int>(frames))
        << "GuidanceStatus in every tick: the configured goal is set from the first";
    for (std::size_t i = 0; i < frames; ++i) {
        const TickFrames& t = r.ticks[i];
        ASSERT_TRUE(t.guidance && t.guidance->status) << "tick " << i;
        EXPECT_EQ(t.guidance->goalPlaceId, c.fuelId)
            << "tick " << i << ": the goal is the fuel station (tag 'fuel' of the configuration)";
        if (t.guidance->nextPlaceId) {
            EXPECT_EQ(c.restrictedIds.count(*t.guidance->nextPlaceId), 0u)
                << "tick " << i << ": the route leads into restricted place "
                << *t.guidance->nextPlaceId;
        }
        const bool lost = *t.guidance->status == can::RouteStatus::kLost;
        if (!lost) {
            EXPECT_EQ(t.guidance->currentPlaceId, t.localization->placeId)
                << "tick " << i << ": guidance plans from the localized place";
        }
    }
}

/// Route statuses over frames [from, to) of a drive.
struct StatusCounts {
    int frames = 0;
    int correctPlace = 0;  ///< LocalizationStatus place = the true place
    int localized = 0;     ///< guidance not "lost"
    int onRoute = 0;
    int offRoute = 0;
    int goalReached = 0;
    int lost = 0;
    /// The best constant answer's correct places: the frames of the true
    /// place the window spends most frames in (always naming it).
    int constantPlace = 0;
    double onRouteShare() const { return static_cast<double>(onRoute) / std::max(1, localized); }
    double correctShare() const { return static_cast<double>(correctPlace) / std::max(1, frames); }
    double constantShare() const {
        return static_cast<double>(constantPlace) / std::max(1, frames);
    }
};

StatusCounts countStatuses(const Replay& r, const std::vector<GroundTruth>& truth, std::size_t from,
                           std::size_t to) {
    StatusCounts c;
    std::map<int, int> framesIn;  // frames per true place
    for (std::size_t i = from; i < to; ++i) {
        ++c.frames;
        c.constantPlace = std::max(c.constantPlace, ++framesIn[truth[i].placeId]);
        c.correctPlace += r.ticks[i].localization->placeId == truth[i].placeId ? 1 : 0;
        const can::RouteStatus s = *r.ticks[i].guidance->status;
        if (s == can::RouteStatus::kLost) {
            ++c.lost;
            continue;
        }
        ++c.localized;
        c.onRoute += s == can::RouteStatus::kOnRoute ? 1 : 0;
        c.offRoute += s == can::RouteStatus::kOffRoute ? 1 : 0;
        c.goalReached += s == can::RouteStatus::kGoalReached ? 1 : 0;
    }
    return c;
}

/// The share of frames [from, to) that always reporting "on route" gets
/// right: those whose true place is on `route` before its goal.
double constantOnRouteShare(const std::vector<GroundTruth>& truth, const std::vector<int>& route,
                            std::size_t from, std::size_t to) {
    int right = 0;
    for (std::size_t i = from; i < to; ++i) {
        right += std::find(route.begin(), route.end() - 1, truth[i].placeId) != route.end() - 1;
    }
    return static_cast<double>(right) / static_cast<double>(std::max<std::size_t>(1, to - from));
}

std::string describe(const StatusCounts& c) {
    return fmt::format(
        "{} frames: correct place {} ({:.3f}; the best constant answer {}, {:.3f}), localized "
        "{}, on route {} ({:.3f} of localized), off route {}, goal reached {}, lost {}",
        c.frames, c.correctPlace, c.correctShare(), c.constantPlace, c.constantShare(), c.localized,
        c.onRoute, c.onRouteShare(), c.offRoute, c.goalReached, c.lost);
}

/// The first frame in the goal place, and the first goal-reached status from it.
struct Arrival {
    std::size_t frame = 0;
    std::optional<std::size_t> goalReached;
};

Arrival arrivalAt(const Replay& r, const std::vector<GroundTruth>& truth, int goalId,
                  std::size_t from) {
    Arrival a;
    a.frame = truth.size();
    for (std::size_t i = from; i < truth.size(); ++i) {
        if (truth[i].placeId == goalId) {
            a.frame = i;
            break;
        }
    }
    for (std::size_t i = a.frame; i < truth.size(); ++i) {
        if (r.ticks[i].guidance->status == can::RouteStatus::kGoalReached) {
            a.goalReached = i;
            break;
        }
    }
    return a;
}

long orMinusOne(std::optional<std::size_t> v, std::size_t base = 0) {
    return v ? static_cast<long>(*v) - static_cast<long>(base) : -1L;
}

TEST(GuidanceDrive, FarEndToFuelKeepsOnRouteAndEndsInGoalReached) {
    if (!haveData()) {
        GTEST_SKIP() << "no guidance drive data in " << kData.string()
                     << " (made by the ctest fixture daemon.guidance_drive_data)";
    }
    const Camp& c = camp();
    const std::vector<int> route = c.routeToFuel("route-runway-tents");
    ASSERT_EQ(route.size(), 10u) << "the far end: nine legs around tent city";
    const std::vector<GroundTruth> truth = truthOf("to-fuel");
    ASSERT_GT(truth.size(), 1000u);
    const Replay r = replay("to-fuel");
    EXPECT_TRUE(r.summary.endOfRecording);
    expectEveryTickConsistent(r, truth.size());
    if (HasFatalFailure()) {
        return;
    }
    // The drive follows the planned route: every frame's true place is on it.
    for (std::size_t i = 0; i < truth.size(); ++i) {
        ASSERT_NE(std::find(route.begin(), route.end(), truth[i].placeId), route.end())
            << "frame " << i << " is in place " << truth[i].placeId << ", not on the route";
    }
    // One frame is not enough to be sure: the first frame's view down the
    // fuel line is explained almost as well by the transit place
    // route-dome-garage as by its own place. With the untempered map the
    // filter named route-dome-garage with confidence 1.00 (a 7-nat lead).
    ASSERT_TRUE(r.ticks[0].localization->confidence.has_value());
    EXPECT_LT(*r.ticks[0].localization->confidence, 0.9)
        << "the first frame's confidence (measured 0.372)";
    const Arrival arrival = arrivalAt(r, truth, c.fuelId, 0);
    ASSERT_LT(arrival.frame, truth.size());
    const StatusCounts before = countStatuses(r, truth, 0, arrival.frame);
    const StatusCounts atGoal = countStatuses(r, truth, arrival.frame, truth.size());
    fmt::print(
        "guidance drive to-fuel: {} frames ({:.1f} s of drive replayed in {:.1f} s); before the "
        "arrival at frame {}: {}; goal reached at frame {} ({} frames after the arrival); from "
        "the arrival: {}; last status {}\n",
        truth.size(), truth.size() / 5.0, r.wallS, arrival.frame, describe(before),
        orMinusOne(arrival.goalReached), orMinusOne(arrival.goalReached, arrival.frame),
        describe(atGoal), statusName(r.ticks[truth.size() - 1].guidance));

    // Bounds: the figures measured on this data (the printed line) with a
    // margin. Measured (the demo's tempered map): 1302 frames, arrival at
    // frame 1229; before it 1181 of 1229 localized, 1096 on route (0.928),
    // 79 off route (stage 1 naming a place off the route: re-planned and
    // held off route for 10 ticks), 6 goal reached too early (stage 1 naming
    // the fuel station from the garage apron), 48 lost; goal reached in the
    // arrival frame and in 71 of the 73 frames from it. (The untempered map
    // before: 1192 localized, 0.910 on route, 27 goal reached too early.)
    // The route share cannot carry an accuracy floor: the drive stays on
    // its route (checked above), so the best constant answer, always "on
    // route", scores 1.0 before the arrival and no bound can stand above it;
    // the share bound only limits false off-route statuses. What shows the
    // camera is used is the share of frames naming the true place: measured
    // 0.731 before the arrival, where the best constant answer (the place
    // the drive spends most frames in) gets 155 of 1229 (0.126); the floor
    // 0.60 stands at least 0.2 above it. (Goal reached at the fuel station
    // is the same case as the route share: always "goal reached" is right
    // there.)
    const double constantOnRoute = constantOnRouteShare(truth, route, 0, arrival.frame);
    EXPECT_GE(before.onRouteShare(), 0.85)
        << "share of localized frames on route before the arrival (measured 0.928; always on "
           "route: "
        << constantOnRoute << ", so this is no accuracy floor)";
    EXPECT_GE(0.60, before.constantShare() + 0.2)
        << "the correct-place floor must stand clearly above the best constant answer ("
        << before.constantShare() << ")";
    EXPECT_GE(before.correctShare(), 0.60)
        << "share of frames naming the true place before the arrival (measured 0.731)";
    EXPECT_GE(before.localized, before.frames * 93 / 100)
        << "localized frames before the arrival (measured 1181 of 1229)";
    EXPECT_LE(before.goalReached, 40) << "goal reached before arriving (measured 6)";
    ASSERT_TRUE(arrival.goalReached.has_value())
        << "goal reached after arriving at the fuel station";
    EXPECT_LE(*arrival.goalReached - arrival.frame, 10u)
        << "goal reached within 2 s of arriving (measured: in the arrival frame)";
    EXPECT_GE(atGoal.goalReached, atGoal.frames * 9 / 10)
        << "goal reached while at the fuel station (measured 71 of 73 frames)";
    EXPECT_EQ(r.ticks[truth.size() - 1].guidance->status, can::RouteStatus::kGoalReached)
        << "the drive ends in goal reached";
}

TEST(GuidanceDrive, KidnappedMidRouteReplansWithinTheRelocalizationTime) {
    if (!haveData()) {
        GTEST_SKIP() << "no guidance drive data in " << kData.string()
                     << " (made by the ctest fixture daemon.guidance_drive_data)";
    }
    const Camp& c = camp();
    const int domeId = c.idOf("main-dome");
    const std::vector<int> before = c.routeToFuel("route-runway-tents");
    const std::vector<int> after = c.routeToFuel("main-dome");
    ASSERT_GE(after.size(), 2u);
    ASSERT_EQ(std::find(before.begin(), before.end(), domeId), before.end())
        << "the main dome is not on the route from the far end: the kidnapping leaves the route";
    const std::vector<GroundTruth> truth = truthOf("kidnap");
    ASSERT_GT(truth.size(), 100u);
    const Replay r = replay("kidnap");
    EXPECT_TRUE(r.summary.endOfRecording);
    expectEveryTickConsistent(r, truth.size());
    if (HasFatalFailure()) {
        return;
    }
    // The teleport: the one jump of the true position (0.3 m a frame otherwise).
    std::optional<std::size_t> kidnap;
    for (std::size_t i = 1; i < truth.size(); ++i) {
        if (std::hypot(truth[i].pose.xEastM - truth[i - 1].pose.xEastM,
                       truth[i].pose.yNorthM - truth[i - 1].pose.yNorthM) > 10.0) {
            ASSERT_FALSE(kidnap.has_value()) << "one kidnapping";
            kidnap = i;
        }
    }
    ASSERT_TRUE(kidnap.has_value());
    ASSERT_EQ(truth[*kidnap].placeId, domeId);
    // Relocalized: the first frame from the kidnapping whose place is right.
    // Re-planned: guidance plans from the main dome, with its route's next place.
    std::optional<std::size_t> relocalized, replanned;
    for (std::size_t i = *kidnap; i < truth.size(); ++i) {
        const TickFrames& t = r.ticks[i];
        if (!relocalized && t.localization->placeId == truth[i].placeId) {
            relocalized = i;
        }
        if (!replanned && t.guidance->currentPlaceId == domeId &&
            t.guidance->nextPlaceId == after[1] &&
            (t.guidance->status == can::RouteStatus::kOffRoute ||
             t.guidance->status == can::RouteStatus::kOnRoute)) {
            replanned = i;
        }
    }
    const StatusCounts first = countStatuses(r, truth, 0, *kidnap);
    const std::size_t settled = std::min(truth.size(), replanned.value_or(*kidnap) + 10);
    const Arrival arrival = arrivalAt(r, truth, c.fuelId, *kidnap);
    const StatusCounts second = countStatuses(r, truth, settled, arrival.frame);
    std::string trace;
    for (std::size_t i = *kidnap >= 3 ? *kidnap - 3 : 0; i < std::min(truth.size(), *kidnap + 12);
         ++i) {
        trace += fmt::format("{}:{}@{}->{}(true {}) ", i, statusName(r.ticks[i].guidance),
                             r.ticks[i].guidance->currentPlaceId.value_or(-1),
                             r.ticks[i].guidance->nextPlaceId.value_or(-1), truth[i].placeId);
    }
    fmt::print(
        "guidance drive kidnap: {} frames ({:.1f} s of drive replayed in {:.1f} s); before the "
        "kidnapping at frame {}: {}; relocalized after {} frames, re-planned from the main dome "
        "after {} frames; from 10 frames after the re-plan to the arrival at frame {}: {}; goal "
        "reached {} frames after the arrival; last status {}\n{}\n",
        truth.size(), truth.size() / 5.0, r.wallS, *kidnap, describe(first),
        orMinusOne(relocalized, *kidnap), orMinusOne(replanned, *kidnap), arrival.frame,
        describe(second), orMinusOne(arrival.goalReached, arrival.frame),
        statusName(r.ticks[truth.size() - 1].guidance), trace);

    // Bounds: measured figures (printed line) with a margin. Measured:
    // relocalized and re-planned in the teleport frame itself (0 frames
    // after it), then off route for the 10 held ticks and on route; before
    // the kidnapping 289 of 299 frames on route (0.967: the first ticks
    // re-plan once from a wrong first place), from 10 frames after the
    // re-plan to the arrival 429 of 509 localized frames (0.843; 6 goal
    // reached too early, from the garage apron as in the drive above; the
    // untempered map: 0.862 and 27).
    ASSERT_TRUE(relocalized.has_value()) << "stage 1 relocalizes after the kidnapping";
    ASSERT_TRUE(replanned.has_value()) << "guidance re-plans from the new place";
    EXPECT_LE(*relocalized - *kidnap, 5u) << "relocalized within 1 s (measured 0 frames)";
    EXPECT_LE(*replanned, *relocalized + 1)
        << "guidance re-plans within the relocalization time (the same tick; measured 0 frames "
           "after the kidnapping for both)";
    // As in the drive above, always "on route" scores 1.0 on both stretches
    // (the share bounds limit false off-route statuses, they are no accuracy
    // floor); the correct-place floors stand above the best constant answer
    // (the stretch's most frequent true place): before the kidnapping
    // measured 0.799 against the constant's 154 of 299 (0.515), floor 0.70
    // at least 0.15 above it; on the new route measured 0.670 against 155 of
    // 509 (0.305), floor 0.55 at least 0.2 above it.
    EXPECT_GE(first.onRouteShare(), 0.90)
        << "on route before the kidnapping (measured 0.967; always on route: "
        << constantOnRouteShare(truth, before, 0, *kidnap) << ")";
    EXPECT_GE(second.onRouteShare(), 0.80)
        << "on route on the new route (measured 0.843; always on route: "
        << constantOnRouteShare(truth, after, settled, arrival.frame) << ")";
    EXPECT_GE(0.70, first.constantShare() + 0.15)
        << "the correct-place floor before the kidnapping must stand clearly above the best "
           "constant answer ("
        << first.constantShare() << ")";
    EXPECT_GE(first.correctShare(), 0.70)
        << "share of frames naming the true place before the kidnapping (measured 0.799)";
    EXPECT_GE(0.55, second.constantShare() + 0.2)
        << "the correct-place floor on the new route must stand clearly above the best constant "
           "answer ("
        << second.constantShare() << ")";
    EXPECT_GE(second.correctShare(), 0.55)
        << "share of frames naming the true place on the new route (measured 0.670)";
    EXPECT_LE(second.goalReached, 40) << "goal reached before arriving (measured 6)";
    ASSERT_TRUE(arrival.goalReached.has_value());
    EXPECT_LE(*arrival.goalReached - arrival.frame, 10u) << "goal reached within 2 s of arriving";
    EXPECT_EQ(r.ticks[truth.size() - 1].guidance->status, can::RouteStatus::kGoalReached)
        << "the drive ends in goal reached";
}

}  // namespace
}  // namespace camploc::daemon
