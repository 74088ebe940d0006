#include "replay_fixture.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>

#include <camploc/daemon/systemd_notifier.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/can_config.h>

namespace camploc::daemon::testing {

LockStepReplay runLockStepReplay(const DaemonConfig& config, std::shared_ptr<const SiteMap> map) {
    LockStepReplay r;
    ::unsetenv("NOTIFY_SOCKET");
    std::filesystem::remove(config.can.logOutput);
    hal::SimulatedClock clock(lockStepStartNs(config.camera));
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    Result<std::unique_ptr<hal::FrameSource>> camera = registry.create(config.camera, clock);
    if (!camera) {
        ADD_FAILURE() << "the recording driver opens " << config.camera.recording.path << ": "
                      << camera.error().message;
        return r;
    }
    const Status started = (*camera)->start();
    if (!started) {
        ADD_FAILURE() << "the recording starts: " << started.error().message;
        return r;
    }
    Result<std::unique_ptr<hal::CanBus>> bus = hal::openCanBus(config.can, clock);
    if (!bus) {
        ADD_FAILURE() << "the candump log transport opens " << config.can.logOutput << ": "
                      << bus.error().message;
        return r;
    }
    SystemdNotifier notifier;
    RunOptions options;
    options.lockStepClock = &clock;
    const MonotonicNs t0 = steadyNowNs();
    {
        DaemonRunner runner(config, std::move(map), **camera, **bus, clock, notifier, nullptr,
                            options);
        r.summary = runner.run();
        r.stats = runner.stats();
    }
    r.wallS = nsToSeconds(steadyNowNs() - t0);
    bus->reset();  // closes the log, so all of it is on disk
    std::ifstream in(config.can.logOutput, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    r.log = text.str();
    return r;
}

}  // namespace camploc::daemon::testing
