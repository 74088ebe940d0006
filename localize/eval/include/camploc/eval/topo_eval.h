// Evaluation of the topological stage: visual place recognition on a
// reference and a query traversal (`camploc eval vpr`), and the
// dissertation's ten-fold protocol on a survey (`camploc eval topo`).
#pragma once

#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/mapping/survey.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {

// --- visual place recognition on two traversals ---

struct VprInput {
    std::string name;
    std::vector<std::filesystem::path> reference;
    std::vector<std::filesystem::path> query;
    std::vector<int> exactMatch;                   ///< per query: the reference index
    std::vector<std::vector<int>> toleranceMatch;  ///< per query: references counted correct
    std::string toleranceLabel;                    ///< e.g. "+-2 frames"
};

/// Where the public datasets are: $CAMPLOC_DATASETS, else `fallback`
/// (callers pass <repo>/../shared/datasets or ../shared/datasets). kNotFound
/// names the folder looked for.
Result<std::filesystem::path> findDatasets(const std::filesystem::path& fallback);
/// Nordland summer (reference) vs winter (query), the first `frames` frames;
/// same file name = same place, tolerance +-`tolerance` indices. With
/// `winterReference` the seasons swap roles (a second test of settings chosen
/// on the first).
Result<VprInput> loadNordland(const std::filesystem::path& datasets, int frames = 2000,
                              int tolerance = 2, bool winterReference = false);
/// Corridor ref vs query with ground_truth.csv (its listed references are the
/// tolerance set; the middle one is the exact match).
Result<VprInput> loadCorridor(const std::filesystem::path& datasets);

struct VprOptions {
    TopoTrainOptions
        train;  ///< descriptors, PCA, mixtures (floorFraction matters: few images per place)
    int placeSize = 1;  ///< consecutive reference frames per place
    /// 0: the dissertation's transition model on the chain of places; k > 0:
    /// TransitionModel::alongRoute with step k (the query advances k places
    /// per frame).
    int routeStep = 0;
    TransitionOptions transitions;
    FilterOptions filter;
    /// 0: off; w > 0: each frame's log-likelihoods are replaced by their
    /// z-scores within the places w either side along the route
    /// (localContrastNormalise), SeqSLAM's local contrast enhancement.
    int contrastHalfWindow = 0;
};

/// SeqSLAM's local contrast enhancement of one frame's scores along a route
/// of places: each value becomes (value - mean) / standard deviation over the
/// places at most `halfWindow` before or after it (a floor of 1e-9 on the
/// deviation).
void localContrastNormalise(std::vector<double>& values, int halfWindow);

struct PrPoint {
    double confidence;  ///< answers below this are withheld
    double precision;
    double recall;  ///< correct answers over all queries
};

struct VprMethodResult {
    std::string method;  ///< "ml", "hmm-forward", "viterbi"
    int correctExact = 0;
    int correctTolerant = 0;
    int queries = 0;
    std::vector<PrPoint> pr;         ///< empty for viterbi (no confidence)
    std::vector<int> answers;        ///< per query: the place answered
    std::vector<double> confidence;  ///< per query (empty for viterbi)
    /// Highest recall with precision >= 0.99 (and 1.0), tolerant matching.
    double recallAtPrecision99 = 0.0;
    double recallAtPrecision100 = 0.0;
    double recallExact() const { return queries ? static_cast<double>(correctExact) / queries : 0; }
    double recallTolerant() const {
        return queries ? static_cast<double>(correctTolerant) / queries : 0;
    }
};

struct VprReport {
    std::string dataset;
    int places = 0;
    std::vector<VprMethodResult> methods;
};

Result<VprReport> evaluateVpr(const VprInput& input, const VprOptions& options,
                              const ProgressFn& progress = {});

// --- the ten-fold protocol (section 4.2, Appendix A) ---

/// An evaluation route (named EvalRoute, apart from route.h's planned
/// Route: one name, one type, or the program breaks the one-definition
/// rule): place ids in visiting order; `teleportBefore[k]` marks the visit
/// the robot is carried to (Table 4.4's asterisk).
struct EvalRoute {
    std::string name;
    std::vector<int> placeIds;
    std::vector<bool> teleportBefore;
};

/// Route file (docs/topological.md): one route per line,
///   name: id id id *id id ...
/// '#' starts a comment; '*' marks the teleported visit. Errors name file:line.
Result<std::vector<EvalRoute>> loadRoutes(const std::filesystem::path& path);

struct TenfoldOptions {
    /// descriptors: each entry is one evaluated descriptor set, a single name
    /// or a fused set "a[:w]+b[:w]" (parseFusion); weights are ignored (the
    /// set's own are used).
    TopoTrainOptions train;
    LocalizerOptions localizer;
    int folds = 10;
    int minImagesPerVisit = 3;  ///< each visit draws a random number of test images
    int maxImagesPerVisit = 8;
    unsigned seed = 1;
    /// Also score an answer as right within tolerance when the answered
    /// place has a survey image within this many metres of the test image,
    /// facing the same way (otherPlaceViewDistances' 25 degrees): the
    /// neighbouring place seen from just across the edge. <= 0 disables;
    /// needs posed surveys.
    double edgeToleranceM = 5.0;
};

/// One bin of a reliability table: answers whose confidence (posterior of
/// the best place) lies in [lower, upper), how often they were right.
struct ReliabilityBin {
    double lower = 0.0;
    double upper = 0.0;
    long count = 0;
    double meanConfidence = 0.0;
    double accuracy = 0.0;
};

/// Appendix A columns for one route, descriptor and classifier.
struct TenfoldRow {
    std::string route;
    std::string descriptor;
    std::string classifier;
    long totalImages = 0;  ///< over all folds
    long correct = 0;
    /// Right, or a place with a view within TenfoldOptions::edgeToleranceM
    /// of the test image facing the same way; -1 when not scored (no poses).
    long correctWithinTolerance = -1;
    double bestFoldFraction = 0.0;
    double worstFoldFraction = 0.0;
    double localizeAvg = 0.0;  ///< images until the first correct answer
    int localizeBest = 0;
    int localizeWorst = 0;
    /// Images after each teleport until correct again; negative = no teleport.
    double kidnapAvg = -1.0;
    int kidnapBest = -1;
    int kidnapWorst = -1;
    int neverLocalized = 0;  ///< folds that never answered correctly
    /// Calibration of the confidence over every answer of every fold: the
    /// reliability table and its expected calibration error.
    std::vector<ReliabilityBin> reliability;
    double ece = 0.0;
    /// ML only (else negative / 0): the ECE when the log-likelihoods are
    /// multiplied by a temperature fitted (minimum ECE), for each fold, on the held-out
    /// log-likelihoods of the other folds' images; and its mean over folds.
    double eceTempered = -1.0;
    double temperature = 0.0;
    double fraction() const { return totalImages ? static_cast<double>(correct) / totalImages : 0; }
    double fractionWithinTolerance() const {
        return totalImages ? static_cast<double>(correctWithinTolerance) / totalImages : 0;
    }
};

/// Test images whose nearest view of another place lies in [fromM, toM).
struct BorderBin {
    double fromM = 0.0;
    double toM = 0.0;  ///< infinity for the last bin
    long images = 0;   ///< over all folds
    long correct = 0;  ///< maximum likelihood right
    double accuracy() const { return images ? static_cast<double>(correct) / images : 0; }
};

/// For every survey image, the distance in metres to the nearest survey
/// image of another place that faces the same way (yaw within
/// `headingToleranceDeg`): how close the image stands to a view the
/// neighbouring place was surveyed with. Infinity when there is none or the
/// image (or every other) has no pose. `placeOf` is the place index of each
/// image (surveyPlaceIndices).
std::vector<double> otherPlaceViewDistances(const SurveyManifest& survey,
                                            const std::vector<int>& placeOf,
                                            double headingToleranceDeg = 25.0);
/// For every survey image, the other places (indices, ascending) with a
/// survey image within `radiusM` of it facing the same way.
std::vector<std::vector<int>> placesViewedNearby(const SurveyManifest& survey,
                                                 const std::vector<int>& placeOf, double radiusM,
                                                 double headingToleranceDeg = 25.0);

/// Per descriptor, route-free checks of the survey -> model pairing: the
/// maximum-likelihood place of every training image under the model trained
/// on it (resubstitution; low means the pairing or the model is broken), and
/// of every test image of the fold (what the routes sample from).
struct TenfoldCheck {
    std::string descriptor;
    long trainImages = 0;  ///< over all folds
    long trainCorrect = 0;
    long testImages = 0;
    long testCorrect = 0;
    /// Test images (all folds) by true place (row) and maximum-likelihood
    /// place (column), place indices.
    std::vector<std::vector<long>> confusion;
    /// Test images by otherPlaceViewDistances (bins 0, 2.5, 5, 10, 15, 20 m
    /// and beyond); empty when the survey has no poses.
    std::vector<BorderBin> byBorderDistance;
    double trainAccuracy() const {
        return trainImages ? static_cast<double>(trainCorrect) / trainImages : 0;
    }
    double testAccuracy() const {
        return testImages ? static_cast<double>(testCorrect) / testImages : 0;
    }
};

struct TenfoldReport {
    std::vector<TenfoldRow> rows;      ///< route-major, then descriptor, then classifier
    std::vector<TenfoldCheck> checks;  ///< one per descriptor
};

/// Runs the protocol: each place's images split into `folds` random sets;
/// fold f trains on the others and drives every route with test images of
/// fold f, for every descriptor in options.train.descriptors separately and
/// every classifier in `classifiers`. Rows name a set by fusionName.
Result<TenfoldReport> evaluateTenfold(const SurveyManifest& survey, const SiteDescription& site,
                                      const std::vector<EvalRoute>& routes,
                                      const std::vector<ClassifierKind>& classifiers,
                                      const TenfoldOptions& options,
                                      const ProgressFn& progress = {});

}  // namespace camploc::localize
