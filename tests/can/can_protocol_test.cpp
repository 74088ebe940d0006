// The CAN protocol codec: identifiers, CRC, every message's round trip
// (values and "not available"), range errors, and command rejection.
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include <camploc/can/bus_load.h>
#include <camploc/can/can_protocol.h>
#include <camploc/can/can_protocol_config.h>
#include <camploc/can/command_receiver.h>
#include <camploc/core/log.h>

namespace camploc::can {
namespace {

const ProtocolConfig kConfig{};

TEST(J1939Id, ComposesAndParsesPdu2AndPdu1) {
    // NMEA 2000 129025 from 0x80 at priority 2: 0x09F80180.
    const std::uint32_t id = makeJ1939Id(J1939Id{2, kPgnPositionRapid, 0xFF, 0x80});
    EXPECT_EQ(id, 0x09F80180u) << "129025 prio 2 from 0x80";
    const J1939Id back = parseJ1939Id(id);
    EXPECT_EQ(back.priority, 2);
    EXPECT_EQ(back.pgn, kPgnPositionRapid);
    EXPECT_EQ(back.source, 0x80);
    EXPECT_EQ(back.destination, 0xFF);
    // Proprietary A (PDU1): the destination sits in PS, the PGN has PS = 0.
    const std::uint32_t cmd = makeJ1939Id(J1939Id{3, kPgnCommand, 0x80, 0x27});
    EXPECT_EQ(cmd, 0x0CEF8027u) << "Proprietary A to 0x80 from 0x27";
    const J1939Id c = parseJ1939Id(cmd);
    EXPECT_EQ(c.pgn, kPgnCommand);
    EXPECT_EQ(c.destination, 0x80);
    EXPECT_EQ(c.source, 0x27);
}

TEST(Crc8, MatchesTheSaeJ1850CheckValue) {
    const std::string check = "123456789";
    EXPECT_EQ(crc8SaeJ1850(std::span<const std::uint8_t>(
                  reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
              0x4B)
        << "CRC-8/SAE-J1850 check value is 0x4B";
    const std::array<std::uint8_t, 7> payload = {1, 2, 3, 4, 5, 6, 7};
    EXPECT_NE(messageCrc(kPgnSitePosition, payload), messageCrc(kPgnSiteHeading, payload))
        << "the PGN is part of the CRC, so one message cannot pass as another";
}

TEST(RollingCounter, WrapsAfterFifteen) {
    RollingCounter c;
    for (int i = 0; i < 40; ++i) {
        EXPECT_EQ(c.next(), i % 16);
    }
}

TEST(Codec, PositionRapidRoundTripAndNotAvailable) {
    const Result<hal::CanFrame> f = encode(PositionRapid{75.1, -42.32}, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->id, 0x09F80180u);
    EXPECT_EQ(f->length, 8);
    // 75.1 deg = 751000000 = 0x2CC359C0, little-endian.
    EXPECT_EQ(f->data[0], 0xC0);
    EXPECT_EQ(f->data[3], 0x2C);
    const Result<PositionRapid> d = decodePositionRapid(*f);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(*d->latitudeDeg, 75.1, 0.5e-7);
    EXPECT_NEAR(*d->longitudeDeg, -42.32, 0.5e-7);

    const Result<hal::CanFrame> na = encode(PositionRapid{}, kConfig);
    ASSERT_TRUE(na.ok());
    EXPECT_EQ(na->data[0], 0xFF);
    EXPECT_EQ(na->data[3], 0x7F) << "signed NA is 0x7FFFFFFF";
    const Result<PositionRapid> dn = decodePositionRapid(*na);
    ASSERT_TRUE(dn.ok());
    EXPECT_FALSE(dn->latitudeDeg.has_value());
    EXPECT_FALSE(dn->longitudeDeg.has_value());

    EXPECT_FALSE(encode(PositionRapid{std::nan(""), 0.0}, kConfig).ok()) << "NaN latitude";
    EXPECT_FALSE(encode(PositionRapid{0.0, 250.0}, kConfig).ok()) << "longitude 250 deg";
}

TEST(Codec, VesselHeadingWrapsAndMarksReference) {
    VesselHeading m;
    m.sid = 17;
    m.headingRad = -0.5;  // wrapped to 2 pi - 0.5
    m.reference = HeadingReference::kTrue;
    const Result<hal::CanFrame> f = encode(m, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(parseJ1939Id(f->id).pgn, kPgnVesselHeading);
    const Result<VesselHeading> d = decodeVesselHeading(*f);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->sid, 17);
    EXPECT_NEAR(*d->headingRad, 2 * std::numbers::pi - 0.5, 0.5e-4);
    EXPECT_FALSE(d->deviationRad.has_value()) << "deviation not available";
    EXPECT_FALSE(d->variationRad.has_value()) << "variation not available";
    EXPECT_EQ(d->reference, HeadingReference::kTrue);
    EXPECT_EQ(f->data[7] & 0x03, 0) << "reference bits 56-57 = 0 (true)";
    EXPECT_EQ(f->data[7] & 0xFC, 0xFC) << "reserved bits are 1";

    m.headingRad = 2 * std::numbers::pi - 1e-6;  // rounds to 2 pi: must become 0
    const Result<VesselHeading> d2 = decodeVesselHeading(*encode(m, kConfig));
    ASSERT_TRUE(d2.ok());
    EXPECT_NEAR(*d2->headingRad, 0.0, 1e-12);
}

TEST(Codec, VehiclePositionUsesOffsetEncoding) {
    const Result<hal::CanFrame> f = encode(VehiclePosition{-79.47, -112.09}, kConfig);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(parseJ1939Id(f->id).priority, 6);
    const Result<VehiclePosition> d = decodeVehiclePosition(*f);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(*d->latitudeDeg, -79.47, 0.5e-7);
    EXPECT_NEAR(*d->longitudeDeg, -112.09, 0.5e-7);
    const Result<VehiclePosition> n = decodeVehiclePosition(*encode(VehiclePosition{}, kConfig));
    ASSERT_TRUE(n.ok());
    EXPECT_FALSE(n->latitudeDeg.has_value());
}

TEST(Codec, SitePositionRoundTripRangeAndCrc) {
    const Result<hal::CanFrame> f = encode(SitePosition{9, 1234.567, -7999.999}, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    const Result<SitePosition> d = decodeSitePosition(*f);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->counter, 9);
    EXPECT_NEAR(*d->xEastM, 1234.567, 0.5e-3);
    EXPECT_NEAR(*d->yNorthM, -7999.999, 0.5e-3);

    const Result<SitePosition> na = decodeSitePosition(*encode(SitePosition{3, {}, 2.0}, kConfig));
    ASSERT_TRUE(na.ok());
    EXPECT_FALSE(na->xEastM.has_value()) << "unknown x must decode as not available";
    EXPECT_NEAR(*na->yNorthM, 2.0, 0.5e-3);

    const Result<hal::CanFrame> tooFar = encode(SitePosition{0, 9000.0, 0.0}, kConfig);
    ASSERT_FALSE(tooFar.ok());
    EXPECT_NE(tooFar.error().message.find("XEast"), std::string::npos) << tooFar.error().message;

    hal::CanFrame corrupt = *f;
    corrupt.data[2] ^= 0x01;
    const Result<SitePosition> bad = decodeSitePosition(corrupt);
    ASSERT_FALSE(bad.ok()) << "a flipped bit must fail the CRC";
    EXPECT_NE(bad.error().message.find("CRC"), std::string::npos);

    hal::CanFrame shortFrame = *f;
    shortFrame.length = 7;
    EXPECT_FALSE(decodeSitePosition(shortFrame).ok()) << "wrong length";
    EXPECT_FALSE(decodeSiteHeading(*f).ok()) << "a SitePosition frame is not a SiteHeading";
}

TEST(Codec, SiteHeadingSaturatesSigmas) {
    const Result<hal::CanFrame> f =
        encode(SiteHeading{15, std::numbers::pi / 2, 0.0123, 100.0}, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    const Result<SiteHeading> d = decodeSiteHeading(*f);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->counter, 15);
    EXPECT_NEAR(*d->yawRad, std::numbers::pi / 2, 0.5e-4);
    EXPECT_NEAR(*d->positionSigmaM, 0.0123, 0.5e-3);
    EXPECT_NEAR(*d->headingSigmaRad, 6.4255, 1e-9) << "saturates at the largest valid value";
    EXPECT_FALSE(encode(SiteHeading{0, 0.0, -1.0, {}}, kConfig).ok()) << "negative sigma";
    const Result<SiteHeading> n = decodeSiteHeading(*encode(SiteHeading{}, kConfig));
    ASSERT_TRUE(n.ok());
    EXPECT_FALSE(n->yawRad || n->positionSigmaM || n->headingSigmaRad);
}

TEST(Codec, LocalizationStatusEveryMode) {
    for (int mode = 0; mode <= 5; ++mode) {
        LocalizationStatus m;
        m.counter = static_cast<std::uint8_t>(mode);
        m.mode = static_cast<LocalizationMode>(mode);
        m.placeId = 42;
        m.confidence = 0.874;
        m.nearRestricted = mode % 2 == 0;
        m.estimateAgeS = 0.0876;
        m.inlierCount = 400;  // saturates
        m.poseSource = mode % 2 == 0 ? PoseSource::kContinuous : PoseSource::kCell;
        const Result<hal::CanFrame> f = encode(m, kConfig);
        ASSERT_TRUE(f.ok()) << f.error().message;
        const Result<LocalizationStatus> d = decodeLocalizationStatus(*f);
        ASSERT_TRUE(d.ok());
        EXPECT_EQ(d->mode, m.mode);
        EXPECT_EQ(d->placeId, 42);
        EXPECT_NEAR(*d->confidence, 0.876, 1e-9) << "0.4 % steps";
        EXPECT_EQ(d->nearRestricted, m.nearRestricted);
        EXPECT_NEAR(*d->estimateAgeS, 0.088, 1e-9) << "1 ms steps";
        EXPECT_EQ(d->inlierCount, 250) << "saturates at 250";
        EXPECT_EQ(d->poseSource, m.poseSource);
    }
    const Result<LocalizationStatus> n =
        decodeLocalizationStatus(*encode(LocalizationStatus{}, kConfig));
    ASSERT_TRUE(n.ok());
    EXPECT_FALSE(n->mode || n->placeId || n->confidence || n->nearRestricted || n->estimateAgeS ||
                 n->inlierCount || n->poseSource)
        << "every unknown field decodes as not available";
    EXPECT_EQ(encode(LocalizationStatus{}, kConfig)->data[3] & 0x0C, 0x0C)
        << "PoseSource not available: bits 26-27 all ones";
    LocalizationStatus bad;
    bad.placeId = 251;
    EXPECT_FALSE(encode(bad, kConfig).ok()) << "place id 251";
    bad = {};
    bad.confidence = 1.5;
    EXPECT_FALSE(encode(bad, kConfig).ok()) << "confidence 1.5";
}

TEST(Codec, TrackerStatusRoundTripSaturatesAndNotAvailable) {
    for (int state = 0; state <= 4; ++state) {
        TrackerStatus m;
        m.counter = static_cast<std::uint8_t>(state + 9);
        m.state = static_cast<TrackState>(state);
        m.fixAgeS = 1.2346;
        m.lastEnd = static_cast<TrackEnd>(state % 4 + 1);
        m.rejectedFixes = 300;  // saturates
        m.odometry = static_cast<OdometryState>(state % 4 + 1);
        const Result<hal::CanFrame> f = encode(m, kConfig);
        ASSERT_TRUE(f.ok()) << f.error().message;
        EXPECT_EQ(parseJ1939Id(f->id).pgn, kPgnTrackerStatus);
        const Result<TrackerStatus> d = decodeTrackerStatus(*f);
        ASSERT_TRUE(d.ok()) << d.error().message;
        EXPECT_EQ(d->counter, m.counter);
        EXPECT_EQ(d->state, m.state);
        EXPECT_NEAR(*d->fixAgeS, 1.235, 1e-9) << "1 ms steps";
        EXPECT_EQ(d->lastEnd, m.lastEnd);
        EXPECT_EQ(d->rejectedFixes, 250) << "saturates at 250";
        EXPECT_EQ(d->odometry, m.odometry);
    }
    TrackerStatus old;
    old.fixAgeS = 100.0;
    EXPECT_NEAR(*decodeTrackerStatus(*encode(old, kConfig))->fixAgeS, 64.255, 1e-9)
        << "a fix older than the field saturates, never wraps";
    const Result<TrackerStatus> n = decodeTrackerStatus(*encode(TrackerStatus{}, kConfig));
    ASSERT_TRUE(n.ok());
    EXPECT_FALSE(n->state || n->fixAgeS || n->lastEnd || n->rejectedFixes || n->odometry)
        << "every unknown field decodes as not available";
    TrackerStatus bad;
    bad.fixAgeS = -0.1;
    EXPECT_FALSE(encode(bad, kConfig).ok()) << "a negative fix age";
    hal::CanFrame corrupt =
        *encode(TrackerStatus{2, TrackState::kTracking, 0.1, {}, 0, OdometryState::kOk}, kConfig);
    corrupt.data[1] ^= 0x01;
    EXPECT_FALSE(decodeTrackerStatus(corrupt).ok()) << "a flipped bit fails the CRC";
}

// The drive system's odometry messages, as their standards lay them out:
// J1939 CCVS1 bytes 2-3 at 1/256 km/h, VDC2 bytes 4-5 at 1/8192 rad/s from
// -3.92; NMEA 2000 128259 ground speed bytes 4-5 at 0.01 m/s, 127251 rate
// bytes 2-5 signed at 3.125e-8 rad/s.
TEST(Codec, OdometryMessagesRoundTripInTheirStandardLayouts) {
    const hal::CanFrame cc = *encode(Ccvs1{25.0 / 3.6}, 0x00);  // 25 km/h
    EXPECT_EQ(parseJ1939Id(cc.id).pgn, kPgnCcvs1);
    EXPECT_EQ(parseJ1939Id(cc.id).source, 0x00);
    EXPECT_EQ(cc.data[1] | cc.data[2] << 8, 25 * 256) << "bytes 2-3, 1/256 km/h";
    EXPECT_EQ(cc.data[0], 0xFF) << "the drive system's other fields: not available";
    EXPECT_NEAR(*decodeCcvs1(cc)->wheelSpeedMps, 25.0 / 3.6, 1e-9);
    const hal::CanFrame vd = *encode(Vdc2{0.5}, 0x0B);
    EXPECT_EQ(parseJ1939Id(vd.id).pgn, kPgnVdc2);
    EXPECT_EQ(vd.data[3] | vd.data[4] << 8, std::lround((0.5 + 3.92) * 8192)) << "bytes 4-5";
    EXPECT_NEAR(*decodeVdc2(vd)->yawRateRadS, 0.5, 1.0 / 8192);
    EXPECT_NEAR(*decodeVdc2(*encode(Vdc2{-3.9}, 0x0B))->yawRateRadS, -3.9, 1.0 / 8192);
    EXPECT_FALSE(decodeVdc2(*encode(Vdc2{}, 0x0B))->yawRateRadS.has_value());
    EXPECT_FALSE(encode(Vdc2{5.0}, 0x0B).ok()) << "beyond the signal's range";
    const hal::CanFrame sp = *encode(SpeedOverGround{7, 1.23}, 0x23);
    EXPECT_EQ(parseJ1939Id(sp.id).pgn, kPgnSpeed);
    EXPECT_EQ(sp.data[0], 7) << "SID";
    EXPECT_EQ(sp.data[3] | sp.data[4] << 8, 123) << "bytes 4-5, 0.01 m/s";
    EXPECT_EQ(sp.data[1] & sp.data[2], 0xFF) << "water-referenced speed not available";
    EXPECT_NEAR(*decodeSpeedOverGround(sp)->groundSpeedMps, 1.23, 1e-9);
    const hal::CanFrame rt = *encode(RateOfTurn{8, -0.25}, 0x23);
    EXPECT_EQ(parseJ1939Id(rt.id).pgn, kPgnRateOfTurn);
    const std::int32_t raw = static_cast<std::int32_t>(
        static_cast<std::uint32_t>(rt.data[1]) | static_cast<std::uint32_t>(rt.data[2]) << 8 |
        static_cast<std::uint32_t>(rt.data[3]) << 16 |
        static_cast<std::uint32_t>(rt.data[4]) << 24);
    EXPECT_EQ(raw, -8'000'000) << "bytes 2-5 signed, 3.125e-8 rad/s";
    EXPECT_NEAR(*decodeRateOfTurn(rt)->rateRadS, -0.25, 1e-9);
    EXPECT_EQ(decodeRateOfTurn(rt)->sid, 8);
    EXPECT_FALSE(decodeCcvs1(rt).ok()) << "another PGN";
}

TEST(Codec, HeartbeatAndDiagnosticsRoundTrip) {
    Heartbeat h;
    h.counter = 4;
    h.state = DaemonState::kPaused;
    h.uptimeS = 86400 * 3 + 5;
    h.camera = CameraState::kStalled;
    h.frameRateHz = 9.8;
    h.deadlineMisses = 3;
    h.busState = hal::CanBusState::kErrorPassive;
    h.fault = DaemonFault::kCanLogWrite;
    const Result<Heartbeat> d = decodeHeartbeat(*encode(h, kConfig));
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->state, DaemonState::kPaused);
    EXPECT_EQ(d->uptimeS, 86400 * 3 + 5);
    EXPECT_EQ(d->camera, CameraState::kStalled);
    EXPECT_NEAR(*d->frameRateHz, 9.8, 1e-9);
    EXPECT_EQ(d->deadlineMisses, 3);
    EXPECT_EQ(d->busState, hal::CanBusState::kErrorPassive);
    EXPECT_EQ(d->fault, DaemonFault::kCanLogWrite) << "expected Fault 2 (CAN log write failed)";
    h.uptimeS = 5'000'000;
    EXPECT_EQ(decodeHeartbeat(*encode(h, kConfig))->uptimeS, 1048573) << "uptime saturates";
    const Result<Heartbeat> n = decodeHeartbeat(*encode(Heartbeat{}, kConfig));
    ASSERT_TRUE(n.ok());
    EXPECT_FALSE(n->state || n->uptimeS || n->camera || n->frameRateHz || n->deadlineMisses ||
                 n->busState || n->fault);

    CanDiagnostics c{7, 96, 255, 70000, 2, 5, 40};
    const Result<CanDiagnostics> dc = decodeCanDiagnostics(*encode(c, kConfig));
    ASSERT_TRUE(dc.ok());
    EXPECT_EQ(dc->txErrorCounter, 96);
    EXPECT_EQ(dc->rxErrorCounter, 250) << "saturates at 250";
    EXPECT_EQ(dc->txDropped, 64255) << "saturates at 64255";
    EXPECT_EQ(dc->busOffCount, 2);
    EXPECT_EQ(dc->errorPassiveCount, 5);
    EXPECT_EQ(dc->linkDownCount, 13) << "LinkDownCount (4 bits) saturates at 13";
    const Result<CanDiagnostics> dn = decodeCanDiagnostics(*encode(CanDiagnostics{}, kConfig));
    ASSERT_TRUE(dn.ok());
    EXPECT_FALSE(dn->linkDownCount.has_value()) << "0xF is not available";
}

TEST(Codec, DecodeAnyNamesEverySignal) {
    const Result<DecodedMessage> m = decodeAny(*encode(SitePosition{1, 10.0, {}}, kConfig));
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->spec->name, "SitePosition");
    EXPECT_TRUE(m->crcValid);
    ASSERT_EQ(m->signals.size(), 4u);
    EXPECT_EQ(m->signals[1].spec->name, "XEast");
    EXPECT_NEAR(*m->signals[1].value, 10.0, 1e-9);
    EXPECT_FALSE(m->signals[2].value.has_value());
    EXPECT_EQ(m->signals[2].raw, 0xFFFFFFu);
    hal::CanFrame other = hal::CanFrame::extendedData(0x18FEE000, std::array<std::uint8_t, 8>{});
    EXPECT_EQ(decodeAny(other).error().code, ErrorCode::kNotFound) << "not a camploc PGN";
}

TEST(BusLoad, FrameBitsAndDefaultLoad) {
    const FrameBits ext = classicFrameBits(true, 8);
    EXPECT_EQ(ext.nominal, 131) << "extended 8-byte frame without stuffing";
    EXPECT_EQ(ext.worstCase, 160) << "with the worst case of 29 stuff bits";
    const FrameBits std8 = classicFrameBits(false, 8);
    EXPECT_EQ(std8.nominal, 111);
    EXPECT_EQ(std8.worstCase, 135) << "the textbook worst case of a standard 8-byte frame";
    const BusLoad at250 = defaultBusLoad(250'000);
    EXPECT_DOUBLE_EQ(at250.framesPerSecond, 83.0)
        << "8 messages at 10 Hz (5 pose, the tracker's, 2 guidance), 3 at 1 Hz";
    EXPECT_NEAR(at250.worstCaseShare, 83.0 * 160 / 250'000, 1e-12);
    EXPECT_NEAR(defaultBusLoad(500'000).nominalShare, 83.0 * 131 / 500'000, 1e-12);
}

class Commands : public ::testing::Test {
protected:
    void SetUp() override {
        sink_ = std::make_shared<MemoryLogSink>();
        previous_ = setLogSink(sink_);
    }
    void TearDown() override { setLogSink(previous_); }

    static hal::CanFrame command(std::uint8_t counter, CommandCode code,
                                 std::optional<std::uint16_t> arg = std::nullopt) {
        return *encode(Command{counter, static_cast<std::uint8_t>(code), arg}, kConfig);
    }
    static CommandAck ackOf(const CommandOutcome& o) {
        const Result<CommandAck> a = decodeCommandAck(o.ackFrame);
        EXPECT_TRUE(a.ok()) << "the acknowledgement must decode";
        return a.ok() ? *a : CommandAck{};
    }

    std::shared_ptr<MemoryLogSink> sink_;
    std::shared_ptr<LogSink> previous_;
};

TEST_F(Commands, AcceptsAndAcknowledgesEachCommand) {
    CommandReceiver rx(kConfig);
    const std::array codes = {CommandCode::kResetBelief, CommandCode::kSetPriorPlace,
                              CommandCode::kPause, CommandCode::kResume,
                              CommandCode::kSelectSiteMap};
    std::uint8_t counter = 5;
    for (CommandCode code : codes) {
        const bool needsArg =
            code == CommandCode::kSetPriorPlace || code == CommandCode::kSelectSiteMap;
        const std::optional<CommandOutcome> o = rx.handle(
            command(counter, code, needsArg ? std::optional<std::uint16_t>(7) : std::nullopt));
        ASSERT_TRUE(o.has_value());
        EXPECT_EQ(o->result, AckResult::kAccepted) << toString(code) << ": " << o->reason;
        ASSERT_TRUE(o->command.has_value());
        EXPECT_EQ(o->command->code, static_cast<std::uint8_t>(code));
        const CommandAck ack = ackOf(*o);
        EXPECT_EQ(ack.result, AckResult::kAccepted);
        EXPECT_EQ(ack.commandCode, static_cast<std::uint8_t>(code));
        EXPECT_EQ(ack.commandCounter, counter);
        EXPECT_EQ(parseJ1939Id(o->ackFrame.id).pgn, kPgnCommandAck);
        counter = static_cast<std::uint8_t>((counter + 1) & 0x0F);
    }
    EXPECT_EQ(rx.stats().accepted, 5u);
    EXPECT_EQ(rx.stats().rejected(), 0u);
}

TEST_F(Commands, RejectsBadCrcCounterCodeLengthAndArgument) {
    CommandReceiver rx(kConfig);
    ASSERT_EQ(rx.handle(command(0, CommandCode::kPause))->result, AckResult::kAccepted);

    hal::CanFrame badCrc = command(1, CommandCode::kResume);
    badCrc.data[7] ^= 0x5A;
    std::optional<CommandOutcome> o = rx.handle(badCrc);
    ASSERT_TRUE(o.has_value());
    EXPECT_EQ(o->result, AckResult::kBadCrc);
    EXPECT_FALSE(o->command.has_value()) << "never acted on";
    EXPECT_EQ(ackOf(*o).result, AckResult::kBadCrc);

    o = rx.handle(command(0, CommandCode::kResume));  // repeat of counter 0
    EXPECT_EQ(o->result, AckResult::kBadCounter) << "a replayed counter is rejected";
    EXPECT_FALSE(o->command.has_value());
    o = rx.handle(command(1, CommandCode::kResume));  // back in step after the reference moved
    EXPECT_EQ(o->result, AckResult::kAccepted) << o->reason;
    o = rx.handle(command(5, CommandCode::kResume));  // jump
    EXPECT_EQ(o->result, AckResult::kBadCounter);

    hal::CanFrame unknown = *encode(Command{6, 99, std::nullopt}, kConfig);
    o = rx.handle(unknown);
    EXPECT_EQ(o->result, AckResult::kUnknownCommand);
    EXPECT_FALSE(o->command.has_value());

    hal::CanFrame shortFrame = command(7, CommandCode::kPause);
    shortFrame.length = 6;
    o = rx.handle(shortFrame);
    EXPECT_EQ(o->result, AckResult::kWrongLength);

    o = rx.handle(command(7, CommandCode::kSetPriorPlace, 251));
    EXPECT_EQ(o->result, AckResult::kInvalidArgument) << "place id 251";
    o = rx.handle(command(8, CommandCode::kSetPriorPlace));
    EXPECT_EQ(o->result, AckResult::kInvalidArgument) << "missing place id";

    EXPECT_EQ(rx.stats().accepted, 2u);
    EXPECT_EQ(rx.stats().badCrc, 1u);
    EXPECT_EQ(rx.stats().badCounter, 2u);
    EXPECT_EQ(rx.stats().unknownCommand, 1u);
    EXPECT_EQ(rx.stats().wrongLength, 1u);
    EXPECT_EQ(rx.stats().invalidArgument, 2u);
    EXPECT_EQ(ackOf(*o).rejectedTotal, 7) << "the ack carries the rejection total";

    std::size_t warnings = 0;
    for (const MemoryLogSink::Entry& e : sink_->entries()) {
        warnings += e.level == LogLevel::kWarning && e.category == "can.commands" ? 1 : 0;
    }
    EXPECT_EQ(warnings, 7u) << "every rejection is logged";
}

TEST_F(Commands, IgnoresTrafficNotAddressedToUs) {
    CommandReceiver rx(kConfig);
    ProtocolConfig other = kConfig;
    other.sourceAddress = 0x81;  // addressed to someone else
    EXPECT_FALSE(rx.handle(*encode(Command{0, 3, std::nullopt}, other)).has_value());
    other = kConfig;
    other.controllerAddress = 0x30;  // from an unexpected node
    EXPECT_FALSE(rx.handle(*encode(Command{0, 3, std::nullopt}, other)).has_value());
    EXPECT_FALSE(rx.handle(*encode(SitePosition{}, kConfig)).has_value());
    EXPECT_EQ(rx.stats().accepted + rx.stats().rejected(), 0u);
}

TEST(ProtocolConfig, ParsesAndValidates) {
    const ProtocolConfig c = parseProtocolConfig(loadYamlString(
        "source_address: 144\ncontroller_address: 39\npriority_pose: 1\n", "p.yaml"));
    EXPECT_EQ(c.sourceAddress, 144);
    EXPECT_EQ(c.controllerAddress, 39);
    EXPECT_EQ(c.priorityPose, 1);
    EXPECT_THROW(parseProtocolConfig(loadYamlString("source_address: 254\n", "p.yaml")),
                 ConfigError);
    EXPECT_THROW(parseProtocolConfig(loadYamlString("sourceaddress: 1\n", "p.yaml")), ConfigError);
}

}  // namespace
}  // namespace camploc::can
