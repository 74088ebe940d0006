#include <gtest/gtest.h>

#include <camploc/core/log.h>

namespace camploc {
namespace {

class LogTest : public ::testing::Test {
protected:
    void SetUp() override { previous_ = setLogSink(sink_); }
    void TearDown() override { setLogSink(previous_); }
    std::shared_ptr<MemoryLogSink> sink_ = std::make_shared<MemoryLogSink>();
    std::shared_ptr<LogSink> previous_;
};

TEST_F(LogTest, ThresholdFiltersLowerLevels) {
    const Logger log("camera", LogLevel::kWarning);
    log.info("dropped {}", 1);
    log.warning("kept {}", 2);
    log.error("kept {}", 3);
    const auto entries = sink_->entries();
    ASSERT_EQ(entries.size(), 2u) << "info is below the warning threshold and must be dropped";
    EXPECT_EQ(entries[0].message, "kept 2");
    EXPECT_EQ(entries[0].category, "camera");
    EXPECT_EQ(entries[1].level, LogLevel::kError);
}

TEST_F(LogTest, LevelsComeFromConfigurationPerCategory) {
    LogConfig config;
    config.defaultLevel = LogLevel::kWarning;
    config.categories["can"] = LogLevel::kDebug;
    const Logger can("can", config);
    const Logger camera("camera", config);
    can.debug("frame");
    camera.info("not shown");
    ASSERT_EQ(sink_->entries().size(), 1u);
    EXPECT_EQ(sink_->entries()[0].category, "can");
}

TEST_F(LogTest, StructuredFieldsReachTheSink) {
    const Logger log("daemon", LogLevel::kInfo);
    log.logFields(LogLevel::kInfo, {{"PLACE", "fuel-station"}, {"MODE", "tracking"}}, "tick {}", 7);
    const auto entries = sink_->entries();
    ASSERT_EQ(entries.size(), 1u);
    ASSERT_EQ(entries[0].fields.size(), 2u);
    EXPECT_EQ(entries[0].fields[0].key, "PLACE");
    EXPECT_EQ(entries[0].fields[0].value, "fuel-station");
}

TEST(LogLevel, ParsesEveryNameAndRejectsOthers) {
    LogLevel l = LogLevel::kInfo;
    EXPECT_TRUE(parseLogLevel("debug", &l));
    EXPECT_EQ(l, LogLevel::kDebug);
    EXPECT_TRUE(parseLogLevel("error", &l));
    EXPECT_EQ(l, LogLevel::kError);
    EXPECT_FALSE(parseLogLevel("verbose", &l));
    EXPECT_EQ(l, LogLevel::kError) << "a failed parse must leave the level unchanged";
}

TEST(RepeatLimiter, PassesFirstAndNewConditionsThenOneCountPerIntervalAndTheRecovery) {
    constexpr std::int64_t kSecond = 1'000'000'000;
    // An injected clock: ten ticks a second, the time passed in.
    RepeatLimiter limiter("camera", "frames failed", 60 * kSecond);
    EXPECT_EQ(limiter.filter("device-lost", "lost; next reopen in 700 ms", 0),
              "camera: lost; next reopen in 700 ms")
        << "the first one passes";
    EXPECT_TRUE(limiter.active());
    // Ten ticks a second for 59.9 s, each with another message: all silent.
    int passed = 0;
    for (int t = 1; t < 600; ++t) {
        passed += !limiter
                       .filter("device-lost", fmt::format("lost; next reopen in {} ms", 700 - t),
                               t * kSecond / 10)
                       .empty();
    }
    EXPECT_EQ(passed, 0) << "expected the repeats of one key inside the interval to stay silent";
    EXPECT_EQ(limiter.filter("device-lost", "lost; next reopen in 90 ms", 60 * kSecond),
              "camera: 600 more frames failed in the last 60 s (latest: lost; next reopen in 90 "
              "ms)")
        << "expected one line with the count and the latest message after the interval";
    EXPECT_EQ(limiter.filter("device-lost", "lost", 60 * kSecond + 1), "")
        << "expected the interval to restart at that line";
    EXPECT_EQ(limiter.filter("io", "EIO", 60 * kSecond + 2), "camera: EIO")
        << "expected another key to pass at once";
    EXPECT_EQ(limiter.cleared(63 * kSecond), "camera: back after 63 s, 603 frames failed")
        << "expected the recovery line with the time since the first occurrence and the total";
    EXPECT_FALSE(limiter.active());
    EXPECT_EQ(limiter.cleared(64 * kSecond), "") << "expected no second recovery line";
    EXPECT_EQ(limiter.filter("io", "EIO", 65 * kSecond), "camera: EIO")
        << "expected the key to pass at once after cleared()";
    EXPECT_EQ(limiter.cleared(66 * kSecond), "camera: back after 1 s, 1 frames failed")
        << "expected the count and the time to restart with a new condition";
}

}  // namespace
}  // namespace camploc
