// Progress of long offline work (map building, evaluation): a callback the
// front end turns into a progress line.
#pragma once

#include <cstddef>
#include <functional>
#include <string_view>

namespace camploc {

/// Called as work progresses: stage name, items done, items in total.
using ProgressFn = std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;

}  // namespace camploc
