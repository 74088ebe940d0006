// The set-goal command's argument: a place id or a site tag by its code.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include <camploc/core/result.h>

namespace camploc::can {

/// The goal tag code table (docs/can-protocol.md): code -> site tag.
/// "restricted" is never a goal and has no code.
struct GoalTagCode {
    std::uint8_t code;
    std::string_view tag;
};
std::span<const GoalTagCode> goalTagCodes();
std::optional<std::string_view> goalTagName(std::uint8_t code);
std::optional<std::uint8_t> goalTagCode(std::string_view tag);

/// A set-goal argument: the high byte says what the low byte is
/// (0: a place id 0..250, 1: a tag code from goalTagCodes()).
struct GoalArgument {
    enum class Kind : std::uint8_t { kPlace = 0, kTag = 1 };
    Kind kind = Kind::kPlace;
    std::uint8_t value = 0;
};
std::uint16_t encodeGoalArgument(const GoalArgument& goal);
/// kInvalidArgument (naming the problem) for an unknown kind, a place id
/// above 250 or a tag code not in the table.
Result<GoalArgument> decodeGoalArgument(std::uint16_t argument);

}  // namespace camploc::can
