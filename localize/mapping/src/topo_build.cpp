#include <exception>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/parallel.h>
#include <camploc/core/statistics.h>
#include <camploc/mapping/topo_build.h>

namespace camploc::localize {
namespace {

/// parallelFor's item callback reporting as `stage` of `progress`.
ItemDoneFn stageProgress(const ProgressFn& progress, std::string_view stage) {
    if (!progress) {
        return {};
    }
    return [progress, stage](std::size_t done, std::size_t total) { progress(stage, done, total); };
}

}  // namespace

Result<std::vector<Eigen::MatrixXd>> extractDescriptors(
    const std::vector<DescriptorConfig>& configs, std::size_t count, const ImageLoader& load,
    int threads, const ProgressFn& progress) {
    std::vector<Eigen::MatrixXd> out;
    for (const DescriptorConfig& c : configs) {
        out.emplace_back(static_cast<Eigen::Index>(count), c.size());
    }
    Status s = parallelFor(
        count, threads,
        [&](std::size_t i) -> Status {
            Result<cv::Mat> image = load(i);
            if (!image) {
                return image.error();
            }
            for (std::size_t c = 0; c < configs.size(); ++c) {
                Result<std::vector<double>> d = computeDescriptor(configs[c], *image);
                if (!d) {
                    return fail(d.error().code, fmt::format("image {}: {}", i, d.error().message));
                }
                out[c].row(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::RowVectorXd>(
                    d->data(), static_cast<Eigen::Index>(d->size()));
            }
            return {};
        },
        stageProgress(progress, "descriptors"));
    if (!s) {
        return s.error();
    }
    return out;
}

Result<TopoModel> trainTopoModel(const std::vector<Eigen::MatrixXd>& raw,
                                 const std::vector<int>& placeOfRow, std::size_t placeCount,
                                 const TopoTrainOptions& o, const std::vector<std::size_t>& rowsIn,
                                 const ProgressFn& progress) {
    if (raw.size() != o.descriptors.size() || raw.empty()) {
        return fail(ErrorCode::kInvalidArgument,
                    "train: one descriptor matrix per descriptor needed");
    }
    if (!o.weights.empty() && o.weights.size() != o.descriptors.size()) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("train: {} weights for {} descriptors", o.weights.size(),
                                o.descriptors.size()));
    }
    std::vector<std::size_t> rows = rowsIn;
    if (rows.empty()) {
        for (std::size_t i = 0; i < placeOfRow.size(); ++i) {
            rows.push_back(i);
        }
    }
    std::vector<std::vector<std::size_t>> rowsOfPlace(placeCount);
    for (std::size_t r : rows) {
        const int p = placeOfRow.at(r);
        if (p < 0 || static_cast<std::size_t>(p) >= placeCount) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("train: row {} has place {}", r, p));
        }
        rowsOfPlace[static_cast<std::size_t>(p)].push_back(r);
    }
    for (std::size_t p = 0; p < placeCount; ++p) {
        if (rowsOfPlace[p].empty()) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("train: place index {} has no training images", p));
        }
    }
    std::vector<int> placeOfTrainingRow(rows.size());  // the discriminant's labels
    for (std::size_t i = 0; i < rows.size(); ++i) {
        placeOfTrainingRow[i] = placeOfRow[rows[i]];
    }
    std::vector<TopoChannel> channels;
    std::vector<Eigen::MatrixXd> reduced;
    for (std::size_t c = 0; c < o.descriptors.size(); ++c) {
        Result<DescriptorConfig> cfg = parseDescriptorName(o.descriptors[c]);
        if (!cfg) {
            return cfg.error();
        }
        TopoChannel ch;
        ch.descriptor = *cfg;
        ch.weight = o.weights.empty() ? 1.0 : o.weights[c];
        Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), raw[c].cols());
        for (std::size_t i = 0; i < rows.size(); ++i) {
            x.row(static_cast<Eigen::Index>(i)) = raw[c].row(static_cast<Eigen::Index>(rows[i]));
        }
        int k = o.pcaComponents < 0 ? cfg->defaultComponents() : o.pcaComponents;
        if (cfg->kind == DescriptorKind::kEigenimage && k == 0) {
            k = cfg->defaultComponents();  // eigenimages are the PCA projection
        }
        if (k > 0) {
            Result<PcaBasis> basis =
                o.discriminantComponents > 0
                    ? PcaBasis::fitDiscriminant(x, placeOfTrainingRow, k, o.discriminantComponents)
                    : PcaBasis::fit(x, k);
            if (!basis) {
                return basis.error();
            }
            ch.pca = std::move(basis).value();
            x = ((x.rowwise() - ch.pca->mean().transpose()) * ch.pca->components().transpose())
                    .eval();
        }
        reduced.push_back(std::move(x));
        channels.push_back(std::move(ch));
    }
    // Row index within `rows` for each place, then fit the mixtures in parallel.
    std::vector<std::vector<std::size_t>> localRows(placeCount);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        localRows[static_cast<std::size_t>(placeOfRow[rows[i]])].push_back(i);
    }
    std::vector<Eigen::VectorXd> pooled;
    for (const Eigen::MatrixXd& x : reduced) {
        pooled.push_back(((x.rowwise() - x.colwise().mean()).array().square().colwise().sum() /
                          static_cast<double>(x.rows()))
                             .transpose());
    }
    for (TopoChannel& ch : channels) {
        ch.mixtures.resize(placeCount);
    }
    std::vector<double> thresholds(placeCount, 0.0);
    Status s = parallelFor(
        placeCount, o.threads,
        [&](std::size_t p) -> Status {
            std::vector<double> own(localRows[p].size(), 0.0);
            for (std::size_t c = 0; c < channels.size(); ++c) {
                Eigen::MatrixXd x(static_cast<Eigen::Index>(localRows[p].size()),
                                  reduced[c].cols());
                for (std::size_t i = 0; i < localRows[p].size(); ++i) {
                    x.row(static_cast<Eigen::Index>(i)) =
                        reduced[c].row(static_cast<Eigen::Index>(localRows[p][i]));
                }
                Result<GaussianMixture> g = GaussianMixture::fit(x, o.gmm, pooled[c]);
                if (!g) {
                    return fail(g.error().code,
                                fmt::format("place index {}: {}", p, g.error().message));
                }
                for (Eigen::Index i = 0; i < x.rows(); ++i) {
                    own[static_cast<std::size_t>(i)] +=
                        channels[c].weight * g->logLikelihood(x.row(i).transpose());
                }
                channels[c].mixtures[p] = std::move(g).value();
            }
            double dims = 0.0;
            for (std::size_t c = 0; c < channels.size(); ++c) {
                dims += channels[c].weight * static_cast<double>(reduced[c].cols());
            }
            thresholds[p] = quantile(own, o.lostQuantile) - o.lostMarginPerDim * dims;
            return {};
        },
        stageProgress(progress, "mixtures"));
    if (!s) {
        return s.error();
    }
    return TopoModel(placeCount, std::move(channels), std::move(thresholds));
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

}  // namespace camploc::localize
