#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/daemon_runner.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/memory_bus.h>
#include <camploc/hal/recording.h>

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

TEST(DaemonConfig, CanLogOutputThatIsAnInputIsRefusedNamingBothKeys) {
    const std::string can = "can: {transport: candump, log: {output: ";
    EXPECT_THAT(
        errorOf("map: /var/lib/camploc/site.map\n" + can + "/var/lib/camploc/./x/../site.map}}\n"),
        HasSubstr("can.log.output /var/lib/camploc/./x/../site.map is the same file as "
                  "map (/var/lib/camploc/site.map)"));
    EXPECT_THAT(errorOf("map: m\n" + can + "camplocd.yaml}}\n"),
                HasSubstr("can.log.output /etc/camploc/camplocd.yaml is the same file as the "
                          "configuration file itself"));
    EXPECT_THAT(errorOf("map: m\n" + can + "in.log, input: ./in.log}}\n"),
                HasSubstr("can.log.output /etc/camploc/in.log is the same file as can.log.input "
                          "(/etc/camploc/./in.log)"));
    // A replayed recording folder: neither its files nor anything inside it.
    const std::filesystem::path rec = std::filesystem::path(::testing::TempDir()) / "cfg-rec";
    std::filesystem::create_directories(rec);
    const std::string camera =
        "camera: {driver: recording, recording: {path: " + rec.string() + "}}\n";
    EXPECT_THAT(
        errorOf("map: m\n" + camera + can + rec.string() + "/index.tsv}}\n"),
        HasSubstr("can.log.output " + rec.string() + "/index.tsv is inside camera.recording.path"));
    // An output beside the inputs is fine.
    EXPECT_EQ(errorOf("map: m\n" + camera + can + rec.string() + "-can.log}}\n"), "(no error)");
    EXPECT_EQ(errorOf("map: site.map\n" + can + "camploc-can.log}}\n"), "(no error)");
}

TEST(DaemonConfig, UnknownKeysAreErrorsAtEveryLevel) {
    EXPECT_THAT(errorOf("map: m\nmapp: n\n"), HasSubstr("unknown key 'mapp'"));
    EXPECT_THAT(errorOf("map: m\nloop: {rate_hz: 10, jitter: 1}\n"),
                HasSubstr("loop.jitter: unknown key 'jitter' (accepted here: rate_hz)"));
    EXPECT_THAT(errorOf("map: m\nlog: {categories: {daemon: chatty}}\n"),
                HasSubstr("log.categories.daemon: expected one of debug"));
}

TEST(DaemonConfig, UnknownLogCategoryIsRefusedNamingTheKnownOnes) {
    EXPECT_EQ(errorOf("map: m\nlog:\n  categories:\n    daemon: debug\n    camra: debug\n"),
              "/etc/camploc/camplocd.yaml:5:12: log.categories.camra: unknown log category "
              "'camra' (known: camera, can.commands, daemon, daemon.pipeline)");
    const DaemonConfig c = parseDaemonConfig(
        "map: m\nlog: {categories: {camera: warning, can.commands: error, daemon: debug, "
        "daemon.pipeline: notice}}\n",
        "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.log.levelFor("camera"), LogLevel::kWarning);
    EXPECT_EQ(c.log.levelFor("can.commands"), LogLevel::kError);
    EXPECT_EQ(c.log.levelFor("daemon"), LogLevel::kDebug);
    EXPECT_EQ(c.log.levelFor("daemon.pipeline"), LogLevel::kNotice);
}

TEST(DaemonConfig, DuplicateKeyIsRefusedNamingBothLines) {
    // An override appended at the end must not be ignored silently.
    EXPECT_EQ(errorOf("map: m\nloop:\n  rate_hz: 10\nlocalizer: {}\nloop:\n  rate_hz: 5\n"),
              "/etc/camploc/camplocd.yaml:5:1: loop: duplicate key 'loop' (first at line 2); "
              "each key may appear once");
    EXPECT_EQ(errorOf("map: m\nloop:\n  rate_hz: 10\n  rate_hz: 5\n"),
              "/etc/camploc/camplocd.yaml:4:3: loop.rate_hz: duplicate key 'rate_hz' (first at "
              "line 3); each key may appear once");
    EXPECT_THAT(errorOf("map: m\nlog: {categories: {daemon: info, daemon: debug}}\n"),
                HasSubstr("log.categories.daemon: duplicate key 'daemon' (first at line 2)"));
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
    EXPECT_TRUE(c.localizer.stage2Resection) << "the rover's camera is level, as the survey's";
    EXPECT_FALSE(parseDaemonConfig("map: m\nlocalizer: {stage2_resection: false}\n",
                                   "/etc/camploc/camplocd.yaml")
                     .localizer.stage2Resection);
}

TEST(DaemonConfig, TrackerSettingsAreReadAndCheckedAndTheTrackerIsOnByDefault) {
    const DaemonConfig d = parseDaemonConfig("map: m\n", "/etc/camploc/camplocd.yaml");
    EXPECT_TRUE(d.localizer.tracker) << "the tracker is on unless the file turns it off";
    const DaemonConfig c = parseDaemonConfig(
        "map: m\nlocalizer: {tracker: false, tracker_max_sigma_m: 2.5, "
        "tracker_acceleration_sigma: 0.8, tracker_yaw_acceleration_sigma: 0.3, "
        "tracker_fix_sigma_scale: 1.5, place_hysteresis_m: 1.0, confident_above: 0.7, "
        "unconfident_below: 0.3, tracker_kidnap_distance_m: 45, tracker_odometry_speed_sigma: "
        "0.3, tracker_odometry_yaw_rate_sigma: 0.04, tracker_lateral_speed_sigma: 0.2, "
        "tracker_challenger_fixes: 3, tracker_search_after_s: 1.5, "
        "tracker_challenger_cell_answers: 2, tracker_challenger_cell_answers_odometry: 4}\n",
        "/etc/camploc/camplocd.yaml");
    EXPECT_FALSE(c.localizer.tracker);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.maxPositionSigmaM, 2.5);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.accelerationSigma, 0.8);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.yawAccelerationSigma, 0.3);
    EXPECT_DOUBLE_EQ(c.localizer.placeHysteresisM, 1.0);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.fixSigmaScale, 1.5);
    EXPECT_DOUBLE_EQ(c.localizer.stage1ElsewhereM, 45.0);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.odometrySpeedSigma, 0.3);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.odometryYawRateSigma, 0.04);
    EXPECT_DOUBLE_EQ(c.localizer.trackerSettings.lateralSpeedSigma, 0.2);
    EXPECT_DOUBLE_EQ(trackedPoseOptions(c.localizer).stage1ElsewhereM, 45.0);
    EXPECT_EQ(trackedPoseOptions(c.localizer).challengerFixesToDrop, 3);
    EXPECT_EQ(trackedPoseOptions(d.localizer).challengerFixesToDrop, 1)
        << "one continuous pose of the place stage 1 names instead drops the track by default";
    EXPECT_THAT(errorOf("map: m\nlocalizer: {tracker_challenger_fixes: 0}\n"),
                HasSubstr("tracker_challenger_fixes"));
    EXPECT_EQ(trackedPoseOptions(c.localizer).challengerCellAnswersToDrop, 2);
    EXPECT_EQ(trackedPoseOptions(c.localizer).challengerCellAnswersToDropWithOdometry, 4);
    EXPECT_EQ(trackedPoseOptions(d.localizer).challengerCellAnswersToDrop, 1)
        << "one cell answer of the challenger ends a camera-only track by default";
    EXPECT_EQ(trackedPoseOptions(d.localizer).challengerCellAnswersToDropWithOdometry, 0)
        << "cell answers never end a track odometry carries, by default";
    EXPECT_THAT(errorOf("map: m\nlocalizer: {tracker_challenger_cell_answers_odometry: -1}\n"),
                HasSubstr("tracker_challenger_cell_answers_odometry"));
    EXPECT_DOUBLE_EQ(trackedPoseOptions(c.localizer).searchStage1AfterS, 1.5);
    EXPECT_DOUBLE_EQ(trackedPoseOptions(d.localizer).searchStage1AfterS, 0.5)
        << "after 0.5 s without a fix stage 2 also looks where stage 1 says, by default";
    EXPECT_THAT(errorOf("map: m\nlocalizer: {tracker_search_after_s: -1}\n"),
                HasSubstr("tracker_search_after_s"));
    EXPECT_DOUBLE_EQ(d.localizer.trackerSettings.fixSigmaScale, 2.0)
        << "stage 2's sigmas are doubled in the tracker unless the file says otherwise";
    const localize::TrackedPose::Options o = trackedPoseOptions(c.localizer);
    EXPECT_FALSE(o.on);
    EXPECT_DOUBLE_EQ(o.tracker.fixSigmaScale, 1.5);
    EXPECT_DOUBLE_EQ(o.placeHysteresisM, 1.0);
    EXPECT_DOUBLE_EQ(o.stage1ConfidentAbove, 0.7)
        << "the tracker's stage-1 check is confident where stage 2 starts: confident_above";
    EXPECT_THAT(errorOf("map: m\nlocalizer: {tracker_fix_sigma_scale: 0}\n"),
                HasSubstr("tracker_fix_sigma_scale"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {tracker_max_sigma_m: 0}\n"),
                HasSubstr("tracker_max_sigma_m"))
        << "a zero sigma bound would never publish a tracked pose: refused, naming the key";
    EXPECT_THAT(errorOf("map: m\nlocalizer: {place_hysteresis_m: -1}\n"),
                HasSubstr("place_hysteresis_m"));
}

TEST(DaemonConfig, OdometrySectionIsReadAndCheckedAndAbsentMeansCameraOnly) {
    const DaemonConfig none = parseDaemonConfig("map: m\n", "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(none.odometry.protocol, can::OdometryProtocol::kNone)
        << "without the section the tracker runs camera only";
    const DaemonConfig c = parseDaemonConfig(
        "map: m\nodometry: {protocol: nmea2000, source_address: 35, invert_yaw_rate: true, "
        "stale_after_s: 0.3, max_speed_mps: 5, max_yaw_rate: 1.5, stuck_after_s: 2}\n",
        "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.odometry.protocol, can::OdometryProtocol::kNmea2000);
    EXPECT_EQ(c.odometry.sourceAddress, std::optional<std::uint8_t>(35));
    EXPECT_TRUE(c.odometry.invertYawRate);
    EXPECT_DOUBLE_EQ(c.odometry.staleAfterS, 0.3);
    EXPECT_DOUBLE_EQ(c.odometry.maxSpeedMps, 5.0);
    EXPECT_DOUBLE_EQ(c.odometry.maxYawRateRadS, 1.5);
    EXPECT_DOUBLE_EQ(c.odometry.stuckAfterS, 2.0);
    EXPECT_FALSE(parseDaemonConfig("map: m\nodometry: {protocol: j1939}\n", "x.yaml")
                     .odometry.sourceAddress.has_value())
        << "no source address: any";
    EXPECT_THAT(errorOf("map: m\nodometry: {protocol: canopen}\n"), HasSubstr("protocol"));
    EXPECT_THAT(errorOf("map: m\nodometry: {source_address: 254}\n"), HasSubstr("source_address"))
        << "254 is J1939's null address, 255 the global one: neither sends odometry";
    EXPECT_THAT(errorOf("map: m\nodometry: {stale_ms: 200}\n"), HasSubstr("stale_ms"))
        << "an unknown key is refused";
}

// A recording with the drive system's odometry beside it (odometry.log):
// played into the bus's receive side on the recording's timeline when the
// configuration has an odometry section, left alone without one, refused
// with a looping replay.
TEST(DaemonConfig, RecordedOdometryIsPlayedIntoTheBusOnlyWithAnOdometrySection) {
    const std::filesystem::path rec = std::filesystem::path(::testing::TempDir()) / "odometry-rec";
    std::filesystem::remove_all(rec);
    hal::RecordingHeader header;
    header.source = "test";
    header.widthPx = 8;
    header.heightPx = 4;
    Result<hal::RecordingWriter> w = hal::RecordingWriter::create(rec, header);
    ASSERT_TRUE(w.ok()) << w.error().message;
    for (int i = 0; i < 2; ++i) {
        Frame f;
        f.image = cv::Mat(4, 8, CV_8UC3, cv::Scalar(10, 20, 30));
        f.captureNs = 5'000'000'000 + i * 200'000'000;
        f.sequence = static_cast<std::uint64_t>(i);
        ASSERT_TRUE(w->append(f).ok());
    }
    ASSERT_TRUE(w->close().ok());
    std::ofstream(rec / "odometry.log") << "(0000000005.020000) can0 18FEF100#FF0001FFFFFFFFFF\n"
                                        << "(0000000005.040000) can0 18FEF100#FF0101FFFFFFFFFF\n";
    const std::string camera =
        "map: m\ncamera: {driver: recording, recording: {path: " + rec.string() + "}}\n";
    // The lock-step clock starts at the first frame: the timelines are one.
    hal::SimulatedClock clock(5'000'000'000);
    std::string note;
    Result<std::unique_ptr<hal::CanBus>> without = withRecordedOdometry(
        std::make_unique<hal::MemoryBus>(), parseDaemonConfig(camera, "c.yaml"), clock, &note);
    ASSERT_TRUE(without.ok());
    EXPECT_EQ(dynamic_cast<hal::PlaybackCanBus*>(without->get()), nullptr);
    EXPECT_THAT(note, HasSubstr("not played: no odometry section"));
    Result<std::unique_ptr<hal::CanBus>> with = withRecordedOdometry(
        std::make_unique<hal::MemoryBus>(),
        parseDaemonConfig(camera + "odometry: {protocol: j1939}\n", "c.yaml"), clock, &note);
    ASSERT_TRUE(with.ok()) << with.error().message;
    EXPECT_THAT(note, HasSubstr("2 frames played"));
    EXPECT_FALSE((*with)->receive()->has_value()) << "the first is 20 ms after the first frame";
    clock.advance(20'000'000);
    Result<std::optional<hal::CanFrame>> f = (*with)->receive();
    ASSERT_TRUE(f.ok() && f->has_value());
    EXPECT_EQ((*f)->timestampNs, 5'020'000'000);
    const std::string looping =
        "map: m\ncamera: {driver: recording, recording: {path: " + rec.string() +
        ", loop: true}}\nodometry: {protocol: j1939}\n";
    Result<std::unique_ptr<hal::CanBus>> loop = withRecordedOdometry(
        std::make_unique<hal::MemoryBus>(), parseDaemonConfig(looping, "c.yaml"), clock, &note);
    ASSERT_FALSE(loop.ok());
    EXPECT_THAT(loop.error().message, HasSubstr("a looping replay cannot play"));
}

TEST(DaemonConfig, ChangedSectionsCompareContentNotLayout) {
    const std::string a =
        "# rover 3\nmap: site.map\nloop: {rate_hz: 10}\ncamera:\n  driver: v4l2\n"
        "  v4l2: {device: /dev/video0}\nlocalizer: {stage2: true}\n";
    const std::string sameInBlockStyle =
        "map: site.map\nloop:\n  rate_hz: 10   # Hz\ncamera: {driver: v4l2, v4l2: {device: "
        "/dev/video0}}\nlocalizer:\n  stage2: true\n";
    EXPECT_TRUE(changedSections(a, sameInBlockStyle).empty())
        << "expected comments, layout and flow/block style not to count";
    const std::string changed =
        "map: other.map\nloop: {rate_hz: 5}\ncamera:\n  driver: v4l2\n"
        "  v4l2: {device: /dev/video1}\nguidance: {goal: fuel}\n";
    EXPECT_EQ(changedSections(a, changed),
              (std::vector<std::string>{"map", "loop", "camera", "guidance", "localizer"}))
        << "expected changed values, a new section and a removed one, in that order";
    EXPECT_THROW(changedSections(a, "map: [unclosed"), ConfigError);
}

TEST(DaemonConfig, LocalizerAndRealtimeSectionsAreValidated) {
    const DaemonConfig c = parseDaemonConfig(
        "map: m\nlocalizer: {classifier: bayes, stage2: false, stage2_budget_ms: 25, "
        "stage2_feature_downscale: 1, confident_above: 0.9, unconfident_below: 0.4, "
        "ticks_to_lose: 3}\n"
        "realtime: {fifo_priority: 20, cpus: [1], lock_memory: true}\n",
        "/etc/camploc/camplocd.yaml");
    EXPECT_EQ(c.localizer.classifier, localize::ClassifierKind::kNaiveBayes);
    EXPECT_FALSE(c.localizer.stage2);
    EXPECT_DOUBLE_EQ(c.localizer.stage2BudgetMs, 25.0);
    EXPECT_DOUBLE_EQ(c.localizer.stage2FeatureDownscale, 1.0);
    EXPECT_DOUBLE_EQ(parseDaemonConfig("map: m\n", "x.yaml").localizer.stage2FeatureDownscale, 0.5)
        << "the default: SIFT on the half-size frame";
    EXPECT_EQ(c.localizer.mode.ticksToLose, 3);
    EXPECT_EQ(c.realtime.fifoPriority, 20);
    EXPECT_EQ(c.realtime.cpus, std::vector<int>{1});
    EXPECT_TRUE(c.realtime.lockMemory);

    EXPECT_THAT(errorOf("map: m\nlocalizer: {classifier: svm}\n"),
                HasSubstr("localizer.classifier: expected one of hmm, ml, bayes, found 'svm'"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {stage2_budget_ms: .nan}\n"),
                HasSubstr("localizer.stage2_budget_ms: expected a number"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {stage2_feature_downscale: 2}\n"),
                HasSubstr("localizer.stage2_feature_downscale: expected"));
    EXPECT_THAT(errorOf("map: m\nlocalizer: {confident_above: 0.5, unconfident_below: 0.7}\n"),
                HasSubstr("localizer.unconfident_below (0.7) must not be above "
                          "localizer.confident_above (0.5)"));
    // Against a default: confident_above under the default unconfident_below
    // (0.5), and unconfident_below over the default confident_above (0.8).
    EXPECT_EQ(errorOf("map: m\nlocalizer:\n  confident_above: 0.3\n"),
              "/etc/camploc/camplocd.yaml:3:20: localizer.confident_above: "
              "localizer.unconfident_below (0.5, the default) must not be above "
              "localizer.confident_above (0.3)");
    EXPECT_THAT(errorOf("map: m\nlocalizer: {unconfident_below: 0.9}\n"),
                HasSubstr("localizer.unconfident_below (0.9) must not be above "
                          "localizer.confident_above (0.8, the default)"));
    EXPECT_EQ(errorOf("map: m\nlocalizer: {confident_above: 0.3, unconfident_below: 0.3}\n"),
              "(no error)")
        << "equal thresholds are consistent";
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

TEST(DaemonConfig, GuidanceGoalIsATagOrAPlaceByNameOrId) {
    EXPECT_FALSE(parseDaemonConfig("map: m\n", "c.yaml").guidance.goal.has_value())
        << "no guidance section: no goal";
    const DaemonConfig tag = parseDaemonConfig("map: m\nguidance: {goal: fuel}\n", "c.yaml");
    ASSERT_TRUE(tag.guidance.goal.has_value());
    EXPECT_EQ(tag.guidance.goal->kind, GoalSetting::Kind::kTag);
    EXPECT_EQ(tag.guidance.goal->tag, "fuel");
    EXPECT_EQ(tag.guidance.goal->where, "c.yaml:2:18: guidance.goal") << "names file, line, key";
    const DaemonConfig name =
        parseDaemonConfig("map: m\nguidance:\n  goal: place:fuel-station\n", "c.yaml");
    ASSERT_TRUE(name.guidance.goal.has_value());
    EXPECT_EQ(name.guidance.goal->kind, GoalSetting::Kind::kPlaceName);
    EXPECT_EQ(name.guidance.goal->placeName, "fuel-station");
    const DaemonConfig id = parseDaemonConfig("map: m\nguidance: {goal: 'place:26'}\n", "c.yaml");
    ASSERT_TRUE(id.guidance.goal.has_value());
    EXPECT_EQ(id.guidance.goal->kind, GoalSetting::Kind::kPlaceId);
    EXPECT_EQ(id.guidance.goal->placeId, 26);

    EXPECT_EQ(errorOf("map: m\nguidance: {goal: 'place:'}\n"),
              "/etc/camploc/camplocd.yaml:2:18: guidance.goal: expected a tag (e.g. fuel), "
              "place:NAME or place:ID, found 'place:'");
    EXPECT_THAT(errorOf("map: m\nguidance: {goal: 'place:300'}\n"),
                HasSubstr("guidance.goal: expected a place id 0..250 after place:"));
    EXPECT_THAT(errorOf("map: m\nguidance: {goal: 26}\n"),
                HasSubstr("guidance.goal: '26' is not a tag; a place id is written place:26"));
    EXPECT_THAT(errorOf("map: m\nguidance: {goal: restricted}\n"),
                HasSubstr("guidance.goal: 'restricted' places are never a goal"));
    EXPECT_THAT(errorOf("map: m\nguidance: {goal: 'site:fuel'}\n"),
                HasSubstr("guidance.goal: expected a tag"));
    EXPECT_THAT(errorOf("map: m\nguidance: {goal: [fuel]}\n"),
                HasSubstr("guidance.goal: expected a tag"));
    EXPECT_THAT(errorOf("map: m\nguidance: {gaol: fuel}\n"),
                HasSubstr("guidance.gaol: unknown key 'gaol' (accepted here: goal)"));
}

localize::SiteDescription smallCamp() {
    // 1 dome - 2 fuel pumps (fuel) - 3 drill (restricted, tagged unload).
    std::vector<localize::Place> places(3);
    places[0] = {1, "dome", {}, Eigen::Vector2d(0.0, 0.0), {}, {}};
    places[1] = {2, "pumps", {"fuel"}, Eigen::Vector2d(40.0, 0.0), {}, {}};
    places[2] = {3, "drill", {"restricted", "unload"}, Eigen::Vector2d(80.0, 0.0), {}, {}};
    return localize::SiteDescription("small", localize::GeodeticOrigin{75.1, -42.32, 2900}, places,
                                     {{1, 2}, {2, 3}});
}

std::string resolveError(const std::string& goal) {
    const DaemonConfig c =
        parseDaemonConfig("map: m\nguidance:\n  goal: " + goal + "\n", "/etc/camploc/c.yaml");
    try {
        resolveGuidanceGoal(c.guidance, smallCamp());
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(DaemonConfig, GuidanceGoalIsResolvedOnTheSiteWithErrorsNamingFileAndKey) {
    const localize::SiteDescription site = smallCamp();
    auto resolve = [&site](const std::string& goal) {
        return resolveGuidanceGoal(
            parseDaemonConfig("map: m\nguidance: {goal: '" + goal + "'}\n", "c.yaml").guidance,
            site);
    };
    EXPECT_FALSE(resolveGuidanceGoal(GuidanceConfig{}, site).has_value());
    const std::optional<localize::RouteGoal> tag = resolve("fuel");
    ASSERT_TRUE(tag.has_value());
    EXPECT_FALSE(tag->placeId.has_value());
    EXPECT_EQ(tag->tag, "fuel");
    const std::optional<localize::RouteGoal> byName = resolve("place:pumps");
    ASSERT_TRUE(byName && byName->placeId);
    EXPECT_EQ(*byName->placeId, 2) << "a place name becomes its id";
    const std::optional<localize::RouteGoal> byId = resolve("place:1");
    ASSERT_TRUE(byId && byId->placeId);
    EXPECT_EQ(*byId->placeId, 1);

    EXPECT_EQ(resolveError("bakery"),
              "/etc/camploc/c.yaml:3:9: guidance.goal: site small has no place tagged 'bakery'");
    EXPECT_EQ(resolveError("place:garage"),
              "/etc/camploc/c.yaml:3:9: guidance.goal: site small has no place 'garage'");
    EXPECT_EQ(resolveError("place:7"),
              "/etc/camploc/c.yaml:3:9: guidance.goal: site small has no place 7");
    EXPECT_EQ(resolveError("place:drill"),
              "/etc/camploc/c.yaml:3:9: guidance.goal: place drill (3) is restricted in site "
              "small (never on a route)");
    EXPECT_EQ(resolveError("unload"),
              "/etc/camploc/c.yaml:3:9: guidance.goal: every place tagged 'unload' in site small "
              "is restricted (never on a route)");
}

TEST(DaemonConfig, ExampleGuidanceSectionParsesWhenUncommented) {
    // config/camplocd.yaml carries the guidance section commented out.
    std::ifstream in(CAMPLOC_SOURCE_DIR "/config/camplocd.yaml");
    std::string text, line;
    int uncommented = 0;
    while (std::getline(in, line)) {
        if (line.starts_with("#guidance:") || line.starts_with("#  goal:")) {
            line.erase(0, 1);
            ++uncommented;
        }
        text += line + "\n";
    }
    ASSERT_EQ(uncommented, 2) << "the commented guidance example (section and goal)";
    EXPECT_FALSE(
        loadDaemonConfig(CAMPLOC_SOURCE_DIR "/config/camplocd.yaml").guidance.goal.has_value())
        << "commented out: no goal";
    const DaemonConfig c = parseDaemonConfig(text, "camplocd.yaml");
    ASSERT_TRUE(c.guidance.goal.has_value());
    EXPECT_EQ(c.guidance.goal->tag, "fuel");
}

}  // namespace
}  // namespace camploc::daemon
