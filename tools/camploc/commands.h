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
/// Stage 1 (topological): camploc map build/info, camploc eval vpr/topo.
void registerTopoCommands(CLI::App& app);

/// The subcommand `name` of `app`, created (with `description`, requiring a
/// subcommand) if no other area has created it yet, so several areas can add
/// commands under "map" or "eval".
inline CLI::App* sharedSubcommand(CLI::App& app, const std::string& name,
                                  const std::string& description) {
    const std::vector<CLI::App*> existing =
        app.get_subcommands([&](CLI::App* sub) { return sub->get_name() == name; });
    if (!existing.empty()) {
        return existing.front();
    }
    return app.add_subcommand(name, description)->require_subcommand(1);
}
void registerSimCommands(CLI::App& app);
void registerCanCommands(CLI::App& app);
void registerCameraCommands(CLI::App& app);  // record, cameras
void registerGeoCommands(CLI::App& app);
/// camploc eval geo-drive: stage 2 alone on a recorded drive against a map.
void registerGeoDriveCommands(CLI::App& app);
void registerRouteCommands(CLI::App& app);
void registerReplayCommands(CLI::App& app);  // replay report
/// camploc import: posed image sequences into a survey folder and/or a recording.
void registerImportCommands(CLI::App& app);

}  // namespace camploc::tools
