// Which CAN transport to use, from configuration. The daemon embeds this as
// the `can:` section of its file; the tools build it from their options.
//
//   can:
//     transport: socketcan        # socketcan | candump | memory
//     interface: can0             # SocketCAN interface / name on log lines
//     fd: false                   # CAN FD (CAN_RAW_FD_FRAMES)
//     log:                        # candump: the bus itself; others: a copy beside it
//       output: camploc-can.log   # frames we send are appended here
//       input: commands.log       # candump only, optional; commands are read (followed)
//     memory_tx_queue: 64         # memory transport only: frames before ENOBUFS
//
// Relative log paths are relative to the configuration file's folder.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <camploc/core/result.h>
#include <camploc/core/yaml.h>
#include <camploc/hal/can_bus.h>
#include <camploc/hal/clock.h>

namespace camploc::hal {

enum class CanTransport { kSocketCan, kCandumpLog, kMemory };
std::string_view toString(CanTransport transport);

struct CanConfig {
    CanTransport transport = CanTransport::kSocketCan;
    std::string interface = "can0";
    bool fd = false;
    std::filesystem::path logOutput;
    std::filesystem::path logInput;
    std::size_t memoryTxQueue = 64;
};

/// Reads a `can:` map (every key validated, unknown keys rejected). Throws
/// ConfigError naming file, line and key.
CanConfig parseCanConfig(YamlMap map);

/// Opens the configured transport. The clock is borrowed (candump timestamps).
Result<std::unique_ptr<CanBus>> openCanBus(const CanConfig& config, const Clock& clock);

}  // namespace camploc::hal
