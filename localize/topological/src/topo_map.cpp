#include <exception>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/topological/topo_map.h>

namespace camploc::localize {

Status addTopoSections(MapFileWriter& writer, const SiteDescription& site, const TopoModel& model) {
    if (model.placeCount() != site.placeCount()) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("model has {} places, site {}", model.placeCount(), site.placeCount()));
    }
    if (Status s = writer.addSection("site", formatSiteDescription(site)); !s) {
        return s;
    }
    return model.writeSections(writer);
}

Result<TopoMap> readTopoMap(const MapFileReader& reader) {
    Result<std::string_view> siteText = reader.section("site");
    if (!siteText) {
        return siteText.error();
    }
    TopoMap map;
    try {
        map.site = std::make_unique<SiteDescription>(
            parseSiteDescription(std::string(*siteText), reader.name() + ": section 'site'"));
    } catch (const std::exception& e) {
        return fail(ErrorCode::kCorrupt, e.what());
    }
    Result<TopoModel> model = TopoModel::readSections(reader, map.site->placeCount());
    if (!model) {
        return model.error();
    }
    map.model = std::make_unique<TopoModel>(std::move(model).value());
    return map;
}

}  // namespace camploc::localize
