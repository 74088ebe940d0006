// The map file sections the topological stage owns ("site" and "topo.*";
// see docs/formats.md "Map file").
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {

/// A loaded topological map: the site and the model, validated against each other.
struct TopoMap {
    std::unique_ptr<SiteDescription> site;
    std::unique_ptr<TopoModel> model;
};

/// Adds the "site" section (formatSiteDescription's YAML) and the topo.* sections.
Status addTopoSections(MapFileWriter& writer, const SiteDescription& site, const TopoModel& model);
/// Reads them back; errors name the file and the section.
Result<TopoMap> readTopoMap(const MapFileReader& reader);

}  // namespace camploc::localize
