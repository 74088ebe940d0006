#include <gtest/gtest.h>
#include <sched.h>

#include <camploc/daemon/realtime.h>

namespace camploc::daemon {
namespace {

TEST(Realtime, EachSettingIsEitherAppliedOrReportedRefused) {
    RealtimeConfig c;
    c.cpus = {0};
    const RealtimeReport r = applySchedulingSettings(c);
    EXPECT_EQ(r.applied.size() + r.refused.size(), 1u)
        << "one setting was asked for; it must be reported exactly once";
    if (!r.applied.empty()) {
        EXPECT_EQ(r.applied[0], "CPU affinity 0");
        EXPECT_EQ(sched_getcpu(), 0);
    }
}

TEST(Realtime, NothingConfiguredDoesNothing) {
    const RealtimeReport r = applySchedulingSettings(RealtimeConfig{});
    EXPECT_TRUE(r.applied.empty());
    EXPECT_TRUE(r.refused.empty());
    EXPECT_TRUE(applyMemoryLock(RealtimeConfig{}).applied.empty());
}

}  // namespace
}  // namespace camploc::daemon
