#include <algorithm>
#include <exception>

#include <fmt/format.h>

#include <camploc/geometric/geo_map.h>
#include <camploc/localizer/site_map.h>
#include <camploc/site/map_file.h>

namespace camploc::localize {

std::size_t SiteMap::geometricPlaces() const {
    return static_cast<std::size_t>(std::count_if(geometric.begin(), geometric.end(),
                                                  [](const auto& g) { return g != nullptr; }));
}

Result<std::shared_ptr<const SiteMap>> makeSiteMap(
    TopoMap topo, std::vector<std::unique_ptr<GeometricModel>> geometric,
    const std::filesystem::path& path) {
    if (!topo.site || !topo.model) {
        return fail(ErrorCode::kInvalidArgument, fmt::format("{}: incomplete map", path.string()));
    }
    const std::size_t places = topo.site->placeCount();
    if (topo.model->placeCount() != places) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: topological model has {} places, the site {}", path.string(),
                                topo.model->placeCount(), places));
    }
    if (geometric.empty()) {
        geometric.resize(places);
    }
    if (geometric.size() != places) {
        return fail(ErrorCode::kCorrupt, fmt::format("{}: {} geometric entries for {} places",
                                                     path.string(), geometric.size(), places));
    }
    auto map = std::make_shared<SiteMap>();
    map->path = path;
    try {
        map->geodesy = std::make_unique<SiteGeodesy>(topo.site->origin());
    } catch (const std::exception& e) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: site origin: {}", path.string(), e.what()));
    }
    map->graph = placeGraph(*topo.site);
    map->site = std::move(topo.site);
    map->topo = std::move(topo.model);
    map->geometric = std::move(geometric);
    return std::shared_ptr<const SiteMap>(std::move(map));
}

Result<std::shared_ptr<const SiteMap>> readSiteMap(const MapFileReader& reader) {
    Result<TopoMap> topo = readTopoMap(reader);
    if (!topo) {
        return topo.error();
    }
    Result<std::vector<std::unique_ptr<GeometricModel>>> geometric =
        readGeometricModels(reader, *topo->site);
    if (!geometric) {
        return geometric.error();
    }
    return makeSiteMap(std::move(topo).value(), std::move(geometric).value(), reader.name());
}

Result<std::shared_ptr<const SiteMap>> loadSiteMap(const std::filesystem::path& path) {
    Result<MapFileReader> reader = MapFileReader::open(path);
    if (!reader) {
        return reader.error();
    }
    return readSiteMap(*reader);  // the reader's name is the path
}

}  // namespace camploc::localize
