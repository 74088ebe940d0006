#include <fmt/format.h>

#include <camploc/can/command_receiver.h>
#include <camploc/can/goal_tags.h>

namespace camploc::can {

// --- CommandReceiver ---

CommandReceiver::CommandReceiver(ProtocolConfig config, LogLevel logThreshold)
    : config_(config), log_("can.commands", logThreshold) {}

CommandOutcome CommandReceiver::reject(AckResult result, std::optional<Command> echo,
                                       std::string reason) {
    switch (result) {
        case AckResult::kBadCrc:
            ++stats_.badCrc;
            break;
        case AckResult::kBadCounter:
            ++stats_.badCounter;
            break;
        case AckResult::kUnknownCommand:
            ++stats_.unknownCommand;
            break;
        case AckResult::kWrongLength:
            ++stats_.wrongLength;
            break;
        case AckResult::kInvalidArgument:
            ++stats_.invalidArgument;
            break;
        case AckResult::kAccepted:
        case AckResult::kUnknownGoal:
        case AckResult::kGoalUnreachable:
            break;
    }
    log_.warning("rejected command: {} ({} rejected so far)", reason, stats_.rejected());
    CommandOutcome out;
    out.result = result;
    out.reason = std::move(reason);
    CommandAck ack;
    ack.counter = ackCounter_.next();
    ack.result = result;
    if (echo) {
        ack.commandCode =
            echo->code <= 250 ? std::optional<std::uint8_t>(echo->code) : std::nullopt;
        ack.commandCounter = echo->counter;
        // A raw argument in the J1939 reserved range (above 0xFAFF) cannot be
        // echoed: it would make the acknowledgement unencodable.
        ack.argument = echo->argument && *echo->argument <= maxEchoedArgumentRaw() ? echo->argument
                                                                                   : std::nullopt;
    }
    ack.rejectedTotal = static_cast<std::int64_t>(stats_.rejected());
    if (Result<hal::CanFrame> frame = encode(ack, config_)) {
        out.ackFrame = *frame;
    }
    return out;
}

std::optional<CommandOutcome> CommandReceiver::handle(const hal::CanFrame& frame) {
    if (!frame.extended || frame.error || frame.remote) {
        return std::nullopt;
    }
    const J1939Id id = parseJ1939Id(frame.id);
    if (id.pgn != kPgnCommand || id.destination != config_.sourceAddress ||
        (config_.controllerAddress != 0xFF && id.source != config_.controllerAddress)) {
        return std::nullopt;
    }
    if (frame.length != 8 || frame.fd) {
        return reject(AckResult::kWrongLength, std::nullopt,
                      fmt::format("{} data bytes (expected 8)", frame.length));
    }
    // Raw fields for the echo, even when the CRC says they cannot be trusted.
    Command raw;
    raw.counter = static_cast<std::uint8_t>(frame.data[0] & 0x0F);
    raw.code = frame.data[1];
    const auto rawArg = static_cast<std::uint16_t>(frame.data[2] | (frame.data[3] << 8));
    raw.argument = rawArg == 0xFFFF ? std::nullopt : std::optional<std::uint16_t>(rawArg);
    const std::uint8_t expectedCrc = messageCrc(kPgnCommand, frame.payload());
    if (frame.data[7] != expectedCrc) {
        return reject(AckResult::kBadCrc, raw,
                      fmt::format("bad CRC {:02X} (expected {:02X})", frame.data[7], expectedCrc));
    }
    Result<Command> command = decodeCommand(frame);
    if (!command) {
        return reject(AckResult::kBadCrc, raw, command.error().message);
    }
    if (lastCounter_ && command->counter != ((*lastCounter_ + 1) & 0x0F)) {
        const std::uint8_t expected = static_cast<std::uint8_t>((*lastCounter_ + 1) & 0x0F);
        lastCounter_ = command->counter;
        return reject(AckResult::kBadCounter, *command,
                      fmt::format("counter {} (expected {})", command->counter, expected));
    }
    lastCounter_ = command->counter;
    const auto code = static_cast<CommandCode>(command->code);
    switch (code) {
        case CommandCode::kResetBelief:
        case CommandCode::kPause:
        case CommandCode::kResume:
        case CommandCode::kClearGoal:
            break;
        case CommandCode::kSetGoal: {
            if (!command->argument) {
                return reject(AckResult::kInvalidArgument, *command,
                              "set-goal needs a place (0x00nn) or tag (0x01nn) argument");
            }
            Result<GoalArgument> goal = decodeGoalArgument(*command->argument);
            if (!goal) {
                return reject(AckResult::kInvalidArgument, *command, goal.error().message);
            }
            break;
        }
        case CommandCode::kSetPriorPlace:
        case CommandCode::kSelectSiteMap:
            if (!command->argument || *command->argument > 250) {
                return reject(AckResult::kInvalidArgument, *command,
                              fmt::format("{} needs an argument in [0, 250]", toString(code)));
            }
            break;
        default:
            return reject(AckResult::kUnknownCommand, *command,
                          fmt::format("unknown command code {}", command->code));
    }
    CheckResult check;
    if (check_) {
        check = check_(*command);
        if (!actedOn(check.result)) {
            return reject(check.result, *command, std::move(check.reason));
        }
    }
    if (check.result == AckResult::kAccepted) {
        ++stats_.accepted;
        log_.info("accepted command {} (argument {})", toString(code),
                  command->argument ? std::to_string(*command->argument) : std::string("none"));
    } else {
        ++stats_.goalWithoutRoute;
        log_.warning("command {} acted on as {}: {}", toString(code), toString(check.result),
                     check.reason);
    }
    CommandOutcome out;
    out.result = check.result;
    out.reason = check.reason;
    out.command = *command;
    CommandAck ack;
    ack.counter = ackCounter_.next();
    ack.result = check.result;
    ack.commandCode = command->code;
    ack.commandCounter = command->counter;
    ack.argument = command->argument;
    ack.rejectedTotal = static_cast<std::int64_t>(stats_.rejected());
    if (Result<hal::CanFrame> f = encode(ack, config_)) {
        out.ackFrame = *f;
    }
    return out;
}

}  // namespace camploc::can
