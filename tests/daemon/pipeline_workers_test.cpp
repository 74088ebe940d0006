// Lock-step replay with stage 2 on worker threads (PipelineOptions::
// lockStepWorkers) publishes exactly what the inline path publishes, also
// across a reset-belief command and a map swap. The fixture is cheap enough
// for ThreadSanitizer (label `thread`): the two-place map of synthetic images
// in tests/localizer/synthetic_map.h, no simulator rendering.
//
// GCC 12 at -O2 with -fsanitize=thread reports a false -Wmaybe-uninitialized
// when this file copies PipelineOptions (the disengaged
// std::optional<RouteGoal>'s string is never read); -Werror would stop the
// ThreadSanitizer build on it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/can/can_protocol.h>
#include <camploc/daemon/pipeline.h>
#include <camploc/geometric/geometric.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/memory_bus.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/site.h>
#include <camploc/topological/descriptor.h>
#include <camploc/topological/topo_map.h>
#include <camploc/topological/topo_model.h>

#include "../localizer/synthetic_map.h"

namespace camploc::daemon {
namespace {

using localize::testing::buildSyntheticMap;
using localize::testing::SyntheticCamp;

// A memory bus that records the clock at every send, as the candump log
// stamps its lines.
class StampingBus final : public hal::CanBus {
public:
    explicit StampingBus(const hal::Clock& clock) : clock_(clock), bus_("mem0", 1 << 16) {}
    const std::string& name() const override { return bus_.name(); }
    bool fdEnabled() const override { return bus_.fdEnabled(); }
    Status send(const hal::CanFrame& frame) override {
        stamps.push_back(clock_.nowNs());
        return bus_.send(frame);
    }
    Result<std::optional<hal::CanFrame>> receive() override { return bus_.receive(); }
    hal::CanBusStatus status() const override { return bus_.status(); }
    void inject(const hal::CanFrame& frame) { bus_.inject(frame); }
    std::vector<hal::CanFrame> drainTransmitted() { return bus_.drainTransmitted(); }

    std::vector<MonotonicNs> stamps;

private:
    const hal::Clock& clock_;
    hal::MemoryBus bus_;
};

struct ReplayRun {
    std::vector<hal::CanFrame> sent;
    std::vector<MonotonicNs> stamps;
    PipelineStats stats;
};

// Ticks over `frames` frames at 5 Hz on a simulated clock; a reset-belief
// command arrives before tick `resetAt`, a map swap before `swapAt`.
ReplayRun replay(const std::shared_ptr<const SiteMap>& map, const std::vector<cv::Mat>& frames,
                 bool workers, std::size_t resetAt, std::size_t swapAt) {
    hal::SimulatedClock clock(5 * kNsPerSecond);
    StampingBus bus(clock);
    PipelineOptions o;
    o.lockStepClock = &clock;
    o.lockStepWorkers = workers;
    o.localizer.detectOutliers = false;
    o.localizer.mode.confidentAbove = 0.6;
    ReplayRun r;
    {
        Pipeline pipeline(o, map, bus, clock);
        for (std::size_t i = 0; i < frames.size(); ++i) {
            clock.set(5 * kNsPerSecond + static_cast<MonotonicNs>(i) * kNsPerSecond / 5);
            if (i == resetAt) {
                can::Command cmd;
                cmd.code = static_cast<std::uint8_t>(can::CommandCode::kResetBelief);
                Result<hal::CanFrame> f = can::encode(cmd, o.protocol);
                EXPECT_TRUE(f.ok());
                bus.inject(*f);
            }
            if (i == swapAt) {
                pipeline.swapMap(map);
            }
            TickInput in;
            Frame f;
            f.image = frames[i];
            f.captureNs = clock.nowNs();
            f.sequence = i;
            in.frame = std::move(f);
            pipeline.tick(std::move(in));
        }
        pipeline.finish();
        r.stats = pipeline.stats();
    }
    r.sent = bus.drainTransmitted();
    r.stamps = bus.stamps;
    return r;
}

std::string describe(const hal::CanFrame& f) {
    std::string bytes;
    for (int i = 0; i < f.length; ++i) {
        bytes += fmt::format("{:02x}", f.data[static_cast<std::size_t>(i)]);
    }
    return fmt::format("{:08x}#{}", f.id, bytes);
}

TEST(PipelineWorkers, LockStepWithStage2WorkersPublishesWhatTheInlinePathPublishes) {
    // OpenCV's own parallel_for runs on oneTBB, which is not instrumented:
    // ThreadSanitizer cannot see its joins and reports memory handed from
    // its pool to this thread as a race. The threads under test are the
    // pipeline's, so OpenCV runs single-threaded here.
    cv::setNumThreads(1);
    const SyntheticCamp camp;
    const std::shared_ptr<const SiteMap> map = buildSyntheticMap(camp);
    ASSERT_NE(map, nullptr);
    // Textured, blue, textured again: stage 2 runs on the textured frames.
    std::vector<cv::Mat> frames;
    for (int i = 0; i < 8; ++i) {
        frames.push_back(camp.texturedView(i % 2, i / 4 % 2, 2.0 + i, 300 + i));
    }
    for (int i = 0; i < 4; ++i) {
        frames.push_back(camp.blueView(i % 2, 0, 1.0 + i, 400 + i));
    }
    for (int i = 0; i < 8; ++i) {
        frames.push_back(camp.texturedView(1 - i % 2, i / 4 % 2, 4.0 - i, 500 + i));
    }
    const std::size_t resetAt = 5, swapAt = 16;
    const ReplayRun inlined = replay(map, frames, false, resetAt, swapAt);
    const ReplayRun workers = replay(map, frames, true, resetAt, swapAt);

    EXPECT_GE(inlined.stats.stage2Runs, 8u) << "stage 2 runs on most textured frames";
    EXPECT_GE(inlined.stats.stage2Fixes, 4u) << "and gives fixes on the synthetic views";
    EXPECT_EQ(inlined.stats.resets, 1u) << "the reset-belief command is acted on";
    EXPECT_EQ(inlined.stats.stage1Errors, 0u) << "stage 1 works on every frame";
    EXPECT_EQ(workers.stats.stage1Errors, 0u)
        << "stage 1 on a copy of the localizer works on every frame";
    EXPECT_EQ(inlined.stats.mapSwaps, 1u);
    EXPECT_EQ(workers.stats.stage2Runs, inlined.stats.stage2Runs);
    EXPECT_EQ(workers.stats.stage2Fixes, inlined.stats.stage2Fixes);
    EXPECT_EQ(workers.stats.resets, 1u);
    EXPECT_EQ(workers.stats.mapSwaps, 1u);
    EXPECT_EQ(workers.stats.frames, frames.size());
    ASSERT_EQ(workers.sent.size(), inlined.sent.size())
        << "the same number of CAN frames with and without stage-2 workers";
    for (std::size_t i = 0; i < inlined.sent.size(); ++i) {
        ASSERT_EQ(describe(workers.sent[i]), describe(inlined.sent[i]))
            << "CAN frame " << i << " differs between the worker and inline paths";
        ASSERT_EQ(workers.sent[i].extended, inlined.sent[i].extended) << "CAN frame " << i;
        ASSERT_EQ(workers.stamps[i], inlined.stamps[i])
            << "CAN frame " << i << " is sent at another time on the clock";
    }
}

}  // namespace
}  // namespace camploc::daemon
