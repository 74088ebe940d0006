// The daemon's configuration, read from one YAML file.
//
// Every key is validated; an error names the file, line, key, what was
// expected and what was found, and an unknown key is an error. The example
// in config/camplocd.yaml documents every key; config/camplocd-replay.yaml
// replays a recording with the CAN output written to a candump log.
#pragma once

#include <filesystem>
#include <string>

#include <camploc/core/log.h>
#include <camploc/daemon/can_protocol.h>
#include <camploc/daemon/mode_machine.h>
#include <camploc/daemon/realtime.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/can_config.h>
#include <camploc/localize/topo_model.h>

namespace camploc::daemon {

struct LoopConfig {
    double rateHz = 10.0;  ///< fixed loop rate, [1, 30] Hz
};

/// How the two stages run (the `localizer:` section).
struct LocalizerConfig {
    localize::ClassifierKind classifier = localize::ClassifierKind::kHmm;
    bool detectOutliers = true;    ///< stage 1's learned "lost" thresholds
    bool stage2 = true;            ///< run the geometric stage where a place has a model
    double stage2BudgetMs = 60.0;  ///< time budget of one stage-2 run, (0, 1000] ms
    /// Run stage 2 on a worker thread so the loop never waits for it (real
    /// time only; a lock-step replay waits for each result, to stay deterministic).
    bool stage2Worker = true;
    int stage2MaxFeatures = 500;  ///< SIFT keypoints of a query image
    ModeThresholds mode;          ///< confidence thresholds of the mode machine
};

struct DaemonConfig {
    std::filesystem::path sourceFile;  ///< the file this was read from
    LogConfig log;
    LoopConfig loop;
    /// The site map to load; relative paths are relative to the config file.
    std::filesystem::path mapPath;
    /// The camera; without a `camera:` section, V4L2 on /dev/video0.
    hal::CameraConfig camera;
    /// The CAN transport; without a `can:` section, SocketCAN on can0.
    hal::CanConfig can;
    can::ProtocolConfig protocol;
    LocalizerConfig localizer;
    RealtimeConfig realtime;
};

/// Reads and validates a configuration file. Throws camploc::ConfigError.
DaemonConfig loadDaemonConfig(const std::filesystem::path& path);
/// Parses configuration text; `name` stands for the file in messages (and
/// its folder is the base of relative paths).
DaemonConfig parseDaemonConfig(const std::string& yamlText, const std::string& name);

}  // namespace camploc::daemon
