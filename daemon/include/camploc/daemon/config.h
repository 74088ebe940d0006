// The daemon's configuration, read from one YAML file.
//
// Every key is validated; an error names the file, line, key, what was
// expected and what was found, and an unknown key is an error. The example
// in config/camplocd.yaml documents every key.
#pragma once

#include <filesystem>
#include <string>

#include <camploc/core/log.h>

namespace camploc::daemon {

struct LoopConfig {
    double rateHz = 10.0;  ///< fixed loop rate, [1, 30] Hz
};

struct DaemonConfig {
    std::filesystem::path sourceFile;  ///< the file this was read from
    LogConfig log;
    LoopConfig loop;
    /// The site map to load; relative paths are relative to the config file.
    std::filesystem::path mapPath;
};

/// Reads and validates a configuration file. Throws camploc::ConfigError.
DaemonConfig loadDaemonConfig(const std::filesystem::path& path);
/// Parses configuration text; `name` stands for the file in messages.
DaemonConfig parseDaemonConfig(const std::string& yamlText, const std::string& name);

}  // namespace camploc::daemon
