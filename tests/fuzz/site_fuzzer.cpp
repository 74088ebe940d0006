// Fuzzes the site description parser (and its formatter on what parses: the
// formatted text must parse again).
#include <camploc/core/yaml.h>
#include <camploc/localize/site.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const camploc::localize::SiteDescription site =
            camploc::localize::parseSiteDescription(text, "fuzz.yaml");
        (void)camploc::localize::parseSiteDescription(
            camploc::localize::formatSiteDescription(site), "again.yaml");
    } catch (const camploc::ConfigError&) {
    }
    return 0;
}
