// Building the topological stage from a survey, and the map file sections it
// owns ("site" and "topo.*"; see docs/formats.md "Map file").
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/localize/map_file.h>
#include <camploc/localize/site.h>
#include <camploc/localize/survey.h>
#include <camploc/localize/topo_model.h>

namespace camploc::localize {

/// The place graph of a site as index-based adjacency lists.
std::vector<std::vector<std::size_t>> placeGraph(const SiteDescription& site);

/// Place index (position in the site) of every survey image. Errors name the
/// manifest line's image and its unknown place id, or a place without images.
Result<std::vector<int>> surveyPlaceIndices(const SurveyManifest& survey,
                                            const SiteDescription& site);

/// Reads an image of the survey (grey or BGR, 8 bit); the error names the file.
Result<cv::Mat> loadSurveyImage(const SurveyManifest& survey, std::size_t index);

/// Extracts descriptors of every survey image (both cores) and trains the
/// model: the core of `camploc map build`.
Result<TopoModel> buildTopoModel(const SurveyManifest& survey, const SiteDescription& site,
                                 const TopoTrainOptions& options, const ProgressFn& progress = {});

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
