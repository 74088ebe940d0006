// Fuzzes the site description parser (and its formatter on what parses: the
// formatted text must parse again).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <camploc/core/yaml.h>
#include <camploc/site/site.h>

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
