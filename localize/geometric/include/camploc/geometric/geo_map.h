// The geometric stage's part of the map file: one "geo.<place id>" section
// per place that has reference views (serializeGeometricModel's bytes; see
// docs/formats.md "Map file"). Building the models from a survey is
// camploc::mapping's job (camploc/mapping/geo_build.h).
#pragma once

#include <memory>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/geometric/geometric.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>

namespace camploc::localize {

/// Section name of a place's geometric model: "geo.<place id>".
std::string geometricSectionName(int placeId);

/// Adds one "geo.<place id>" section per non-null entry (serializeGeometricModel).
/// Errors: byPlace.size() != site.placeCount() (kInvalidArgument).
Status addGeometricSections(MapFileWriter& writer, const SiteDescription& site,
                            const std::vector<const GeometricModel*>& byPlace);

/// One entry per place index of `site`; null where the map has no model for
/// that place. Errors (kCorrupt) name the file and section: a section that
/// does not parse, or a "geo.*" section naming a place the site does not have.
Result<std::vector<std::unique_ptr<GeometricModel>>> readGeometricModels(
    const MapFileReader& reader, const SiteDescription& site);

}  // namespace camploc::localize
