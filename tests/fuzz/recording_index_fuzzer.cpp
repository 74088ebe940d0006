// Fuzzes the recording index line and header parsers; they return errors and
// never throw. A line that parses must format back to a line that parses to
// the same entry.
#include <camploc/hal/recording.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    camploc::Result<camploc::hal::RecordingEntry> e = camploc::hal::parseIndexLine(text);
    if (e.ok()) {
        camploc::Result<camploc::hal::RecordingEntry> again =
            camploc::hal::parseIndexLine(camploc::hal::formatIndexLine(*e));
        if (!again.ok() || again->sequence != e->sequence || again->file != e->file) {
            std::abort();
        }
    }
    (void)camploc::hal::parseRecordingHeader(text, "fuzz.yaml");
    return 0;
}
