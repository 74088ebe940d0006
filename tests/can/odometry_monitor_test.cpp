// The odometry monitor: the drive system's messages of the configured
// protocol and source become readings for the tracker; stale, out-of-range
// and stuck values are refused, counted and told apart.
#include <gtest/gtest.h>

#include <camploc/can/odometry_monitor.h>

namespace camploc::can {
namespace {

constexpr MonotonicNs kMs = kNsPerMillisecond;
constexpr MonotonicNs kSampleNs = 20 * kMs;  // 50 Hz

hal::CanFrame at(hal::CanFrame f, MonotonicNs t) {
    f.timestampNs = t;
    return f;
}

OdometryConfig j1939() {
    OdometryConfig c;
    c.protocol = OdometryProtocol::kJ1939;
    c.sourceAddress = 0x0B;
    return c;
}

// CCVS1 then VDC2 every 20 ms: each VDC2 gives a reading with the speed
// that came just before it; another source, another PGN, or the other
// protocol's messages give nothing.
TEST(OdometryMonitor, PairsSpeedWithYawRateFromTheConfiguredSourceOnly) {
    OdometryMonitor m(j1939());
    EXPECT_EQ(m.state(0), OdometryState::kStale) << "no message yet";
    std::vector<OdometryReading> got;
    for (int i = 0; i < 10; ++i) {
        const MonotonicNs t = kNsPerSecond + i * kSampleNs;
        const double yaw = 0.1 + 0.001 * i;  // a real sensor's value moves
        const bool alone = m.receive(at(*encode(Ccvs1{1.0 + 0.01 * i}, 0x0B), t), t).has_value();
        EXPECT_EQ(alone, i == 0)
            << "a speed is a reading of its own before any yaw rate came, and waits for its "
               "yaw rate once they come (sample "
            << i << ")";
        if (auto r = m.receive(at(*encode(Vdc2{yaw}, 0x0B), t + kMs), t + kMs)) {
            got.push_back(*r);
        }
        EXPECT_FALSE(m.receive(at(*encode(Vdc2{0.9}, 0x0C), t + 2 * kMs), t + 2 * kMs))
            << "another source address";
        EXPECT_FALSE(m.receive(at(*encode(RateOfTurn{0, 0.9}, 0x0B), t), t)) << "NMEA 2000";
    }
    ASSERT_EQ(got.size(), 10u);
    EXPECT_EQ(got[3].tNs, kNsPerSecond + 3 * kSampleNs + kMs) << "the yaw rate's time stamp";
    EXPECT_NEAR(*got[3].speedMps, 1.03, 1.0 / 256 / 3.6);
    EXPECT_NEAR(*got[3].yawRateRadS, 0.103, 1.0 / 8192);
    EXPECT_EQ(m.state(kNsPerSecond + 10 * kSampleNs), OdometryState::kOk);
    EXPECT_EQ(m.counts().messages, 20u) << "the configured source's odometry messages";
}

// NMEA 2000 turns clockwise positive: the reading is counter-clockwise.
// invert_yaw_rate flips a sender that does otherwise.
TEST(OdometryMonitor, NmeaRateOfTurnIsClockwiseAndInvertFlipsIt) {
    OdometryConfig c;
    c.protocol = OdometryProtocol::kNmea2000;
    OdometryMonitor m(c);
    m.receive(at(*encode(SpeedOverGround{1, 2.0}, 0x23), kNsPerSecond), kNsPerSecond);
    const std::optional<OdometryReading> r =
        m.receive(at(*encode(RateOfTurn{1, 0.2}, 0x23), kNsPerSecond + kMs), kNsPerSecond);
    ASSERT_TRUE(r.has_value()) << "any source when none is configured";
    EXPECT_NEAR(*r->yawRateRadS, -0.2, 1e-6) << "to starboard is clockwise: negative";
    EXPECT_NEAR(*r->speedMps, 2.0, 1e-9);
    c.invertYawRate = true;
    OdometryMonitor inv(c);
    EXPECT_NEAR(*inv.receive(at(*encode(RateOfTurn{1, 0.2}, 0x23), kNsPerSecond), 0)->yawRateRadS,
                0.2, 1e-6);
}

// A dropout, a frozen yaw rate and a wild speed: each is told apart within
// the configured time, its values refused (the reading carries the other
// signal only), counted, and the state recovers with good values.
TEST(OdometryMonitor, StaleStuckAndOutOfRangeAreDetectedRefusedAndRecover) {
    OdometryMonitor m(j1939());
    MonotonicNs t = kNsPerSecond;
    auto sample = [&](std::optional<double> speed, std::optional<double> yaw) {
        std::optional<OdometryReading> r;
        if (speed) {
            r = m.receive(at(*encode(Ccvs1{*speed}, 0x0B), t), t);
        }
        if (yaw) {
            r = m.receive(at(*encode(Vdc2{*yaw}, 0x0B), t + kMs), t + kMs);
        }
        t += kSampleNs;
        return r;
    };
    for (int i = 0; i < 50; ++i) {
        sample(1.0 + 0.001 * i, 0.01 * (i % 7));
    }
    EXPECT_EQ(m.state(t), OdometryState::kOk);
    // 2 s dropout of both: stale after 0.2 s, and counted once.
    t += 2 * kNsPerSecond;
    EXPECT_EQ(m.speedState(t), OdometryState::kStale);
    EXPECT_EQ(m.yawRateState(t), OdometryState::kStale);
    for (int i = 0; i < 5; ++i) {
        sample(1.0 + 0.001 * i, 0.01 * (i % 7));
    }
    EXPECT_EQ(m.state(t), OdometryState::kOk) << "back with the messages";
    EXPECT_EQ(m.counts().staleSpells, 2u) << "one spell of each signal";
    // The yaw rate frozen at 0.123 rad/s: stuck after 0.4 s (stuck_after_s).
    int firstRefused = -1;
    for (int i = 0; i < 75; ++i) {
        const std::optional<OdometryReading> r = sample(1.0 + 0.001 * i, 0.123);
        if (firstRefused < 0 && r && !r->yawRateRadS) {
            firstRefused = i;
        }
        ASSERT_TRUE(r.has_value());
        EXPECT_TRUE(r->speedMps.has_value()) << "the speed still goes in, sample " << i;
    }
    EXPECT_EQ(firstRefused, 20) << "refused from 0.4 s of one raw value (20 samples at 50 Hz)";
    EXPECT_EQ(m.yawRateState(t), OdometryState::kStuck);
    EXPECT_EQ(m.speedState(t), OdometryState::kOk);
    EXPECT_EQ(m.state(t), OdometryState::kStuck) << "the worse of the two";
    EXPECT_EQ(m.counts().stuck, 55u);
    sample(1.0, 0.2);
    EXPECT_EQ(m.state(t), OdometryState::kOk) << "a moving value again";
    // A wheel standing still reads 0 for as long as it stands: not stuck.
    for (int i = 0; i < 100; ++i) {
        sample(0.0, 0.001 * (i % 3));
    }
    EXPECT_EQ(m.speedState(t), OdometryState::kOk) << "0 m/s held for 2 s is a standing rover";
    // 60 m/s (beyond max_speed_mps 10): out of range at once, refused.
    const std::optional<OdometryReading> wild = sample(60.0, 0.05);
    ASSERT_TRUE(wild.has_value());
    EXPECT_FALSE(wild->speedMps.has_value()) << "a wild speed never reaches the tracker";
    EXPECT_TRUE(wild->yawRateRadS.has_value());
    EXPECT_EQ(m.speedState(t), OdometryState::kOutOfRange);
    EXPECT_EQ(m.counts().outOfRange, 1u);
    sample(1.0, 0.06);
    EXPECT_EQ(m.state(t), OdometryState::kOk);
    // A raw value in J1939's error range (0xFE00: "error") is no value.
    hal::CanFrame error = *encode(Ccvs1{1.0}, 0x0B);
    error.data[1] = 0x00;
    error.data[2] = 0xFE;
    m.receive(at(error, t), t);
    EXPECT_EQ(m.speedState(t), OdometryState::kOutOfRange);
    EXPECT_EQ(m.counts().outOfRange, 2u);
}

// Only the speed is coming (no yaw-rate sender): each speed message is a
// reading of its own once the yaw rate is stale.
TEST(OdometryMonitor, SpeedAloneGivesReadingsWhenTheYawRateIsStale) {
    OdometryMonitor m(j1939());
    int readings = 0;
    for (int i = 0; i < 20; ++i) {
        const MonotonicNs t = kNsPerSecond + i * kSampleNs;
        if (auto r = m.receive(at(*encode(Ccvs1{1.0 + 0.001 * i}, 0x0B), t), t)) {
            ++readings;
            EXPECT_FALSE(r->yawRateRadS.has_value());
        }
    }
    EXPECT_EQ(readings, 20);
    EXPECT_EQ(m.yawRateState(kNsPerSecond + 20 * kSampleNs), OdometryState::kStale);
    OdometryMonitor none;
    EXPECT_FALSE(none.receive(*encode(Ccvs1{1.0}, 0x0B), 0)) << "not configured: nothing read";
    EXPECT_EQ(none.state(0), OdometryState::kNotConfigured);
}

}  // namespace
}  // namespace camploc::can
