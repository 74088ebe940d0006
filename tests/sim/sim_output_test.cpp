// Survey and drive outputs round-trip through the foundation's readers.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/can/can_protocol.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/recording.h>
#include <camploc/mapping/survey.h>
#include <camploc/sim/drive.h>
#include <camploc/sim/survey.h>
#include <camploc/site/site.h>

#include "sim_test_util.h"

namespace camploc::sim {
namespace {

using testing::sampleCamp;
using testing::TempDir;

SurveyOptions smallSurvey() {
    SurveyOptions o;
    o.places = {"snow-patio", "fuel-station"};
    o.imagesPerPlace = 4;
    o.imagesPerGridCellHeading = 1;
    o.seed = 11;
    return o;
}

TEST(SimSurvey, ManifestSiteAndImagesRoundTrip) {
    TempDir dir("survey");
    const Renderer renderer(sampleCamp(), CameraModel::withFieldOfView(640, 240, 90.0));
    const SurveyOptions o = smallSurvey();
    const SurveySummary s = writeSurvey(renderer, o, dir.path());
    EXPECT_EQ(s.placeImages, 8u) << "4 images in each of 2 places";
    EXPECT_EQ(s.gridImages, 160u) << "the patio grid: 20 cells x 8 headings x 1 image";

    const localize::SurveyManifest m = localize::loadSurveyManifest(s.manifest);
    ASSERT_EQ(m.images.size(), 168u);
    const localize::SiteDescription site = localize::loadSiteDescription(s.site);
    EXPECT_EQ(site.placeCount(), sampleCamp().places.size());
    const localize::Place& patio = site.places()[*site.indexOfName("snow-patio")];
    ASSERT_EQ(patio.grids.size(), 1u);
    const localize::SurveyGrid& grid = patio.grids.front();
    std::set<std::pair<int, int>> cellsAndBins;
    for (const localize::SurveyImage& img : m.images) {
        ASSERT_TRUE(img.pose.has_value()) << img.image;
        const Eigen::Vector2d p(img.pose->xEastM, img.pose->yNorthM);
        EXPECT_EQ(sampleCamp().placeIdAt(p), img.placeId)
            << img.image << " should lie inside its place";
        EXPECT_FALSE(img.conditions.empty());
        if (img.gridLabel) {
            EXPECT_EQ(img.gridLabel->grid, grid.name);
            cellsAndBins.insert({img.gridLabel->cell, img.gridLabel->headingBin});
            EXPECT_LT((p - grid.cellCentreM(img.gridLabel->cell)).norm(), 0.015)
                << "grid images sit on their cell within the 1 cm jitter";
            const double dYaw = wrapAngleRad(
                img.pose->yawRad - degToRad(grid.headingYawDeg(img.gridLabel->headingBin)));
            EXPECT_LT(std::abs(radToDeg(dYaw)), 1.01) << "heading within the 1 degree jitter";
        }
    }
    EXPECT_EQ(cellsAndBins.size(), 160u) << "every cell x heading bin once";
    // Images exist, decode, and have the camera's size; camera.yaml states it.
    for (std::size_t i = 0; i < m.images.size(); i += 17) {
        const cv::Mat img = cv::imread(m.imagePath(m.images[i]).string(), cv::IMREAD_COLOR);
        ASSERT_FALSE(img.empty()) << m.imagePath(m.images[i]);
        EXPECT_EQ(img.cols, 640);
        EXPECT_EQ(img.rows, 240);
    }
    const std::string cameraYaml = formatCameraYaml(renderer.camera());
    EXPECT_NE(cameraYaml.find("fx_px: 320.000000"), std::string::npos) << cameraYaml;
    EXPECT_TRUE(std::filesystem::exists(s.camera));
}

TEST(SimSurvey, OutputDoesNotDependOnTheNumberOfThreads) {
    TempDir one("jobs1");
    TempDir two("jobs2");
    const Renderer renderer(sampleCamp(), CameraModel::withFieldOfView(640, 240, 90.0));
    SurveyOptions o = smallSurvey();
    o.gridImages = false;
    o.jobs = 1;
    (void)writeSurvey(renderer, o, one.path());
    o.jobs = 2;
    (void)writeSurvey(renderer, o, two.path());
    const localize::SurveyManifest a = localize::loadSurveyManifest(one.path() / "manifest.csv");
    const localize::SurveyManifest b = localize::loadSurveyManifest(two.path() / "manifest.csv");
    ASSERT_EQ(a.images.size(), b.images.size());
    for (std::size_t i = 0; i < a.images.size(); ++i) {
        const cv::Mat ia = cv::imread(a.imagePath(a.images[i]).string(), cv::IMREAD_UNCHANGED);
        const cv::Mat ib = cv::imread(b.imagePath(b.images[i]).string(), cv::IMREAD_UNCHANGED);
        EXPECT_EQ(imageHash(ia), imageHash(ib)) << a.images[i].image << " differs with 2 jobs";
    }
}

TEST(SimSurvey, DriveSamplingPosesImagesAlongTheTracksUnderAFewWeathers) {
    SurveyOptions o;
    o.places = {"main-dome", "garage-west-bay", "fuel-station"};
    o.imagesPerPlace = 60;
    o.gridImages = false;
    o.sampling = PlaceSampling::kDrive;
    o.drives = 3;
    o.driveHeadingSpreadDeg = 10;
    o.driveLateralSpreadM = 1.0;
    const Scene& scene = sampleCamp();
    const std::vector<SurveyTask> tasks = planSurvey(scene, o);
    ASSERT_EQ(tasks.size(), 180u) << "60 images in each of 3 places";
    std::map<int, std::set<std::string>> weathers;  // place id -> weathers seen
    for (const SurveyTask& t : tasks) {
        const localize::SurveyImage& img = t.image;
        ASSERT_TRUE(img.pose.has_value()) << img.image;
        const Eigen::Vector2d p(img.pose->xEastM, img.pose->yNorthM);
        EXPECT_EQ(scene.placeIdAt(p), img.placeId) << img.image << " should lie inside its place";
        const ScenePlace* place = scene.placeById(img.placeId);
        ASSERT_NE(place, nullptr);
        const Eigen::Vector2d c = *place->place.centroidM;
        // On some track from the centroid towards a neighbour's centroid:
        // within 1 m across it and heading along it (either way) within 10 deg.
        bool onTrack = false;
        for (const auto& [a, b] : scene.edgesById) {
            if (a != img.placeId && b != img.placeId) {
                continue;
            }
            const Eigen::Vector2d n = *scene.placeById(a == img.placeId ? b : a)->place.centroidM;
            const Eigen::Vector2d dir = (n - c).normalized();
            const Eigen::Vector2d rel = p - c;
            const double across = std::abs(rel.x() * dir.y() - rel.y() * dir.x());
            const double along = rel.dot(dir);
            const double trackYaw = std::atan2(dir.y(), dir.x());
            const double dYaw =
                std::min(std::abs(wrapAngleRad(img.pose->yawRad - trackYaw)),
                         std::abs(wrapAngleRad(img.pose->yawRad - trackYaw - std::numbers::pi)));
            onTrack = onTrack || (across <= 1.0 + 1e-3 && along >= -1.0 - 1e-3 &&
                                  radToDeg(dYaw) <= 10.0 + 1e-3);
        }
        EXPECT_TRUE(onTrack) << img.image << " at (" << p.x() << ", " << p.y() << ") yaw "
                             << radToDeg(img.pose->yawRad) << " deg is on none of its tracks";
        // The weather without the per-image sensor effects.
        Conditions w = t.conditions;
        w.noiseVariance = 0;
        w.motionBlurPx = 0;
        w.motionBlurAngleDeg = 0;
        weathers[img.placeId].insert(formatConditions(w));
    }
    for (const auto& [id, seen] : weathers) {
        EXPECT_LE(seen.size(), 3u) << "place " << id << ": at most one weather per drive";
    }
    EXPECT_EQ(weathers[13], weathers[26]) << "outdoor places share the drives' weathers";
    // Planning is deterministic.
    const std::vector<SurveyTask> again = planSurvey(scene, o);
    ASSERT_EQ(again.size(), tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) {
        EXPECT_EQ(again[i].image.conditions, tasks[i].image.conditions);
        EXPECT_EQ(again[i].seed, tasks[i].seed);
    }
}

TEST(SimSurvey, EdgeMarginKeepsEveryPlaceImageThatFarInside) {
    const Scene& scene = sampleCamp();
    for (const PlaceSampling sampling : {PlaceSampling::kDrive, PlaceSampling::kRandom}) {
        SurveyOptions o;
        o.places = {"main-dome", "fuel-station", "tent-city"};
        o.imagesPerPlace = 40;
        o.gridImages = false;
        o.sampling = sampling;
        const auto nearestEdgeM = [&](const std::vector<SurveyTask>& tasks) {
            double nearest = 1e300;
            for (const SurveyTask& t : tasks) {
                const Eigen::Vector2d p(t.image.pose->xEastM, t.image.pose->yNorthM);
                nearest = std::min(nearest,
                                   *scene.placeById(t.image.placeId)->place.signedEdgeDistanceM(p));
            }
            return nearest;
        };
        const char* name = sampling == PlaceSampling::kDrive ? "drive" : "random";
        EXPECT_LT(nearestEdgeM(planSurvey(scene, o)), 2.0)
            << name << ": without a margin some of 120 images stand within 2 m of an edge";
        o.edgeMarginM = 6.0;
        const std::vector<SurveyTask> tasks = planSurvey(scene, o);
        ASSERT_EQ(tasks.size(), 120u) << name;
        EXPECT_GE(nearestEdgeM(tasks), 6.0 - 1e-3)
            << name << ": with a 6 m margin every image stands at least 6 m inside its place";
    }
    SurveyOptions o;
    o.places = {"main-dome"};
    o.gridImages = false;
    o.edgeMarginM = 25.0;
    EXPECT_THROW((void)planSurvey(scene, o), std::runtime_error)
        << "a 40 m cell has no point 25 m inside it";
    o.edgeMarginM = -1.0;
    EXPECT_THROW((void)planSurvey(scene, o), std::invalid_argument);
}

TEST(SimSurvey, RandomSamplingIsStillTheDefault) {
    SurveyOptions o;
    EXPECT_EQ(o.sampling, PlaceSampling::kRandom)
        << "other surveys rely on random poses being the default";
}

TEST(SimSurvey, VaryNothingDrawsOnlyPlainOvercastImages) {
    SurveyOptions o;
    o.imagesPerPlace = 6;
    o.gridImages = false;
    o.varyNothing();
    EXPECT_TRUE(o.indoorMix.indoor) << "the indoor mix must stay indoor";
    const std::vector<SurveyTask> tasks = planSurvey(sampleCamp(), o);
    ASSERT_FALSE(tasks.empty());
    for (const SurveyTask& t : tasks) {
        // Compared as text: the sun's position is drawn but unused under overcast.
        EXPECT_EQ(formatConditions(t.conditions), formatConditions(Conditions{}))
            << t.image.image << ": expected plain overcast conditions";
    }
}

TEST(SimSurvey, UnknownPlaceIsRefused) {
    SurveyOptions o;
    o.places = {"no-such-place"};
    EXPECT_THROW((void)planSurvey(sampleCamp(), o), std::runtime_error);
}

TEST(SimDrive, RecordingRoundTripsWithGroundTruth) {
    TempDir dir("drive");
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0);
    const Renderer renderer(sampleCamp(), cam);
    DriveOptions o;
    o.route = {"main-dome", "route-dome-garage", "*tent-city"};
    o.rateHz = 5.0;
    o.speedMps = 8.0;
    o.dwellS = 0.4;
    o.whiteoutS = {{1.0, 2.0}};
    o.conditions.noiseVariance = kDissertationNoiseVariance;
    Result<std::vector<DriveFrame>> frames = planDrive(sampleCamp(), cam, o);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    ASSERT_GT(frames->size(), 10u);
    const Status st = writeDrive(renderer, *frames, o, dir.path() / "rec");
    ASSERT_TRUE(st.ok()) << st.error().message;

    Result<hal::RecordingReader> rec = hal::RecordingReader::open(dir.path() / "rec");
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    EXPECT_TRUE(rec->warnings().empty());
    EXPECT_EQ(rec->header().site, "sample-camp");
    EXPECT_EQ(rec->header().widthPx, 640);
    EXPECT_EQ(rec->header().heightPx, 240);
    EXPECT_DOUBLE_EQ(rec->header().frameRateHz, 5.0);
    ASSERT_TRUE(rec->header().intrinsics.has_value());
    EXPECT_DOUBLE_EQ(rec->header().intrinsics->fxPx, 320.0);
    ASSERT_EQ(rec->entries().size(), frames->size());
    const int domeId = sampleCamp().placeByName("main-dome")->place.id;
    const int tentsId = sampleCamp().placeByName("tent-city")->place.id;
    EXPECT_EQ(rec->entries().front().truth->placeId, domeId);
    EXPECT_EQ(rec->entries().back().truth->placeId, tentsId);
    int whiteout = 0, teleports = 0;
    for (std::size_t i = 0; i < frames->size(); ++i) {
        const hal::RecordingEntry& e = rec->entries()[i];
        const DriveFrame& f = (*frames)[i];
        ASSERT_TRUE(e.truth.has_value());
        EXPECT_EQ(e.captureNs, f.captureNs);
        EXPECT_NEAR(e.truth->pose.xEastM, f.pose.xEastM, 1e-6);
        EXPECT_NEAR(e.truth->pose.yNorthM, f.pose.yNorthM, 1e-6);
        EXPECT_NEAR(wrapAngleRad(e.truth->pose.yawRad - f.pose.yawRad), 0.0, 1e-6);
        EXPECT_EQ(e.truth->placeId, f.placeId);
        whiteout += e.truth->conditions.find("fog=0.15") != std::string::npos;
        if (i > 0) {
            EXPECT_EQ(e.captureNs - rec->entries()[i - 1].captureNs, 200'000'000) << "5 Hz";
            const double jump =
                std::hypot(e.truth->pose.xEastM - rec->entries()[i - 1].truth->pose.xEastM,
                           e.truth->pose.yNorthM - rec->entries()[i - 1].truth->pose.yNorthM);
            if (f.teleported) {
                ++teleports;
                EXPECT_GT(jump, 30.0) << "a kidnapping moves the rover far";
            } else {
                EXPECT_LE(jump, 8.0 / 5.0 + 1e-6) << "no faster than the speed";
            }
        }
    }
    EXPECT_EQ(teleports, 1);
    EXPECT_EQ(whiteout, 5) << "frames in the 1 s whiteout window at 5 Hz";
    // Frames are lossless and reproduce the renderer's bytes.
    Result<Frame> f0 = rec->loadFrame(3);
    ASSERT_TRUE(f0.ok()) << f0.error().message;
    EXPECT_EQ(imageHash(f0->image),
              imageHash(renderer.render((*frames)[3].pose, (*frames)[3].conditions,
                                        deriveSeed(o.seed, 3))));
}

// The drive's odometry log: CCVS1 and VDC2 at 50 Hz on the recording's
// timeline, the wheel speed the true speed times the scale, the yaw rate the
// true one plus the bias (averaged over the drive, within their noise), no
// motion across a kidnapping, and the faults where they were asked for.
TEST(SimDrive, OdometryLogCarriesTheMotionWithItsErrorsAndFaults) {
    TempDir dir("odometry");
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0);
    DriveOptions o;
    o.route = {"main-dome", "route-dome-garage", "*tent-city"};
    o.rateHz = 5.0;
    o.speedMps = 2.0;
    o.dwellS = 0.4;
    Result<std::vector<DriveFrame>> frames = planDrive(sampleCamp(), cam, o);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    OdometryOptions odo;
    odo.dropoutS = {{2.0, 3.0}};
    odo.freezeS = {{4.0, 5.0}};
    odo.wildSpeedS = {6.0};
    ASSERT_TRUE(writeOdometryLog(*frames, odo, dir.path() / "odometry.log").ok());
    std::ifstream in(dir.path() / "odometry.log");
    std::string line;
    const MonotonicNs t0 = frames->front().captureNs;
    double scaleSum = 0.0, biasSum = 0.0;
    int moving = 0, turning = 0, speeds = 0, inDropout = 0, wild = 0, frozenRepeats = 0;
    std::optional<std::uint64_t> lastYawRaw;
    while (std::getline(in, line)) {
        Result<hal::CandumpRecord> r = hal::parseCandumpLine(line);
        ASSERT_TRUE(r.ok()) << line;
        const double tS = nsToSeconds(r->timestampNs - t0);
        inDropout += tS >= 2.0 && tS < 3.0 ? 1 : 0;
        // The true motion of the frame interval the sample is in.
        std::size_t i = 1;
        while (i + 1 < frames->size() && (*frames)[i].captureNs < r->timestampNs - 1'000'000) {
            ++i;
        }
        const DriveFrame& a = (*frames)[i - 1];
        const DriveFrame& b = (*frames)[i];
        const double speed =
            b.teleported
                ? 0.0
                : std::hypot(b.pose.xEastM - a.pose.xEastM, b.pose.yNorthM - a.pose.yNorthM) / 0.2;
        const double yawRate =
            b.teleported ? 0.0 : wrapAngleRad(b.pose.yawRad - a.pose.yawRad) / 0.2;
        if (Result<can::Ccvs1> m = can::decodeCcvs1(r->frame)) {
            ++speeds;
            wild += *m->wheelSpeedMps > 50.0 ? 1 : 0;
            if (speed > 1.0 && *m->wheelSpeedMps < 50.0) {
                scaleSum += *m->wheelSpeedMps / speed;
                ++moving;
            }
            if (b.teleported) {
                EXPECT_LT(*m->wheelSpeedMps, 0.2) << "a kidnapping turns no track, t " << tS;
            }
        } else if (Result<can::Vdc2> y = can::decodeVdc2(r->frame)) {
            const std::uint64_t raw = r->frame.data[3] | r->frame.data[4] << 8;
            if (tS >= 4.05 && tS < 5.0 && lastYawRaw) {
                frozenRepeats += raw == *lastYawRaw ? 1 : 0;
            }
            lastYawRaw = raw;
            biasSum += *y->yawRateRadS - yawRate;
            ++turning;
        } else {
            FAIL() << "not CCVS1 or VDC2: " << line;
        }
    }
    const double driveS = nsToSeconds(frames->back().captureNs - t0);
    EXPECT_NEAR(speeds, driveS * 50.0 - 50.0, 3.0) << "50 Hz but for the 1 s dropout";
    EXPECT_EQ(inDropout, 0) << "no message in the dropout";
    EXPECT_EQ(wild, 1) << "one wild speed";
    EXPECT_GE(frozenRepeats, 45) << "the yaw rate frozen bit for bit for 1 s at 50 Hz";
    ASSERT_GT(moving, 50);
    EXPECT_NEAR(scaleSum / moving, 1.03, 0.005) << "the wheel speed's scale error";
    EXPECT_NEAR(biasSum / turning, 0.005, 0.0015) << "the yaw-rate bias";
}

// Rover motion: the speed ramps at no more than the acceleration, the rover
// stands at each stop, turns on the spot only for large heading changes and
// drives in arcs (moving and turning at once) otherwise, never faster than
// the speed or the turn rate; it ends where the route does.
TEST(SimDrive, RoverMotionAcceleratesBrakesAndTurnsInArcs) {
    const CameraModel cam = CameraModel::withFieldOfView(64, 24, 90.0);
    DriveOptions o;
    o.route = {"main-dome", "route-dome-garage", "garage-apron", "snow-patio"};
    o.rateHz = 10.0;
    o.speedMps = 4.0;
    o.turnRateDegPerS = 30.0;
    o.dwellS = 1.0;
    o.motion = DriveMotion::kRover;
    o.accelerationMps2 = 0.5;
    Result<std::vector<DriveFrame>> frames = planDrive(sampleCamp(), cam, o);
    ASSERT_TRUE(frames.ok()) << frames.error().message;
    const double dt = 0.1;
    int arcs = 0, onTheSpot = 0, standing = 0, cruising = 0;
    double worstAccel = 0.0, fastest = 0.0, fastestTurn = 0.0;
    double lastSpeed = 0.0;
    for (std::size_t i = 1; i < frames->size(); ++i) {
        const SitePose& a = (*frames)[i - 1].pose;
        const SitePose& b = (*frames)[i].pose;
        const double speed = std::hypot(b.xEastM - a.xEastM, b.yNorthM - a.yNorthM) / dt;
        const double yawRate = std::abs(wrapAngleRad(b.yawRad - a.yawRad)) / dt;
        worstAccel = std::max(worstAccel, std::abs(speed - lastSpeed) / dt);
        fastest = std::max(fastest, speed);
        fastestTurn = std::max(fastestTurn, yawRate);
        const bool moving = speed > 0.05, turning = yawRate > degToRad(1.0);
        arcs += moving && turning;
        onTheSpot += !moving && turning;
        standing += !moving && !turning;
        cruising += speed > 0.95 * o.speedMps;
        lastSpeed = speed;
    }
    // Frame-to-frame speeds are averages over a frame period: the frame in
    // which the rover comes to stand moves only part of it, so the change in
    // average speed may exceed the acceleration by up to half (measured:
    // 0.73 m/s^2 at 0.5, on the stopping frame).
    EXPECT_LE(worstAccel, 1.5 * o.accelerationMps2) << "m/s^2 between frames";
    EXPECT_LE(fastest, 1.01 * o.speedMps) << "m/s";
    EXPECT_LE(fastestTurn, 1.01 * degToRad(o.turnRateDegPerS)) << "rad/s";
    EXPECT_GE(arcs, 10) << "frames moving and turning at once";
    EXPECT_GE(standing, 3 * 10) << "a 1 s stop at each of the three stops after the first";
    EXPECT_GE(cruising, 20) << "frames at the cruising speed";
    const ScenePlace* patio = sampleCamp().placeByName("snow-patio");
    EXPECT_NEAR(frames->back().pose.xEastM, patio->place.centroidM->x(), 0.06);
    EXPECT_NEAR(frames->back().pose.yNorthM, patio->place.centroidM->y(), 0.06);
    fmt::print(
        "rover motion: {} frames, {} in arcs, {} turning on the spot, {} standing, {} "
        "cruising; worst acceleration {:.2f} m/s^2\n",
        frames->size(), arcs, onTheSpot, standing, cruising, worstAccel);
    DriveOptions legs = o;
    legs.motion = DriveMotion::kLegs;
    Result<std::vector<DriveFrame>> straight = planDrive(sampleCamp(), cam, legs);
    ASSERT_TRUE(straight.ok());
    int legArcs = 0;
    for (std::size_t i = 1; i < straight->size(); ++i) {
        const SitePose& a = (*straight)[i - 1].pose;
        const SitePose& b = (*straight)[i].pose;
        legArcs += std::hypot(b.xEastM - a.xEastM, b.yNorthM - a.yNorthM) > 0.005 &&
                   std::abs(wrapAngleRad(b.yawRad - a.yawRad)) > degToRad(0.1);
    }
    EXPECT_LE(legArcs, 3)
        << "the default legs motion turns on the spot: at most the last part-step of each "
           "leg's turn goes with its first metres";
    o.accelerationMps2 = 0.0;
    EXPECT_FALSE(planDrive(sampleCamp(), cam, o).ok()) << "a zero acceleration is refused";
}

TEST(SimDrive, BadRoutesAreRefused) {
    const CameraModel cam = CameraModel::withFieldOfView(640, 240, 90.0);
    DriveOptions o;
    o.route = {"main-dome", "atlantis"};
    Result<std::vector<DriveFrame>> r = planDrive(sampleCamp(), cam, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("atlantis"), std::string::npos) << r.error().message;
    o.route = {};
    EXPECT_FALSE(planDrive(sampleCamp(), cam, o).ok());
    o.route = {"main-dome"};
    o.rateHz = 0;
    EXPECT_FALSE(planDrive(sampleCamp(), cam, o).ok());
}

}  // namespace
}  // namespace camploc::sim
