// Building the topological stage from a survey (the core of `camploc map
// build`): descriptors of every survey image, then the PCA (or discriminant),
// the per-place mixtures and the lost thresholds of a TopoModel.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <camploc/core/progress.h>
#include <camploc/core/result.h>
#include <camploc/mapping/survey.h>
#include <camploc/site/site.h>
#include <camploc/topological/descriptor.h>
#include <camploc/topological/gmm.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {

struct TopoTrainOptions {
    /// Descriptor names (descriptor.h); several = fusion.
    std::vector<std::string> descriptors{"colour-hist-1x1"};
    std::vector<double> weights;  ///< per descriptor, default 1 each
    /// PCA components: -1 = the descriptor's default (Table 4.3), 0 = none.
    int pcaComponents = -1;
    /// Fisher's linear discriminant of the places after the PCA (beyond the
    /// dissertation; PcaBasis::fitDiscriminant): 0 = off, > 0 = this many
    /// output dimensions, at most places - 1 and the PCA components.
    int discriminantComponents = 0;
    GmmOptions gmm;
    int threads = 2;
    /// Lost threshold per place: this quantile of its own training images'
    /// log-likelihoods, minus lostMarginPerDim nats per modelled dimension.
    double lostQuantile = 0.01;
    double lostMarginPerDim = 2.0;
};

/// Loads image `index` of a training or test set (8-bit grey or BGR).
using ImageLoader = std::function<Result<cv::Mat>(std::size_t index)>;

/// Raw descriptors of `count` images for each descriptor: one matrix per
/// descriptor, row i = image i. Runs on `threads` threads; the result does not
/// depend on the thread count. The error names the failing image.
Result<std::vector<Eigen::MatrixXd>> extractDescriptors(
    const std::vector<DescriptorConfig>& configs, std::size_t count, const ImageLoader& load,
    int threads, const ProgressFn& progress = {});

/// Trains from raw descriptors (as extractDescriptors returns) and the place
/// index of each row. Every place needs at least one image. `rows` selects
/// the training rows (empty = all), so folds need no copies.
Result<TopoModel> trainTopoModel(const std::vector<Eigen::MatrixXd>& raw,
                                 const std::vector<int>& placeOfRow, std::size_t placeCount,
                                 const TopoTrainOptions& options,
                                 const std::vector<std::size_t>& rows = {},
                                 const ProgressFn& progress = {});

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

}  // namespace camploc::localize
