// The drive system's odometry as the tracker takes it: wheel speed and yaw
// rate from J1939 (CCVS1, VDC2) or NMEA 2000 (128259 Speed, 127251 Rate of
// Turn) frames of the configured source, each value checked before it is
// used. A value is refused when it is out of range (beyond the configured
// bounds, or the message's error range) or stuck (the same raw value for
// longer than a real sensor holds one; a wheel standing still may); a signal
// is stale when no message came for a while. Refusals are counted, and the
// state of each signal is what TrackerStatus reports.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include <camploc/can/can_protocol.h>
#include <camploc/core/time.h>
#include <camploc/hal/can_bus.h>

namespace camploc::can {

enum class OdometryProtocol : std::uint8_t { kNone, kJ1939, kNmea2000 };

struct OdometryConfig {
    OdometryProtocol protocol = OdometryProtocol::kNone;
    /// Source address of the drive system's messages; nullopt: any.
    std::optional<std::uint8_t> sourceAddress;
    /// The yaw rate's sign as the sender has it: J1939 VDC2 is
    /// counter-clockwise positive, NMEA 2000 127251 clockwise positive;
    /// true flips it (a sender that does otherwise).
    bool invertYawRate = false;
    double staleAfterS = 0.2;     ///< no message for this long: stale
    double maxSpeedMps = 10.0;    ///< faster is out of range
    double maxYawRateRadS = 2.0;  ///< faster is out of range
    double stuckAfterS = 0.4;     ///< the same raw value for this long: stuck
};

struct OdometryCounts {
    std::uint64_t messages = 0;     ///< odometry messages of the configured source
    std::uint64_t outOfRange = 0;   ///< values refused as out of range
    std::uint64_t stuck = 0;        ///< values refused as stuck
    std::uint64_t staleSpells = 0;  ///< times a signal went stale
};

/// One sample for the tracker: either value may be missing (refused, or stale).
struct OdometryReading {
    MonotonicNs tNs = 0;
    std::optional<double> speedMps;
    std::optional<double> yawRateRadS;  ///< counter-clockwise positive
};

class OdometryMonitor {
public:
    explicit OdometryMonitor(OdometryConfig config = {}) : c_(config) {}

    /// A received frame; the reading it gives (a yaw-rate message with the
    /// latest fresh speed, or a speed message while the yaw rate is stale),
    /// or nullopt when it is not odometry of the configured source or gives
    /// nothing usable. Frames without a time stamp take `nowNs`.
    std::optional<OdometryReading> receive(const hal::CanFrame& frame, MonotonicNs nowNs);
    OdometryState speedState(MonotonicNs nowNs);
    OdometryState yawRateState(MonotonicNs nowNs);
    /// The worse of the two (the higher value).
    OdometryState state(MonotonicNs nowNs);
    const OdometryCounts& counts() const { return counts_; }
    bool configured() const { return c_.protocol != OdometryProtocol::kNone; }

private:
    struct Signal {
        std::optional<MonotonicNs> lastNs;  ///< last message
        std::optional<double> value;        ///< last accepted value, at lastNs
        bool refusedOutOfRange = false, refusedStuck = false;
        std::uint64_t raw = 0;
        MonotonicNs rawSinceNs = 0;  ///< the raw value has been the same since
        bool stale = true;
    };
    /// Checks one value; true when it may be used.
    bool accept(Signal& s, std::optional<double> value, std::uint64_t raw, double maxAbs,
                bool zeroMayStay, MonotonicNs tNs);
    OdometryState stateOf(Signal& s, MonotonicNs nowNs);

    OdometryConfig c_;
    Signal speed_, yaw_;
    OdometryCounts counts_;
};

}  // namespace camploc::can
