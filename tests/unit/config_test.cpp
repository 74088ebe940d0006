#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace camploc::daemon {
namespace {

using ::testing::HasSubstr;

std::string errorOf(const std::string& text) {
    try {
        parseDaemonConfig(text, "/etc/camploc/camplocd.yaml");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(DaemonConfig, ExampleConfigurationLoads) {
    const DaemonConfig c = loadDaemonConfig(CAMPLOC_SOURCE_DIR "/config/camplocd.yaml");
    EXPECT_DOUBLE_EQ(c.loop.rateHz, 10.0);
    EXPECT_EQ(c.log.defaultLevel, LogLevel::kInfo);
    EXPECT_EQ(c.mapPath, "/var/lib/camploc/site.map");
}

TEST(DaemonConfig, RelativeMapPathIsRelativeToTheConfigFile) {
    const DaemonConfig c = parseDaemonConfig("map: maps/camp.map\n", "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.mapPath, "/etc/camploc/maps/camp.map");
    EXPECT_DOUBLE_EQ(c.loop.rateHz, 10.0) << "the loop rate defaults to 10 Hz";
}

TEST(DaemonConfig, ErrorsNameFileLineKeyExpectedAndFound) {
    EXPECT_EQ(errorOf("loop:\n  rate_hz: 45\nmap: m\n"),
              "/etc/camploc/camplocd.yaml:2:12: loop.rate_hz: expected a number in [1, 30], "
              "found '45'");
    EXPECT_THAT(errorOf("loop:\n  rate_hz: .nan\nmap: m\n"), HasSubstr("found '.nan'"));
    EXPECT_THAT(errorOf("log:\n  level: loud\nmap: m\n"),
                HasSubstr("log.level: expected one of debug, info, notice, warning, error, found "
                          "'loud'"));
    EXPECT_THAT(errorOf("loop: {rate_hz: 10}\n"), HasSubstr("required key 'map' is missing"));
}

TEST(DaemonConfig, UnknownKeysAreErrorsAtEveryLevel) {
    EXPECT_THAT(errorOf("map: m\nmapp: n\n"), HasSubstr("unknown key 'mapp'"));
    EXPECT_THAT(errorOf("map: m\nloop: {rate_hz: 10, jitter: 1}\n"),
                HasSubstr("loop.jitter: unknown key 'jitter' (accepted here: rate_hz)"));
    EXPECT_THAT(errorOf("map: m\nlog: {categories: {can: chatty}}\n"),
                HasSubstr("log.categories.can: expected one of debug"));
}

}  // namespace
}  // namespace camploc::daemon
