// The candump log format of can-utils (`candump -L`, read by `canplayer`,
// `log2asc`), one frame per line:
//
//   (1700000000.123456) can0 19FF5080#0102030405060708     classic, 29-bit id
//   (1700000000.123456) can0 123#DEADBEEF                  classic, 11-bit id
//   (1700000000.123456) can0 123#R                         remote request
//   (1700000000.123456) can0 19FF5080##1001122...          CAN FD (flags nibble, data)
//   (1700000000.123456) can0 20000004#0004000000000000     error frame
//
// CandumpLogBus is a CanBus that appends what it sends to such a log (so a
// user without CAN hardware sees exactly what would be on the bus, and can
// replay it onto a real bus with canplayer) and reads commands from another
// log, following it as it grows (so `camploc can send --log` can feed a
// running daemon).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <camploc/core/result.h>
#include <camploc/hal/can_bus.h>
#include <camploc/hal/unique_fd.h>
#include <camploc/hal/clock.h>

namespace camploc::hal {

struct CandumpRecord {
    MonotonicNs timestampNs = 0;  ///< the "(seconds.micro)" field, microsecond resolution
    std::string interface;
    CanFrame frame;  ///< frame.timestampNs == timestampNs
};

/// Formats one line (without newline). The timestamp is truncated to whole
/// microseconds, as candump writes it.
std::string formatCandumpLine(const CanFrame& frame, std::string_view interface,
                              MonotonicNs timestampNs);
/// Parses one line (without newline); the error says what is wrong with it.
Result<CandumpRecord> parseCandumpLine(std::string_view line);

struct CandumpLogOptions {
    std::string interface = "can0";    ///< the interface name written on each line
    std::filesystem::path outputPath;  ///< appended to (created); empty: sends are discarded
    std::filesystem::path inputPath;   ///< followed as it grows; empty: nothing is received
    bool fd = false;                   ///< allow CAN FD frames
    /// Receive only lines for this interface (e.g. a log of several buses).
    bool filterInterface = false;
};


class CandumpLogBus final : public CanBus {
public:
    /// Opens (creates) the output and opens the input, which must exist.
    /// The clock stamps the lines written; it is borrowed and must outlive
    /// the bus. An input log is read from its beginning.
    static Result<std::unique_ptr<CandumpLogBus>> open(const CandumpLogOptions& options,
                                                       const Clock& clock);

    const std::string& name() const override { return options_.interface; }
    bool fdEnabled() const override { return options_.fd; }
    /// Appends one line with a single write(2) to a file opened O_APPEND, so
    /// concurrent writers never interleave partial lines.
    Status send(const CanFrame& frame) override;
    /// The next complete line of the input. A malformed line is counted
    /// (rxMalformed) and reported as kCorrupt naming file and line number;
    /// the following call goes on with the next line.
    Result<std::optional<CanFrame>> receive() override;
    CanBusStatus status() const override { return tracker_.status(); }
    /// The interface named on the line of the last frame received.
    const std::string& lastInterface() const { return lastInterface_; }

private:
    CandumpLogBus(CandumpLogOptions options, const Clock& clock, UniqueFd out, UniqueFd in);

    CandumpLogOptions options_;
    const Clock& clock_;
    UniqueFd out_;
    UniqueFd in_;
    std::string pending_;  ///< input read but not yet split into lines
    std::uint64_t lineNumber_ = 0;
    std::string lastInterface_;
    CanStatusTracker tracker_;
};

}  // namespace camploc::hal
