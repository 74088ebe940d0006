// Subcommand registration for the camploc tool. Each area of the tool lives in
// its own <area>_commands.cpp and adds its subcommands to the app, with a
// callback that does the work; main() only parses and reports errors.
#pragma once

#include <CLI/CLI.hpp>

namespace camploc::tools {

/// Set by a subcommand callback: the process exit code.
int& exitCode();

void registerConfigCommands(CLI::App& app);
void registerSiteCommands(CLI::App& app);
void registerSimCommands(CLI::App& app);
void registerCanCommands(CLI::App& app);
void registerCameraCommands(CLI::App& app);  // record, cameras
void registerGeoCommands(CLI::App& app);

}  // namespace camploc::tools
