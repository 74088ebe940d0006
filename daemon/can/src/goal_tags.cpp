#include <array>

#include <fmt/format.h>

#include <camploc/can/goal_tags.h>

namespace camploc::can {

namespace {

// The set-goal tag codes (docs/can-protocol.md).
constexpr std::array kGoalTags = {
    GoalTagCode{1, "fuel"},    GoalTagCode{2, "unload"},    GoalTagCode{3, "garage"},
    GoalTagCode{4, "parking"}, GoalTagCode{5, "main-dome"}, GoalTagCode{6, "shelter"},
    GoalTagCode{7, "cargo"},   GoalTagCode{8, "stores"},    GoalTagCode{9, "science"},
    GoalTagCode{10, "power"},  GoalTagCode{11, "comms"},    GoalTagCode{12, "runway"},
};

}  // namespace

// --- goals ---

std::span<const GoalTagCode> goalTagCodes() {
    return kGoalTags;
}

std::optional<std::string_view> goalTagName(std::uint8_t code) {
    for (const GoalTagCode& t : kGoalTags) {
        if (t.code == code) {
            return t.tag;
        }
    }
    return std::nullopt;
}

std::optional<std::uint8_t> goalTagCode(std::string_view tag) {
    for (const GoalTagCode& t : kGoalTags) {
        if (t.tag == tag) {
            return t.code;
        }
    }
    return std::nullopt;
}

std::uint16_t encodeGoalArgument(const GoalArgument& goal) {
    return static_cast<std::uint16_t>((static_cast<unsigned>(goal.kind) << 8) | goal.value);
}

Result<GoalArgument> decodeGoalArgument(std::uint16_t argument) {
    const unsigned kind = argument >> 8;
    const auto value = static_cast<std::uint8_t>(argument & 0xFF);
    if (kind == 0) {
        if (value > 250) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("set-goal: place id {} is outside [0, 250]", value));
        }
        return GoalArgument{GoalArgument::Kind::kPlace, value};
    }
    if (kind == 1) {
        if (!goalTagName(value)) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("set-goal: unknown tag code {}", value));
        }
        return GoalArgument{GoalArgument::Kind::kTag, value};
    }
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("set-goal: argument 0x{:04X} is neither a place (0x00nn) nor a tag "
                            "(0x01nn)",
                            argument));
}

}  // namespace camploc::can
