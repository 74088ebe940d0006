// camploc config ...: configuration files; camploc site ...: site descriptions.
#include <memory>

#include <fmt/format.h>

#include <camploc/daemon/config.h>
#include <camploc/site/site.h>

#include "commands.h"

namespace camploc::tools {

void registerConfigCommands(CLI::App& app) {
    CLI::App* config = app.add_subcommand("config", "configuration files")->require_subcommand(1);
    auto path = std::make_shared<std::string>();
    CLI::App* check = config->add_subcommand("check", "validate a camplocd configuration");
    check->add_option("file", *path, "configuration file")->required();
    check->callback([path] {
        const daemon::DaemonConfig c = daemon::loadDaemonConfig(*path);
        fmt::print("{}: valid (loop {} Hz, log level {}, map {}, camera {}, CAN {} {})\n", *path,
                   c.loop.rateHz, toString(c.log.defaultLevel), c.mapPath.string(), c.camera.driver,
                   hal::toString(c.can.transport), c.can.interface);
    });
}

void registerSiteCommands(CLI::App& app) {
    CLI::App* site = app.add_subcommand("site", "site descriptions")->require_subcommand(1);
    auto path = std::make_shared<std::string>();
    CLI::App* show = site->add_subcommand("show", "validate and summarise a site description");
    show->add_option("file", *path, "site description (YAML)")->required();
    show->callback([path] {
        const localize::SiteDescription s = localize::loadSiteDescription(*path);
        fmt::print(
            "site {}: origin {:.6f} {:.6f} {:.1f} m, grid angle {} deg, {} places, {} edges\n",
            s.name(), s.origin().latitudeDeg, s.origin().longitudeDeg, s.origin().heightM,
            s.origin().gridAngleDeg, s.placeCount(), s.edges().size());
        for (std::size_t i = 0; i < s.placeCount(); ++i) {
            const localize::Place& p = s.places()[i];
            std::string tags;
            for (const std::string& t : p.tags) {
                tags += (tags.empty() ? "" : ",") + t;
            }
            std::string neighbours;
            for (std::size_t j : s.neighbours(i)) {
                neighbours += (neighbours.empty() ? "" : " ") + s.places()[j].name;
            }
            fmt::print("  {:3d} {:<24} tags [{}] grids {} -> {}\n", p.id, p.name, tags,
                       p.grids.size(), neighbours);
        }
    });
}

}  // namespace camploc::tools
