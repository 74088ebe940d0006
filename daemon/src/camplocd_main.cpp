// camplocd: the camploc localization daemon.
#include <cstdlib>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <camploc/core/log.h>
#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/version.h>
#include <camploc/hal/journal_log_sink.h>

int main(int argc, char** argv) {
    using namespace camploc;
    CLI::App app{
        "camplocd: camera-only localization daemon for a polar rover.\n"
        "Reads its configuration, localizes the rover in the camp map from camera\n"
        "frames and publishes the pose on the CAN bus."};
    std::string configPath = "/etc/camploc/camplocd.yaml";
    bool checkOnly = false;
    app.add_option("-c,--config", configPath, "configuration file")->capture_default_str();
    app.add_flag("--check-config", checkOnly, "validate the configuration and exit");
    app.set_version_flag("-V,--version", std::string("camplocd ") + daemon::kVersion);
    CLI11_PARSE(app, argc, argv);

    setLogSink(hal::makeDefaultLogSink());
    daemon::DaemonConfig config;
    try {
        config = daemon::loadDaemonConfig(configPath);
    } catch (const ConfigError& e) {
        std::cerr << "camplocd: configuration error: " << e.what() << "\n";
        return 2;
    }
    const Logger log("daemon", config.log);
    log.info("configuration {} is valid: loop {} Hz, map {}", configPath, config.loop.rateHz,
             config.mapPath.string());
    if (checkOnly) {
        return EXIT_SUCCESS;
    }
    // The localization loop is delivered by the daemon issue; until then the
    // daemon validates its configuration and says plainly that it stops here.
    log.error("the localization loop is not part of this build yet; only --check-config works");
    return 3;
}
