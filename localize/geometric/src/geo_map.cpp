#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include <fmt/format.h>

#include <camploc/core/pose.h>
#include <camploc/core/yaml.h>
#include <camploc/geometric/geo_map.h>

namespace camploc::localize {

namespace {

constexpr std::string_view kPrefix = "geo.";

}  // namespace

std::string geometricSectionName(int placeId) {
    return fmt::format("geo.{}", placeId);
}

Status addGeometricSections(MapFileWriter& writer, const SiteDescription& site,
                            const std::vector<const GeometricModel*>& byPlace) {
    if (byPlace.size() != site.placeCount()) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("geometric models: {} entries for the {} places of site '{}'",
                                byPlace.size(), site.placeCount(), site.name()));
    }
    for (std::size_t p = 0; p < byPlace.size(); ++p) {
        if (byPlace[p] == nullptr) {
            continue;
        }
        if (Status s = writer.addSection(geometricSectionName(site.places()[p].id),
                                         serializeGeometricModel(*byPlace[p]));
            !s) {
            return s;
        }
    }
    return {};
}

Result<std::vector<std::unique_ptr<GeometricModel>>> readGeometricModels(
    const MapFileReader& reader, const SiteDescription& site) {
    std::vector<std::unique_ptr<GeometricModel>> out(site.placeCount());
    for (const std::string& name : reader.sectionNames()) {
        if (name.rfind(kPrefix, 0) != 0) {
            continue;
        }
        const std::string idText = name.substr(kPrefix.size());
        int id = -1;
        const bool numeric =
            !idText.empty() && idText.size() <= 3 &&
            std::all_of(idText.begin(), idText.end(), [](char c) { return c >= '0' && c <= '9'; });
        if (numeric) {
            id = std::stoi(idText);
        }
        const std::optional<std::size_t> index = numeric ? site.indexOfId(id) : std::nullopt;
        if (!index) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section '{}': site '{}' has no place with id '{}'",
                                    reader.name(), name, site.name(), idText));
        }
        Result<std::string_view> bytes = reader.section(name);
        if (!bytes) {
            return bytes.error();
        }
        Result<GeometricModel> model = deserializeGeometricModel(std::string(*bytes));
        if (!model) {
            return fail(ErrorCode::kCorrupt, fmt::format("{}: section '{}': {}", reader.name(),
                                                         name, model.error().message));
        }
        out[*index] = std::make_unique<GeometricModel>(std::move(model).value());
    }
    return out;
}

}  // namespace camploc::localize
