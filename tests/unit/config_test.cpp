#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>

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

TEST(DaemonConfig, ExampleConfigurationHasTheRoverDevices) {
    const DaemonConfig c = loadDaemonConfig(CAMPLOC_SOURCE_DIR "/config/camplocd.yaml");
    EXPECT_EQ(c.camera.driver, "v4l2");
    EXPECT_EQ(c.camera.v4l2.device, "/dev/video0");
    EXPECT_EQ(c.can.transport, hal::CanTransport::kSocketCan);
    EXPECT_EQ(c.can.interface, "can0");
    EXPECT_EQ(c.protocol.sourceAddress, 0x80);
    EXPECT_EQ(c.localizer.classifier, localize::ClassifierKind::kHmm);
    EXPECT_TRUE(c.localizer.stage2);
    EXPECT_DOUBLE_EQ(c.localizer.stage2BudgetMs, 60.0);
    EXPECT_DOUBLE_EQ(c.localizer.mode.confidentAbove, 0.8);
    EXPECT_EQ(c.realtime.fifoPriority, 0);
    EXPECT_TRUE(c.realtime.cpus.empty());
}

TEST(DaemonConfig, ReplayConfigurationPathsAreRelativeToTheFile) {
    const DaemonConfig c = loadDaemonConfig(CAMPLOC_SOURCE_DIR "/config/camplocd-replay.yaml");
    const std::filesystem::path dir = CAMPLOC_SOURCE_DIR "/config";
    EXPECT_EQ(c.camera.driver, "recording");
    EXPECT_EQ(c.camera.recording.mode, hal::ReplayMode::kLockStep);
    EXPECT_EQ(c.camera.recording.path, dir / "../out/demo/drive");
    EXPECT_EQ(c.can.transport, hal::CanTransport::kCandumpLog);
    EXPECT_EQ(c.can.logOutput, dir / "../out/demo/camploc-can.log");
    EXPECT_EQ(c.mapPath, dir / "../out/demo/site.map");
}

TEST(DaemonConfig, DefaultsWithoutDeviceSections) {
    const DaemonConfig c = parseDaemonConfig("map: m\n", "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.camera.driver, "v4l2") << "a rover camera by default";
    EXPECT_EQ(c.can.transport, hal::CanTransport::kSocketCan);
    EXPECT_TRUE(c.localizer.stage2Worker);
}

TEST(DaemonConfig, LocalizerAndRealtimeSectionsAreValidated) {
    const DaemonConfig c = parseDaemonConfig(
        "map: m\nlocalizer: {classifier: bayes, stage2: false, stage2_budget_ms: 25, "
        "confident_above: 0.9, unconfident_below: 0.4, ticks_to_lose: 3}\n"
        "realtime: {fifo_priority: 20, cpus: [1], lock_memory: true}\n",
        "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.localizer.classifier, localize::ClassifierKind::kNaiveBayes);
    EXPECT_FALSE(c.localizer.stage2);
    EXPECT_DOUBLE_EQ(c.localizer.stage2BudgetMs, 25.0);
    EXPECT_EQ(c.localizer.mode.ticksToLose, 3);
    EXPECT_EQ(c.realtime.fifoPriority, 20);
    EXPECT_EQ(c.realtime.cpus, std::vector<int>{1});
    EXPECT_TRUE(c.realtime.lockMemory);

    EXPECT_THAT(errorOf("map: m\nlocalizer: {classifier: svm}\n"),
                HasSubstr("localizer.classifier: expected one of hmm, ml, bayes, found 'svm'"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {stage2_budget_ms: .nan}\n"),
                HasSubstr("localizer.stage2_budget_ms: expected a number"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {confident_above: 0.5, unconfident_below: 0.7}\n"),
                HasSubstr("unconfident_below must not be above confident_above"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {stage_2: true}\n"),
                HasSubstr("localizer.stage_2: unknown key 'stage_2'"));
    EXPECT_THAT(errorOf("map: m\nrealtime: {fifo_priority: 120}\n"),
                HasSubstr("realtime.fifo_priority: expected"));
    EXPECT_THAT(errorOf("map: m\nrealtime: {cpus: 1}\n"),
                HasSubstr("realtime.cpus: expected a list of CPU numbers"));
    EXPECT_THAT(errorOf("map: m\ncamera: {driver: v4l2, widht_px: 3}\n"),
                HasSubstr("camera.widht_px: unknown key"));
    EXPECT_THAT(errorOf("map: m\ncan: {transport: candump}\n"),
                HasSubstr("transport 'candump' needs"));
    EXPECT_THAT(errorOf("map: m\nprotocol: {source_adress: 1}\n"),
                HasSubstr("protocol.source_adress: unknown key"));
}

}  // namespace
}  // namespace camploc::daemon
