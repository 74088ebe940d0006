// camploc can decode | send: the CAN protocol from the command line.
//
//   camploc can decode FILE|--interface IF [--json] [--follow] [--count N] [--duration S]
//   camploc can send COMMAND [ARG] (--log FILE | --interface IF) [--counter N]
//
// Thin front ends over hal (transports) and camploc::can (the codec).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <unistd.h>

#include <camploc/can/bus_load.h>
#include <camploc/can/can_protocol.h>
#include <camploc/can/goal_tags.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/socketcan_bus.h>

#include "commands.h"

namespace camploc::tools {

namespace {

namespace can = camploc::can;

struct CanToolOptions {
    std::string file;
    std::string interface;
    bool json = false;
    bool follow = false;
    long count = 0;        // 0: no limit
    double durationS = 0;  // 0: no limit
    bool fd = false;
    int sourceAddress = 0x80;
    int controllerAddress = 0x27;
    // send
    std::string command;
    int argument = -1;
    std::string tag;   // set-goal --tag
    int counter = -1;  // -1: continue from the log, else 0
    bool corruptCrc = false;
    double ackTimeoutS = 1.0;
    std::string logInterface = "can0";
};

can::ProtocolConfig protocolOf(const CanToolOptions& o) {
    can::ProtocolConfig c;
    c.sourceAddress = static_cast<std::uint8_t>(o.sourceAddress);
    c.controllerAddress = static_cast<std::uint8_t>(o.controllerAddress);
    return c;
}

/// JSON string literal (names from our tables and interface names).
std::string jsonString(std::string_view s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
            out += c;
        }
    }
    return out + "\"";
}

/// The name of an enumerated signal value, or empty.
std::string valueName(std::string_view message, std::string_view signal, double value) {
    const auto v = static_cast<int>(value);
    if (signal == "Mode" && v <= 5) {
        return std::string(toString(static_cast<can::LocalizationMode>(v)));
    }
    if (signal == "DaemonState" && v <= 4) {
        return std::string(toString(static_cast<can::DaemonState>(v)));
    }
    if (signal == "CameraState" && v <= 4) {
        return std::string(toString(static_cast<can::CameraState>(v)));
    }
    if (signal == "BusState" && v <= 3) {
        return std::string(toString(static_cast<hal::CanBusState>(v)));
    }
    if (signal == "Result" && v <= 7) {
        return std::string(toString(static_cast<can::AckResult>(v)));
    }
    if (signal == "CommandCode" && v >= 1 && v <= 7) {
        return std::string(toString(static_cast<can::CommandCode>(v)));
    }
    if (signal == "Reference" && message == "VesselHeading" && v <= 1) {
        return v == 0 ? "true" : "magnetic";
    }
    if (signal == "Restricted" && message == "GuidanceStatus" && v <= 1) {
        return v == 1 ? "in-or-about-to-enter-restricted" : "clear";
    }
    if (signal == "Restricted" && v <= 1) {
        return v == 1 ? "in-or-next-to-restricted" : "clear";
    }
    if (signal == "Status" && message == "GuidanceStatus" && v <= 5) {
        return std::string(toString(static_cast<can::RouteStatus>(v)));
    }
    if (signal == "Uncertain" && v <= 1) {
        return v == 1 ? "split-belief" : "certain";
    }
    if (signal == "BearingSource" && v <= 1) {
        return v == 0 ? "pose" : "place-centroid";
    }
    return {};
}

std::string hexData(const hal::CanFrame& f) {
    std::string s;
    for (std::uint8_t b : f.payload()) {
        s += fmt::format("{:02X}", b);
    }
    return s;
}

struct DecodeTally {
    std::uint64_t frames = 0;
    std::uint64_t ours = 0;
    std::uint64_t other = 0;
    std::uint64_t badCrc = 0;
    std::uint64_t errorFrames = 0;
    std::uint64_t malformed = 0;
};

void printFrame(const hal::CanFrame& f, const std::string& iface, bool json, DecodeTally* tally) {
    ++tally->frames;
    const double t = nsToSeconds(f.timestampNs);
    const std::string id = f.extended ? fmt::format("{:08X}", f.id) : fmt::format("{:03X}", f.id);
    if (f.error) {
        ++tally->errorFrames;
        if (json) {
            fmt::print(
                "{{\"t\": {:.6f}, \"interface\": {}, \"error_frame\": true, \"class\": {}, "
                "\"data\": \"{}\"}}\n",
                t, jsonString(iface), f.id, hexData(f));
        } else {
            fmt::print("({:.6f}) {} error frame class 0x{:08X} data {}\n", t, iface, f.id,
                       hexData(f));
        }
        return;
    }
    const Result<can::DecodedMessage> m = can::decodeAny(f);
    if (!m) {
        ++tally->other;
        if (json) {
            fmt::print(
                "{{\"t\": {:.6f}, \"interface\": {}, \"id\": \"{}\", \"message\": null, "
                "\"data\": \"{}\", \"note\": {}}}\n",
                t, jsonString(iface), id, hexData(f), jsonString(m.error().message));
        } else {
            fmt::print("({:.6f}) {} {}#{} ({})\n", t, iface, id, hexData(f), m.error().message);
        }
        return;
    }
    ++tally->ours;
    tally->badCrc += m->crcValid ? 0 : 1;
    std::string fields;
    for (const can::DecodedSignal& s : m->signals) {
        const std::string name(s.spec->name);
        std::string text;
        if (!s.value) {
            text = json ? "null" : "n/a";
        } else if (name == "CRC" || name == "Counter") {
            text = fmt::format("{}", s.raw);
        } else {
            text = fmt::format("{:.10g}", *s.value);
            const std::string label = valueName(m->spec->name, name, *s.value);
            if (!label.empty() && !json) {
                text += "(" + label + ")";
            }
        }
        if (json) {
            fields += fmt::format("{}{}: {}", fields.empty() ? "" : ", ", jsonString(name), text);
        } else {
            fields += fmt::format(
                " {}={}{}", name, text,
                s.value && !s.spec->unit.empty() ? " " + std::string(s.spec->unit) : "");
        }
    }
    if (json) {
        fmt::print(
            "{{\"t\": {:.6f}, \"interface\": {}, \"id\": \"{}\", \"pgn\": {}, \"source\": "
            "{}, \"priority\": {}, \"message\": {}, \"crc_ok\": {}, \"signals\": {{{}}}}}\n",
            t, jsonString(iface), id, m->id.pgn, m->id.source, m->id.priority,
            jsonString(m->spec->name), m->crcValid ? "true" : "false", fields);
    } else {
        fmt::print("({:.6f}) {} {} {} from 0x{:02X}{}:{}\n", t, iface, id, m->spec->name,
                   m->id.source,
                   m->spec->protectedByCrc ? (m->crcValid ? " crc ok" : " BAD CRC") : "", fields);
    }
}

void runDecode(const CanToolOptions& o) {
    if (o.file.empty() == o.interface.empty()) {
        throw CLI::ValidationError("give either a candump log FILE or --interface, not both");
    }
    hal::SystemClock clock;
    std::unique_ptr<hal::CanBus> bus;
    const hal::CandumpLogBus* log = nullptr;
    if (!o.file.empty()) {
        hal::CandumpLogOptions lo;
        lo.inputPath = o.file;
        lo.fd = true;  // show FD frames in logs too
        Result<std::unique_ptr<hal::CandumpLogBus>> b = hal::CandumpLogBus::open(lo, clock);
        if (!b) {
            throw std::runtime_error(b.error().message);
        }
        log = b->get();
        bus = std::move(b).value();
    } else {
        Result<std::unique_ptr<hal::SocketCanBus>> b = hal::SocketCanBus::open(o.interface, o.fd);
        if (!b) {
            throw std::runtime_error(b.error().message);
        }
        bus = std::move(b).value();
    }
    DecodeTally tally;
    const MonotonicNs start = clock.nowNs();
    const bool live = !o.interface.empty() || o.follow;
    while (o.count <= 0 || tally.frames < static_cast<std::uint64_t>(o.count)) {
        if (o.durationS > 0 && nsToSeconds(clock.nowNs() - start) >= o.durationS) {
            break;
        }
        Result<std::optional<hal::CanFrame>> r = bus->receive();
        if (!r) {
            if (r.error().code != ErrorCode::kCorrupt) {
                throw std::runtime_error(r.error().message);
            }
            ++tally.malformed;
            fmt::print(stderr, "camploc: {}\n", r.error().message);
            continue;
        }
        if (!r->has_value()) {
            if (!live) {
                break;  // end of the log
            }
            ::usleep(2000);
            continue;
        }
        printFrame(**r, log != nullptr ? log->lastInterface() : o.interface, o.json, &tally);
        std::fflush(stdout);
    }
    fmt::print(stderr,
               "camploc can decode: {} frames: {} camploc ({} with a bad CRC), {} other, {} error "
               "frames, {} malformed lines\n",
               tally.frames, tally.ours, tally.badCrc, tally.other, tally.errorFrames,
               tally.malformed);
    exitCode() = tally.malformed > 0 || tally.badCrc > 0 ? 1 : 0;
}

/// The counter after the last command in a candump log, or 0.
std::uint8_t nextCounterFromLog(const std::filesystem::path& path,
                                const can::ProtocolConfig& config) {
    std::ifstream in(path);
    std::optional<std::uint8_t> last;
    for (std::string line; std::getline(in, line);) {
        const Result<hal::CandumpRecord> r = hal::parseCandumpLine(line);
        if (!r || !r->frame.extended || r->frame.error) {
            continue;
        }
        const can::J1939Id id = can::parseJ1939Id(r->frame.id);
        if (id.pgn == can::kPgnCommand && id.destination == config.sourceAddress &&
            r->frame.length == 8) {
            last = static_cast<std::uint8_t>(r->frame.data[0] & 0x0F);
        }
    }
    return last ? static_cast<std::uint8_t>((*last + 1) & 0x0F) : 0;
}

void runSend(const CanToolOptions& o) {
    if (o.file.empty() == o.interface.empty()) {
        throw CLI::ValidationError("give either --log FILE or --interface, not both");
    }
    const can::ProtocolConfig config = protocolOf(o);
    can::Command command;
    bool needsArg = false;
    if (o.command == "reset-belief") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kResetBelief);
    } else if (o.command == "set-prior-place") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kSetPriorPlace);
        needsArg = true;
    } else if (o.command == "pause") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kPause);
    } else if (o.command == "resume") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kResume);
    } else if (o.command == "select-site-map") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kSelectSiteMap);
        needsArg = true;
    } else if (o.command == "set-goal") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kSetGoal);
    } else if (o.command == "clear-goal") {
        command.code = static_cast<std::uint8_t>(can::CommandCode::kClearGoal);
    } else {
        throw CLI::ValidationError("unknown command '" + o.command +
                                   "' (reset-belief, set-prior-place, pause, resume, "
                                   "select-site-map, set-goal, clear-goal)");
    }
    if (o.command == "set-goal") {
        if ((o.argument >= 0) == !o.tag.empty()) {
            throw CLI::ValidationError("set-goal needs a place id 0..250 or --tag NAME (not both)");
        }
        can::GoalArgument goal{can::GoalArgument::Kind::kPlace,
                               static_cast<std::uint8_t>(std::max(o.argument, 0))};
        if (!o.tag.empty()) {
            const std::optional<std::uint8_t> code = can::goalTagCode(o.tag);
            if (!code) {
                std::string known;
                for (const can::GoalTagCode& t : can::goalTagCodes()) {
                    known += (known.empty() ? "" : ", ") + std::string(t.tag);
                }
                throw CLI::ValidationError("--tag: unknown goal tag '" + o.tag + "' (" + known +
                                           ")");
            }
            goal = {can::GoalArgument::Kind::kTag, *code};
        }
        command.argument = can::encodeGoalArgument(goal);
    } else {
        if (!o.tag.empty()) {
            throw CLI::ValidationError("--tag is for set-goal only");
        }
        if (needsArg != (o.argument >= 0)) {
            throw CLI::ValidationError(needsArg ? o.command + " needs an argument in [0, 250]"
                                                : o.command + " takes no argument");
        }
        if (needsArg) {
            command.argument = static_cast<std::uint16_t>(o.argument);
        }
    }
    if (o.counter >= 0) {
        command.counter = static_cast<std::uint8_t>(o.counter);
    } else if (!o.file.empty() && std::filesystem::is_regular_file(o.file)) {
        // Only a regular file has earlier commands: a device such as
        // /dev/full reads as endless zeros.
        command.counter = nextCounterFromLog(o.file, config);
    }
    Result<hal::CanFrame> frame = can::encode(command, config);
    if (!frame) {
        throw std::runtime_error(frame.error().message);
    }
    if (o.corruptCrc) {
        frame->data[7] ^= 0xFF;
    }
    hal::SystemClock clock;
    if (!o.file.empty()) {
        hal::CandumpLogOptions lo;
        lo.interface = o.logInterface;
        lo.outputPath = o.file;
        Result<std::unique_ptr<hal::CandumpLogBus>> bus = hal::CandumpLogBus::open(lo, clock);
        if (!bus) {
            throw std::runtime_error(bus.error().message);
        }
        if (Status s = (*bus)->send(*frame); !s) {
            throw std::runtime_error(s.error().message);
        }
        fmt::print("appended {} (counter {}) to {}: {:08X}#{}\n", o.command, command.counter,
                   o.file, frame->id, hexData(*frame));
        return;
    }
    Result<std::unique_ptr<hal::SocketCanBus>> bus = hal::SocketCanBus::open(o.interface, false);
    if (!bus) {
        throw std::runtime_error(bus.error().message);
    }
    if (Status s = (*bus)->send(*frame); !s) {
        throw std::runtime_error(s.error().message);
    }
    fmt::print("sent {} (counter {}) on {}; waiting {:.1f} s for the acknowledgement\n", o.command,
               command.counter, o.interface, o.ackTimeoutS);
    const MonotonicNs deadline = clock.nowNs() + secondsToNs(o.ackTimeoutS);
    while (clock.nowNs() < deadline) {
        Result<std::optional<hal::CanFrame>> r = (*bus)->receive();
        if (r && r->has_value() && (*r)->extended && !(*r)->error &&
            can::parseJ1939Id((*r)->id).pgn == can::kPgnCommandAck &&
            can::parseJ1939Id((*r)->id).source == config.sourceAddress) {
            const Result<can::CommandAck> ack = can::decodeCommandAck(**r);
            if (ack) {
                fmt::print("acknowledged: {} (command counter {})\n", toString(ack->result),
                           ack->commandCounter ? std::to_string(*ack->commandCounter) : "n/a");
                exitCode() = ack->result == can::AckResult::kAccepted ? 0 : 1;
                return;
            }
        }
        ::usleep(2000);
    }
    fmt::print(stderr, "camploc: no acknowledgement from 0x{:02X} within {:.1f} s\n",
               config.sourceAddress, o.ackTimeoutS);
    exitCode() = 1;
}

void addAddressOptions(CLI::App* cmd, CanToolOptions& o) {
    cmd->add_option("--source-address", o.sourceAddress, "camploc's J1939 source address")
        ->check(CLI::Range(0, 253))
        ->capture_default_str();
    cmd->add_option("--controller-address", o.controllerAddress,
                    "the vehicle controller's source address")
        ->check(CLI::Range(0, 253))
        ->capture_default_str();
}

}  // namespace

void runBusLoad(const std::vector<double>& bitRates) {
    const can::FrameBits bits = can::classicFrameBits(true, 8);
    fmt::print("message              PGN     rate Hz\n");
    for (const can::MessageSpec& m : can::allMessages()) {
        fmt::print("{:<20} 0x{:05X} {:>7}\n", m.name, m.pgn,
                   m.defaultRateHz > 0 ? fmt::format("{:g}", m.defaultRateHz) : "event");
    }
    fmt::print("extended 8-byte frame: {} bits, {} with worst-case stuffing\n", bits.nominal,
               bits.worstCase);
    for (double rate : bitRates) {
        const can::BusLoad load = can::defaultBusLoad(rate);
        fmt::print(
            "{:g} kbit/s: {:g} frames/s, {:g} bit/s = {:.2f} % nominal, {:g} bit/s = {:.2f} % "
            "worst case\n",
            rate / 1000, load.framesPerSecond, load.nominalBitsPerSecond, 100 * load.nominalShare,
            load.worstCaseBitsPerSecond, 100 * load.worstCaseShare);
    }
}

void registerCanCommands(CLI::App& app) {
    CLI::App* can = app.add_subcommand("can", "the camploc CAN protocol (decode, send commands)")
                        ->require_subcommand(1);
    auto opts = std::make_shared<CanToolOptions>();

    CLI::App* decode = can->add_subcommand(
        "decode", "decode a candump log (candump -L format) or a live SocketCAN interface");
    decode->add_option("file", opts->file, "candump log file")->check(CLI::ExistingFile);
    decode->add_option("-i,--interface", opts->interface, "live SocketCAN interface, e.g. can0");
    decode->add_flag("--json", opts->json, "one JSON object per frame (JSON Lines)");
    decode->add_flag("-f,--follow", opts->follow, "keep reading the log as it grows");
    decode->add_option("-n,--count", opts->count, "stop after N frames")
        ->check(CLI::PositiveNumber);
    decode->add_option("--duration", opts->durationS, "stop after S seconds")
        ->check(CLI::PositiveNumber);
    decode->add_flag("--fd", opts->fd, "receive CAN FD frames on the interface");
    decode->callback([opts] { runDecode(*opts); });

    CLI::App* send = can->add_subcommand(
        "send", "send a vehicle-controller command to camploc (to an interface or a candump log)");
    send->add_option("command", opts->command,
                     "reset-belief | set-prior-place | pause | resume | select-site-map | "
                     "set-goal | clear-goal")
        ->required();
    send->add_option("argument", opts->argument, "place id or map slot, 0..250")
        ->check(CLI::Range(0, 250));
    std::string tagList;
    for (const can::GoalTagCode& t : can::goalTagCodes()) {
        tagList += (tagList.empty() ? "" : ", ") + std::string(t.tag);
    }
    send->add_option("--tag", opts->tag,
                     "set-goal: the goal is the nearest place with this tag (" + tagList + ")");
    send->add_option("-l,--log", opts->file, "append the frame to this candump log");
    send->add_option("-i,--interface", opts->interface, "send on this SocketCAN interface");
    send->add_option("--counter", opts->counter,
                     "rolling counter 0..15 (default: after the last command in the log, else 0)")
        ->check(CLI::Range(0, 15));
    send->add_option("--log-interface", opts->logInterface, "interface name written in the log")
        ->capture_default_str();
    send->add_flag("--corrupt-crc", opts->corruptCrc,
                   "send a deliberately bad CRC (tests the receiver's rejection)");
    send->add_option("--ack-timeout", opts->ackTimeoutS, "seconds to wait for the acknowledgement")
        ->capture_default_str();
    addAddressOptions(send, *opts);
    send->callback([opts] { runSend(*opts); });

    auto rates = std::make_shared<std::vector<double>>(std::vector<double>{250'000, 500'000});
    CLI::App* load = can->add_subcommand(
        "bus-load", "the bus load of the default message rates (stuffing worst case included)");
    load->add_option("--bitrate", *rates, "bit rates in bit/s")
        ->check(CLI::Range(10'000.0, 1'000'000.0))
        ->capture_default_str();
    load->callback([rates] { runBusLoad(*rates); });
}

}  // namespace camploc::tools
