// The map the daemon localizes against: a map file's site, topological
// model and geometric models, read and checked against each other in one
// place (the daemon, the tools and the tests all load maps through it).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/geometric/geometric.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_map.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {

/// A loaded site map; immutable and shared (a reload builds a new one beside it).
struct SiteMap {
    std::filesystem::path path;
    std::unique_ptr<SiteDescription> site;
    std::unique_ptr<TopoModel> topo;
    std::vector<std::vector<std::size_t>> graph;  ///< place adjacency by index
    /// One entry per place index; null for a place without a geometric model.
    std::vector<std::unique_ptr<GeometricModel>> geometric;
    std::unique_ptr<SiteGeodesy> geodesy;

    std::size_t geometricPlaces() const;
};

/// Assembles and validates a map from its parts (`geometric` empty = none, or
/// one entry per place). Errors name `path`.
Result<std::shared_ptr<const SiteMap>> makeSiteMap(
    TopoMap topo, std::vector<std::unique_ptr<GeometricModel>> geometric,
    const std::filesystem::path& path);
/// Reads and validates a map (site, topological model and, when the file has
/// them, the geometric models) from an opened map file; errors name the file
/// and section.
Result<std::shared_ptr<const SiteMap>> readSiteMap(const MapFileReader& reader);
/// Opens, reads and validates a map file (readSiteMap).
Result<std::shared_ptr<const SiteMap>> loadSiteMap(const std::filesystem::path& path);

}  // namespace camploc::localize
