// Commands from the vehicle controller: validation, counting and acknowledgement.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <camploc/can/can_protocol.h>
#include <camploc/core/log.h>
#include <camploc/hal/can_bus.h>

namespace camploc::can {

struct CommandStats {
    std::uint64_t accepted = 0;
    std::uint64_t badCrc = 0;
    std::uint64_t badCounter = 0;
    std::uint64_t unknownCommand = 0;
    std::uint64_t wrongLength = 0;
    std::uint64_t invalidArgument = 0;
    /// Set-goal commands acted on with kUnknownGoal / kGoalUnreachable (not rejections).
    std::uint64_t goalWithoutRoute = 0;
    std::uint64_t rejected() const {
        return badCrc + badCounter + unknownCommand + wrongLength + invalidArgument;
    }
};

struct CommandOutcome {
    AckResult result = AckResult::kAccepted;
    std::optional<Command> command;  ///< set only when actedOn(result): act on this
    hal::CanFrame ackFrame;          ///< the acknowledgement to send
    std::string reason;              ///< why it was rejected or has no route (empty when accepted)
};

/// Validates commands addressed to camploc. Counter rule: after the first
/// valid command, each must carry the previous counter + 1 (mod 16); a
/// repeat or a jump is rejected as a bad counter and its counter becomes the
/// new reference, so a restarted controller is back in step with its next
/// command. Rejections are counted and logged (category "can.commands"),
/// never acted on; every command frame is acknowledged.
///
/// A command that passed these checks can be checked further by the part of
/// the daemon that knows the site (setCommandCheck): e.g. a set-goal for a
/// place the site does not have is acknowledged as kUnknownGoal.
class CommandReceiver {
public:
    /// The result of a site-level check: kAccepted, or the ack result and why.
    struct CheckResult {
        AckResult result = AckResult::kAccepted;
        std::string reason;
    };
    using CommandCheck = std::function<CheckResult(const Command&)>;

    explicit CommandReceiver(ProtocolConfig config, LogLevel logThreshold = LogLevel::kInfo);
    /// Called for every command that passed the protocol checks, before it
    /// is acknowledged. A result for which actedOn() is false rejects it.
    void setCommandCheck(CommandCheck check) { check_ = std::move(check); }
    /// nullopt when the frame is not a command to us (other bus traffic).
    std::optional<CommandOutcome> handle(const hal::CanFrame& frame);
    const CommandStats& stats() const { return stats_; }

private:
    CommandOutcome reject(AckResult result, std::optional<Command> echo, std::string reason);

    ProtocolConfig config_;
    Logger log_;
    CommandStats stats_;
    std::optional<std::uint8_t> lastCounter_;
    RollingCounter ackCounter_;
    CommandCheck check_;
};

}  // namespace camploc::can
