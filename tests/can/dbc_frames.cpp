// Writes the codec's output for every message of the protocol, with the
// codec's own decoded value of every signal, as JSON for the independent DBC
// check (tests/can/dbc-check/check.js decodes the same bytes with candied
// and config/camploc.dbc and compares signal by signal).
//
//   can_dbc_frames OUT.json [OUT.log]
//
// With OUT.log it also writes the same frames as a candump log (10 ms apart)
// for the `camploc can decode` CLI tests.
//
// JSON is hand-formatted here: the content is numbers and names from the
// codec's own tables, nothing that needs escaping, so a JSON library would
// add a dependency for no gain.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/goal_tags.h>
#include <camploc/hal/candump.h>

namespace {

using namespace camploc;
using namespace camploc::can;

std::string frameJson(const std::string& caseName, const hal::CanFrame& frame) {
    const Result<DecodedMessage> m = decodeAny(frame);
    if (!m) {
        throw std::runtime_error(caseName +
                                 ": codec cannot decode its own frame: " + m.error().message);
    }
    if (!m->crcValid) {
        throw std::runtime_error(caseName + ": codec wrote a bad CRC");
    }
    std::string data;
    for (std::size_t i = 0; i < frame.length; ++i) {
        data += fmt::format("{}{}", i ? "," : "", frame.data[i]);
    }
    std::string signals;
    for (const DecodedSignal& s : m->signals) {
        // Signed signals: the raw integer is the two's-complement value, as
        // DBC decoders report it.
        std::int64_t raw = static_cast<std::int64_t>(s.raw);
        if (s.spec->isSigned && (s.raw >> (s.spec->length - 1)) != 0) {
            raw -= std::int64_t{1} << s.spec->length;
        }
        signals += fmt::format("{}\n      \"{}\": {{\"raw\": {}, \"value\": {}}}",
                               signals.empty() ? "" : ",", s.spec->name, raw,
                               s.value ? fmt::format("{:.17g}", *s.value) : "null");
    }
    return fmt::format(
        "    {{\"case\": \"{}\", \"message\": \"{}\", \"id\": {}, \"data\": [{}], \"signals\": "
        "{{{}\n    }}}}",
        caseName, m->spec->name, frame.id, data, signals);
}

struct Collected {
    std::vector<std::string> json;
    std::vector<hal::CanFrame> frames;
};

template <typename M>
void add(Collected& out, const std::string& name, const M& message, const ProtocolConfig& config) {
    const Result<hal::CanFrame> f = encode(message, config);
    if (!f) {
        throw std::runtime_error(name + ": " + f.error().message);
    }
    out.json.push_back(frameJson(name, *f));
    out.frames.push_back(*f);
}

/// A message received from the drive system, sent from `source`.
template <typename M>
void addReceived(Collected& out, const std::string& name, const M& message, std::uint8_t source) {
    const Result<hal::CanFrame> f = encode(message, source);
    if (!f) {
        throw std::runtime_error(name + ": " + f.error().message);
    }
    out.json.push_back(frameJson(name, *f));
    out.frames.push_back(*f);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || argc > 3 || std::string(argv[1]) == "--help") {
        std::fprintf(stderr, "usage: can_dbc_frames OUT.json [OUT.log]\n");
        return argc == 2 ? 0 : 2;
    }
    try {
        const ProtocolConfig c;
        Collected frames;
        add(frames, "position NorthGRIP", PositionRapid{75.1, -42.32}, c);
        add(frames, "position extremes", PositionRapid{-90.0, 179.9999999}, c);
        add(frames, "position NA", PositionRapid{}, c);
        add(frames, "heading true", VesselHeading{200, 1.2345, {}, {}, HeadingReference::kTrue}, c);
        add(frames, "heading all fields",
            VesselHeading{0, 6.2831, -0.1234, 3.1, HeadingReference::kMagnetic}, c);
        add(frames, "heading NA", VesselHeading{}, c);
        add(frames, "vehicle position WAIS", VehiclePosition{-79.47, -112.09}, c);
        add(frames, "vehicle position NA", VehiclePosition{}, c);
        add(frames, "site position", SitePosition{3, 1234.567, -7999.999}, c);
        add(frames, "site position max", SitePosition{15, 8449.535, 0.0}, c);
        add(frames, "site position NA", SitePosition{0, {}, {}}, c);
        add(frames, "site heading", SiteHeading{7, std::numbers::pi / 3, 0.042, 0.0123}, c);
        add(frames, "site heading NA", SiteHeading{8, {}, {}, {}}, c);
        for (int mode = 0; mode <= 6; ++mode) {
            LocalizationStatus s;
            s.counter = static_cast<std::uint8_t>(mode);
            s.mode = static_cast<LocalizationMode>(mode);
            s.placeId = 10 * mode;
            s.confidence = std::min(1.0, 0.2 * mode);
            s.nearRestricted = mode == 3;
            s.estimateAgeS = 0.031 * (mode + 1);
            s.inlierCount = 37 * mode;
            if (mode >= 2) {
                s.poseSource = mode % 2 == 0 ? PoseSource::kContinuous : PoseSource::kCell;
            }
            add(frames, fmt::format("status mode {}", mode), s, c);
        }
        add(frames, "status NA", LocalizationStatus{}, c);
        for (int state = 0; state <= 4; ++state) {
            TrackerStatus t;
            t.counter = static_cast<std::uint8_t>(state + 4);
            t.state = static_cast<TrackState>(state);
            t.lastEnd = static_cast<TrackEnd>(state % 4 + 1);
            t.odometry = static_cast<OdometryState>(state);
            if (state >= 2) {
                t.fixAgeS = 0.4 + 1.7 * state;
                t.rejectedFixes = 3 * state;
            }
            add(frames, fmt::format("tracker state {}", state), t, c);
        }
        add(frames, "tracker fix age saturated",
            TrackerStatus{1, TrackState::kDeadReckoning, 64.255, TrackEnd::kNone, 250,
                          OdometryState::kStuck},
            c);
        add(frames, "tracker NA", TrackerStatus{}, c);
        addReceived(frames, "CCVS1 25 km/h", Ccvs1{25.0 / 3.6}, 0x00);
        addReceived(frames, "CCVS1 standing", Ccvs1{0.0}, 0x00);
        addReceived(frames, "CCVS1 NA", Ccvs1{}, 0x00);
        addReceived(frames, "VDC2 left", Vdc2{0.4321}, 0x0B);
        addReceived(frames, "VDC2 right", Vdc2{-1.25}, 0x0B);
        addReceived(frames, "VDC2 NA", Vdc2{}, 0x0B);
        addReceived(frames, "speed", SpeedOverGround{3, 1.37}, 0x23);
        addReceived(frames, "speed NA", SpeedOverGround{}, 0x23);
        addReceived(frames, "rate of turn starboard", RateOfTurn{4, 0.123456}, 0x23);
        addReceived(frames, "rate of turn port", RateOfTurn{5, -0.75}, 0x23);
        addReceived(frames, "rate of turn NA", RateOfTurn{}, 0x23);
        add(frames, "heartbeat",
            Heartbeat{2, DaemonState::kRunning, 93784, CameraState::kOk, 10.0, 1,
                      hal::CanBusState::kErrorWarning, DaemonFault::kNone},
            c);
        add(frames, "heartbeat NA", Heartbeat{}, c);
        add(frames, "heartbeat CAN log write failed",
            Heartbeat{3, DaemonState::kDegraded, 120, CameraState::kOk, 9.8, 0,
                      hal::CanBusState::kErrorActive, DaemonFault::kCanLogWrite},
            c);
        add(frames, "heartbeat reload failed",
            Heartbeat{4, DaemonState::kDegraded, 121, CameraState::kOk, 10.0, 0,
                      hal::CanBusState::kErrorActive, DaemonFault::kReloadFailed},
            c);
        add(frames, "diagnostics", CanDiagnostics{5, 17, 3, 1234, 1, 2, 3}, c);
        add(frames, "diagnostics NA", CanDiagnostics{}, c);
        add(frames, "ack accepted", CommandAck{1, AckResult::kAccepted, 2, 9, 42, 0}, c);
        add(frames, "ack rejected", CommandAck{2, AckResult::kBadCrc, {}, {}, {}, 3}, c);
        for (std::uint8_t code = 1; code <= 5; ++code) {
            add(frames, fmt::format("command {}", code),
                Command{static_cast<std::uint8_t>(code + 10), code,
                        code == 2 || code == 5 ? std::optional<std::uint16_t>(code * 11)
                                               : std::nullopt},
                c);
        }
        add(frames, "ack unknown goal", CommandAck{3, AckResult::kUnknownGoal, 6, 4, 0x0102, 0}, c);
        add(frames, "ack goal unreachable", CommandAck{4, AckResult::kGoalUnreachable, 6, 5, 11, 1},
            c);
        add(frames, "command set-goal tag fuel",
            Command{1, static_cast<std::uint8_t>(CommandCode::kSetGoal),
                    encodeGoalArgument({GoalArgument::Kind::kTag, *goalTagCode("fuel")})},
            c);
        add(frames, "command set-goal place 26",
            Command{2, static_cast<std::uint8_t>(CommandCode::kSetGoal),
                    encodeGoalArgument({GoalArgument::Kind::kPlace, 26})},
            c);
        add(frames, "command clear-goal",
            Command{3, static_cast<std::uint8_t>(CommandCode::kClearGoal), std::nullopt}, c);
        for (int status = 0; status <= 5; ++status) {
            GuidanceStatus g;
            g.counter = static_cast<std::uint8_t>(status + 4);
            g.status = static_cast<RouteStatus>(status);
            g.goalPlaceId = 26;
            g.currentPlaceId = 13 + status;
            g.nextPlaceId = 18;
            g.restrictedPlaceId = status == 2 ? std::optional<int>(23) : std::nullopt;
            g.uncertain = status == 1;
            g.restricted = status == 2;
            g.remainingM = 118.4 * status;
            add(frames, fmt::format("guidance status {}", status), g, c);
        }
        add(frames, "guidance status extremes",
            GuidanceStatus{15, RouteStatus::kOnRoute, 250, 0, 250, 250, false, true, 4093.0}, c);
        add(frames, "guidance status NA", GuidanceStatus{}, c);
        add(frames, "guidance waypoint",
            GuidanceWaypoint{9, BearingSource::kPose, 2.3456, 5.4321, 57.3}, c);
        add(frames, "guidance waypoint centroid, pole cap",
            GuidanceWaypoint{10, BearingSource::kCentroid, {}, 6.2831, 6425.5}, c);
        add(frames, "guidance waypoint NA", GuidanceWaypoint{}, c);
        std::string json = "{\n  \"frames\": [\n";
        for (std::size_t i = 0; i < frames.json.size(); ++i) {
            json += frames.json[i] + (i + 1 < frames.json.size() ? ",\n" : "\n");
        }
        json += "  ]\n}\n";
        std::ofstream out(argv[1]);
        out << json;
        if (!out) {
            std::fprintf(stderr, "can_dbc_frames: cannot write %s\n", argv[1]);
            return 1;
        }
        std::printf("can_dbc_frames: wrote %zu frames to %s\n", frames.json.size(), argv[1]);
        if (argc == 3) {
            std::ofstream log(argv[2]);
            MonotonicNs t = 1'000 * kNsPerSecond;
            for (const hal::CanFrame& f : frames.frames) {
                log << hal::formatCandumpLine(f, "can0", t) << "\n";
                t += 10 * kNsPerMillisecond;
            }
            if (!log) {
                std::fprintf(stderr, "can_dbc_frames: cannot write %s\n", argv[2]);
                return 1;
            }
            std::printf("can_dbc_frames: wrote the candump log %s\n", argv[2]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "can_dbc_frames: %s\n", e.what());
        return 1;
    }
    return 0;
}
