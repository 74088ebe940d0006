// Fuzzes the daemon configuration parser: any input either parses or is a
// ConfigError; anything else escaping, or a sanitizer report, is a bug.
#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)camploc::daemon::parseDaemonConfig(text, "fuzz.yaml");
    } catch (const camploc::ConfigError&) {
    }
    return 0;
}
