// camploc: the command-line front end (map building, evaluation, recording,
// decoding, simulation). Each subcommand is a thin layer over the libraries;
// see commands.h for how areas register theirs.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>

#include <camploc/core/yaml.h>
#include <camploc/daemon/version.h>

#include "commands.h"

namespace camploc::tools {

int& exitCode() {
    static int code = EXIT_SUCCESS;
    return code;
}

}  // namespace camploc::tools

int main(int argc, char** argv) {
    using namespace camploc;
    CLI::App app{"camploc: command-line tools for the camploc localization daemon"};
    app.require_subcommand(1);
    app.set_version_flag("-V,--version", std::string("camploc ") + daemon::kVersion);
    tools::registerConfigCommands(app);
    tools::registerSiteCommands(app);
    tools::registerTopoCommands(app);
    tools::registerSimCommands(app);
    tools::registerCanCommands(app);
    tools::registerCameraCommands(app);
    tools::registerGeoCommands(app);
    tools::registerGeoDriveCommands(app);
    tools::registerRouteCommands(app);
    tools::registerReplayCommands(app);
    tools::registerImportCommands(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const ConfigError& e) {
        std::cerr << "camploc: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "camploc: " << e.what() << "\n";
        return 1;
    }
    // Output printed to a full disk or a closed pipe fails only at the flush:
    // say so instead of exiting 0 with the output cut short.
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0 || !std::cout) {
        std::cerr << "camploc: writing standard output: " << std::strerror(errno) << "\n";
        return 1;
    }
    return tools::exitCode();
}
