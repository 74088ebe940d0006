// CanPublisher: the estimate -> frames rules (not-available handling, pole
// cap, counters, age), decoded back with the codec.
#include <numbers>

#include <gtest/gtest.h>

#include <camploc/can/can_protocol_config.h>
#include <camploc/can/can_publisher.h>
#include <camploc/core/yaml.h>
#include <camploc/hal/can_config.h>
#include <camploc/hal/memory_bus.h>

namespace camploc::can {
namespace {

const ProtocolConfig kConfig{};

PoseReport trackingAt(const localize::SiteGeodesy& geo, double x, double y, double yawRad) {
    PoseReport r;
    r.captureNs = 5'000'000'000;
    r.mode = LocalizationMode::kTracking;
    SitePose pose;
    pose.xEastM = x;
    pose.yNorthM = y;
    pose.yawRad = yawRad;
    pose.covariance.diagonal() << 0.04 * 0.04, 0.02 * 0.02, 0.01 * 0.01;
    r.pose = pose;
    const Result<localize::GeodeticFix> fix = geo.toGeodetic(pose);
    EXPECT_TRUE(fix.ok());
    if (fix) {
        r.fix = *fix;
    }
    r.placeId = 7;
    r.confidence = 0.9;
    r.nearRestricted = false;
    r.inlierCount = 57;
    r.poseSource = PoseSource::kContinuous;
    return r;
}

TEST(CanPublisher, TrackingEstimateBecomesFiveConsistentFrames) {
    const localize::SiteGeodesy geo(localize::GeodeticOrigin{75.10, -42.32, 2917, 0});
    CanPublisher pub(kConfig);
    const PoseReport r = trackingAt(geo, 12.5, -3.25, std::numbers::pi / 4);
    const std::vector<hal::CanFrame> f = pub.poseFrames(r, r.captureNs + 87'000'000);
    ASSERT_EQ(f.size(), 5u);
    const Result<PositionRapid> pos = decodePositionRapid(f[0]);
    ASSERT_TRUE(pos.ok());
    EXPECT_NEAR(*pos->latitudeDeg, r.fix->latitudeDeg, 0.5e-7);
    EXPECT_NEAR(*pos->longitudeDeg, r.fix->longitudeDeg, 0.5e-7);
    const Result<VesselHeading> hdg = decodeVesselHeading(f[1]);
    ASSERT_TRUE(hdg.ok());
    EXPECT_NEAR(*hdg->headingRad, degToRad(r.fix->headingDeg), 0.5e-4);
    EXPECT_EQ(hdg->reference, HeadingReference::kTrue);
    EXPECT_EQ(hdg->sid, 0);
    const Result<SitePosition> site = decodeSitePosition(f[2]);
    ASSERT_TRUE(site.ok());
    EXPECT_NEAR(*site->xEastM, 12.5, 0.5e-3);
    EXPECT_NEAR(*site->yNorthM, -3.25, 0.5e-3);
    const Result<SiteHeading> yaw = decodeSiteHeading(f[3]);
    ASSERT_TRUE(yaw.ok());
    EXPECT_NEAR(*yaw->yawRad, std::numbers::pi / 4, 0.5e-4);
    EXPECT_NEAR(*yaw->positionSigmaM, std::sqrt(0.5 * (0.0016 + 0.0004)), 0.5e-3);
    EXPECT_NEAR(*yaw->headingSigmaRad, 0.01, 0.5e-4);
    const Result<LocalizationStatus> st = decodeLocalizationStatus(f[4]);
    ASSERT_TRUE(st.ok());
    EXPECT_EQ(st->mode, LocalizationMode::kTracking);
    EXPECT_EQ(st->placeId, 7);
    EXPECT_NEAR(*st->estimateAgeS, 0.087, 1e-9) << "capture to send";
    EXPECT_EQ(st->inlierCount, 57);
    EXPECT_EQ(st->poseSource, PoseSource::kContinuous);

    const std::vector<hal::CanFrame> g = pub.poseFrames(r, r.captureNs + 187'000'000);
    EXPECT_EQ(decodeSitePosition(g[2])->counter, 1) << "counters roll per message";
    EXPECT_EQ(decodeLocalizationStatus(g[4])->counter, 1);
    EXPECT_EQ(decodeVesselHeading(g[1])->sid, 1);
}

TEST(CanPublisher, LostMeansNotAvailableNeverAStaleNumber) {
    CanPublisher pub(kConfig);
    PoseReport lost;
    lost.mode = LocalizationMode::kLost;
    const std::vector<hal::CanFrame> f = pub.poseFrames(lost, 1'000);
    ASSERT_EQ(f.size(), 5u);
    EXPECT_FALSE(decodePositionRapid(f[0])->latitudeDeg.has_value());
    EXPECT_FALSE(decodeVesselHeading(f[1])->headingRad.has_value());
    EXPECT_FALSE(decodeSitePosition(f[2])->xEastM.has_value());
    EXPECT_FALSE(decodeSiteHeading(f[3])->yawRad.has_value());
    const Result<LocalizationStatus> st = decodeLocalizationStatus(f[4]);
    EXPECT_EQ(st->mode, LocalizationMode::kLost);
    EXPECT_FALSE(st->placeId.has_value());
    EXPECT_FALSE(st->estimateAgeS.has_value()) << "no capture time, no age";
    EXPECT_FALSE(st->poseSource.has_value()) << "no position, no pose source";

    // A fix without a pose (inconsistent input) is not published either.
    PoseReport odd;
    odd.fix = localize::GeodeticFix{};
    EXPECT_FALSE(decodePositionRapid(pub.poseFrames(odd, 0)[0])->latitudeDeg.has_value());
}

TEST(CanPublisher, AtTheSouthPoleTrueHeadingIsNotAvailable) {
    const localize::SiteGeodesy pole(localize::GeodeticOrigin{-90.0, 0.0, 2835, 0});
    CanPublisher pub(kConfig);
    const PoseReport r = trackingAt(pole, 0, 0, 1.0);
    ASSERT_EQ(r.fix->headingReference, localize::HeadingReference::kGridNorth);
    const std::vector<hal::CanFrame> f = pub.poseFrames(r, r.captureNs);
    EXPECT_FALSE(decodeVesselHeading(f[1])->headingRad.has_value())
        << "VesselHeading is true heading; none exists at the pole";
    EXPECT_NEAR(*decodeSiteHeading(f[3])->yawRad, 1.0, 0.5e-4) << "site yaw still valid";
    EXPECT_NEAR(*decodePositionRapid(f[0])->latitudeDeg, -90.0, 0.5e-7);
    // 100 m from the pole the true heading exists again.
    const PoseReport near = trackingAt(pole, 0, 100, 1.0);
    EXPECT_TRUE(decodeVesselHeading(pub.poseFrames(near, near.captureNs)[1])->headingRad);
}

TEST(CanPublisher, UnrepresentablePositionIsNotAvailableAndCounted) {
    const localize::SiteGeodesy geo(localize::GeodeticOrigin{72.58, -38.46, 3216, 0});
    CanPublisher pub(kConfig);
    const PoseReport r = trackingAt(geo, 9000, 10, 0);
    const std::vector<hal::CanFrame> f = pub.poseFrames(r, r.captureNs);
    ASSERT_EQ(f.size(), 5u);
    const Result<SitePosition> site = decodeSitePosition(f[2]);
    ASSERT_TRUE(site.ok());
    EXPECT_FALSE(site->xEastM.has_value()) << "9000 m is beyond SitePosition's range";
    EXPECT_FALSE(site->yNorthM.has_value());
    EXPECT_EQ(pub.unrepresentable(), 1u);
    EXPECT_TRUE(decodePositionRapid(f[0])->latitudeDeg.has_value()) << "geodetic still fine";
}

TEST(CanPublisher, HealthFramesCarryUptimeAndBusStatus) {
    hal::MemoryBus bus("mem0", 1);
    ASSERT_TRUE(bus.send(hal::CanFrame::extendedData(1, {})).ok());
    ASSERT_FALSE(bus.send(hal::CanFrame::extendedData(1, {})).ok());  // one dropped
    CanPublisher pub(kConfig);
    HealthReport h;
    h.state = DaemonState::kDegraded;
    h.startNs = 1'000'000'000;
    h.camera = CameraState::kStalled;
    h.frameRateHz = 4.2;
    h.deadlineMisses = 6;
    h.bus = bus.status();
    const std::vector<hal::CanFrame> f = pub.healthFrames(h, 3'601'500'000'000);
    ASSERT_EQ(f.size(), 3u);
    EXPECT_FALSE(decodeVehiclePosition(f[0])->latitudeDeg.has_value()) << "no fix yet";
    const Result<Heartbeat> hb = decodeHeartbeat(f[1]);
    ASSERT_TRUE(hb.ok());
    EXPECT_EQ(hb->uptimeS, 3600) << "whole seconds since start";
    EXPECT_EQ(hb->state, DaemonState::kDegraded);
    EXPECT_EQ(hb->camera, CameraState::kStalled);
    EXPECT_NEAR(*hb->frameRateHz, 4.2, 1e-9);
    EXPECT_EQ(hb->busState, hal::CanBusState::kErrorActive);
    const Result<CanDiagnostics> d = decodeCanDiagnostics(f[2]);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->txDropped, 1);
    EXPECT_FALSE(d->txErrorCounter.has_value()) << "not reported by the driver yet";
}

}  // namespace
}  // namespace camploc::can

namespace camploc::can {
namespace {

TEST(CanExampleConfig, ParsesWithTheDefaults) {
    YamlMap root = loadYamlFile(std::string(CAMPLOC_SOURCE_DIR) + "/config/can.yaml");
    const hal::CanConfig can = hal::parseCanConfig(root.required("can").asMap());
    const ProtocolConfig protocol = parseProtocolConfig(root.required("protocol").asMap());
    root.finish();
    EXPECT_EQ(can.transport, hal::CanTransport::kCandumpLog);
    EXPECT_EQ(can.logOutput.filename(), "camploc-can.log");
    EXPECT_EQ(can.logOutput.parent_path().filename(), "config") << "relative to the file";
    const ProtocolConfig defaults;
    EXPECT_EQ(protocol.sourceAddress, defaults.sourceAddress) << "the DBC's ids assume 0x80";
    EXPECT_EQ(protocol.controllerAddress, defaults.controllerAddress);
    EXPECT_EQ(protocol.priorityPose, defaults.priorityPose);
    EXPECT_EQ(protocol.prioritySafety, defaults.prioritySafety);
    EXPECT_EQ(protocol.priorityHealth, defaults.priorityHealth);
}

}  // namespace
}  // namespace camploc::can
