#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include <camploc/can/can_protocol.h>

namespace camploc::can {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Counter and CRC of every protected message.
constexpr SignalSpec kCounter{"Counter", 0, 4, 1, 0, false, "", false};
constexpr SignalSpec kCrc{"CRC", 56, 8, 1, 0, false, "", false};

// NMEA 2000 129025 Position Rapid Update.
constexpr SignalSpec kPrLatitude{"Latitude", 0, 32, 0.0000001, 0, true, "deg"};
constexpr SignalSpec kPrLongitude{"Longitude", 32, 32, 0.0000001, 0, true, "deg"};
constexpr std::array kPositionRapid = {kPrLatitude, kPrLongitude};

// NMEA 2000 127250 Vessel Heading.
constexpr SignalSpec kVhSid{"Sid", 0, 8, 1, 0, false, ""};
constexpr SignalSpec kVhHeading{"Heading", 8, 16, 0.0001, 0, false, "rad"};
constexpr SignalSpec kVhDeviation{"Deviation", 24, 16, 0.0001, 0, true, "rad"};
constexpr SignalSpec kVhVariation{"Variation", 40, 16, 0.0001, 0, true, "rad"};
constexpr SignalSpec kVhReference{"Reference", 56, 2, 1, 0, false, ""};
constexpr std::array kVesselHeading = {kVhSid, kVhHeading, kVhDeviation, kVhVariation,
                                       kVhReference};

// J1939 65267 Vehicle Position.
constexpr SignalSpec kVpLatitude{"Latitude", 0, 32, 0.0000001, -210, false, "deg"};
constexpr SignalSpec kVpLongitude{"Longitude", 32, 32, 0.0000001, -210, false, "deg"};
constexpr std::array kVehiclePosition = {kVpLatitude, kVpLongitude};

// Proprietary B 0xFF50 SitePosition.
constexpr SignalSpec kSpX{"XEast", 8, 24, 0.001, -8000, false, "m"};
constexpr SignalSpec kSpY{"YNorth", 32, 24, 0.001, -8000, false, "m"};
constexpr std::array kSitePosition = {kCounter, kSpX, kSpY, kCrc};

// 0xFF51 SiteHeading.
constexpr SignalSpec kShYaw{"Yaw", 8, 16, 0.0001, 0, false, "rad"};
constexpr SignalSpec kShPosSigma{"PositionStdDev", 24, 16, 0.001, 0, false, "m"};
constexpr SignalSpec kShHdgSigma{"HeadingStdDev", 40, 16, 0.0001, 0, false, "rad"};
constexpr std::array kSiteHeading = {kCounter, kShYaw, kShPosSigma, kShHdgSigma, kCrc};

// 0xFF52 LocalizationStatus.
constexpr SignalSpec kLsMode{"Mode", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kLsPlace{"PlaceId", 8, 8, 1, 0, false, ""};
constexpr SignalSpec kLsConfidence{"Confidence", 16, 8, 0.4, 0, false, "%"};
constexpr SignalSpec kLsRestricted{"Restricted", 24, 2, 1, 0, false, ""};
constexpr SignalSpec kLsAge{"EstimateAge", 32, 16, 0.001, 0, false, "s"};
constexpr SignalSpec kLsPoseSource{"PoseSource", 26, 2, 1, 0, false, ""};
constexpr SignalSpec kLsInliers{"InlierCount", 48, 8, 1, 0, false, ""};
constexpr std::array kLocalizationStatus = {kCounter,      kLsMode,       kLsPlace,
                                            kLsConfidence, kLsRestricted, kLsPoseSource,
                                            kLsAge,        kLsInliers,    kCrc};

// 0xFF56 TrackerStatus.
constexpr SignalSpec kTsState{"TrackState", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kTsFixAge{"FixAge", 8, 16, 0.001, 0, false, "s"};
constexpr SignalSpec kTsEnd{"LastTrackEnd", 24, 4, 1, 0, false, ""};
constexpr SignalSpec kTsOdometry{"OdometryState", 28, 4, 1, 0, false, ""};
constexpr SignalSpec kTsRejected{"RejectedFixes", 32, 8, 1, 0, false, ""};
constexpr std::array kTrackerStatus = {kCounter,    kTsState,    kTsFixAge, kTsEnd,
                                       kTsOdometry, kTsRejected, kCrc};

// 0xFF53 Heartbeat.
constexpr SignalSpec kHbState{"DaemonState", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kHbUptime{"Uptime", 8, 20, 1, 0, false, "s"};
constexpr SignalSpec kHbCamera{"CameraState", 28, 4, 1, 0, false, ""};
constexpr SignalSpec kHbRate{"FrameRate", 32, 8, 0.2, 0, false, "Hz"};
constexpr SignalSpec kHbMisses{"DeadlineMisses", 40, 8, 1, 0, false, ""};
constexpr SignalSpec kHbBus{"BusState", 48, 3, 1, 0, false, ""};
constexpr SignalSpec kHbFault{"Fault", 52, 4, 1, 0, false, ""};
constexpr std::array kHeartbeat = {kCounter,  kHbState, kHbUptime, kHbCamera, kHbRate,
                                   kHbMisses, kHbBus,   kHbFault,  kCrc};

// 0xFF54 CanDiagnostics.
constexpr SignalSpec kCdLinkDown{"LinkDownCount", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kCdTec{"TxErrorCounter", 8, 8, 1, 0, false, ""};
constexpr SignalSpec kCdRec{"RxErrorCounter", 16, 8, 1, 0, false, ""};
constexpr SignalSpec kCdDropped{"TxDropped", 24, 16, 1, 0, false, ""};
constexpr SignalSpec kCdBusOff{"BusOffCount", 40, 8, 1, 0, false, ""};
constexpr SignalSpec kCdPassive{"ErrorPassiveCount", 48, 8, 1, 0, false, ""};
constexpr std::array kCanDiagnostics = {kCounter,   kCdLinkDown, kCdTec,     kCdRec,
                                        kCdDropped, kCdBusOff,   kCdPassive, kCrc};

// 0xFF55 CommandAck.
constexpr SignalSpec kAkResult{"Result", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kAkCode{"CommandCode", 8, 8, 1, 0, false, ""};
constexpr SignalSpec kAkCounter{"CommandCounter", 16, 8, 1, 0, false, ""};
constexpr SignalSpec kAkArgument{"Argument", 24, 16, 1, 0, false, ""};
constexpr SignalSpec kAkRejected{"RejectedTotal", 40, 16, 1, 0, false, ""};
constexpr std::array kCommandAck = {kCounter,    kAkResult,   kAkCode, kAkCounter,
                                    kAkArgument, kAkRejected, kCrc};

// Proprietary A 0xEF00 Command (vehicle controller -> camploc).
constexpr SignalSpec kCmCode{"CommandCode", 8, 8, 1, 0, false, ""};
constexpr SignalSpec kCmArgument{"Argument", 16, 16, 1, 0, false, ""};
constexpr std::array kCommand = {kCounter, kCmCode, kCmArgument, kCrc};

// 0xFF58 GuidanceStatus.
constexpr SignalSpec kGsStatus{"Status", 4, 4, 1, 0, false, ""};
constexpr SignalSpec kGsGoal{"GoalPlaceId", 8, 8, 1, 0, false, ""};
constexpr SignalSpec kGsCurrent{"CurrentPlaceId", 16, 8, 1, 0, false, ""};
constexpr SignalSpec kGsNext{"NextPlaceId", 24, 8, 1, 0, false, ""};
constexpr SignalSpec kGsRestrictedPlace{"RestrictedPlaceId", 32, 8, 1, 0, false, ""};
constexpr SignalSpec kGsUncertain{"Uncertain", 40, 2, 1, 0, false, ""};
constexpr SignalSpec kGsRestricted{"Restricted", 42, 2, 1, 0, false, ""};
constexpr SignalSpec kGsRemaining{"RemainingLength", 44, 12, 1, 0, false, "m"};
constexpr std::array kGuidanceStatus = {
    kCounter,           kGsStatus,    kGsGoal,       kGsCurrent,   kGsNext,
    kGsRestrictedPlace, kGsUncertain, kGsRestricted, kGsRemaining, kCrc};

// 0xFF59 GuidanceWaypoint.
constexpr SignalSpec kGwSource{"BearingSource", 4, 2, 1, 0, false, ""};
constexpr SignalSpec kGwBearingTrue{"BearingTrue", 8, 16, 0.0001, 0, false, "rad"};
constexpr SignalSpec kGwBearingSite{"BearingSite", 24, 16, 0.0001, 0, false, "rad"};
constexpr SignalSpec kGwDistance{"Distance", 40, 16, 0.1, 0, false, "m"};
constexpr std::array kGuidanceWaypoint = {kCounter,       kGwSource,   kGwBearingTrue,
                                          kGwBearingSite, kGwDistance, kCrc};

// Received: J1939 65265 CCVS1 (SPN 84), 61449 VDC2 (SPN 1808); NMEA 2000
// 128259 Speed, 127251 Rate of Turn. The other fields of the J1939
// messages are the drive system's; camploc reads these signals only.
constexpr SignalSpec kCcWheelSpeed{"WheelBasedVehicleSpeed", 8, 16, 1.0 / 256.0, 0, false, "km/h"};
constexpr std::array kCcvs1 = {kCcWheelSpeed};
constexpr SignalSpec kVdYawRate{"YawRate", 24, 16, 1.0 / 8192.0, -3.92, false, "rad/s"};
constexpr std::array kVdc2 = {kVdYawRate};
constexpr SignalSpec kSpSid{"Sid", 0, 8, 1, 0, false, ""};
constexpr SignalSpec kSpGround{"SpeedGroundReferenced", 24, 16, 0.01, 0, false, "m/s"};
constexpr std::array kSpeed = {kSpSid, kSpGround};
constexpr SignalSpec kRtSid{"Sid", 0, 8, 1, 0, false, ""};
constexpr SignalSpec kRtRate{"Rate", 8, 32, 3.125e-8, 0, true, "rad/s"};
constexpr std::array kRateOfTurn = {kRtSid, kRtRate};

constexpr std::array kMessages = {
    MessageSpec{"PositionRapid", kPgnPositionRapid, false, 10, kPositionRapid},
    MessageSpec{"VesselHeading", kPgnVesselHeading, false, 10, kVesselHeading},
    MessageSpec{"VehiclePosition", kPgnVehiclePosition, false, 1, kVehiclePosition},
    MessageSpec{"SitePosition", kPgnSitePosition, true, 10, kSitePosition},
    MessageSpec{"SiteHeading", kPgnSiteHeading, true, 10, kSiteHeading},
    MessageSpec{"LocalizationStatus", kPgnLocalizationStatus, true, 10, kLocalizationStatus},
    MessageSpec{"Heartbeat", kPgnHeartbeat, true, 1, kHeartbeat},
    MessageSpec{"CanDiagnostics", kPgnCanDiagnostics, true, 1, kCanDiagnostics},
    MessageSpec{"CommandAck", kPgnCommandAck, true, 0, kCommandAck},
    MessageSpec{"Command", kPgnCommand, true, 0, kCommand},
    MessageSpec{"TrackerStatus", kPgnTrackerStatus, true, 10, kTrackerStatus},
    MessageSpec{"GuidanceStatus", kPgnGuidanceStatus, true, 10, kGuidanceStatus},
    MessageSpec{"GuidanceWaypoint", kPgnGuidanceWaypoint, true, 10, kGuidanceWaypoint},
    // Received (the rate is the sender's, not camploc's: 0 here).
    MessageSpec{"CCVS1", kPgnCcvs1, false, 0, kCcvs1},
    MessageSpec{"VDC2", kPgnVdc2, false, 0, kVdc2},
    MessageSpec{"Speed", kPgnSpeed, false, 0, kSpeed},
    MessageSpec{"RateOfTurn", kPgnRateOfTurn, false, 0, kRateOfTurn},
};

std::uint64_t loadLe(const hal::CanFrame& f) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < 8; ++i) {
        v |= static_cast<std::uint64_t>(f.data[i]) << (8 * i);
    }
    return v;
}

std::uint64_t mask(int length) {
    return length >= 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << length) - 1);
}

std::uint64_t getRaw(const hal::CanFrame& f, const SignalSpec& s) {
    return (loadLe(f) >> s.startBit) & mask(s.length);
}

void setRaw(hal::CanFrame& f, const SignalSpec& s, std::uint64_t raw) {
    std::uint64_t v = loadLe(f);
    v &= ~(mask(s.length) << s.startBit);
    v |= (raw & mask(s.length)) << s.startBit;
    for (std::size_t i = 0; i < 8; ++i) {
        f.data[i] = static_cast<std::uint8_t>(v >> (8 * i));
    }
}

std::int64_t signExtend(std::uint64_t raw, int length) {
    const std::uint64_t sign = std::uint64_t{1} << (length - 1);
    return static_cast<std::int64_t>((raw ^ sign) - sign);
}

enum class Range { kStrict, kSaturate };

/// Physical value (or nullopt: not available) to raw bits.
Result<std::uint64_t> toRaw(const SignalSpec& s, std::optional<double> value,
                            Range range = Range::kStrict) {
    if (!value) {
        return s.notAvailableRaw();
    }
    if (!std::isfinite(*value)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: value is not finite ({})", s.name, *value));
    }
    const double scaled = std::round((*value - s.offset) / s.factor);
    const auto lo = static_cast<double>(s.minValidRaw());
    const auto hi = static_cast<double>(s.maxValidRaw());
    double raw = scaled;
    if (scaled < lo || scaled > hi) {
        if (range == Range::kStrict) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("{}: {} {} is outside [{}, {}] {}", s.name, *value, s.unit,
                                    lo * s.factor + s.offset, hi * s.factor + s.offset, s.unit));
        }
        raw = std::clamp(scaled, lo, hi);
    }
    const auto r = static_cast<std::int64_t>(raw);
    return static_cast<std::uint64_t>(r) & mask(s.length);
}

std::optional<double> toPhysical(const SignalSpec& s, std::uint64_t raw) {
    if (s.hasNotAvailable && raw == s.notAvailableRaw()) {
        return std::nullopt;
    }
    const std::int64_t r = s.isSigned ? signExtend(raw, s.length) : static_cast<std::int64_t>(raw);
    if (s.hasNotAvailable && (r > s.maxValidRaw() || r < s.minValidRaw())) {
        return std::nullopt;  // J1939 error indicator / reserved range: no data
    }
    return static_cast<double>(r) * s.factor + s.offset;
}

/// An angle wrapped into [0, 2 pi) and quantised so that it never rounds up
/// to 2 pi itself.
std::optional<double> wrapPositive(std::optional<double> angleRad, double factor) {
    if (!angleRad || !std::isfinite(*angleRad)) {
        return angleRad;
    }
    double a = std::fmod(*angleRad, kTwoPi);
    if (a < 0) {
        a += kTwoPi;
    }
    if (std::round(a / factor) * factor >= kTwoPi) {
        a = 0.0;
    }
    return a;
}

/// Builds frames field by field; the first error is kept.
class FrameBuilder {
public:
    FrameBuilder(std::uint32_t pgn, std::uint8_t priority, std::uint8_t source,
                 std::uint8_t destination = 0xFF)
        : pgn_(pgn) {
        J1939Id id;
        id.priority = priority;
        id.pgn = pgn;
        id.source = source;
        id.destination = destination;
        frame_.id = makeJ1939Id(id);
        frame_.extended = true;
        frame_.length = 8;
        std::fill_n(frame_.data.begin(), 8, std::uint8_t{0xFF});  // reserved bits are 1
    }
    FrameBuilder& set(const SignalSpec& s, std::optional<double> value,
                      Range range = Range::kStrict) {
        if (!error_) {
            Result<std::uint64_t> raw = toRaw(s, value, range);
            if (raw) {
                setRaw(frame_, s, *raw);
            } else {
                error_ = raw.error();
            }
        }
        return *this;
    }
    FrameBuilder& counter(std::uint8_t value) {
        setRaw(frame_, kCounter, value & 0x0F);
        return *this;
    }
    Result<hal::CanFrame> finish(bool withCrc) {
        if (error_) {
            return *error_;
        }
        if (withCrc) {
            setRaw(frame_, kCrc, messageCrc(pgn_, frame_.payload()));
        }
        return frame_;
    }

private:
    std::uint32_t pgn_;
    hal::CanFrame frame_;
    std::optional<Error> error_;
};

template <typename T>
std::optional<double> opt(const std::optional<T>& v) {
    return v ? std::optional<double>(static_cast<double>(*v)) : std::nullopt;
}

template <typename E>
std::optional<double> optEnum(const std::optional<E>& v) {
    return v ? std::optional<double>(static_cast<double>(static_cast<std::uint8_t>(*v)))
             : std::nullopt;
}

/// Checks frame shape, PGN and CRC, then exposes signal values.
class FrameReader {
public:
    static Result<FrameReader> open(const hal::CanFrame& f, std::uint32_t pgn) {
        const MessageSpec* spec = findMessage(pgn);
        if (!f.extended || f.error || f.remote || f.fd) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: not a classic 29-bit data frame", spec->name));
        }
        const J1939Id id = parseJ1939Id(f.id);
        if (id.pgn != pgn) {
            return fail(
                ErrorCode::kInvalidArgument,
                fmt::format("{}: frame carries PGN {} instead of {}", spec->name, id.pgn, pgn));
        }
        if (f.length != 8) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: wrong length {} (expected 8)", spec->name, f.length));
        }
        if (spec->protectedByCrc && getRaw(f, kCrc) != messageCrc(pgn, f.payload())) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: bad CRC {:02X} (expected {:02X})", spec->name,
                                    getRaw(f, kCrc), messageCrc(pgn, f.payload())));
        }
        return FrameReader(f);
    }
    std::optional<double> get(const SignalSpec& s) const { return toPhysical(s, getRaw(f_, s)); }
    template <typename T>
    std::optional<T> getInt(const SignalSpec& s) const {
        const std::optional<double> v = get(s);
        return v ? std::optional<T>(static_cast<T>(std::llround(*v))) : std::nullopt;
    }
    template <typename E>
    std::optional<E> getEnum(const SignalSpec& s, int maxValue) const {
        const std::optional<double> v = get(s);
        if (!v || *v > maxValue) {
            return std::nullopt;
        }
        return static_cast<E>(static_cast<std::uint8_t>(*v));
    }
    std::uint8_t counter() const { return static_cast<std::uint8_t>(getRaw(f_, kCounter)); }

private:
    explicit FrameReader(const hal::CanFrame& f) : f_(f) {}
    hal::CanFrame f_;
};

}  // namespace

// --- identifiers ---

std::uint32_t makeJ1939Id(const J1939Id& id) {
    const std::uint32_t pgn = id.pgn & 0x3FFFF;
    const std::uint32_t pf = (pgn >> 8) & 0xFF;
    std::uint32_t out =
        (static_cast<std::uint32_t>(id.priority & 7) << 26) | (pgn << 8) | id.source;
    if (pf < 240) {
        out = (static_cast<std::uint32_t>(id.priority & 7) << 26) | ((pgn & 0x3FF00) << 8) |
              (static_cast<std::uint32_t>(id.destination) << 8) | id.source;
    }
    return out;
}

J1939Id parseJ1939Id(std::uint32_t id29) {
    J1939Id id;
    id.priority = static_cast<std::uint8_t>((id29 >> 26) & 7);
    id.source = static_cast<std::uint8_t>(id29 & 0xFF);
    const std::uint32_t pf = (id29 >> 16) & 0xFF;
    const std::uint32_t ps = (id29 >> 8) & 0xFF;
    const std::uint32_t page = (id29 >> 24) & 3;
    if (pf < 240) {
        id.pgn = (page << 16) | (pf << 8);
        id.destination = static_cast<std::uint8_t>(ps);
    } else {
        id.pgn = (page << 16) | (pf << 8) | ps;
        id.destination = 0xFF;
    }
    return id;
}

// --- integrity ---

// Hand-written: a CRC-8 is a few lines, and Debian 12 has no packaged
// library for it short of Boost.CRC (libboost-dev is not a dependency).
std::uint8_t crc8SaeJ1850(std::span<const std::uint8_t> bytes, std::uint8_t initial) {
    std::uint8_t crc = initial;
    for (std::uint8_t b : bytes) {
        crc ^= b;
        for (int i = 0; i < 8; ++i) {
            crc = static_cast<std::uint8_t>((crc & 0x80) != 0 ? (crc << 1) ^ 0x1D : crc << 1);
        }
    }
    return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::uint8_t messageCrc(std::uint32_t pgn, std::span<const std::uint8_t> payload) {
    std::array<std::uint8_t, 10> bytes{};
    bytes[0] = static_cast<std::uint8_t>(pgn);
    bytes[1] = static_cast<std::uint8_t>(pgn >> 8);
    bytes[2] = static_cast<std::uint8_t>(pgn >> 16);
    const std::size_t n = std::min<std::size_t>(payload.size(), 7);
    std::copy_n(payload.begin(), n, bytes.begin() + 3);
    return crc8SaeJ1850(std::span<const std::uint8_t>(bytes.data(), 3 + n));
}

// --- signal specs ---

std::uint64_t SignalSpec::notAvailableRaw() const {
    return isSigned ? mask(length - 1) : mask(length);
}

std::int64_t SignalSpec::maxValidRaw() const {
    if (!hasNotAvailable) {
        return static_cast<std::int64_t>(mask(length));
    }
    if (isSigned) {
        return static_cast<std::int64_t>(mask(length - 1)) - 2;
    }
    switch (length) {
        case 8:
            return 0xFA;
        case 16:
            return 0xFAFF;
        case 24:
            return 0xFAFFFF;
        case 32:
            return 0xFAFFFFFF;
        default:
            return static_cast<std::int64_t>(mask(length)) - 2;
    }
}

std::int64_t SignalSpec::minValidRaw() const {
    return isSigned ? -static_cast<std::int64_t>(mask(length - 1)) - 1 : 0;
}

std::span<const MessageSpec> allMessages() {
    return kMessages;
}

const MessageSpec* findMessage(std::uint32_t pgn) {
    for (const MessageSpec& m : kMessages) {
        if (m.pgn == pgn) {
            return &m;
        }
    }
    return nullptr;
}

Result<DecodedMessage> decodeAny(const hal::CanFrame& frame) {
    if (!frame.extended || frame.error || frame.remote) {
        return fail(ErrorCode::kNotFound, "not a 29-bit data frame");
    }
    DecodedMessage out;
    out.id = parseJ1939Id(frame.id);
    out.spec = findMessage(out.id.pgn);
    if (out.spec == nullptr) {
        return fail(ErrorCode::kNotFound,
                    fmt::format("PGN {} is not a camploc message", out.id.pgn));
    }
    if (frame.length != 8 || frame.fd) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: wrong length {} (expected 8)", out.spec->name, frame.length));
    }
    for (const SignalSpec& s : out.spec->signals) {
        const std::uint64_t raw = getRaw(frame, s);
        out.signals.push_back(DecodedSignal{&s, raw, toPhysical(s, raw)});
    }
    if (out.spec->protectedByCrc) {
        out.crcValid = getRaw(frame, kCrc) == messageCrc(out.id.pgn, frame.payload());
    }
    return out;
}

// --- names ---

std::string_view toString(LocalizationMode mode) {
    switch (mode) {
        case LocalizationMode::kInitializing:
            return "initializing";
        case LocalizationMode::kLocalizing:
            return "localizing";
        case LocalizationMode::kTracking:
            return "tracking";
        case LocalizationMode::kTopologicalOnly:
            return "topological-only";
        case LocalizationMode::kLost:
            return "lost";
        case LocalizationMode::kDegraded:
            return "degraded";
        case LocalizationMode::kDeadReckoning:
            return "dead-reckoning";
    }
    return "unknown";
}

std::string_view toString(TrackState state) {
    switch (state) {
        case TrackState::kOff:
            return "off";
        case TrackState::kNoTrack:
            return "no-track";
        case TrackState::kTracking:
            return "tracking";
        case TrackState::kDeadReckoning:
            return "dead-reckoning";
        case TrackState::kRelocalizing:
            return "relocalizing";
    }
    return "unknown";
}

std::string_view toString(TrackEnd end) {
    switch (end) {
        case TrackEnd::kNone:
            return "none";
        case TrackEnd::kSigmaBound:
            return "sigma-bound";
        case TrackEnd::kStage1Elsewhere:
            return "stage1-elsewhere";
        case TrackEnd::kGateRestart:
            return "gate-restart";
        case TrackEnd::kReset:
            return "reset";
    }
    return "unknown";
}

std::string_view toString(OdometryState state) {
    switch (state) {
        case OdometryState::kNotConfigured:
            return "not-configured";
        case OdometryState::kOk:
            return "ok";
        case OdometryState::kStale:
            return "stale";
        case OdometryState::kOutOfRange:
            return "out-of-range";
        case OdometryState::kStuck:
            return "stuck";
    }
    return "unknown";
}

std::string_view toString(DaemonFault fault) {
    switch (fault) {
        case DaemonFault::kNone:
            return "none";
        case DaemonFault::kReloadFailed:
            return "reload failed";
        case DaemonFault::kCanLogWrite:
            return "CAN log write failed";
    }
    return "unknown";
}

std::string_view toString(DaemonState state) {
    switch (state) {
        case DaemonState::kStarting:
            return "starting";
        case DaemonState::kRunning:
            return "running";
        case DaemonState::kPaused:
            return "paused";
        case DaemonState::kDegraded:
            return "degraded";
        case DaemonState::kStopping:
            return "stopping";
    }
    return "unknown";
}

std::string_view toString(CameraState state) {
    switch (state) {
        case CameraState::kOk:
            return "ok";
        case CameraState::kStarting:
            return "starting";
        case CameraState::kStalled:
            return "stalled";
        case CameraState::kError:
            return "error";
        case CameraState::kAbsent:
            return "absent";
    }
    return "unknown";
}

std::string_view toString(CommandCode code) {
    switch (code) {
        case CommandCode::kResetBelief:
            return "reset-belief";
        case CommandCode::kSetPriorPlace:
            return "set-prior-place";
        case CommandCode::kPause:
            return "pause";
        case CommandCode::kResume:
            return "resume";
        case CommandCode::kSelectSiteMap:
            return "select-site-map";
        case CommandCode::kSetGoal:
            return "set-goal";
        case CommandCode::kClearGoal:
            return "clear-goal";
    }
    return "unknown";
}

std::string_view toString(RouteStatus status) {
    switch (status) {
        case RouteStatus::kNoGoal:
            return "no-goal";
        case RouteStatus::kOnRoute:
            return "on-route";
        case RouteStatus::kOffRoute:
            return "off-route";
        case RouteStatus::kGoalReached:
            return "goal-reached";
        case RouteStatus::kNoSafeRoute:
            return "no-safe-route";
        case RouteStatus::kLost:
            return "lost";
    }
    return "unknown";
}

std::string_view toString(AckResult result) {
    switch (result) {
        case AckResult::kAccepted:
            return "accepted";
        case AckResult::kBadCrc:
            return "bad-crc";
        case AckResult::kBadCounter:
            return "bad-counter";
        case AckResult::kUnknownCommand:
            return "unknown-command";
        case AckResult::kWrongLength:
            return "wrong-length";
        case AckResult::kInvalidArgument:
            return "invalid-argument";
        case AckResult::kUnknownGoal:
            return "unknown-goal";
        case AckResult::kGoalUnreachable:
            return "goal-unreachable";
    }
    return "unknown";
}

std::int64_t maxEchoedArgumentRaw() {
    return kAkArgument.maxValidRaw();
}

// --- encoders ---

Result<hal::CanFrame> encode(const PositionRapid& m, const ProtocolConfig& c) {
    return FrameBuilder(kPgnPositionRapid, c.priorityPose, c.sourceAddress)
        .set(kPrLatitude, m.latitudeDeg)
        .set(kPrLongitude, m.longitudeDeg)
        .finish(false);
}

Result<hal::CanFrame> encode(const VesselHeading& m, const ProtocolConfig& c) {
    return FrameBuilder(kPgnVesselHeading, c.priorityPose, c.sourceAddress)
        .set(kVhSid, opt(m.sid))
        .set(kVhHeading, wrapPositive(m.headingRad, kVhHeading.factor))
        .set(kVhDeviation, m.deviationRad)
        .set(kVhVariation, m.variationRad)
        .set(kVhReference, optEnum(m.reference))
        .finish(false);
}

Result<hal::CanFrame> encode(const VehiclePosition& m, const ProtocolConfig& c) {
    return FrameBuilder(kPgnVehiclePosition, c.priorityHealth, c.sourceAddress)
        .set(kVpLatitude, m.latitudeDeg)
        .set(kVpLongitude, m.longitudeDeg)
        .finish(false);
}

Result<hal::CanFrame> encode(const SitePosition& m, const ProtocolConfig& c) {
    return FrameBuilder(kPgnSitePosition, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kSpX, m.xEastM)
        .set(kSpY, m.yNorthM)
        .finish(true);
}

Result<hal::CanFrame> encode(const SiteHeading& m, const ProtocolConfig& c) {
    if (m.positionSigmaM && *m.positionSigmaM < 0) {
        return fail(ErrorCode::kInvalidArgument, "PositionStdDev: negative");
    }
    if (m.headingSigmaRad && *m.headingSigmaRad < 0) {
        return fail(ErrorCode::kInvalidArgument, "HeadingStdDev: negative");
    }
    return FrameBuilder(kPgnSiteHeading, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kShYaw, wrapPositive(m.yawRad, kShYaw.factor))
        .set(kShPosSigma, m.positionSigmaM, Range::kSaturate)
        .set(kShHdgSigma, m.headingSigmaRad, Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const LocalizationStatus& m, const ProtocolConfig& c) {
    if (m.confidence && (*m.confidence < 0 || *m.confidence > 1)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("Confidence: {} is outside [0, 1]", *m.confidence));
    }
    if (m.estimateAgeS && *m.estimateAgeS < 0) {
        return fail(ErrorCode::kInvalidArgument, "EstimateAge: negative");
    }
    if (m.inlierCount && *m.inlierCount < 0) {
        return fail(ErrorCode::kInvalidArgument, "InlierCount: negative");
    }
    const std::optional<double> confidencePct =
        m.confidence ? std::optional<double>(*m.confidence * 100.0) : std::nullopt;
    const std::optional<double> restricted =
        m.nearRestricted ? std::optional<double>(*m.nearRestricted ? 1.0 : 0.0) : std::nullopt;
    return FrameBuilder(kPgnLocalizationStatus, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kLsMode, optEnum(m.mode))
        .set(kLsPlace, opt(m.placeId))
        .set(kLsConfidence, confidencePct)
        .set(kLsRestricted, restricted)
        .set(kLsPoseSource, optEnum(m.poseSource))
        .set(kLsAge, m.estimateAgeS, Range::kSaturate)
        .set(kLsInliers, opt(m.inlierCount), Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const TrackerStatus& m, const ProtocolConfig& c) {
    if (m.fixAgeS && *m.fixAgeS < 0) {
        return fail(ErrorCode::kInvalidArgument, "FixAge: negative");
    }
    if (m.rejectedFixes && *m.rejectedFixes < 0) {
        return fail(ErrorCode::kInvalidArgument, "RejectedFixes: negative");
    }
    return FrameBuilder(kPgnTrackerStatus, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kTsState, optEnum(m.state))
        .set(kTsFixAge, m.fixAgeS, Range::kSaturate)
        .set(kTsEnd, optEnum(m.lastEnd))
        .set(kTsOdometry, optEnum(m.odometry))
        .set(kTsRejected, opt(m.rejectedFixes), Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const Heartbeat& m, const ProtocolConfig& c) {
    if ((m.uptimeS && *m.uptimeS < 0) || (m.deadlineMisses && *m.deadlineMisses < 0) ||
        (m.frameRateHz && *m.frameRateHz < 0)) {
        return fail(ErrorCode::kInvalidArgument, "Heartbeat: negative uptime, rate or misses");
    }
    return FrameBuilder(kPgnHeartbeat, c.priorityHealth, c.sourceAddress)
        .counter(m.counter)
        .set(kHbState, optEnum(m.state))
        .set(kHbUptime, opt(m.uptimeS), Range::kSaturate)
        .set(kHbCamera, optEnum(m.camera))
        .set(kHbRate, m.frameRateHz, Range::kSaturate)
        .set(kHbMisses, opt(m.deadlineMisses), Range::kSaturate)
        .set(kHbBus, optEnum(m.busState))
        .set(kHbFault, optEnum(m.fault))
        .finish(true);
}

Result<hal::CanFrame> encode(const CanDiagnostics& m, const ProtocolConfig& c) {
    const auto nonNeg = [](const auto& v) { return !v || *v >= 0; };
    if (!nonNeg(m.txErrorCounter) || !nonNeg(m.rxErrorCounter) || !nonNeg(m.txDropped) ||
        !nonNeg(m.busOffCount) || !nonNeg(m.errorPassiveCount) || !nonNeg(m.linkDownCount)) {
        return fail(ErrorCode::kInvalidArgument, "CanDiagnostics: negative counter");
    }
    return FrameBuilder(kPgnCanDiagnostics, c.priorityHealth, c.sourceAddress)
        .counter(m.counter)
        .set(kCdTec, opt(m.txErrorCounter), Range::kSaturate)
        .set(kCdRec, opt(m.rxErrorCounter), Range::kSaturate)
        .set(kCdDropped, opt(m.txDropped), Range::kSaturate)
        .set(kCdBusOff, opt(m.busOffCount), Range::kSaturate)
        .set(kCdPassive, opt(m.errorPassiveCount), Range::kSaturate)
        .set(kCdLinkDown, opt(m.linkDownCount), Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const CommandAck& m, const ProtocolConfig& c) {
    if (m.rejectedTotal && *m.rejectedTotal < 0) {
        return fail(ErrorCode::kInvalidArgument, "RejectedTotal: negative");
    }
    return FrameBuilder(kPgnCommandAck, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kAkResult, static_cast<double>(static_cast<std::uint8_t>(m.result)))
        .set(kAkCode, opt(m.commandCode))
        .set(kAkCounter, opt(m.commandCounter))
        .set(kAkArgument, opt(m.argument))
        .set(kAkRejected, opt(m.rejectedTotal), Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const Command& m, const ProtocolConfig& c) {
    return FrameBuilder(kPgnCommand, c.prioritySafety, c.controllerAddress, c.sourceAddress)
        .counter(m.counter)
        .set(kCmCode, static_cast<double>(m.code))
        .set(kCmArgument, opt(m.argument))
        .finish(true);
}

Result<hal::CanFrame> encode(const GuidanceStatus& m, const ProtocolConfig& c) {
    if (m.remainingM && *m.remainingM < 0) {
        return fail(ErrorCode::kInvalidArgument, "RemainingLength: negative");
    }
    const auto flag = [](const std::optional<bool>& b) {
        return b ? std::optional<double>(*b ? 1.0 : 0.0) : std::nullopt;
    };
    return FrameBuilder(kPgnGuidanceStatus, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kGsStatus, optEnum(m.status))
        .set(kGsGoal, opt(m.goalPlaceId))
        .set(kGsCurrent, opt(m.currentPlaceId))
        .set(kGsNext, opt(m.nextPlaceId))
        .set(kGsRestrictedPlace, opt(m.restrictedPlaceId))
        .set(kGsUncertain, flag(m.uncertain))
        .set(kGsRestricted, flag(m.restricted))
        .set(kGsRemaining, m.remainingM, Range::kSaturate)
        .finish(true);
}

Result<hal::CanFrame> encode(const GuidanceWaypoint& m, const ProtocolConfig& c) {
    if (m.distanceM && *m.distanceM < 0) {
        return fail(ErrorCode::kInvalidArgument, "Distance: negative");
    }
    return FrameBuilder(kPgnGuidanceWaypoint, c.prioritySafety, c.sourceAddress)
        .counter(m.counter)
        .set(kGwSource, optEnum(m.source))
        .set(kGwBearingTrue, wrapPositive(m.bearingTrueRad, kGwBearingTrue.factor))
        .set(kGwBearingSite, wrapPositive(m.bearingSiteRad, kGwBearingSite.factor))
        .set(kGwDistance, m.distanceM, Range::kSaturate)
        .finish(true);
}

// --- decoders ---

Result<PositionRapid> decodePositionRapid(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnPositionRapid);
    if (!r) {
        return r.error();
    }
    return PositionRapid{r->get(kPrLatitude), r->get(kPrLongitude)};
}

Result<VesselHeading> decodeVesselHeading(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnVesselHeading);
    if (!r) {
        return r.error();
    }
    VesselHeading m;
    m.sid = r->getInt<std::uint8_t>(kVhSid);
    m.headingRad = r->get(kVhHeading);
    m.deviationRad = r->get(kVhDeviation);
    m.variationRad = r->get(kVhVariation);
    m.reference = r->getEnum<HeadingReference>(kVhReference, 1);
    return m;
}

Result<VehiclePosition> decodeVehiclePosition(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnVehiclePosition);
    if (!r) {
        return r.error();
    }
    return VehiclePosition{r->get(kVpLatitude), r->get(kVpLongitude)};
}

Result<SitePosition> decodeSitePosition(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnSitePosition);
    if (!r) {
        return r.error();
    }
    return SitePosition{r->counter(), r->get(kSpX), r->get(kSpY)};
}

Result<SiteHeading> decodeSiteHeading(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnSiteHeading);
    if (!r) {
        return r.error();
    }
    return SiteHeading{r->counter(), r->get(kShYaw), r->get(kShPosSigma), r->get(kShHdgSigma)};
}

Result<LocalizationStatus> decodeLocalizationStatus(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnLocalizationStatus);
    if (!r) {
        return r.error();
    }
    LocalizationStatus m;
    m.counter = r->counter();
    m.mode = r->getEnum<LocalizationMode>(kLsMode, 6);
    m.placeId = r->getInt<int>(kLsPlace);
    if (const std::optional<double> pct = r->get(kLsConfidence)) {
        m.confidence = *pct / 100.0;
    }
    if (const std::optional<int> restricted = r->getInt<int>(kLsRestricted)) {
        m.nearRestricted = *restricted == 1;
    }
    m.estimateAgeS = r->get(kLsAge);
    m.inlierCount = r->getInt<int>(kLsInliers);
    m.poseSource = r->getEnum<PoseSource>(kLsPoseSource, 1);
    return m;
}

Result<TrackerStatus> decodeTrackerStatus(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnTrackerStatus);
    if (!r) {
        return r.error();
    }
    TrackerStatus m;
    m.counter = r->counter();
    m.state = r->getEnum<TrackState>(kTsState, 4);
    m.fixAgeS = r->get(kTsFixAge);
    m.lastEnd = r->getEnum<TrackEnd>(kTsEnd, 4);
    m.odometry = r->getEnum<OdometryState>(kTsOdometry, 4);
    m.rejectedFixes = r->getInt<int>(kTsRejected);
    return m;
}

Result<Heartbeat> decodeHeartbeat(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnHeartbeat);
    if (!r) {
        return r.error();
    }
    Heartbeat m;
    m.counter = r->counter();
    m.state = r->getEnum<DaemonState>(kHbState, 4);
    m.uptimeS = r->getInt<std::int64_t>(kHbUptime);
    m.camera = r->getEnum<CameraState>(kHbCamera, 4);
    m.frameRateHz = r->get(kHbRate);
    m.deadlineMisses = r->getInt<int>(kHbMisses);
    m.busState = r->getEnum<hal::CanBusState>(kHbBus, 3);
    m.fault = r->getEnum<DaemonFault>(kHbFault, 2);
    return m;
}

Result<CanDiagnostics> decodeCanDiagnostics(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnCanDiagnostics);
    if (!r) {
        return r.error();
    }
    CanDiagnostics m;
    m.counter = r->counter();
    m.txErrorCounter = r->getInt<int>(kCdTec);
    m.rxErrorCounter = r->getInt<int>(kCdRec);
    m.txDropped = r->getInt<std::int64_t>(kCdDropped);
    m.busOffCount = r->getInt<std::int64_t>(kCdBusOff);
    m.errorPassiveCount = r->getInt<std::int64_t>(kCdPassive);
    m.linkDownCount = r->getInt<std::int64_t>(kCdLinkDown);
    return m;
}

Result<CommandAck> decodeCommandAck(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnCommandAck);
    if (!r) {
        return r.error();
    }
    CommandAck m;
    m.counter = r->counter();
    const std::optional<AckResult> result = r->getEnum<AckResult>(kAkResult, 7);
    if (!result) {
        return fail(ErrorCode::kCorrupt, "CommandAck: unknown result code");
    }
    m.result = *result;
    m.commandCode = r->getInt<std::uint8_t>(kAkCode);
    m.commandCounter = r->getInt<std::uint8_t>(kAkCounter);
    m.argument = r->getInt<std::uint16_t>(kAkArgument);
    m.rejectedTotal = r->getInt<std::int64_t>(kAkRejected);
    return m;
}

Result<Command> decodeCommand(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnCommand);
    if (!r) {
        return r.error();
    }
    Command m;
    m.counter = r->counter();
    m.code = static_cast<std::uint8_t>(getRaw(f, kCmCode));
    m.argument = r->getInt<std::uint16_t>(kCmArgument);
    return m;
}

Result<GuidanceStatus> decodeGuidanceStatus(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnGuidanceStatus);
    if (!r) {
        return r.error();
    }
    const auto flag = [&r](const SignalSpec& s) {
        const std::optional<int> v = r->getInt<int>(s);
        return v ? std::optional<bool>(*v == 1) : std::nullopt;
    };
    GuidanceStatus m;
    m.counter = r->counter();
    m.status = r->getEnum<RouteStatus>(kGsStatus, 5);
    m.goalPlaceId = r->getInt<int>(kGsGoal);
    m.currentPlaceId = r->getInt<int>(kGsCurrent);
    m.nextPlaceId = r->getInt<int>(kGsNext);
    m.restrictedPlaceId = r->getInt<int>(kGsRestrictedPlace);
    m.uncertain = flag(kGsUncertain);
    m.restricted = flag(kGsRestricted);
    m.remainingM = r->get(kGsRemaining);
    return m;
}

Result<GuidanceWaypoint> decodeGuidanceWaypoint(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnGuidanceWaypoint);
    if (!r) {
        return r.error();
    }
    GuidanceWaypoint m;
    m.counter = r->counter();
    m.source = r->getEnum<BearingSource>(kGwSource, 1);
    m.bearingTrueRad = r->get(kGwBearingTrue);
    m.bearingSiteRad = r->get(kGwBearingSite);
    m.distanceM = r->get(kGwDistance);
    return m;
}

Result<hal::CanFrame> encode(const Ccvs1& m, std::uint8_t sourceAddress) {
    const std::optional<double> kmh =
        m.wheelSpeedMps ? std::optional<double>(*m.wheelSpeedMps * 3.6) : std::nullopt;
    return FrameBuilder(kPgnCcvs1, 6, sourceAddress).set(kCcWheelSpeed, kmh).finish(false);
}

Result<hal::CanFrame> encode(const Vdc2& m, std::uint8_t sourceAddress) {
    return FrameBuilder(kPgnVdc2, 2, sourceAddress).set(kVdYawRate, m.yawRateRadS).finish(false);
}

Result<hal::CanFrame> encode(const SpeedOverGround& m, std::uint8_t sourceAddress) {
    return FrameBuilder(kPgnSpeed, 2, sourceAddress)
        .set(kSpSid, opt(m.sid))
        .set(kSpGround, m.groundSpeedMps)
        .finish(false);
}

Result<hal::CanFrame> encode(const RateOfTurn& m, std::uint8_t sourceAddress) {
    return FrameBuilder(kPgnRateOfTurn, 2, sourceAddress)
        .set(kRtSid, opt(m.sid))
        .set(kRtRate, m.rateRadS)
        .finish(false);
}

Result<Ccvs1> decodeCcvs1(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnCcvs1);
    if (!r) {
        return r.error();
    }
    Ccvs1 m;
    if (const std::optional<double> kmh = r->get(kCcWheelSpeed)) {
        m.wheelSpeedMps = *kmh / 3.6;
    }
    return m;
}

Result<Vdc2> decodeVdc2(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnVdc2);
    if (!r) {
        return r.error();
    }
    return Vdc2{r->get(kVdYawRate)};
}

Result<SpeedOverGround> decodeSpeedOverGround(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnSpeed);
    if (!r) {
        return r.error();
    }
    SpeedOverGround m;
    m.sid = r->getInt<std::uint8_t>(kSpSid);
    m.groundSpeedMps = r->get(kSpGround);
    return m;
}

Result<RateOfTurn> decodeRateOfTurn(const hal::CanFrame& f) {
    Result<FrameReader> r = FrameReader::open(f, kPgnRateOfTurn);
    if (!r) {
        return r.error();
    }
    RateOfTurn m;
    m.sid = r->getInt<std::uint8_t>(kRtSid);
    m.rateRadS = r->get(kRtRate);
    return m;
}

bool actedOn(AckResult result) {
    return result == AckResult::kAccepted || result == AckResult::kUnknownGoal ||
           result == AckResult::kGoalUnreachable;
}

}  // namespace camploc::can
