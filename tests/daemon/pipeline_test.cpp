// The wired pipeline on a simulated drive: the real recording driver in
// lock-step, the real candump log and memory CAN transports, the real map
// and stage-2 models; the CAN output is decoded and compared with the
// recording's ground truth.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Core>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/goal_tags.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/daemon_runner.h>
#include <camploc/daemon/pipeline.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/can_config.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/memory_bus.h>
#include <camploc/hal/recording.h>
#include <camploc/hal/socketcan_bus.h>

#include "daemon_fixture.h"
#include "replay_fixture.h"

namespace camploc::daemon {
namespace {

using testing::fixture;

hal::CameraConfig replayCamera() {
    hal::CameraConfig c;
    c.driver = "recording";
    c.recording.path = fixture().drive;
    c.recording.mode = hal::ReplayMode::kLockStep;
    return c;
}

/// One tick's decoded pose frames.
struct DecodedTick {
    std::optional<can::LocalizationStatus> status;
    std::optional<can::SitePosition> position;
    std::optional<can::SiteHeading> heading;
    std::optional<can::TrackerStatus> tracker;
};

struct DecodedLog {
    std::vector<DecodedTick> ticks;  ///< one per LocalizationStatus, in order
    std::vector<can::Heartbeat> heartbeats;
    int undecodable = 0;
};

DecodedLog decodeLog(const std::string& text) {
    DecodedLog out;
    DecodedTick cur;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        Result<hal::CandumpRecord> r = hal::parseCandumpLine(line);
        if (!r) {
            ++out.undecodable;
            continue;
        }
        const hal::CanFrame& f = r->frame;
        const std::uint32_t pgn = can::parseJ1939Id(f.id).pgn;
        if (pgn == can::kPgnSitePosition) {
            Result<can::SitePosition> m = can::decodeSitePosition(f);
            m ? void(cur.position = *m) : void(++out.undecodable);
        } else if (pgn == can::kPgnSiteHeading) {
            Result<can::SiteHeading> m = can::decodeSiteHeading(f);
            m ? void(cur.heading = *m) : void(++out.undecodable);
        } else if (pgn == can::kPgnLocalizationStatus) {
            Result<can::LocalizationStatus> m = can::decodeLocalizationStatus(f);
            if (!m) {
                ++out.undecodable;
                continue;
            }
            cur.status = *m;
            out.ticks.push_back(cur);
            cur = {};
        } else if (pgn == can::kPgnHeartbeat) {
            Result<can::Heartbeat> m = can::decodeHeartbeat(f);
            m ? void(out.heartbeats.push_back(*m)) : void(++out.undecodable);
        }
    }
    return out;
}

using LockStepRun = testing::LockStepReplay;

LockStepRun runLockStep(std::shared_ptr<const SiteMap> map, const std::string& name) {
    DaemonConfig config;
    config.camera = replayCamera();
    config.can.transport = hal::CanTransport::kCandumpLog;
    config.can.logOutput = fixture().dir / (name + ".log");
    config.localizer.stage2Worker = false;
    return testing::runLockStepReplay(config, std::move(map));
}

double headingErrorDeg(double aRad, double bRad) {
    return std::abs(radToDeg(wrapAngleRad(aRad - bRad)));
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) {
        return 0.0;
    }
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

/// Position errors of the best constant answer on these true positions: their
/// mean, published on every frame. An accuracy bound must stand clearly
/// below these, or a daemon publishing one fixed position would meet it.
std::vector<double> constantAnswerErrors(const std::vector<Eigen::Vector2d>& truth) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& g : truth) {
        mean += g;
    }
    mean /= std::max<double>(1.0, static_cast<double>(truth.size()));
    std::vector<double> err;
    for (const Eigen::Vector2d& g : truth) {
        err.push_back((g - mean).norm());
    }
    return err;
}

TEST(DaemonPipeline, LockStepDriveDecodesAndIsDeterministic) {
    const std::shared_ptr<const SiteMap> map = testing::fixtureMapWithGeometry();
    ASSERT_EQ(map->geometricPlaces(), 1u) << "the snow-patio grid gives one stage-2 model";
    const LockStepRun first = runLockStep(map, "lockstep-1");
    const LockStepRun second = runLockStep(map, "lockstep-2");
    ASSERT_FALSE(first.log.empty());
    EXPECT_TRUE(first.summary.endOfRecording) << "the run ends at the end of the recording";
    EXPECT_EQ(first.log, second.log) << "two lock-step runs must write byte-identical CAN logs";

    Result<hal::RecordingReader> rec = hal::RecordingReader::open(fixture().drive);
    ASSERT_TRUE(rec.ok());
    const std::vector<hal::RecordingEntry>& truth = rec->entries();
    const DecodedLog decoded = decodeLog(first.log);
    EXPECT_EQ(decoded.undecodable, 0) << "every frame of the log decodes with a valid CRC";
    // One status per frame, plus the final one at shutdown.
    ASSERT_EQ(decoded.ticks.size(), truth.size() + 1);
    ASSERT_FALSE(decoded.heartbeats.empty());
    EXPECT_EQ(decoded.heartbeats.back().state, can::DaemonState::kStopping)
        << "the last heartbeat says the daemon stopped";

    int inWindow = 0, correct = 0, poses = 0;
    std::map<int, int> truePlaceFrames;  // frames per true place, in the window
    std::set<int> answeredPlaces;        // the places the daemon named, in the window
    std::vector<double> posErr, yawErr;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        const DecodedTick& t = decoded.ticks[i];
        ASSERT_TRUE(t.status && t.status->estimateAgeS) << "tick " << i;
        const GroundTruth& g = *truth[i].truth;
        const double timeS = nsToSeconds(truth[i].captureNs - truth[0].captureNs);
        if (timeS >= testing::kWhiteoutStartS && timeS < testing::kWhiteoutEndS + 3.0) {
            continue;  // the whiteout and the few frames it takes to recover
        }
        ++inWindow;
        ++truePlaceFrames[g.placeId];
        if (t.status->placeId) {
            answeredPlaces.insert(*t.status->placeId);
        }
        if (t.status->placeId && *t.status->placeId == g.placeId) {
            ++correct;
        }
        if (t.position && t.position->xEastM && t.heading && t.heading->yawRad) {
            ++poses;
            posErr.push_back(std::hypot(*t.position->xEastM - g.pose.xEastM,
                                        *t.position->yNorthM - g.pose.yNorthM));
            yawErr.push_back(headingErrorDeg(*t.heading->yawRad, g.pose.yawRad));
        }
    }
    const double fraction = static_cast<double>(correct) / std::max(1, inWindow);
    // The best constant answer: always the place the drive spends most frames in.
    int mostFrequent = 0;
    for (const auto& [place, frames] : truePlaceFrames) {
        mostFrequent = std::max(mostFrequent, frames);
    }
    const double constantFraction = static_cast<double>(mostFrequent) / std::max(1, inWindow);
    const double p50 = quantile(posErr, 0.5), p90 = quantile(posErr, 0.9);
    const double y50 = quantile(yawErr, 0.5), y90 = quantile(yawErr, 0.9);
    fmt::print(
        "lock-step drive: {} frames, place correct {}/{} ({:.3f}) outside the whiteout; {} "
        "metric poses, position error p50 {:.2f} m p90 {:.2f} m, heading error p50 {:.1f} deg "
        "p90 {:.1f} deg; stage 2 runs {} fixes {} refusals {}; the best constant answer (the "
        "most frequent place) is correct on {}/{} ({:.3f}); {} distinct places answered\n",
        truth.size(), correct, inWindow, fraction, poses, p50, p90, y50, y90,
        first.stats.stage2Runs, first.stats.stage2Fixes, first.stats.stage2Refusals, mostFrequent,
        inWindow, constantFraction, answeredPlaces.size());
    // No place-accuracy floor here: on this fixture stage 1 is worse than a
    // constant answer. Measured (the printed line): it names main-dome on
    // every frame (one distinct place; with hmm, ml and bayes alike), correct
    // on 73/234 = 0.312, while always answering the most frequent place is
    // correct on 89/234 = 0.380 (the sample camp's known weakness,
    // docs/topological.md: near chance on simulated places). The former
    // floor, 0.28, passed a daemon that ignores the camera, so this test
    // asserts decoding and determinism only; stage 2,
    // which needs a confident snow-patio, never runs here. The patio-only
    // test below asserts accuracy against ground truth, above its constant
    // answer. What this drive can check: every place named is a place of
    // the site.
    for (const int id : answeredPlaces) {
        EXPECT_TRUE(map->site->indexOfId(id).has_value())
            << "place id " << id << " not in the site";
    }
}

TEST(DaemonPipeline, OneFrameFarAheadLeavesEstimateAgeAndHeartbeatNormal) {
    // The first 40 frames (8 s) of the drive, frame 10 written 10^18 ns ahead
    // of its time with a valid CRC: the reader skips it, so the lock-step
    // clock never jumps and every later frame is fresh.
    Result<hal::RecordingReader> drive = hal::RecordingReader::open(fixture().drive);
    ASSERT_TRUE(drive.ok()) << drive.error().message;
    ASSERT_GE(drive->entries().size(), 40u);
    const std::filesystem::path dir = fixture().dir / "jump-drive";
    std::filesystem::remove_all(dir);
    Result<hal::RecordingWriter> w = hal::RecordingWriter::create(dir, drive->header());
    ASSERT_TRUE(w.ok()) << w.error().message;
    for (std::size_t i = 0; i < 40; ++i) {
        Result<Frame> f = drive->loadFrame(i);
        ASSERT_TRUE(f.ok()) << f.error().message;
        if (i == 10) {
            f->captureNs += 1'000'000'000'000'000'000;
        }
        ASSERT_TRUE(w->append(*f).ok());
    }
    ASSERT_TRUE(w->close().ok());

    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    DaemonConfig config;
    config.camera = replayCamera();
    config.camera.recording.path = dir;
    config.can.transport = hal::CanTransport::kCandumpLog;
    config.can.logOutput = fixture().dir / "jump-drive.log";
    config.localizer.stage2Worker = false;
    const LockStepRun run = testing::runLockStepReplay(config, *map);
    EXPECT_TRUE(run.summary.endOfRecording);
    const DecodedLog decoded = decodeLog(run.log);
    EXPECT_EQ(decoded.ticks.size(), 40u) << "39 frames replayed plus the final status";
    ASSERT_FALSE(decoded.ticks.empty());
    for (std::size_t i = 0; i + 1 < decoded.ticks.size(); ++i) {
        const DecodedTick& t = decoded.ticks[i];
        ASSERT_TRUE(t.status && t.status->estimateAgeS) << "tick " << i;
        EXPECT_LT(*t.status->estimateAgeS, 1.0)
            << "tick " << i << ": EstimateAge " << *t.status->estimateAgeS
            << " s; expected under 1 s on a lock-step replay";
    }
    // 39 frames at 5 Hz span 7.8 s: a heartbeat at the start and one a
    // second after it, plus the final one when the daemon stops.
    int running = 0;
    for (const can::Heartbeat& hb : decoded.heartbeats) {
        running += hb.state != can::DaemonState::kStopping ? 1 : 0;
    }
    EXPECT_GE(running, 7) << "heartbeats while running: expected one a second over 7.8 s";
    ASSERT_FALSE(decoded.heartbeats.empty());
    EXPECT_EQ(decoded.heartbeats.back().state, can::DaemonState::kStopping);
    std::filesystem::remove_all(dir);
}

TEST(DaemonPipeline, LockStepStage2OnThePatioGivesPosesWithinMeasuredBounds) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().patioMap);
    ASSERT_TRUE(map.ok()) << map.error().message;
    ASSERT_EQ((*map)->geometricPlaces(), 1u);
    const LockStepRun run = runLockStep(*map, "lockstep-patio");
    const LockStepRun again = runLockStep(*map, "lockstep-patio-2");
    EXPECT_EQ(run.log, again.log) << "lock-step runs with stage 2 write byte-identical CAN logs";
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(fixture().drive);
    ASSERT_TRUE(rec.ok());
    const std::vector<hal::RecordingEntry>& truth = rec->entries();
    const DecodedLog decoded = decodeLog(run.log);
    ASSERT_EQ(decoded.ticks.size(), truth.size() + 1);
    const int patioId = 24;
    int patioFrames = 0, poses = 0, continuous = 0, unsourced = 0;
    std::vector<double> posErr, yawErr;
    std::vector<SitePose> posedTruth;  // the truth of the frames with a published pose
    for (std::size_t i = 0; i < truth.size(); ++i) {
        const DecodedTick& t = decoded.ticks[i];
        if (truth[i].truth->placeId != patioId) {
            continue;
        }
        ++patioFrames;
        if (t.position && t.position->xEastM && t.heading && t.heading->yawRad) {
            ++poses;
            const SitePose& g = truth[i].truth->pose;
            posedTruth.push_back(g);
            posErr.push_back(
                std::hypot(*t.position->xEastM - g.xEastM, *t.position->yNorthM - g.yNorthM));
            yawErr.push_back(headingErrorDeg(*t.heading->yawRad, g.yawRad));
            if (!t.status || !t.status->poseSource) {
                ++unsourced;
            } else if (*t.status->poseSource == can::PoseSource::kContinuous) {
                ++continuous;
            }
        }
    }
    EXPECT_EQ(unsourced, 0) << "every published position says whether it is a continuous pose";
    EXPECT_GT(continuous, 0) << "continuous poses (PoseSource 0) among the " << poses;
    for (const DecodedTick& t : decoded.ticks) {
        if (t.status && t.status->poseSource) {
            EXPECT_TRUE(t.position && t.position->xEastM)
                << "a pose source without a position: expected not available";
        }
    }
    const double p50 = quantile(posErr, 0.5), p90 = quantile(posErr, 0.9);
    const double y50 = quantile(yawErr, 0.5), y90 = quantile(yawErr, 0.9);
    // The best constant answer on the same frames: always the mean position
    // and the circular mean heading of the truth.
    std::vector<Eigen::Vector2d> posedPositions;
    double sinSum = 0.0, cosSum = 0.0;
    for (const SitePose& g : posedTruth) {
        posedPositions.emplace_back(g.xEastM, g.yNorthM);
        sinSum += std::sin(g.yawRad);
        cosSum += std::cos(g.yawRad);
    }
    const double meanYaw = std::atan2(sinSum, cosSum);
    const std::vector<double> constPosErr = constantAnswerErrors(posedPositions);
    std::vector<double> constYawErr;
    for (const SitePose& g : posedTruth) {
        constYawErr.push_back(headingErrorDeg(meanYaw, g.yawRad));
    }
    const double c50 = quantile(constPosErr, 0.5), c90 = quantile(constPosErr, 0.9);
    const double cy90 = quantile(constYawErr, 0.9);
    fmt::print(
        "patio map: the constant answer (mean position and heading) has position error p50 "
        "{:.2f} m p90 {:.2f} m, heading error p90 {:.1f} deg\n",
        c50, c90, cy90);
    fmt::print(
        "patio map: {} patio frames, {} metric poses ({} continuous); position error p50 {:.2f} m "
        "p90 {:.2f} m, "
        "heading error p50 {:.1f} deg p90 {:.1f} deg; stage 2 runs {} fixes {} refusals {} "
        "({})\n",
        patioFrames, poses, continuous, p50, p90, y50, y90, run.stats.stage2Runs,
        run.stats.stage2Fixes, run.stats.stage2Refusals, run.stats.stage2.summary());
    EXPECT_GT(run.stats.stage2Runs, 0u) << "stage 2 runs where stage 1 is sure of the place";
    EXPECT_GT(poses, 0) << "stage 2 gives metric poses on the snow-patio grid";
    // Bounds a little beyond the values measured on this fixture (printed
    // line) with the default stage2_feature_downscale 0.5 and resection on
    // (20 December): 21 poses of 72 patio frames, all continuous, position
    // error p50 0.02 m p90 0.09 m, heading error p50 0.1 deg p90 0.7 deg.
    // (Before resection, from the bearings: 0.31 / 0.72 m, 0.7 / 2.5 deg.)
    EXPECT_GE(poses, 18) << "metric poses on the patio frames";
    EXPECT_GE(continuous, 18) << "continuous poses on the patio frames";
    constexpr double kP50BoundM = 0.1, kP90BoundM = 0.4, kY90BoundDeg = 1.5;
    EXPECT_LE(p50, kP50BoundM) << "median position error, metres";
    EXPECT_LE(p90, kP90BoundM) << "90th percentile of the position error, metres";
    EXPECT_LE(y90, kY90BoundDeg) << "90th percentile of the heading error, degrees";
    // The position bounds must stand clearly beyond what the constant answer
    // reaches on the same frames (at most half its error), or a daemon
    // publishing one fixed pose would pass them. Measured: the mean position
    // has errors p50 1.58 m, p90 2.17 m against the bounds 0.1 / 0.4 m.
    EXPECT_LE(2 * kP50BoundM, c50) << "the p50 bound is not clearly below the constant answer's";
    EXPECT_LE(2 * kP90BoundM, c90) << "the p90 bound is not clearly below the constant answer's";
    // The heading bound is no accuracy claim: every posed patio frame of this
    // drive looks the same way, so the constant heading meets it (measured
    // p90 0.0 deg). It guards against a regression only; this asserts that
    // the drive still cannot tell, so a drive that turns on the patio makes
    // this fail and the bound can then be checked against the constant.
    EXPECT_LT(cy90, kY90BoundDeg)
        << "the drive now turns on the patio: assert the heading bound above the constant "
           "answer's error ("
        << cy90 << " deg) instead";
}

// The tracker through dropped frames on the patio drive: of every three
// patio frames two are dropped (the tick comes, the frame does not).
// Without the tracker those ticks get no pose; with it, ticks near a fix
// get the tracked pose, say so (LocalizationStatus Mode 6, dead
// reckoning) with a sigma that grows until the next fix, and their errors
// stay within measured bounds well below the constant answer's.
TEST(DaemonPipeline, TheTrackerPublishesPosesThroughDroppedFramesThatSayTheyAreDeadReckoned) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().patioMap);
    ASSERT_TRUE(map.ok()) << map.error().message;
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(fixture().drive);
    ASSERT_TRUE(rec.ok());
    const std::vector<hal::RecordingEntry>& truth = rec->entries();
    const int patioId = 24;
    struct Run {
        int droppedPosed = 0;  ///< dropped patio frames whose tick had a metric pose
        int dropped = 0;
        int deadReckoned = 0;
        int sigmaShrank = 0;
        int trackerFrames = 0;     ///< ticks with a TrackerStatus
        int trackerDisagrees = 0;  ///< ticks whose TrackerStatus contradicts the pose frames
        int fixAgeShrank = 0;      ///< predicted ticks whose FixAge fell from the last
        double fixAgeMax = 0.0;
        int odometryOk = 0;  ///< ticks whose TrackerStatus says the odometry is ok
        std::vector<double> err;
        std::vector<Eigen::Vector2d> truth;
    };
    const auto run = [&](bool tracker, bool odometry = false) {
        Run r;
        hal::SimulatedClock clock(lockStepStartNs(replayCamera()));
        const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
        Result<std::unique_ptr<hal::FrameSource>> camera = registry.create(replayCamera(), clock);
        EXPECT_TRUE(camera.ok());
        EXPECT_TRUE((*camera)->start().ok());
        hal::MemoryBus bus("mem0", 4096);
        PipelineOptions o;
        o.lockStepClock = &clock;
        o.localizer.stage2Worker = false;
        o.localizer.tracker = tracker;
        if (odometry) {
            o.odometry.protocol = can::OdometryProtocol::kJ1939;
            o.odometry.sourceAddress = 0x0B;
        }
        Pipeline pipeline(o, *map, bus, clock);
        int patioFrame = 0;
        double lastSigma = -1.0;  // of the last metric pose in a row; negative: none
        double lastFixAge = 0.0;  // of the last predicted tick in a row
        for (std::size_t i = 0;; ++i) {
            Result<Frame> f = (*camera)->next(kNsPerSecond);
            if (!f) {
                break;
            }
            const bool patio = i < truth.size() && truth[i].truth->placeId == patioId;
            const bool drop = patio && patioFrame++ % 3 != 0;
            if (odometry && i > 0 && i < truth.size()) {
                // The drive system's CCVS1 and VDC2 at 50 Hz over the frame
                // interval, from the true motion (exact: the test is of the
                // path from the bus to the tracker, not of the filter).
                const SitePose& a = truth[i - 1].truth->pose;
                const SitePose& b = truth[i].truth->pose;
                const MonotonicNs t0 = truth[i - 1].captureNs, t1 = truth[i].captureNs;
                const double dt = nsToSeconds(t1 - t0);
                const double speed = std::hypot(b.xEastM - a.xEastM, b.yNorthM - a.yNorthM) / dt;
                const double yawRate = wrapAngleRad(b.yawRad - a.yawRad) / dt;
                for (MonotonicNs t = t0 + 20 * kNsPerMillisecond; t <= t1;
                     t += 20 * kNsPerMillisecond) {
                    // A sensor's noise moves its lowest bit (else it is stuck).
                    const bool odd = (t / (20 * kNsPerMillisecond)) % 2 != 0;
                    const double speedLsb = odd && speed > 0 ? 1.0 / 256 / 3.6 : 0.0;
                    const double yawLsb = odd ? 1.0 / 8192 : 0.0;
                    hal::CanFrame v = can::encode(can::Ccvs1{speed + speedLsb}, 0x0B).value();
                    hal::CanFrame w = can::encode(can::Vdc2{yawRate + yawLsb}, 0x0B).value();
                    v.timestampNs = t;
                    w.timestampNs = t;
                    bus.inject(v);
                    bus.inject(w);
                }
            }
            TickInput in;
            in.camera = can::CameraState::kOk;
            if (!drop) {
                in.frame = std::move(f).value();
            }
            pipeline.tick(std::move(in));
            DecodedTick t;
            for (const hal::CanFrame& sent : bus.drainTransmitted()) {
                const std::uint32_t pgn = can::parseJ1939Id(sent.id).pgn;
                if (pgn == can::kPgnSitePosition) {
                    t.position = can::decodeSitePosition(sent).value();
                } else if (pgn == can::kPgnSiteHeading) {
                    t.heading = can::decodeSiteHeading(sent).value();
                } else if (pgn == can::kPgnLocalizationStatus) {
                    t.status = can::decodeLocalizationStatus(sent).value();
                } else if (pgn == can::kPgnTrackerStatus) {
                    t.tracker = can::decodeTrackerStatus(sent).value();
                }
            }
            if (t.tracker) {
                ++r.trackerFrames;
                const bool dead =
                    t.status && t.status->mode == can::LocalizationMode::kDeadReckoning;
                // Mode 6 is a tracking tick on a predicted pose; TrackState
                // says dead reckoning on every predicted pose (also while
                // the mode machine says lost), or relocalizing (a track in
                // doubt has no fix of its own), always with the pose.
                const std::optional<can::TrackState> state = t.tracker->state;
                const bool predicted = state == can::TrackState::kDeadReckoning ||
                                       state == can::TrackState::kRelocalizing;
                const bool posed = t.position && t.position->xEastM;
                const bool agrees = !tracker ? state == can::TrackState::kOff
                                             : (!dead || predicted) && (!predicted || posed);
                r.trackerDisagrees += agrees ? 0 : 1;
                r.odometryOk += t.tracker->odometry == can::OdometryState::kOk ? 1 : 0;
                if (predicted) {
                    const double age = t.tracker->fixAgeS.value_or(-1.0);
                    r.fixAgeShrank += age < lastFixAge ? 1 : 0;
                    r.fixAgeMax = std::max(r.fixAgeMax, age);
                    lastFixAge = age;
                } else {
                    lastFixAge = 0.0;
                }
            }
            const bool metric = t.position && t.position->xEastM && t.status &&
                                t.status->poseSource == can::PoseSource::kContinuous;
            if (!metric) {
                lastSigma = -1.0;
                continue;
            }
            const double sigma =
                t.heading && t.heading->positionSigmaM ? *t.heading->positionSigmaM : -1.0;
            if (drop) {
                ++r.droppedPosed;
            }
            if (t.status->mode == can::LocalizationMode::kDeadReckoning) {
                ++r.deadReckoned;
                EXPECT_GE(sigma, 0.0) << "tick " << i << ": a dead-reckoned pose has a sigma";
                r.sigmaShrank += sigma >= 0.0 && lastSigma >= 0.0 && sigma < lastSigma ? 1 : 0;
                const SitePose& g = truth[i].truth->pose;
                r.err.push_back(
                    std::hypot(*t.position->xEastM - g.xEastM, *t.position->yNorthM - g.yNorthM));
                r.truth.emplace_back(g.xEastM, g.yNorthM);
            }
            lastSigma = sigma;
        }
        r.dropped = patioFrame - (patioFrame + 2) / 3;
        return r;
    };
    const Run off = run(false);
    const Run on = run(true);
    const Run odo = run(true, true);
    const std::vector<double> constErr = constantAnswerErrors(on.truth);
    const double p50 = quantile(on.err, 0.5), p90 = quantile(on.err, 0.9);
    const double c50 = quantile(constErr, 0.5);
    const double o50 = quantile(odo.err, 0.5), o90 = quantile(odo.err, 0.9);
    fmt::print(
        "tracker through dropped patio frames: {} dropped; a metric pose on {} of them without "
        "the tracker, {} with it ({} dead reckoning: error p50 {:.2f} m p90 {:.2f} m; the "
        "constant answer p50 {:.2f} m); with odometry from the bus {} ({} dead reckoning: p50 "
        "{:.2f} m p90 {:.2f} m; odometry ok on {} of {} ticks)\n",
        on.dropped, off.droppedPosed, on.droppedPosed, on.deadReckoned, p50, p90, c50,
        odo.droppedPosed, odo.deadReckoned, o50, o90, odo.odometryOk, odo.trackerFrames);
    EXPECT_EQ(off.droppedPosed, 0) << "without the tracker a tick without a frame has no pose";
    EXPECT_GT(on.trackerFrames, 100) << "a TrackerStatus on every tick";
    EXPECT_EQ(on.trackerFrames, off.trackerFrames) << "on every tick, tracker on or off";
    EXPECT_EQ(off.trackerDisagrees, 0) << "TrackState says off when the tracker is off";
    EXPECT_EQ(on.trackerDisagrees, 0)
        << "TrackState says dead reckoning on every Mode 6 tick, and only with a pose";
    EXPECT_EQ(on.fixAgeShrank, 0) << "FixAge only grows while the pose is dead reckoned";
    EXPECT_GT(on.fixAgeMax, 0.1) << "FixAge of a dead-reckoned pose is its time since the fix";
    EXPECT_GE(on.dropped, 30) << "the drive drops enough patio frames to measure";
    // Measured (24 December): 48 patio frames dropped, 14 of them with a
    // metric pose, 13 dead-reckoned poses (dropped frames and kept ones
    // stage 2 found no pose on) with errors p50 0.09 m p90 0.90 m; the
    // constant answer p50 1.10 m. Stage 2 poses 21 of the 72 patio frames
    // when none is dropped, so with two in three dropped the fixes are
    // sparse and the track often passes its 1.5 m sigma bound between them.
    EXPECT_GE(on.droppedPosed, 10) << "dropped patio frames with a metric pose";
    EXPECT_GE(on.deadReckoned, 10) << "dead-reckoned poses";
    EXPECT_EQ(on.sigmaShrank, 0) << "between fixes the published sigma only grows";
    constexpr double kP50BoundM = 0.3, kP90BoundM = 1.2;
    EXPECT_LE(p50, kP50BoundM) << "dead-reckoned position error median, metres";
    EXPECT_LE(p90, kP90BoundM) << "dead-reckoned position error p90, metres";
    EXPECT_LE(2 * kP50BoundM, c50) << "the p50 bound is not clearly below the constant answer's";
    // With the drive system's CCVS1 and VDC2 on the bus (50 Hz, from the
    // true motion per frame interval: an arc where the simulated drive
    // turns at a corner). Measured (25 December): odometry ok on 283 of 284
    // ticks, 14 dropped frames with a pose, 13 dead-reckoned poses p50
    // 0.05 m p90 0.38 m.
    EXPECT_GE(odo.odometryOk, 0.95 * odo.trackerFrames) << "TrackerStatus says odometry ok";
    EXPECT_GE(odo.droppedPosed, on.droppedPosed) << "odometry poses at least as many";
    // (Its sigma may shrink between fixes: a velocity measured by the
    // odometry narrows the position it is correlated with.)
    constexpr double kOdoP50BoundM = 0.15, kOdoP90BoundM = 0.6;
    EXPECT_LE(o50, kOdoP50BoundM) << "dead-reckoned error median with odometry, metres";
    EXPECT_LE(o90, kOdoP90BoundM) << "dead-reckoned error p90 with odometry, metres";
    EXPECT_EQ(on.odometryOk, 0) << "without an odometry section: not configured";
}

TEST(DaemonPipeline, ModeMachineDegradesOnCameraLossRecoversAndObeysResetCommand) {
    constexpr double kCameraLostFromS = 10.0;
    Result<localize::MapFileReader> reader = localize::MapFileReader::open(fixture().map);
    ASSERT_TRUE(reader.ok());
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    hal::SimulatedClock clock(lockStepStartNs(replayCamera()));
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    Result<std::unique_ptr<hal::FrameSource>> camera = registry.create(replayCamera(), clock);
    ASSERT_TRUE(camera.ok());
    ASSERT_TRUE((*camera)->start().ok());
    hal::MemoryBus bus("mem0", 4096);
    PipelineOptions o;
    o.lockStepClock = &clock;
    Pipeline pipeline(o, *map, bus, clock);

    std::vector<LocalizerMode> modes;
    std::vector<double> times;
    MonotonicNs firstNs = -1;
    std::optional<std::size_t> resetAt;
    bool sawLocalizingAfterReset = false;
    std::optional<can::CommandAck> ack;
    for (;;) {
        Result<Frame> f = (*camera)->next(kNsPerSecond);
        if (!f) {
            ASSERT_EQ((*camera)->status().state, hal::SourceState::kEnded) << f.error().message;
            break;
        }
        if (firstNs < 0) {
            firstNs = f->captureNs;
        }
        const double t = nsToSeconds(f->captureNs - firstNs);
        // After the whiteout and the recovery, the controller asks for a
        // global relocalization.
        if (!resetAt && t >= testing::kWhiteoutEndS + 6.0) {
            can::Command cmd;
            cmd.code = static_cast<std::uint8_t>(can::CommandCode::kResetBelief);
            Result<hal::CanFrame> frame = can::encode(cmd, o.protocol);
            ASSERT_TRUE(frame.ok());
            bus.inject(*frame);
            resetAt = modes.size();
        }
        TickInput in;
        if (t >= kCameraLostFromS && t < kCameraLostFromS + 2.0) {
            in.camera = can::CameraState::kAbsent;  // no frames while the camera is away
        } else {
            in.frame = std::move(f).value();
        }
        pipeline.tick(std::move(in));
        modes.push_back(pipeline.mode());
        times.push_back(t);
        if (resetAt && modes.size() == *resetAt + 1) {
            sawLocalizingAfterReset = pipeline.mode() == LocalizerMode::kLocalizing;
        }
        for (const hal::CanFrame& sent : bus.drainTransmitted()) {
            if (can::parseJ1939Id(sent.id).pgn == can::kPgnCommandAck) {
                Result<can::CommandAck> a = can::decodeCommandAck(sent);
                ASSERT_TRUE(a.ok());
                ack = *a;
            }
        }
    }
    const auto settled = [](LocalizerMode m) {
        return m == LocalizerMode::kTracking || m == LocalizerMode::kTopologicalOnly;
    };
    const auto anyIn = [&](double from, double to, auto pred) {
        for (std::size_t i = 0; i < modes.size(); ++i) {
            if (times[i] >= from && times[i] < to && pred(modes[i])) {
                return true;
            }
        }
        return false;
    };
    std::string trace;
    for (std::size_t i = 0; i < modes.size(); ++i) {
        trace += fmt::format("{:.1f}:{} ", times[i], toString(modes[i]));
    }
    EXPECT_EQ(modes.front(), LocalizerMode::kLocalizing) << trace;
    EXPECT_TRUE(anyIn(0.0, testing::kWhiteoutStartS, settled))
        << "settles before the whiteout: " << trace;
    // The whiteout does not make this fixture's stage 1 unconfident (it names
    // main-dome throughout), so "lost" is not reached here; the camera going
    // away is: degraded, then localizing and settled again once it is back.
    EXPECT_TRUE(anyIn(kCameraLostFromS, kCameraLostFromS + 2.0,
                      [](LocalizerMode m) { return m == LocalizerMode::kDegraded; }))
        << "degraded while the camera is absent: " << trace;
    EXPECT_TRUE(anyIn(kCameraLostFromS + 2.0, kCameraLostFromS + 5.0, settled))
        << "recovers when the camera is back: " << trace;
    ASSERT_TRUE(resetAt.has_value()) << "the drive is long enough for the reset command";
    EXPECT_TRUE(sawLocalizingAfterReset) << "the reset command restarts localization: " << trace;
    ASSERT_TRUE(ack.has_value()) << "the command is acknowledged";
    EXPECT_EQ(ack->result, can::AckResult::kAccepted);
    EXPECT_EQ(pipeline.stats().resets, 1u);
    EXPECT_TRUE(settled(modes.back())) << "settles again after the reset: " << trace;
}

TEST(DaemonPipeline, ConfiguredGoalFromTheFirstTickCommandsOverrideItAndMapSwapsKeepIt) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    // The goal as camplocd reads it: the configuration's guidance section,
    // resolved on the map's site.
    const DaemonConfig config =
        parseDaemonConfig("map: site.map\nguidance: {goal: 'place:snow-patio'}\n",
                          (fixture().dir / "goal.yaml").string());
    PipelineOptions o;
    o.localizer.stage2 = false;
    o.goal = resolveGuidanceGoal(config.guidance, *(*map)->site);
    const int patioId = 24, domeId = 13;
    ASSERT_TRUE(o.goal && o.goal->placeId);
    EXPECT_EQ(*o.goal->placeId, patioId) << "place:snow-patio is place 24";
    hal::SimulatedClock clock(lockStepStartNs(replayCamera()));
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    Result<std::unique_ptr<hal::FrameSource>> camera = registry.create(replayCamera(), clock);
    ASSERT_TRUE(camera.ok());
    ASSERT_TRUE((*camera)->start().ok());
    hal::MemoryBus bus("mem0", 4096);
    o.lockStepClock = &clock;
    Pipeline pipeline(o, *map, bus, clock);

    // Ticks: map swaps at 5 and 15, set-goal main dome at 10, clear goal at
    // 20; reloads at 23 (the file's guidance changed: its goal, the snow
    // patio, replaces the running one) and 26 (guidance unchanged: the
    // running goal stays although the settings name another).
    constexpr std::size_t kSwapAt = 5, kSetAt = 10, kSwapAgainAt = 15, kClearAt = 20;
    constexpr std::size_t kReloadAt = 23, kReloadSameAt = 26, kTicks = 29;
    std::uint8_t counter = 0;
    const auto command = [&](can::CommandCode code, std::optional<std::uint16_t> argument) {
        Result<hal::CanFrame> frame = can::encode(
            can::Command{counter++, static_cast<std::uint8_t>(code), argument}, o.protocol);
        ASSERT_TRUE(frame.ok());
        bus.inject(*frame);
    };
    std::vector<std::optional<int>> goals;  ///< per tick; -1: a status without a goal id
    std::vector<can::CommandAck> acks;
    for (std::size_t k = 0; k < kTicks; ++k) {
        Result<Frame> f = (*camera)->next(kNsPerSecond);
        ASSERT_TRUE(f.ok()) << f.error().message;
        if (k == kSwapAt || k == kSwapAgainAt) {
            Result<std::shared_ptr<const SiteMap>> again = loadSiteMap(fixture().map);
            ASSERT_TRUE(again.ok());
            pipeline.swapMap(*again);
        }
        if (k == kReloadAt || k == kReloadSameAt) {
            Result<std::shared_ptr<const SiteMap>> again = loadSiteMap(fixture().map);
            ASSERT_TRUE(again.ok());
            Reconfiguration settings;
            settings.localizer = o.localizer;
            settings.replaceGoal = k == kReloadAt;
            settings.goal = localize::RouteGoal::place(k == kReloadAt ? patioId : domeId);
            pipeline.swapMap(*again, settings);
        }
        if (k == kSetAt) {
            command(can::CommandCode::kSetGoal,
                    can::encodeGoalArgument(
                        {can::GoalArgument::Kind::kPlace, static_cast<std::uint8_t>(domeId)}));
        }
        if (k == kClearAt) {
            command(can::CommandCode::kClearGoal, std::nullopt);
        }
        TickInput in;
        in.frame = std::move(f).value();
        pipeline.tick(std::move(in));
        int statusFrames = 0;
        std::optional<int> goal;
        for (const hal::CanFrame& sent : bus.drainTransmitted()) {
            const std::uint32_t pgn = can::parseJ1939Id(sent.id).pgn;
            if (pgn == can::kPgnGuidanceStatus) {
                Result<can::GuidanceStatus> s = can::decodeGuidanceStatus(sent);
                ASSERT_TRUE(s.ok()) << s.error().message;
                ++statusFrames;
                goal = s->goalPlaceId.value_or(-1);
            } else if (pgn == can::kPgnCommandAck) {
                Result<can::CommandAck> a = can::decodeCommandAck(sent);
                ASSERT_TRUE(a.ok());
                acks.push_back(*a);
            }
        }
        EXPECT_LE(statusFrames, 1) << "tick " << k << ": one GuidanceStatus a tick";
        goals.push_back(goal);
    }
    for (std::size_t k = 0; k < kTicks; ++k) {
        const std::optional<int> want = k < kSetAt      ? std::optional<int>(patioId)
                                        : k < kClearAt  ? std::optional<int>(domeId)
                                        : k < kReloadAt ? std::nullopt
                                                        : std::optional<int>(patioId);
        EXPECT_EQ(goals[k], want) << "tick " << k
                                  << ": the configured goal (snow patio) from the first tick "
                                     "and over a map swap, the commanded one (main dome) from "
                                     "tick 10 and over a swap, no guidance after clear goal, "
                                     "the reloaded file's goal (snow patio) from tick 23, kept "
                                     "over a reload whose guidance section did not change";
    }
    ASSERT_EQ(acks.size(), 2u) << "set-goal and clear-goal are acknowledged";
    EXPECT_EQ(acks[0].result, can::AckResult::kAccepted);
    EXPECT_EQ(acks[1].result, can::AckResult::kAccepted);
    EXPECT_EQ(pipeline.stats().mapSwaps, 4u);
}

// The odometry's faults reach TrackerStatus on the tick they happen in, even
// one that lasts a single sample (a wild wheel speed is refused and the next
// sample is fine again, 20 ms later): each tick reports the worst state a
// sample left since the last one, then the state now.
TEST(DaemonPipeline, OdometryFaultsReachTrackerStatusEvenWhenTheyLastOneSample) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    hal::SimulatedClock clock(kNsPerSecond);
    hal::MemoryBus bus("mem0", 4096);
    PipelineOptions o;
    o.localizer.stage2Worker = false;
    o.odometry.protocol = can::OdometryProtocol::kJ1939;
    o.odometry.sourceAddress = 0x0B;
    Pipeline pipeline(o, *map, bus, clock);
    // 10 Hz ticks without frames, CCVS1 and VDC2 at 50 Hz before each:
    // ticks 0-4 fine, tick 5's interval holds one 60 m/s sample, ticks 6-9
    // fine, no messages for ticks 10-12, then the yaw rate frozen.
    std::string seen;
    int sample = 0;
    for (int tick = 0; tick < 22; ++tick) {
        const MonotonicNs t0 = clock.nowNs() - 100 * kNsPerMillisecond;
        for (int k = 1; k <= 5 && (tick < 10 || tick > 12); ++k, ++sample) {
            const bool odd = sample % 2 != 0;  // the lowest bit moves, as a sensor's noise does
            const double speed = tick == 5 && k == 3 ? 60.0 : 2.0 + (odd ? 1.0 / 256 / 3.6 : 0.0);
            const double yawRate = tick > 12 ? 0.05 : 0.05 + (odd ? 1.0 / 8192 : 0.0);
            hal::CanFrame v = can::encode(can::Ccvs1{speed}, 0x0B).value();
            hal::CanFrame w = can::encode(can::Vdc2{yawRate}, 0x0B).value();
            v.timestampNs = w.timestampNs = t0 + k * 20 * kNsPerMillisecond;
            bus.inject(v);
            bus.inject(w);
        }
        TickInput in;
        in.camera = can::CameraState::kOk;
        pipeline.tick(std::move(in));
        for (const hal::CanFrame& f : bus.drainTransmitted()) {
            if (can::parseJ1939Id(f.id).pgn == can::kPgnTrackerStatus) {
                Result<can::TrackerStatus> ts = can::decodeTrackerStatus(f);
                ASSERT_TRUE(ts.ok()) << ts.error().message;
                seen += fmt::format(
                    "{}:{} ", tick,
                    static_cast<int>(ts->odometry.value_or(can::OdometryState::kNotConfigured)));
            }
        }
        clock.advance(100 * kNsPerMillisecond);
    }
    // 1 ok, 2 stale, 3 out of range, 4 stuck. Tick 0: stale (its first
    // sample is a speed, the yaw rate none yet). Tick 5: the wild sample.
    // No messages from tick 10: stale from tick 12 (more than 0.2 s after
    // the last sample; tick 11 is 0.2 s exactly), and on tick 13, whose
    // first sample came while the yaw rate was still stale. The yaw rate
    // frozen from tick 13's first sample: refused 0.4 s later, tick 17.
    EXPECT_EQ(seen,
              "0:2 1:1 2:1 3:1 4:1 5:3 6:1 7:1 8:1 9:1 10:1 11:1 12:2 13:2 14:1 15:1 16:1 17:4 "
              "18:4 19:4 20:4 21:4 ")
        << "tick:OdometryState of each TrackerStatus";
}

TEST(DaemonPipeline, HeartbeatAtOneHertzAndAtOnceWhenTheCameraStateChanges) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    hal::SimulatedClock clock(kNsPerSecond);
    hal::MemoryBus bus("mem0", 4096);
    PipelineOptions o;
    o.localizer.stage2Worker = false;
    Pipeline pipeline(o, *map, bus, clock);
    // 10 Hz ticks without frames: the camera is fine for ticks 0-14, absent
    // for 15-24 (lost), back from 25.
    std::vector<std::pair<int, can::CameraState>> heartbeats;
    for (int i = 0; i < 40; ++i) {
        TickInput in;
        in.camera = i >= 15 && i < 25 ? can::CameraState::kAbsent : can::CameraState::kOk;
        pipeline.tick(std::move(in));
        for (const hal::CanFrame& f : bus.drainTransmitted()) {
            if (can::parseJ1939Id(f.id).pgn != can::kPgnHeartbeat) {
                continue;
            }
            Result<can::Heartbeat> hb = can::decodeHeartbeat(f);
            ASSERT_TRUE(hb.ok()) << hb.error().message;
            ASSERT_TRUE(hb->camera.has_value()) << "tick " << i << ": camera state not available";
            heartbeats.emplace_back(i, *hb->camera);
        }
        clock.advance(100 * kNsPerMillisecond);
    }
    std::string seen;
    for (const auto& [tick, state] : heartbeats) {
        seen += fmt::format("{}:{} ", tick, static_cast<int>(state));
    }
    // Tick 0 (first), 10 (1 s), 15 (lost: at once), 25 (back: at once, also
    // 1 s after 15), 35 (1 s).
    const std::vector<std::pair<int, can::CameraState>> expected{{0, can::CameraState::kOk},
                                                                 {10, can::CameraState::kOk},
                                                                 {15, can::CameraState::kAbsent},
                                                                 {25, can::CameraState::kOk},
                                                                 {35, can::CameraState::kOk}};
    EXPECT_EQ(heartbeats, expected)
        << "heartbeats (tick:camera state) were " << seen << "; expected 0:0 10:0 15:4 25:0 35:0";
}

/// A bus whose transmit queue is full while `saturated` (a flooded bus:
/// every send fails as ENOBUFS does) and a MemoryBus otherwise.
class SaturableBus final : public hal::CanBus {
public:
    bool saturated = false;
    hal::MemoryBus wire{"mem0", 4096};

    const std::string& name() const override { return wire.name(); }
    bool fdEnabled() const override { return false; }
    Status send(const hal::CanFrame& frame) override {
        if (saturated) {
            return fail(ErrorCode::kBusy, "mem0: transmit queue full, frame dropped");
        }
        return wire.send(frame);
    }
    Result<std::optional<hal::CanFrame>> receive() override { return wire.receive(); }
    hal::CanBusStatus status() const override { return wire.status(); }
};

// On a saturated bus the 10 Hz frames are superseded a tick later, but a
// dropped heartbeat would leave the controller two seconds without one: the
// health frames whose send found the queue full go again on the next tick,
// and the 1 Hz rhythm restarts from the report that went out.
TEST(DaemonPipeline, HealthFramesDroppedOnAFullTransmitQueueGoAgainOnTheNextTick) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    hal::SimulatedClock clock(kNsPerSecond);
    SaturableBus bus;
    PipelineOptions o;
    o.localizer.stage2Worker = false;
    Pipeline pipeline(o, *map, bus, clock);
    // 10 Hz ticks without frames; the queue is full for ticks 8-12, so the
    // heartbeat due at tick 10 cannot go out until tick 13.
    std::vector<int> heartbeatTicks;
    for (int i = 0; i < 36; ++i) {
        bus.saturated = i >= 8 && i <= 12;
        TickInput in;
        in.camera = can::CameraState::kOk;
        pipeline.tick(std::move(in));
        for (const hal::CanFrame& f : bus.wire.drainTransmitted()) {
            if (can::parseJ1939Id(f.id).pgn == can::kPgnHeartbeat) {
                heartbeatTicks.push_back(i);
            }
        }
        clock.advance(100 * kNsPerMillisecond);
    }
    std::string seen;
    for (int t : heartbeatTicks) {
        seen += fmt::format("{} ", t);
    }
    const std::vector<int> want{0, 13, 23, 33};
    EXPECT_EQ(heartbeatTicks, want)
        << "heartbeats went out at ticks " << seen
        << "; expected 0 13 23 33 (tick 10's dropped, sent again at 13, the first tick with "
           "room, then 1 s from there)";
}

/// The CAN_RAW socket under SocketCanBus, played by the test: it records
/// what is written, fails writes with ENETDOWN while the link is down, and
/// delivers error frames as the kernel would (CAN_RAW_ERR_FILTER).
class ScriptedCanSocket final : public hal::CanSocketOps {
public:
    bool up = true;
    std::vector<hal::CanFrame> written;
    std::deque<hal::CanFrame> rx;

    int write(std::span<const std::byte> frame) override {
        if (!up) {
            return ENETDOWN;
        }
        Result<hal::CanFrame> f = hal::decodeKernelFrame(frame);
        if (f.ok()) {
            written.push_back(*f);
        }
        return 0;
    }
    ssize_t read(std::span<std::byte> buffer, hal::CanRxMeta* meta) override {
        if (!up) {
            return -ENETDOWN;
        }
        if (rx.empty()) {
            return -EAGAIN;
        }
        const std::size_t n = hal::encodeKernelFrame(rx.front(), buffer);
        rx.pop_front();
        *meta = {};
        return static_cast<ssize_t>(n);
    }
    bool interfaceUp() override { return up; }
    int reopen() override { return 0; }
};

hal::CanFrame controllerError(std::uint32_t cls, std::uint8_t ctrl = 0, std::uint8_t tec = 0) {
    hal::CanFrame f;
    f.error = true;
    f.id = cls;
    f.length = 8;
    f.data[1] = ctrl;
    f.data[6] = tec;
    return f;
}

// Error-passive, bus-off and restart arrive as error frames through the
// socket seam, then the link goes down for 2 s and comes back: the daemon
// keeps ticking, the heartbeat's BusState follows the controller, the
// CanDiagnostics after the recovery count each fault (LinkDownCount,
// BusOffCount, ErrorPassiveCount), the journal says when each fault started
// and ended, and the first tick after the link is back sends one tick's
// frames, not a backlog.
TEST(DaemonPipeline, CanControllerFaultsAndLinkLossAreCountedOnTheHeartbeatAndLogged) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    auto sink = std::make_shared<MemoryLogSink>();
    const std::shared_ptr<LogSink> previous = setLogSink(sink);
    auto socket = std::make_unique<ScriptedCanSocket>();
    ScriptedCanSocket& sock = *socket;
    hal::SocketCanBus bus("can7", false, std::move(socket));
    hal::SimulatedClock clock(kNsPerSecond);
    PipelineOptions o;
    o.localizer.stage2Worker = false;
    Pipeline pipeline(o, *map, bus, clock);

    struct Seen {
        int tick;
        std::optional<hal::CanBusState> busState;
    };
    std::vector<Seen> heartbeats;
    std::vector<std::pair<int, can::CanDiagnostics>> diagnostics;
    std::map<int, int> framesPerTick;
    std::map<int, int> statusPerTick;
    for (int i = 0; i < 80; ++i) {
        if (i == 10) {
            sock.rx.push_back(
                controllerError(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE, 130));
        } else if (i == 20) {
            sock.rx.push_back(controllerError(CAN_ERR_BUSOFF));
        } else if (i == 30) {
            sock.rx.push_back(controllerError(CAN_ERR_RESTARTED));
        } else if (i == 40) {
            sock.up = false;  // ip link set can7 down
        } else if (i == 60) {
            sock.up = true;
        }
        const std::size_t before = sock.written.size();
        TickInput in;
        in.camera = can::CameraState::kOk;
        pipeline.tick(std::move(in));
        for (std::size_t k = before; k < sock.written.size(); ++k) {
            const hal::CanFrame& f = sock.written[k];
            ++framesPerTick[i];
            const std::uint32_t pgn = can::parseJ1939Id(f.id).pgn;
            if (pgn == can::kPgnHeartbeat) {
                Result<can::Heartbeat> hb = can::decodeHeartbeat(f);
                ASSERT_TRUE(hb.ok()) << hb.error().message;
                heartbeats.push_back({i, hb->busState});
            } else if (pgn == can::kPgnCanDiagnostics) {
                Result<can::CanDiagnostics> d = can::decodeCanDiagnostics(f);
                ASSERT_TRUE(d.ok()) << d.error().message;
                diagnostics.emplace_back(i, *d);
            } else if (pgn == can::kPgnLocalizationStatus) {
                ++statusPerTick[i];
            }
        }
        clock.advance(100 * kNsPerMillisecond);
    }
    setLogSink(previous);

    std::string seen;
    for (const Seen& h : heartbeats) {
        seen += fmt::format("{}:{} ", h.tick,
                            h.busState ? std::string(hal::toString(*h.busState)) : "NA");
    }
    // Heartbeats at ticks 0, 10, ... 30; none while the link is down (40-59);
    // at 60 again (1 s since the last one sent is long past).
    const auto stateAt = [&](int tick) -> std::optional<hal::CanBusState> {
        for (const Seen& h : heartbeats) {
            if (h.tick == tick) {
                return h.busState;
            }
        }
        return std::nullopt;
    };
    EXPECT_EQ(stateAt(10), hal::CanBusState::kErrorPassive)
        << "heartbeats (tick:BusState): " << seen << "; expected error-passive at tick 10";
    EXPECT_EQ(stateAt(20), hal::CanBusState::kBusOff)
        << "heartbeats: " << seen << "; expected bus-off at tick 20";
    EXPECT_EQ(stateAt(30), hal::CanBusState::kErrorActive)
        << "heartbeats: " << seen << "; expected error-active again after the restart";
    for (int i = 40; i < 60; ++i) {
        EXPECT_EQ(framesPerTick[i], 0) << "tick " << i << ": frames written while the link is down";
    }
    ASSERT_TRUE(stateAt(60).has_value())
        << "heartbeats: " << seen << "; expected one in the first tick after the link is back";
    ASSERT_FALSE(diagnostics.empty());
    const auto after = std::find_if(diagnostics.begin(), diagnostics.end(),
                                    [](const auto& d) { return d.first >= 60; });
    ASSERT_NE(after, diagnostics.end()) << "no CanDiagnostics after the link came back";
    EXPECT_EQ(after->first, 60) << "CanDiagnostics in the first tick after the link is back";
    EXPECT_EQ(after->second.linkDownCount, 1) << "CanDiagnostics LinkDownCount after one outage";
    EXPECT_EQ(after->second.busOffCount, 1) << "CanDiagnostics BusOffCount";
    EXPECT_EQ(after->second.errorPassiveCount, 1) << "CanDiagnostics ErrorPassiveCount";
    EXPECT_EQ(after->second.txErrorCounter, 130) << "from the error frame's CAN_ERR_CNT";
    // No backlog: the first tick after the outage sends one LocalizationStatus
    // (the newest estimate), like any other tick, and no more frames than a
    // tick with health frames before the outage (tick 30).
    EXPECT_EQ(statusPerTick[60], 1) << "LocalizationStatus frames in the first tick after up";
    EXPECT_LE(framesPerTick[60], framesPerTick[30])
        << "frames in the first tick after up (tick 30, with health frames, sent "
        << framesPerTick[30] << ")";
    EXPECT_GT(bus.status().txFailed, 0u) << "sends while the link was down are counted";

    std::string journal;
    for (const MemoryLogSink::Entry& e : sink->entries()) {
        if (e.category == "daemon.pipeline") {
            journal += e.message + "\n";
        }
    }
    for (const char* expected :
         {"CAN can7: controller error-passive", "CAN can7: controller bus-off",
          "CAN can7: controller restarted after bus-off",
          "CAN can7: controller back to error-active", "CAN can7: link down",
          "CAN can7: link up again after"}) {
        EXPECT_NE(journal.find(expected), std::string::npos)
            << "expected \"" << expected << "\" in the log; it has:\n"
            << journal;
    }
    EXPECT_NE(pipeline.statusLine().find("CAN can7: error-active, 0 dropped"), std::string::npos)
        << "the status line names the CAN faults: " << pipeline.statusLine();
}

/// The CAN log's file in memory (test-only): a disk that can be made full,
/// with the first write after that cut short (the disk filling mid-line).
class DiskFile final : public AppendFile {
public:
    std::string content;
    bool full = false;
    bool cutNext = false;  ///< the next write while full writes 7 bytes
    off_t open() override { return static_cast<off_t>(content.size()); }
    ssize_t write(std::string_view data) override {
        if (full && cutNext) {
            cutNext = false;
            content.append(data.substr(0, 7));
            return 7;
        }
        if (full) {
            errno = ENOSPC;
            return -1;
        }
        content.append(data);
        return static_cast<ssize_t>(data.size());
    }
    int truncate(off_t size) override {
        content.resize(static_cast<std::size_t>(size));
        return 0;
    }
    void close() override {}
};

TEST(DaemonPipeline, AFailingCanLogDegradesTheHeartbeatWhileTheBusKeepsEveryFrame) {
    Result<std::shared_ptr<const SiteMap>> map = loadSiteMap(fixture().map);
    ASSERT_TRUE(map.ok()) << map.error().message;
    hal::SimulatedClock clock(kNsPerSecond);
    hal::MemoryBus memory("mem0", 1 << 16);
    auto file = std::make_unique<DiskFile>();
    DiskFile& disk = *file;
    hal::LoggedCanBus bus(
        memory, hal::CandumpLogWriter(
                    "can0", LineAppender("disk.log", std::move(file), kNsPerSecond), clock));
    auto sink = std::make_shared<MemoryLogSink>();
    const std::shared_ptr<LogSink> previous = setLogSink(sink);
    PipelineOptions o;
    o.localizer.stage2Worker = false;
    struct Beat {
        int tick;
        can::DaemonState state;
        can::DaemonFault fault;
    };
    std::vector<Beat> beats;
    int ticksWithoutStatus = 0;
    {
        Pipeline pipeline(o, *map, bus, clock);
        // 10 Hz ticks: the disk is full for ticks 10-34 (2.5 s), the first
        // write then cut short.
        for (int i = 0; i < 50; ++i) {
            if (i == 10) {
                disk.full = true;
                disk.cutNext = true;
            }
            if (i == 35) {
                disk.full = false;
            }
            TickInput in;
            in.camera = can::CameraState::kOk;
            pipeline.tick(std::move(in));
            int statuses = 0;
            for (const hal::CanFrame& f : memory.drainTransmitted()) {
                const std::uint32_t pgn = can::parseJ1939Id(f.id).pgn;
                statuses += pgn == can::kPgnLocalizationStatus;
                if (pgn == can::kPgnHeartbeat) {
                    Result<can::Heartbeat> hb = can::decodeHeartbeat(f);
                    ASSERT_TRUE(hb.ok()) << hb.error().message;
                    ASSERT_TRUE(hb->state && hb->fault) << "tick " << i << ": state/fault n/a";
                    beats.push_back({i, *hb->state, *hb->fault});
                }
            }
            ticksWithoutStatus += statuses == 0;
            clock.advance(100 * kNsPerMillisecond);
        }
    }
    setLogSink(previous);
    EXPECT_EQ(ticksWithoutStatus, 0)
        << "expected a LocalizationStatus on the bus in every tick, the failing log too";

    std::string seen;
    for (const Beat& b : beats) {
        seen +=
            fmt::format("{}:{}/{} ", b.tick, static_cast<int>(b.state), static_cast<int>(b.fault));
    }
    // Heartbeats at 1 Hz: ticks 0 (running), 10, 20, 30 (degraded, fault 2:
    // the log failed in tick 10 before its heartbeat), 40 (running again:
    // the retry in tick 36 or later wrote).
    const std::string expected = "0:1/0 10:3/2 20:3/2 30:3/2 40:1/0 ";
    EXPECT_EQ(seen, expected) << "heartbeats (tick:state/fault) were " << seen << "; expected "
                              << expected;

    // Only whole lines, each a candump line; the cut line is gone.
    ASSERT_FALSE(disk.content.empty());
    EXPECT_EQ(disk.content.back(), '\n') << "expected the log to end with a whole line";
    std::istringstream lines(disk.content);
    std::string line;
    int count = 0;
    int bad = 0;
    while (std::getline(lines, line)) {
        ++count;
        bad += !hal::parseCandumpLine(line).ok();
    }
    EXPECT_EQ(bad, 0) << "expected every line of the log to parse, " << bad << " of " << count
                      << " did not";

    std::vector<std::string> logLines;
    for (const MemoryLogSink::Entry& e : sink->entries()) {
        if (e.message.find("CAN log") != std::string::npos) {
            logLines.push_back(e.message);
        }
    }
    ASSERT_EQ(logLines.size(), 2u) << "expected the failure once and the recovery once";
    EXPECT_EQ(logLines[0], "CAN log: disk.log: write failed: No space left on device");
    EXPECT_NE(logLines[1].find("CAN log: back after "), std::string::npos) << logLines[1];
}

}  // namespace
}  // namespace camploc::daemon
