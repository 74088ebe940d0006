// The camploc CAN protocol's codec: message tables and pure encode/decode
// functions (no I/O) used by the daemon and the tools. Beside it in
// camploc::can: the protocol settings' YAML (can_protocol_config.h), bus-load
// arithmetic (bus_load.h), goal tags (goal_tags.h) and the command receiver
// (command_receiver.h). docs/can-protocol.md is the table of every
// message and signal; config/camploc.dbc describes them for DBC tools, and a
// ctest test decodes this codec's output with an independent DBC decoder.
//
// Identifiers are 29-bit J1939 / NMEA 2000: priority (3 bits), reserved and
// data page, PDU format, PDU specific (destination address when PF < 240),
// source address. All payloads are 8 bytes, little-endian (Intel) bit order.
//
// Standard messages, for off-the-shelf tools:
//   NMEA 2000 PGN 129025 Position Rapid Update, PGN 127250 Vessel Heading,
//   J1939 PGN 65267 Vehicle Position.
// Proprietary messages (J1939 Proprietary B, PGN 0xFF50..0xFF55, broadcast),
// each with a 4-bit rolling counter (bits 0-3) and a CRC-8 (bits 56-63):
//   SitePosition, SiteHeading, LocalizationStatus, Heartbeat, CanDiagnostics,
//   CommandAck. Commands from the vehicle controller use J1939 Proprietary A
//   (PGN 0xEF00, addressed to camploc) with the same counter and CRC.
// The pose tracker's state: PGN 0xFF56 TrackerStatus. Guidance
// (return-to-camp routes): PGN 0xFF58 GuidanceStatus and 0xFF59
// GuidanceWaypoint. Both with the same counter and CRC; 0xFF57 and
// 0xFF5A..0xFF5F are free for later messages.
//
// Unknown fields are sent as the J1939 "not available" value (all ones; the
// largest positive value for the NMEA 2000 signed fields); decoders return
// them as an empty std::optional, never as a number.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/hal/can_bus.h>

namespace camploc::can {

// --- identifiers ---

inline constexpr std::uint32_t kPgnPositionRapid = 129025;   ///< NMEA 2000 0x1F801
inline constexpr std::uint32_t kPgnVesselHeading = 127250;   ///< NMEA 2000 0x1F112
inline constexpr std::uint32_t kPgnVehiclePosition = 65267;  ///< J1939 0xFEF3
inline constexpr std::uint32_t kPgnSitePosition = 0xFF50;
inline constexpr std::uint32_t kPgnSiteHeading = 0xFF51;
inline constexpr std::uint32_t kPgnLocalizationStatus = 0xFF52;
inline constexpr std::uint32_t kPgnHeartbeat = 0xFF53;
inline constexpr std::uint32_t kPgnCanDiagnostics = 0xFF54;
inline constexpr std::uint32_t kPgnCommandAck = 0xFF55;
inline constexpr std::uint32_t kPgnTrackerStatus = 0xFF56;
inline constexpr std::uint32_t kPgnGuidanceStatus = 0xFF58;
inline constexpr std::uint32_t kPgnGuidanceWaypoint = 0xFF59;
inline constexpr std::uint32_t kPgnCommand = 0xEF00;  ///< Proprietary A, to camploc
// Received from the drive system: its odometry (which of them, from which
// source address, is the daemon's `odometry:` configuration).
inline constexpr std::uint32_t kPgnCcvs1 = 65265;        ///< J1939 0xFEF1 wheel-based speed
inline constexpr std::uint32_t kPgnVdc2 = 61449;         ///< J1939 0xF009 yaw rate
inline constexpr std::uint32_t kPgnSpeed = 128259;       ///< NMEA 2000 0x1F503 speed
inline constexpr std::uint32_t kPgnRateOfTurn = 127251;  ///< NMEA 2000 0x1F113 rate of turn

struct J1939Id {
    std::uint8_t priority = 6;        ///< 0 (highest) .. 7
    std::uint32_t pgn = 0;            ///< 18 bits; PDU1 PGNs have PS = 0
    std::uint8_t destination = 0xFF;  ///< PDU1 only (PF < 240); 0xFF = global
    std::uint8_t source = 0;
};

/// The 29-bit identifier. PDU1 PGNs (PF < 240) carry `destination` in PS.
std::uint32_t makeJ1939Id(const J1939Id& id);
J1939Id parseJ1939Id(std::uint32_t id29);

/// Addresses and priorities; configurable (see parseProtocolConfig).
struct ProtocolConfig {
    std::uint8_t sourceAddress = 0x80;      ///< camploc's J1939 source address
    std::uint8_t controllerAddress = 0x27;  ///< commands accepted only from here; 0xFF: any
    std::uint8_t priorityPose = 2;          ///< 129025, 127250
    std::uint8_t prioritySafety = 3;        ///< SitePosition, SiteHeading, LocalizationStatus, ack
    std::uint8_t priorityHealth = 6;        ///< Heartbeat, CanDiagnostics, 65267
};

// --- integrity ---

/// CRC-8/SAE-J1850 (polynomial 0x1D, initial 0xFF, final XOR 0xFF, no
/// reflection; check value 0x4B for "123456789").
std::uint8_t crc8SaeJ1850(std::span<const std::uint8_t> bytes, std::uint8_t initial = 0xFF);
/// The CRC of a protected message: over the PGN (3 bytes, little-endian, so a
/// frame of one message can never pass as another) then payload bytes 0..6.
std::uint8_t messageCrc(std::uint32_t pgn, std::span<const std::uint8_t> payload);

/// A 4-bit rolling counter, 0..15 then 0 again; one per message type.
class RollingCounter {
public:
    std::uint8_t next() {
        const std::uint8_t v = value_;
        value_ = static_cast<std::uint8_t>((value_ + 1) & 0x0F);
        return v;
    }

private:
    std::uint8_t value_ = 0;
};

// --- signal layout (shared by the codec, the tools and the DBC test) ---

struct SignalSpec {
    std::string_view name;  ///< as in config/camploc.dbc
    int startBit;           ///< little-endian (Intel) start bit, DBC convention
    int length;             ///< bits
    double factor;
    double offset;
    bool isSigned;
    std::string_view unit;
    /// Whether the signal has a "not available" value (counters and CRCs do not).
    bool hasNotAvailable = true;

    /// The "not available" raw value: all ones, or the largest positive
    /// value for signed signals.
    std::uint64_t notAvailableRaw() const;
    /// Largest raw value that carries data (J1939: 0xFA, 0xFAFF, 0xFAFFFF,
    /// 0xFAFFFFFF for whole bytes; all ones minus 2 otherwise).
    std::int64_t maxValidRaw() const;
    std::int64_t minValidRaw() const;
};

struct MessageSpec {
    std::string_view name;  ///< as in config/camploc.dbc
    std::uint32_t pgn;
    bool protectedByCrc;   ///< Counter in bits 0-3, CRC in bits 56-63
    double defaultRateHz;  ///< 0: on event
    std::span<const SignalSpec> signals;
};

/// Every message of the protocol, in document order.
std::span<const MessageSpec> allMessages();
const MessageSpec* findMessage(std::uint32_t pgn);

/// A decoded signal: the physical value, or nullopt for "not available".
struct DecodedSignal {
    const SignalSpec* spec = nullptr;
    std::uint64_t raw = 0;
    std::optional<double> value;
};

struct DecodedMessage {
    const MessageSpec* spec = nullptr;
    J1939Id id;
    std::vector<DecodedSignal> signals;
    bool crcValid = true;  ///< always true for messages without CRC
};

/// Decodes any frame of the protocol by its PGN (from any source address).
/// kNotFound for frames that are not ours, kCorrupt for a wrong length.
/// A bad CRC is reported in crcValid, not as an error, so tools can show it.
Result<DecodedMessage> decodeAny(const hal::CanFrame& frame);

// --- typed messages ---

enum class LocalizationMode : std::uint8_t {
    kInitializing = 0,
    kLocalizing = 1,       ///< searching: global localization in progress
    kTracking = 2,         ///< place and metric pose known
    kTopologicalOnly = 3,  ///< place known, no metric pose
    kLost = 4,
    kDegraded = 5,       ///< running with a fault (camera, deadlines)
    kDeadReckoning = 6,  ///< metric pose predicted by the tracker, no fix this frame
};
std::string_view toString(LocalizationMode mode);

/// Where a published site position comes from (LocalizationStatus
/// PoseSource): a continuous pose from verified reference views (resected
/// or from their bearings; metric, its sigma about a metre or less), or a
/// cell answer (the best cell of the place's geometric model or its centre:
/// "somewhere here", its sigma the cell's or the place's extent).
enum class PoseSource : std::uint8_t {
    kContinuous = 0,
    kCell = 1,
};

/// The pose tracker's state on this tick (TrackerStatus TrackState).
enum class TrackState : std::uint8_t {
    kOff = 0,            ///< the tracker is turned off (localizer.tracker)
    kNoTrack = 1,        ///< no track: before the first fixes, or after one ended
    kTracking = 2,       ///< the published pose rests on a fix of this tick's frame
    kDeadReckoning = 3,  ///< the published pose is predicted from earlier fixes
    /// Stage 1 keeps naming a place away from the track and stage 2 is
    /// looking there: the track may be lost (a kidnapping), and the pose
    /// goes out with its sigma widened to reach that place.
    kRelocalizing = 4,
};
std::string_view toString(TrackState state);

/// Why the last track ended (TrackerStatus LastTrackEnd).
enum class TrackEnd : std::uint8_t {
    kNone = 0,             ///< none since the daemon started, or since its map was loaded
    kSigmaBound = 1,       ///< its position sigma passed localizer.tracker_max_sigma_m
    kStage1Elsewhere = 2,  ///< stage 1 kept naming a place away from it (a kidnapping)
    kGateRestart = 3,      ///< fixes beyond the gate, several in a row: restarted at the last
    kReset = 4,            ///< a ResetBelief command
};
std::string_view toString(TrackEnd end);

/// The drive system's odometry as the daemon checks it (TrackerStatus
/// OdometryState; OdometryMonitor): the state of one signal, or the worse
/// of the two.
enum class OdometryState : std::uint8_t {
    kNotConfigured = 0,  ///< no `odometry:` section: camera only
    kOk = 1,
    kStale = 2,       ///< no message within odometry.stale_after_s (or none yet)
    kOutOfRange = 3,  ///< the last value was out of range
    kStuck = 4,       ///< the last values were one raw value for odometry.stuck_after_s
};
std::string_view toString(OdometryState state);
/// The worse of two states: the higher value (not configured is the best).
constexpr OdometryState worse(OdometryState a, OdometryState b) {
    return static_cast<std::uint8_t>(a) >= static_cast<std::uint8_t>(b) ? a : b;
}

enum class DaemonState : std::uint8_t {
    kStarting = 0,
    kRunning = 1,
    kPaused = 2,
    kDegraded = 3,
    kStopping = 4
};
/// Why the daemon is degraded, beside the camera (Heartbeat Fault): the most
/// urgent one when several hold.
enum class DaemonFault : std::uint8_t {
    kNone = 0,
    kReloadFailed = 1,  ///< the last SIGHUP reload failed; the old map runs
    kCanLogWrite = 2,   ///< the CAN log cannot be written (disk full, I/O error)
};
std::string_view toString(DaemonFault fault);

std::string_view toString(DaemonState state);

enum class CameraState : std::uint8_t {
    kOk = 0,
    kStarting = 1,
    kStalled = 2,
    kError = 3,
    kAbsent = 4
};
std::string_view toString(CameraState state);

enum class HeadingReference : std::uint8_t { kTrue = 0, kMagnetic = 1 };

/// NMEA 2000 PGN 129025: latitude and longitude, int32 at 1e-7 degree.
struct PositionRapid {
    std::optional<double> latitudeDeg;
    std::optional<double> longitudeDeg;
};

/// NMEA 2000 PGN 127250: heading uint16 at 1e-4 rad in [0, 2 pi).
struct VesselHeading {
    std::optional<std::uint8_t> sid;  ///< ties messages of one fix; 0..250
    std::optional<double> headingRad;
    std::optional<double> deviationRad;
    std::optional<double> variationRad;
    std::optional<HeadingReference> reference;
};

/// J1939 PGN 65267: latitude and longitude, uint32 at 1e-7 degree, offset -210.
struct VehiclePosition {
    std::optional<double> latitudeDeg;
    std::optional<double> longitudeDeg;
};

/// Pose in the site frame at 1 mm, range [-8000, 8449.535] m.
struct SitePosition {
    std::uint8_t counter = 0;
    std::optional<double> xEastM;
    std::optional<double> yNorthM;
};

struct SiteHeading {
    std::uint8_t counter = 0;
    /// Site-frame yaw (CCW from the site's +x), sent in [0, 2 pi) at 1e-4 rad.
    std::optional<double> yawRad;
    std::optional<double> positionSigmaM;   ///< 1 mm, saturates at 64.255 m
    std::optional<double> headingSigmaRad;  ///< 1e-4 rad, saturates at 6.4255 rad
};

struct LocalizationStatus {
    std::uint8_t counter = 0;
    std::optional<LocalizationMode> mode;
    std::optional<int> placeId;        ///< 0..250
    std::optional<double> confidence;  ///< [0, 1], sent at 0.4 % steps
    /// In, or next to, a place tagged "restricted".
    std::optional<bool> nearRestricted;
    std::optional<double> estimateAgeS;    ///< capture to send; 1 ms, saturates at 64.255 s
    std::optional<int> inlierCount;        ///< saturates at 250
    std::optional<PoseSource> poseSource;  ///< of SitePosition; not available without one
};

struct TrackerStatus {
    std::uint8_t counter = 0;
    std::optional<TrackState> state;
    /// Capture of the track's last fix to send: how long the pose has been
    /// dead reckoned. 1 ms, saturates at 64.255 s; not available without a track.
    std::optional<double> fixAgeS;
    std::optional<TrackEnd> lastEnd;
    /// Fixes the tracker's gate rejected in this track; saturates at 250, not
    /// available without a track.
    std::optional<int> rejectedFixes;
    /// The drive system's odometry: the worse of its two signals.
    std::optional<OdometryState> odometry;
};

struct Heartbeat {
    std::uint8_t counter = 0;
    std::optional<DaemonState> state;
    std::optional<std::int64_t> uptimeS;  ///< saturates at 1048573 s
    std::optional<CameraState> camera;
    std::optional<double> frameRateHz;  ///< 0.2 Hz steps, [0, 50]
    std::optional<int> deadlineMisses;  ///< in the last second; saturates at 250
    std::optional<hal::CanBusState> busState;
    std::optional<DaemonFault> fault;
};

struct CanDiagnostics {
    std::uint8_t counter = 0;
    std::optional<int> txErrorCounter;  ///< saturates at 250
    std::optional<int> rxErrorCounter;
    std::optional<std::int64_t> txDropped;    ///< since start; saturates at 64255
    std::optional<std::int64_t> busOffCount;  ///< saturates at 250
    std::optional<std::int64_t> errorPassiveCount;
    /// Times the link went down (ENETDOWN, interface gone) since start;
    /// saturates at 13.
    std::optional<std::int64_t> linkDownCount;
};

/// Guidance status, as localize::GuidanceStatus (same values).
enum class RouteStatus : std::uint8_t {
    kNoGoal = 0,
    kOnRoute = 1,
    kOffRoute = 2,
    kGoalReached = 3,
    kNoSafeRoute = 4,
    kLost = 5,
};
std::string_view toString(RouteStatus status);

/// Where the waypoint bearings are measured from.
enum class BearingSource : std::uint8_t {
    kPose = 0,      ///< the metric pose
    kCentroid = 1,  ///< the current place's centroid (no metric pose)
};

/// 0xFF58: the route state of one tick.
struct GuidanceStatus {
    std::uint8_t counter = 0;
    std::optional<RouteStatus> status;
    std::optional<int> goalPlaceId;        ///< 0..250
    std::optional<int> currentPlaceId;     ///< the place planned from
    std::optional<int> nextPlaceId;        ///< the next place on the route
    std::optional<int> restrictedPlaceId;  ///< the place the alert is for
    std::optional<bool> uncertain;         ///< planned from the most likely place of a split belief
    std::optional<bool> restricted;        ///< in, or about to enter, a restricted place
    std::optional<double> remainingM;      ///< along the route; 1 m, saturates at 4093 m
};

/// 0xFF59: the next waypoint of the route.
struct GuidanceWaypoint {
    std::uint8_t counter = 0;
    std::optional<BearingSource> source;
    /// Bearing to the waypoint clockwise from true north, [0, 2 pi);
    /// not available inside the pole cap (no true north) and while lost.
    std::optional<double> bearingTrueRad;
    /// Bearing to the waypoint CCW from the site's +x, [0, 2 pi).
    std::optional<double> bearingSiteRad;
    std::optional<double> distanceM;  ///< 0.1 m, saturates at 6425.5 m
};

enum class CommandCode : std::uint8_t {
    kResetBelief = 1,    ///< global relocalization; argument not used (0xFFFF)
    kSetPriorPlace = 2,  ///< argument: place id 0..250
    kPause = 3,
    kResume = 4,
    kSelectSiteMap = 5,  ///< argument: map slot 0..250 from the configuration
    kSetGoal = 6,        ///< argument: a goal place or tag, see encodeGoalArgument
    kClearGoal = 7,      ///< argument not used (0xFFFF)
};
std::string_view toString(CommandCode code);

struct Command {
    std::uint8_t counter = 0;
    std::uint8_t code = 0;  ///< CommandCode, raw (unknown codes are rejected)
    std::optional<std::uint16_t> argument;
};

enum class AckResult : std::uint8_t {
    kAccepted = 0,
    kBadCrc = 1,
    kBadCounter = 2,
    kUnknownCommand = 3,
    kWrongLength = 4,
    kInvalidArgument = 5,
    /// Set goal: the goal is set, but the site has no such place or no place
    /// with that tag; guidance reports "no safe route" until the next goal.
    kUnknownGoal = 6,
    /// Set goal: the goal is set, but it is restricted or cannot be reached
    /// without crossing a restricted place; guidance reports "no safe route".
    kGoalUnreachable = 7,
};
std::string_view toString(AckResult result);
/// Whether the daemon acts on a command acknowledged with `result`: accepted,
/// and the two set-goal results above (the goal is set, without a route).
bool actedOn(AckResult result);

struct CommandAck {
    std::uint8_t counter = 0;
    AckResult result = AckResult::kAccepted;
    std::optional<std::uint8_t> commandCode;     ///< echo; empty when unreadable
    std::optional<std::uint8_t> commandCounter;  ///< echo
    std::optional<std::uint16_t> argument;       ///< echo
    std::optional<std::int64_t> rejectedTotal;   ///< since start; saturates at 64255
};
/// The largest raw argument a CommandAck can echo (above it lies the J1939
/// reserved range, which would make the acknowledgement unencodable).
std::int64_t maxEchoedArgumentRaw();

/// J1939 CCVS1 (Cruise Control/Vehicle Speed 1), SPN 84 only.
struct Ccvs1 {
    std::optional<double> wheelSpeedMps;  ///< sent in 1/256 km/h, 0 .. 250.996 km/h
};
/// J1939 VDC2 (Vehicle Dynamic Stability Control 2), SPN 1808 only.
struct Vdc2 {
    /// Counter-clockwise seen from above positive, 1/8192 rad/s, -3.92 .. 3.92 rad/s.
    std::optional<double> yawRateRadS;
};
/// NMEA 2000 128259 Speed, the ground-referenced field only.
struct SpeedOverGround {
    std::optional<std::uint8_t> sid;
    std::optional<double> groundSpeedMps;  ///< 0.01 m/s
};
/// NMEA 2000 127251 Rate of Turn.
struct RateOfTurn {
    std::optional<std::uint8_t> sid;
    /// Clockwise (to starboard) positive, as NMEA 2000 has it; 3.125e-8 rad/s.
    std::optional<double> rateRadS;
};

/// Encoders validate: a non-finite or out-of-range value is an error naming
/// the signal (kInvalidArgument); saturating fields saturate as documented.
Result<hal::CanFrame> encode(const PositionRapid& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const VesselHeading& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const VehiclePosition& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const SitePosition& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const SiteHeading& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const LocalizationStatus& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const TrackerStatus& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const Heartbeat& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const CanDiagnostics& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const CommandAck& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const GuidanceStatus& m, const ProtocolConfig& c);
Result<hal::CanFrame> encode(const GuidanceWaypoint& m, const ProtocolConfig& c);
/// The drive system's messages, from `sourceAddress` (for the simulator and tests).
Result<hal::CanFrame> encode(const Ccvs1& m, std::uint8_t sourceAddress);
Result<hal::CanFrame> encode(const Vdc2& m, std::uint8_t sourceAddress);
Result<hal::CanFrame> encode(const SpeedOverGround& m, std::uint8_t sourceAddress);
Result<hal::CanFrame> encode(const RateOfTurn& m, std::uint8_t sourceAddress);
/// A command as the vehicle controller sends it (for `camploc can send` and tests):
/// from c.controllerAddress to c.sourceAddress.
Result<hal::CanFrame> encode(const Command& m, const ProtocolConfig& c);

/// Decoders check PGN, length and (for protected messages) the CRC.
Result<PositionRapid> decodePositionRapid(const hal::CanFrame& f);
Result<VesselHeading> decodeVesselHeading(const hal::CanFrame& f);
Result<VehiclePosition> decodeVehiclePosition(const hal::CanFrame& f);
Result<SitePosition> decodeSitePosition(const hal::CanFrame& f);
Result<SiteHeading> decodeSiteHeading(const hal::CanFrame& f);
Result<LocalizationStatus> decodeLocalizationStatus(const hal::CanFrame& f);
Result<TrackerStatus> decodeTrackerStatus(const hal::CanFrame& f);
Result<Heartbeat> decodeHeartbeat(const hal::CanFrame& f);
Result<CanDiagnostics> decodeCanDiagnostics(const hal::CanFrame& f);
Result<CommandAck> decodeCommandAck(const hal::CanFrame& f);
Result<GuidanceStatus> decodeGuidanceStatus(const hal::CanFrame& f);
Result<GuidanceWaypoint> decodeGuidanceWaypoint(const hal::CanFrame& f);
Result<Command> decodeCommand(const hal::CanFrame& f);
Result<Ccvs1> decodeCcvs1(const hal::CanFrame& f);
Result<Vdc2> decodeVdc2(const hal::CanFrame& f);
Result<SpeedOverGround> decodeSpeedOverGround(const hal::CanFrame& f);
Result<RateOfTurn> decodeRateOfTurn(const hal::CanFrame& f);

}  // namespace camploc::can
