// Numbers from text: the whole of a field or a YAML scalar, or nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace camploc {

/// The whole of `text` as a finite double: empty when `text` is empty, has
/// anything after the number, is out of range, NaN or infinite.
std::optional<double> parseFiniteDouble(const std::string& text);

/// The whole of `text` as a base-10 integer: empty when `text` is empty, has
/// anything after the number, or is out of the range of std::int64_t.
std::optional<std::int64_t> parseInt64(const std::string& text);

}  // namespace camploc
