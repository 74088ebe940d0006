#include <csignal>

#include <gtest/gtest.h>

#include <camploc/daemon/signals.h>

namespace camploc::daemon {
namespace {

TEST(SignalEvents, TurnsSignalsIntoEvents) {
    SignalEvents events;
    EXPECT_FALSE(events.poll().has_value()) << "nothing pending yet";
    ASSERT_EQ(::raise(SIGHUP), 0);
    EXPECT_EQ(events.poll(), SignalEvent::kReload);
    ASSERT_EQ(::raise(SIGTERM), 0);
    EXPECT_EQ(events.poll(), SignalEvent::kTerminate);
    ASSERT_EQ(::raise(SIGINT), 0);
    EXPECT_EQ(events.poll(), SignalEvent::kTerminate);
    EXPECT_FALSE(events.poll().has_value());
}

}  // namespace
}  // namespace camploc::daemon
