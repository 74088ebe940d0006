#include <exception>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/localize/topo_map.h>

namespace camploc::localize {

std::vector<std::vector<std::size_t>> placeGraph(const SiteDescription& site) {
    std::vector<std::vector<std::size_t>> g(site.placeCount());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        g[i] = site.neighbours(i);
    }
    return g;
}

Result<std::vector<int>> surveyPlaceIndices(const SurveyManifest& survey,
                                            const SiteDescription& site) {
    std::vector<int> out;
    std::vector<int> count(site.placeCount(), 0);
    for (const SurveyImage& img : survey.images) {
        const std::optional<std::size_t> idx = site.indexOfId(img.placeId);
        if (!idx) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("survey image {}: place_id {} is not in site '{}'",
                                    img.image.string(), img.placeId, site.name()));
        }
        out.push_back(static_cast<int>(*idx));
        ++count[*idx];
    }
    for (std::size_t p = 0; p < site.placeCount(); ++p) {
        if (count[p] == 0) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("survey has no images of place {} ({})", site.places()[p].id,
                                    site.places()[p].name));
        }
    }
    return out;
}

Result<cv::Mat> loadSurveyImage(const SurveyManifest& survey, std::size_t index) {
    const std::filesystem::path path = survey.imagePath(survey.images.at(index));
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) {
        return fail(ErrorCode::kNotFound, fmt::format("{}: cannot read the image", path.string()));
    }
    if (image.depth() != CV_8U) {
        image.convertTo(image, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    }
    if (image.channels() == 4) {
        cv::Mat bgr;
        cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
        image = bgr;
    }
    return image;
}

Result<TopoModel> buildTopoModel(const SurveyManifest& survey, const SiteDescription& site,
                                 const TopoTrainOptions& options, const ProgressFn& progress) {
    Result<std::vector<int>> places = surveyPlaceIndices(survey, site);
    if (!places) {
        return places.error();
    }
    std::vector<DescriptorConfig> configs;
    for (const std::string& n : options.descriptors) {
        Result<DescriptorConfig> c = parseDescriptorName(n);
        if (!c) {
            return c.error();
        }
        configs.push_back(*c);
    }
    Result<std::vector<Eigen::MatrixXd>> raw = extractDescriptors(
        configs, survey.images.size(), [&](std::size_t i) { return loadSurveyImage(survey, i); },
        options.threads, progress);
    if (!raw) {
        return raw.error();
    }
    return trainTopoModel(*raw, *places, site.placeCount(), options, {}, progress);
}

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
