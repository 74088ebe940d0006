// The topological stage's model (chapter 4): per descriptor channel a PCA
// basis and one Gaussian mixture per place, plus the learned "lost"
// thresholds; how it is stored in a map file and run online by
// TopoLocalizer. Training it from survey images is camploc::mapping's job
// (camploc/mapping/topo_build.h).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <camploc/core/place_belief.h>
#include <camploc/core/result.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/descriptor.h>
#include <camploc/topological/gmm.h>
#include <camploc/topological/hmm.h>
#include <camploc/topological/pca.h>

namespace camploc::localize {

/// One descriptor with its reduction and per-place densities. Several
/// channels are fused by a weighted sum of their log-likelihoods (the
/// "combination of weighted features" the dissertation suggests).
struct TopoChannel {
    DescriptorConfig descriptor;
    double weight = 1.0;
    std::optional<PcaBasis> pca;            ///< empty: the raw descriptor is modelled
    std::vector<GaussianMixture> mixtures;  ///< one per place, by place index

    /// Raw descriptor -> the vector the mixtures model.
    Eigen::VectorXd reduce(const std::vector<double>& raw) const;
};

/// One descriptor of a fused set and its weight.
struct FusionPart {
    std::string descriptor;  ///< canonical name (descriptor.h)
    double weight = 1.0;
};
/// Parses a descriptor set "name[:weight]+name[:weight]..." (one name = no
/// fusion), e.g. "colour-hist-1x1-hsv-norm+hog:0.5"; the error names the bad
/// part. Names come back canonical.
Result<std::vector<FusionPart>> parseFusion(const std::string& spec);
/// The canonical spelling of a set (weights of 1 omitted).
std::string fusionName(const std::vector<FusionPart>& parts);

/// The trained model. Immutable after training or loading.
class TopoModel {
public:
    TopoModel(std::size_t placeCount, std::vector<TopoChannel> channels,
              std::vector<double> lostThresholds);

    std::size_t placeCount() const { return placeCount_; }
    const std::vector<TopoChannel>& channels() const { return channels_; }
    const std::vector<double>& lostThresholds() const { return lostThresholds_; }

    /// Fused per-place log-likelihoods of an image.
    Result<std::vector<double>> logLikelihoods(const cv::Mat& image) const;
    /// Same from raw descriptors already computed (one per channel).
    std::vector<double> logLikelihoodsFromRaw(const std::vector<std::vector<double>>& raw) const;
    /// True when no place explains the image: every place's log-likelihood
    /// is below its learned threshold (a wall close-up, whiteout, a person in
    /// front of the lens).
    bool isOutlier(const std::vector<double>& logLikelihoods) const;

    /// Map file sections: topo.descriptors, topo.pca, topo.mixtures, topo.lost.
    Status writeSections(MapFileWriter& writer) const;
    /// Reads and validates them (sizes consistent with each other and with
    /// `expectedPlaces` when given); errors name the file and section.
    static Result<TopoModel> readSections(const MapFileReader& reader,
                                          std::optional<std::size_t> expectedPlaces = {});

private:
    std::size_t placeCount_;
    std::vector<TopoChannel> channels_;
    std::vector<double> lostThresholds_;
};

enum class ClassifierKind { kHmm, kMaximumLikelihood, kNaiveBayes };
std::string_view toString(ClassifierKind kind);
Result<ClassifierKind> parseClassifier(std::string_view name);

struct LocalizerOptions {
    ClassifierKind classifier = ClassifierKind::kHmm;
    TransitionOptions transitions;
    FilterOptions filter;
    bool detectOutliers = true;  ///< use the model's lost thresholds
};

/// Stage 1 online: image (or log-likelihoods) in, PlaceBelief out.
class TopoLocalizer {
public:
    /// `model` is borrowed and must outlive the localizer; `neighbours` is the
    /// place graph (index-based adjacency).
    TopoLocalizer(const TopoModel& model, const std::vector<std::vector<std::size_t>>& neighbours,
                  const LocalizerOptions& options);
    /// A copy with the same belief, independent of `other` afterwards (the
    /// daemon runs a frame's stage 1 on a copy ahead of time).
    TopoLocalizer(const TopoLocalizer& other);
    TopoLocalizer& operator=(const TopoLocalizer&) = delete;
    Result<PlaceBelief> localize(const cv::Mat& image);
    Result<PlaceBelief> update(const std::vector<double>& logLikelihoods);
    void reset();
    const TransitionModel& transitions() const { return transitions_; }

private:
    const TopoModel* model_;
    LocalizerOptions options_;
    TransitionModel transitions_;
    ForwardFilter forward_;
    NaiveBayesFilter bayes_;
};

}  // namespace camploc::localize
