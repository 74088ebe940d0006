// Fuzzes the candump log parser: every line of the input through
// hal::parseCandumpLine (errors, never a crash or undefined behaviour); a
// line that parses must give a frame the bus accepts as well formed, and its
// formatCandumpLine text must parse back to the same frame, interface and
// timestamp. The whole input is also read through CandumpLogBus (an
// in-memory file), which splits lines and counts the malformed ones.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <sys/mman.h>
#include <unistd.h>

#include <camploc/hal/candump.h>
#include <camploc/hal/clock.h>

namespace {

void checkLine(std::string_view line) {
    camploc::Result<camploc::hal::CandumpRecord> record = camploc::hal::parseCandumpLine(line);
    if (!record) {
        return;
    }
    const camploc::hal::CanFrame& frame = record->frame;
    if (!frame.error && !camploc::hal::validateFrame(frame, /*fdAllowed=*/true)) {
        std::abort();  // the parser accepted a frame no bus could carry
    }
    const std::string again =
        camploc::hal::formatCandumpLine(frame, record->interface, record->timestampNs);
    camploc::Result<camploc::hal::CandumpRecord> back = camploc::hal::parseCandumpLine(again);
    if (!back || !camploc::hal::sameContent(back->frame, frame) ||
        back->interface != record->interface || back->timestampNs != record->timestampNs) {
        std::abort();  // format and parse disagree
    }
}

void readThroughBus(const std::uint8_t* data, std::size_t size) {
    const int fd = ::memfd_create("candump-fuzz", MFD_CLOEXEC);
    if (fd < 0) {
        return;
    }
    if (size > 0 && ::write(fd, data, size) != static_cast<ssize_t>(size)) {
        ::close(fd);
        return;
    }
    camploc::hal::SimulatedClock clock;
    camploc::hal::CandumpLogOptions options;
    options.inputPath = "/proc/self/fd/" + std::to_string(fd);
    options.fd = (size > 0 && (data[0] & 1) != 0);
    options.filterInterface = (size > 0 && (data[0] & 2) != 0);
    auto bus = camploc::hal::CandumpLogBus::open(options, clock);
    ::close(fd);  // the bus opened its own descriptor
    if (!bus) {
        return;
    }
    // Each call consumes at least one line or reports the end of the input.
    for (std::size_t calls = 0; calls <= size + 1; ++calls) {
        auto frame = (*bus)->receive();
        if (frame && !frame->has_value()) {
            return;
        }
    }
    std::abort();  // receive() kept returning without reaching the end
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string_view::npos) {
            end = text.size();
        }
        checkLine(text.substr(start, end - start));
        start = end + 1;
    }
    readThroughBus(data, size);
    return 0;
}
