// camploc: the command-line front end (map building, evaluation, recording,
// decoding, simulation). Each subcommand is a thin layer over the libraries.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdlib>
#include <exception>
#include <iostream>

#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>
#include <camploc/daemon/version.h>
#include <camploc/localize/site.h>

namespace {

using namespace camploc;

int checkConfig(const std::string& path) {
    const daemon::DaemonConfig c = daemon::loadDaemonConfig(path);
    fmt::print("{}: valid (loop {} Hz, log level {}, map {})\n", path, c.loop.rateHz,
               toString(c.log.defaultLevel), c.mapPath.string());
    return EXIT_SUCCESS;
}

int showSite(const std::string& path) {
    const localize::SiteDescription site = localize::loadSiteDescription(path);
    fmt::print("site {}: origin {:.6f} {:.6f} {:.1f} m, grid angle {} deg, {} places, {} edges\n",
               site.name(), site.origin().latitudeDeg, site.origin().longitudeDeg,
               site.origin().heightM, site.origin().gridAngleDeg, site.placeCount(),
               site.edges().size());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        const localize::Place& p = site.places()[i];
        std::string tags;
        for (const std::string& t : p.tags) {
            tags += (tags.empty() ? "" : ",") + t;
        }
        std::string neighbours;
        for (std::size_t j : site.neighbours(i)) {
            neighbours += (neighbours.empty() ? "" : " ") + site.places()[j].name;
        }
        fmt::print("  {:3d} {:<24} tags [{}] grids {} -> {}\n", p.id, p.name, tags,
                   p.grids.size(), neighbours);
    }
    return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"camploc: command-line tools for the camploc localization daemon"};
    app.require_subcommand(1);
    app.set_version_flag("-V,--version", std::string("camploc ") + daemon::kVersion);

    CLI::App* config = app.add_subcommand("config", "configuration files")->require_subcommand(1);
    std::string configPath;
    CLI::App* configCheck = config->add_subcommand("check", "validate a camplocd configuration");
    configCheck->add_option("file", configPath, "configuration file")->required();

    CLI::App* site = app.add_subcommand("site", "site descriptions")->require_subcommand(1);
    std::string sitePath;
    CLI::App* siteShow = site->add_subcommand("show", "validate and summarise a site description");
    siteShow->add_option("file", sitePath, "site description (YAML)")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (*configCheck) {
            return checkConfig(configPath);
        }
        if (*siteShow) {
            return showSite(sitePath);
        }
    } catch (const ConfigError& e) {
        std::cerr << "camploc: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "camploc: " << e.what() << "\n";
        return 1;
    }
    return EXIT_SUCCESS;
}
