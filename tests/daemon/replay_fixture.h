// camplocd's lock-step replay as the daemon sets it up (the simulated clock
// on the recording's time, the camera from the driver registry, the CAN bus
// from the configuration, a notifier without a systemd socket and
// DaemonRunner), shared by the tests that replay a recording through the
// whole pipeline and read back the candump log it writes.
#pragma once

#include <memory>
#include <string>

#include <camploc/daemon/config.h>
#include <camploc/daemon/daemon_runner.h>
#include <camploc/daemon/pipeline.h>

namespace camploc::daemon::testing {

struct LockStepReplay {
    std::string log;  ///< the candump log the run wrote (config.can.logOutput)
    RunSummary summary;
    PipelineStats stats;
    double wallS = 0.0;  ///< wall-clock seconds of the run, for printed figures only
};

/// Replays `config` (a recording in lock-step, the CAN output in a candump
/// log at config.can.logOutput, removed first since the transport appends)
/// on `map` until the end of the recording, then reads the log. A camera or
/// CAN bus that cannot be opened is a test failure, and nothing is run.
LockStepReplay runLockStepReplay(const DaemonConfig& config, std::shared_ptr<const SiteMap> map);

}  // namespace camploc::daemon::testing
