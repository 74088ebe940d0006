#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/eval/topo_eval.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/topological/topo_map.h>

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;

const char* kSite = R"(site:
  name: tiny-camp
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
places:
  - {id: 1, name: garage}
  - {id: 2, name: fuel}
  - {id: 5, name: dome}
  - {id: 9, name: tents}
edges:
  - [1, 2]
  - [2, 5]
  - [5, 9]
)";

/// Writes a survey of 4 places x 24 images: each place has its own colour
/// layout, with noise and a random shift. With `twins`, places 1 and 2
/// (fuel, dome) share one layout and stand at the same spot, and every image
/// is posed (place p at x = 100 p m, facing east): neighbours that cannot be
/// told apart.
std::filesystem::path writeSurvey(const std::filesystem::path& dir, bool twins = false) {
    std::filesystem::create_directories(dir / "images");
    std::mt19937 rng(2);
    std::uniform_int_distribution<int> shift(-6, 6);
    std::vector<SurveyImage> images;
    const int ids[] = {1, 2, 5, 9};
    for (int p = 0; p < 4; ++p) {
        for (int i = 0; i < 24; ++i) {
            const int look = twins && p == 2 ? 1 : p;
            cv::Mat m(60, 160, CV_8UC3, cv::Scalar(40 * look, 200 - 40 * look, 90));
            cv::rectangle(m, cv::Rect(20 + 30 * look + shift(rng), 10, 30, 40),
                          cv::Scalar(255 - 50 * look, 30 * look, 200), -1);
            cv::Mat noise(m.size(), m.type());
            cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(12));
            m += noise;
            const std::string name =
                "images/p" + std::to_string(p) + "_" + std::to_string(i) + ".png";
            cv::imwrite((dir / name).string(), m);
            SurveyImage s;
            s.image = name;
            s.placeId = ids[p];
            if (twins) {
                s.pose = SitePose{100.0 * look + 0.1 * i, 0.0, 0.0};
            }
            images.push_back(s);
        }
    }
    saveSurveyManifest(images, dir / "manifest.csv");
    std::ofstream(dir / "site.yaml") << kSite;
    return dir;
}

/// Writes the site and model to `file` and loads the map back.
Result<TopoMap> writeAndLoad(const std::filesystem::path& file, const SiteDescription& site,
                             const TopoModel& model) {
    MapFileWriter w;
    if (Status s = addTopoSections(w, site, model); !s) {
        return s.error();
    }
    if (Status s = w.write(file); !s) {
        return s.error();
    }
    Result<MapFileReader> reader = MapFileReader::open(file);
    if (!reader) {
        return reader.error();
    }
    return readTopoMap(*reader);
}

/// Drives a localizer along fuel -> dome with the survey's own images: each
/// must name its place, confidently.
void expectDrivesFuelToDome(TopoLocalizer& loc, const SurveyManifest& survey) {
    for (std::size_t i : {24u, 30u, 40u, 50u, 60u}) {
        Result<cv::Mat> img = loadSurveyImage(survey, i);
        ASSERT_TRUE(img.ok());
        Result<PlaceBelief> b = loc.localize(*img);
        ASSERT_TRUE(b.ok());
        EXPECT_EQ(b->bestIndex, static_cast<int>(i / 24)) << "survey image " << i;
        EXPECT_FALSE(b->lost) << "survey image " << i;
        EXPECT_GT(b->confidence, 0.9) << "survey image " << i;
    }
}

/// writeSurvey in the test's temporary folder `name`, loaded back.
struct TinySurvey {
    std::filesystem::path dir;
    SiteDescription site;
    SurveyManifest survey;
};
TinySurvey tinySurvey(const std::string& name, bool twins = false) {
    const std::filesystem::path dir =
        writeSurvey(std::filesystem::path(testing::TempDir()) / name, twins);
    return {dir, loadSiteDescription(dir / "site.yaml"), loadSurveyManifest(dir / "manifest.csv")};
}

TEST(MapBuild, BuildsWritesAndLoadsAMapThatLocalizes) {
    const auto [dir, site, survey] = tinySurvey("topo_map_build");
    TopoTrainOptions o;
    o.descriptors = {"colour-hist-2x2"};
    o.pcaComponents = 10;
    std::size_t progressCalls = 0;
    Result<TopoModel> model = buildTopoModel(
        survey, site, o, [&](std::string_view, std::size_t, std::size_t) { ++progressCalls; });
    ASSERT_TRUE(model.ok()) << model.error().message;
    EXPECT_GT(progressCalls, survey.images.size()) << "progress is reported per image and place";
    Result<TopoMap> map = writeAndLoad(dir / "tiny.map", site, *model);
    ASSERT_TRUE(map.ok()) << map.error().message;
    EXPECT_EQ(map->site->name(), "tiny-camp");
    EXPECT_EQ(map->model->channels()[0].pca->outputSize(), 10);
    TopoLocalizer loc(*map->model, placeGraph(*map->site), LocalizerOptions{});
    expectDrivesFuelToDome(loc, survey);
    // A close-up of a grey wall is explained by no place: lost.
    const cv::Mat wall(60, 160, CV_8UC3, cv::Scalar(128, 128, 128));
    Result<PlaceBelief> lost = loc.localize(wall);
    ASSERT_TRUE(lost.ok());
    EXPECT_TRUE(lost->lost) << "a featureless wall must be reported lost";
}

TEST(MapBuild, DiscriminantProjectionIsStoredAndLocalizes) {
    const auto [dir, site, survey] = tinySurvey("topo_map_lda");
    TopoTrainOptions o;
    o.descriptors = {"colour-hist-2x2"};
    o.pcaComponents = 20;
    o.discriminantComponents = 25;
    Result<TopoModel> model = buildTopoModel(survey, site, o);
    ASSERT_TRUE(model.ok()) << model.error().message;
    ASSERT_TRUE(model->channels()[0].pca.has_value());
    EXPECT_EQ(model->channels()[0].pca->outputSize(), 3) << "4 places: at most 3 discriminants";
    EXPECT_EQ(model->channels()[0].mixtures[0].dimension(), 3);
    Result<TopoMap> map = writeAndLoad(dir / "lda.map", site, *model);
    ASSERT_TRUE(map.ok()) << map.error().message;
    EXPECT_EQ(map->model->channels()[0].pca->outputSize(), 3) << "the projection round-trips";
    TopoLocalizer loc(*map->model, placeGraph(*map->site), LocalizerOptions{});
    expectDrivesFuelToDome(loc, survey);
}

TEST(MapBuild, SurveyErrorsNameTheImageAndPlace) {
    const std::filesystem::path dir =
        writeSurvey(std::filesystem::path(testing::TempDir()) / "topo_map_bad");
    const SiteDescription site = loadSiteDescription(dir / "site.yaml");
    SurveyManifest survey = loadSurveyManifest(dir / "manifest.csv");
    survey.images[3].placeId = 77;
    Result<std::vector<int>> idx = surveyPlaceIndices(survey, site);
    ASSERT_FALSE(idx.ok());
    EXPECT_THAT(idx.error().message, HasSubstr("place_id 77"));
    EXPECT_THAT(idx.error().message, HasSubstr("p0_3.png"));
    survey = loadSurveyManifest(dir / "manifest.csv");
    survey.images.resize(24 * 3);  // no images of "tents"
    idx = surveyPlaceIndices(survey, site);
    ASSERT_FALSE(idx.ok());
    EXPECT_THAT(idx.error().message, HasSubstr("tents"));
    survey = loadSurveyManifest(dir / "manifest.csv");
    survey.images[0].image = "images/missing.png";
    Result<TopoModel> m = buildTopoModel(survey, site, TopoTrainOptions{});
    ASSERT_FALSE(m.ok());
    EXPECT_THAT(m.error().message, HasSubstr("missing.png"));
}

TEST(RouteTransitions, CentreOnTheNextPlace) {
    const TransitionModel t = TransitionModel::alongRoute(10, 1, TransitionOptions{});
    EXPECT_GT(t.probability(3, 4), t.probability(3, 3)) << "the next place is the most likely";
    EXPECT_NEAR(t.probability(3, 3), t.probability(3, 5), 1e-12)
        << "symmetric around the next place";
    EXPECT_NEAR(t.probability(9, 9), t.probability(9, 9), 0.0);
    double sum = 0;
    for (std::size_t j = 0; j < 10; ++j) {
        sum += t.probability(3, j);
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Routes, ParsesTeleportsAndNamesBadLines) {
    const std::filesystem::path dir = std::filesystem::path(testing::TempDir());
    std::ofstream(dir / "good.routes") << "# comment\nlong: 1 2 5 # tail\n\nkidnap: 1 2 *9 5\n";
    Result<std::vector<EvalRoute>> r = loadRoutes(dir / "good.routes");
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->size(), 2u);
    EXPECT_EQ((*r)[0].placeIds, (std::vector<int>{1, 2, 5}));
    EXPECT_EQ((*r)[1].teleportBefore, (std::vector<bool>{false, false, true, false}));
    std::ofstream(dir / "bad.routes") << "a: 1 2\nb: 1 x2\n";
    Result<std::vector<EvalRoute>> bad = loadRoutes(dir / "bad.routes");
    ASSERT_FALSE(bad.ok());
    EXPECT_THAT(bad.error().message, HasSubstr("bad.routes:2"));
    EXPECT_THAT(bad.error().message, HasSubstr("x2"));
}

/// An upper bound on the best constant answer's fraction on a ten-fold
/// route: the most visited place holds at most its visits times the most
/// images a visit draws, every other visit at least the fewest.
double constantFractionBound(const EvalRoute& route, const TenfoldOptions& o) {
    std::map<int, int> visits;
    int most = 0;
    for (int id : route.placeIds) {
        most = std::max(most, ++visits[id]);
    }
    const double best = static_cast<double>(most) * o.maxImagesPerVisit;
    const double rest =
        static_cast<double>(static_cast<int>(route.placeIds.size()) - most) * o.minImagesPerVisit;
    return best / (best + rest);
}

/// The best constant answer on a VPR query set, counted as `score` counts:
/// the queries that one reference place answers right, for the reference
/// place that answers most of them.
int constantCorrect(const VprInput& in, bool tolerant) {
    std::map<int, int> right;
    int best = 0;
    for (std::size_t q = 0; q < in.query.size(); ++q) {
        if (tolerant) {
            std::set<int> refs(in.toleranceMatch[q].begin(), in.toleranceMatch[q].end());
            for (int ref : refs) {
                best = std::max(best, ++right[ref]);
            }
        } else {
            best = std::max(best, ++right[in.exactMatch[q]]);
        }
    }
    return best;
}

TEST(Tenfold, HmmLocalizesAndRecoversOnASeparableSurvey) {
    const auto [dir, site, survey] = tinySurvey("topo_tenfold");
    const std::vector<EvalRoute> routes{
        {"walk", {1, 2, 5, 9, 5}, {false, false, false, false, false}},
        {"kidnap", {1, 2, 1, 9, 5}, {false, false, false, true, false}}};
    TenfoldOptions o;
    o.train.descriptors = {"colour-hist-1x1", "hu-grey"};
    o.train.pcaComponents = 8;
    o.folds = 3;
    Result<TenfoldReport> report = evaluateTenfold(
        survey, site, routes, {ClassifierKind::kHmm, ClassifierKind::kMaximumLikelihood}, o);
    ASSERT_TRUE(report.ok()) << report.error().message;
    const std::vector<TenfoldRow>* rows = &report->rows;
    ASSERT_EQ(report->checks.size(), 2u) << "one pairing check per descriptor";
    const TenfoldCheck& check = report->checks[0];
    EXPECT_EQ(check.descriptor, "colour-hist-1x1");
    EXPECT_EQ(check.trainImages, 96 * 2) << "each image trains in 2 of 3 folds";
    EXPECT_EQ(check.testImages, 96) << "each image is tested in 1 of 3 folds";
    // The best constant answer, always the place with the most test images
    // (a row of the confusion matrix: the true place), is right on a quarter
    // of them (four places of 24 images; the training images are as
    // balanced); both floors stand at least 0.5 above it. Measured: 1.0 on
    // the training and on the 96 test images.
    long tested = 0, mostOfOnePlace = 0;
    for (const std::vector<long>& row : check.confusion) {
        long n = 0;
        for (long v : row) {
            n += v;
        }
        tested += n;
        mostOfOnePlace = std::max(mostOfOnePlace, n);
    }
    const double constantAccuracy =
        static_cast<double>(mostOfOnePlace) / static_cast<double>(std::max(1L, tested));
    EXPECT_GE(0.95, constantAccuracy + 0.5)
        << "the accuracy floors must stand clearly above the best constant answer ("
        << constantAccuracy << ")";
    EXPECT_GE(check.trainAccuracy(), 0.99) << "training images are recognised as their place";
    EXPECT_GE(check.testAccuracy(), 0.95) << "separable test images are recognised";
    ASSERT_EQ(rows->size(), 2u * 2u * 2u) << "route x descriptor x classifier";
    const TenfoldRow& hmm = (*rows)[4];  // kidnap, colour-hist-1x1, hmm
    EXPECT_EQ(hmm.route, "kidnap");
    EXPECT_EQ(hmm.descriptor, "colour-hist-1x1");
    EXPECT_EQ(hmm.classifier, "hmm");
    EXPECT_GT(hmm.totalImages, 3 * 5 * 3 - 1) << "3 folds x 5 visits x >= 3 images";
    // The best constant answer, always the place the kidnap route visits
    // twice, scores at most 0.64 (2 visits of at most 8 images against 3 of
    // at least 3); the floor stands above that by 0.2. Measured: 82 of 82
    // images (1.0).
    const double constant = constantFractionBound(routes[1], o);
    EXPECT_GE(0.95, constant + 0.2) << "the floor must stand clearly above the best constant "
                                       "answer (at most "
                                    << constant << ")";
    EXPECT_GE(hmm.fraction(), 0.95) << "separable places must be localized (" << hmm.correct
                                    << " of " << hmm.totalImages << ")";
    EXPECT_LE(hmm.localizeAvg, 1.5);
    EXPECT_GE(hmm.kidnapAvg, 1.0) << "a teleport route reports the kidnapped-robot time";
    EXPECT_LE(hmm.kidnapAvg, 2.0);
    EXPECT_LT((*rows)[0].kidnapAvg, 0.0) << "a route without a teleport has no kidnap time";
    EXPECT_EQ(hmm.correctWithinTolerance, -1) << "a survey without poses has no edge tolerance";
    // Calibration: a reliability table over every answer, its ECE, and for
    // ML the ECE after a temperature fitted on the other folds.
    ASSERT_EQ(hmm.reliability.size(), 10u);
    long answers = 0;
    for (const ReliabilityBin& b : hmm.reliability) {
        answers += b.count;
        if (b.count > 0) {
            EXPECT_GE(b.meanConfidence, b.lower - 1e-12);
            EXPECT_LE(b.meanConfidence, b.upper + 1e-12);
        }
    }
    EXPECT_EQ(answers, hmm.totalImages) << "every answer falls in one bin";
    EXPECT_GE(hmm.ece, 0.0);
    EXPECT_LE(hmm.ece, 0.1) << "near-certain right answers are well calibrated";
    EXPECT_LT(hmm.eceTempered, 0.0) << "the temperature is reported for ML only";
    const TenfoldRow& ml = (*rows)[5];  // kidnap, colour-hist-1x1, ml
    ASSERT_EQ(ml.classifier, "ml");
    EXPECT_GE(ml.eceTempered, 0.0);
    EXPECT_LE(ml.eceTempered, 1.0);
    EXPECT_GT(ml.temperature, 0.0);
}

TEST(Tenfold, FusedSetIsOneRowAndTheConfusionCountsEveryTestImage) {
    const auto [dir, site, survey] = tinySurvey("topo_tenfold_fused");
    const std::vector<EvalRoute> routes{
        {"walk", {1, 2, 5, 9, 5}, {false, false, false, false, false}}};
    TenfoldOptions o;
    o.train.descriptors = {"colour-hist-1x1+hog-64x24-c8:0.5"};
    o.train.pcaComponents = 8;
    o.folds = 3;
    Result<TenfoldReport> report = evaluateTenfold(survey, site, routes, {ClassifierKind::kHmm}, o);
    ASSERT_TRUE(report.ok()) << report.error().message;
    ASSERT_EQ(report->rows.size(), 1u) << "one fused set, one route, one classifier";
    EXPECT_EQ(report->rows[0].descriptor, "colour-hist-1x1+hog-64x24-c8:0.5");
    // As above: the walk visits place 5 twice, so the best constant answer
    // scores at most 0.64 and the floor stands 0.2 above it. Measured:
    // 78 of 78 images (1.0).
    const double constant = constantFractionBound(routes[0], o);
    EXPECT_GE(0.95, constant + 0.2) << "the floor must stand clearly above the best constant "
                                       "answer (at most "
                                    << constant << ")";
    EXPECT_GE(report->rows[0].fraction(), 0.95)
        << "separable places must be localized (" << report->rows[0].correct << " of "
        << report->rows[0].totalImages << ")";
    ASSERT_EQ(report->checks.size(), 1u);
    const TenfoldCheck& check = report->checks[0];
    ASSERT_EQ(check.confusion.size(), 4u) << "4 x 4 places";
    long total = 0, diagonal = 0;
    for (std::size_t t = 0; t < 4; ++t) {
        ASSERT_EQ(check.confusion[t].size(), 4u);
        long row = 0;
        for (std::size_t g = 0; g < 4; ++g) {
            row += check.confusion[t][g];
        }
        EXPECT_EQ(row, 24) << "every test image of place " << t << " counted once over the folds";
        total += row;
        diagonal += check.confusion[t][t];
    }
    EXPECT_EQ(total, check.testImages);
    EXPECT_EQ(diagonal, check.testCorrect) << "the diagonal is the images right";
    EXPECT_TRUE(check.byBorderDistance.empty()) << "a survey without poses has no border bins";
    // A bad set is an error naming it.
    o.train.descriptors = {"colour-hist-1x1+hog:zero"};
    Result<TenfoldReport> bad = evaluateTenfold(survey, site, routes, {ClassifierKind::kHmm}, o);
    ASSERT_FALSE(bad.ok());
    EXPECT_THAT(bad.error().message, HasSubstr("colour-hist-1x1+hog:zero"));
}

TEST(Tenfold, BorderDistanceIsTheNearestViewOfAnotherPlaceFacingTheSameWay) {
    SurveyManifest survey;
    auto add = [&](int place, std::optional<SitePose> pose) {
        SurveyImage s;
        s.placeId = place;
        s.pose = pose;
        survey.images.push_back(s);
    };
    add(1, SitePose{0.0, 0.0, 0.0});    // 0: faces east
    add(1, SitePose{10.0, 0.0, 3.1});   // 1: faces west
    add(2, SitePose{3.0, 4.0, 0.2});    // 2: faces east, 5 m from image 0
    add(2, std::nullopt);               // 3: no pose
    add(3, SitePose{10.0, 1.0, -3.1});  // 4: faces west, 1 m from image 1 (yaw wraps)
    const std::vector<int> placeOf{0, 0, 1, 1, 2};
    const std::vector<double> d = otherPlaceViewDistances(survey, placeOf, 25.0);
    ASSERT_EQ(d.size(), 5u);
    EXPECT_NEAR(d[0], 5.0, 1e-12) << "image 2 is another place's view facing the same way";
    EXPECT_NEAR(d[1], 1.0, 1e-12) << "3.1 and -3.1 rad are 0.08 rad apart, not 6.2";
    EXPECT_NEAR(d[2], 5.0, 1e-12);
    EXPECT_TRUE(std::isinf(d[3])) << "an image without a pose has no distance";
    EXPECT_NEAR(d[4], 1.0, 1e-12);
    const std::vector<std::vector<int>> near = placesViewedNearby(survey, placeOf, 2.0, 25.0);
    ASSERT_EQ(near.size(), 5u);
    EXPECT_TRUE(near[0].empty()) << "image 2 is 5 m away, beyond 2 m";
    EXPECT_EQ(near[1], std::vector<int>{2}) << "image 4 (place index 2) is 1 m away";
    EXPECT_TRUE(near[3].empty()) << "no pose";
    EXPECT_EQ(near[4], std::vector<int>{0});
    EXPECT_EQ(placesViewedNearby(survey, placeOf, 6.0, 25.0)[2], std::vector<int>{0})
        << "image 2 sees place index 0's image 0 at 5 m; image 1 faces the other way";
    // Narrower than the 0.2 rad between images 0 and 2: no view faces the same way.
    const std::vector<double> narrow = otherPlaceViewDistances(survey, placeOf, 5.0);
    EXPECT_TRUE(std::isinf(narrow[0])) << "11.5 degrees apart is not within 5";
    EXPECT_NEAR(narrow[1], 1.0, 1e-12) << "4.7 degrees apart is";
}

TEST(Tenfold, TwinNeighboursAreRightWithinTheEdgeTolerance) {
    const auto [dir, site, survey] = tinySurvey("topo_tenfold_twins", true);
    const std::vector<EvalRoute> routes{
        {"walk", {1, 2, 5, 9, 5, 2}, {false, false, false, false, false, false}}};
    TenfoldOptions o;
    o.train.descriptors = {"colour-hist-1x1"};
    o.train.pcaComponents = 8;
    o.folds = 3;
    Result<TenfoldReport> report =
        evaluateTenfold(survey, site, routes, {ClassifierKind::kMaximumLikelihood}, o);
    ASSERT_TRUE(report.ok()) << report.error().message;
    const TenfoldRow& ml = report->rows.at(0);
    EXPECT_LT(ml.fraction(), 0.85) << "fuel and dome look alike: about half their images wrong";
    EXPECT_EQ(ml.correctWithinTolerance, ml.totalImages)
        << "every wrong answer is the twin, whose views stand within 5 m";
    const TenfoldCheck& check = report->checks.at(0);
    ASSERT_EQ(check.byBorderDistance.size(), 6u);
    EXPECT_EQ(check.byBorderDistance[0].images, 48) << "the twins' images are 0-2.5 m apart";
    EXPECT_EQ(check.byBorderDistance[5].images, 48) << "the others are 100 m from any other";
    o.edgeToleranceM = 0.0;
    Result<TenfoldReport> off =
        evaluateTenfold(survey, site, routes, {ClassifierKind::kMaximumLikelihood}, o);
    ASSERT_TRUE(off.ok()) << off.error().message;
    EXPECT_EQ(off->rows.at(0).correctWithinTolerance, -1) << "tolerance 0: not scored";
    EXPECT_EQ(off->rows.at(0).correct, ml.correct) << "the tolerance changes no answer";
}

TEST(Fusion, ParsesWeightsAndCanonicalNames) {
    Result<std::vector<FusionPart>> p = parseFusion("color-hist-1x1-hsv-norm+hog:0.5");
    ASSERT_TRUE(p.ok()) << p.error().message;
    ASSERT_EQ(p->size(), 2u);
    EXPECT_EQ((*p)[0].descriptor, "colour-hist-1x1-hsv-norm");
    EXPECT_DOUBLE_EQ((*p)[0].weight, 1.0);
    EXPECT_EQ((*p)[1].descriptor, "hog");
    EXPECT_DOUBLE_EQ((*p)[1].weight, 0.5);
    EXPECT_EQ(fusionName(*p), "colour-hist-1x1-hsv-norm+hog:0.5");
    for (const char* bad : {"hog:-1", "hog:", "hog+", "nope+hog", "hog:1x"}) {
        EXPECT_FALSE(parseFusion(bad).ok()) << bad << " should be refused";
    }
}

std::filesystem::path datasetsFallback() {
    return std::filesystem::path(CAMPLOC_SOURCE_DIR) / ".." / "shared" / "datasets";
}

/// The datasets folder when it holds `dataset`, else why not (the test skips).
Result<std::filesystem::path> datasetRoot(const std::string& dataset) {
    Result<std::filesystem::path> root = findDatasets(datasetsFallback());
    if (root && !std::filesystem::is_directory(*root / dataset)) {
        return fail(ErrorCode::kNotFound, (*root / dataset).string());
    }
    return root;
}

/// The thumbnail model of `eval vpr`'s defaults with route transitions one
/// place ahead (configurations B and E of docs/topological.md).
VprOptions routeOptions(double variance, double likelihoodScale, int contrastHalfWindow) {
    VprOptions o;
    o.train.descriptors = {"thumbnail"};
    o.train.gmm.components = 1;
    o.train.gmm.floorFraction = 0.05;
    o.routeStep = 1;
    o.transitions.variance = variance;
    o.filter.likelihoodScale = likelihoodScale;
    o.contrastHalfWindow = contrastHalfWindow;
    return o;
}

TEST(CorridorRegression, RecallStaysAboveTheMeasuredFloor) {
    Result<std::filesystem::path> root = datasetRoot("corridor");
    if (!root) {
        GTEST_SKIP() << "datasets folder with corridor/ not found (" << root.error().message << ")";
    }
    Result<VprInput> in = loadCorridor(*root);
    ASSERT_TRUE(in.ok()) << in.error().message;
    const VprOptions o = routeOptions(0.3, 1e-4, 0);  // B
    Result<VprReport> r = evaluateVpr(*in, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->methods.size(), 3u);
    // Measured (docs/topological.md): ML 26/111, forward 107/111, Viterbi 111/111
    // within the ground-truth tolerance. The best constant answer, the one
    // reference place inside the most queries' tolerance sets, gets
    // 5 of 111: every floor stands at least 10 queries above it.
    const int constant = constantCorrect(*in, /*tolerant=*/true);
    EXPECT_GE(22, constant + 10) << "the ML floor must stand clearly above the best constant "
                                    "answer ("
                                 << constant << " of " << r->methods[0].queries << ")";
    EXPECT_GE(r->methods[0].correctTolerant, 22) << "ML recall@1 floor";
    EXPECT_GE(r->methods[1].correctTolerant, 100) << "forward filter recall@1 floor";
    EXPECT_GE(r->methods[2].correctTolerant, 105) << "Viterbi recall@1 floor";
}

TEST(LocalContrast, ZScoresEachValueWithinItsWindow) {
    // Window of 1 either side: place 1 sees {0, 3, 0}: mean 1, sd sqrt(2).
    std::vector<double> v{0.0, 3.0, 0.0, 0.0, 0.0};
    localContrastNormalise(v, 1);
    EXPECT_NEAR(v[1], (3.0 - 1.0) / std::sqrt(2.0), 1e-12) << "the peak's z-score";
    // Place 0 sees {0, 3} (the window is cut at the route's start): mean 1.5, sd 1.5.
    EXPECT_NEAR(v[0], -1.0, 1e-12) << "the first place's window is cut at the start";
    // Places 3 and 4 see only zeros: no spread, so 0 (not NaN).
    EXPECT_DOUBLE_EQ(v[3], 0.0);
    EXPECT_DOUBLE_EQ(v[4], 0.0);
    // Scale and offset of a frame's scores do not matter: a dim frame weighs
    // as much as a clear one.
    std::vector<double> a{-5.0, -1.0, -7.0, -2.0, -9.0, -4.0};
    std::vector<double> b = a;
    for (double& x : b) {
        x = 1000.0 * x - 3e6;
    }
    localContrastNormalise(a, 2);
    localContrastNormalise(b, 2);
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_NEAR(a[i], b[i], 1e-9) << "place " << i << ": z-scores must not depend on scale";
    }
    // Off (0) leaves the values alone.
    std::vector<double> c{1.0, 2.0};
    localContrastNormalise(c, 0);
    EXPECT_EQ(c, (std::vector<double>{1.0, 2.0}));
}

TEST(NordlandRegression, LocalContrastForwardFilterStaysAboveTheMeasuredFloor) {
    Result<std::filesystem::path> root = datasetRoot("nordland");
    if (!root) {
        GTEST_SKIP() << "datasets folder with nordland/ not found (" << root.error().message << ")";
    }
    Result<VprInput> in = loadNordland(*root);
    ASSERT_TRUE(in.ok()) << in.error().message;
    VprOptions o = routeOptions(0.2, 0.3, 30);  // E
    Result<VprReport> r = evaluateVpr(*in, o);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->methods.size(), 3u);
    // Measured: forward 1958 / 2000 exact (40 frames to lock on at the start),
    // Viterbi 2000 / 2000. The best constant answer, always the reference
    // frame most queries match exactly, gets 1 of 2000: the floors
    // stand at least 1500 above it.
    const int constant = constantCorrect(*in, /*tolerant=*/false);
    EXPECT_GE(1940, constant + 1500) << "the floors must stand clearly above the best constant "
                                        "answer ("
                                     << constant << " of " << r->methods[1].queries << ")";
    EXPECT_GE(r->methods[1].correctExact, 1940) << "forward filter recall@1 exact floor (97%)";
    EXPECT_GE(r->methods[2].correctExact, 1960) << "Viterbi recall@1 exact floor (98%)";
    // Control: the same model with a descriptor that recognises almost
    // nothing must not decode the route, or the figures above would be the
    // route prior's, not the images' (measured: forward 13, Viterbi 1).
    o.train.descriptors = {"grey-hist-1x1"};
    Result<VprReport> control = evaluateVpr(*in, o);
    ASSERT_TRUE(control.ok()) << control.error().message;
    EXPECT_LE(control->methods[1].correctExact, 100)
        << "an uninformative descriptor must not track the route (forward filter)";
    EXPECT_LE(control->methods[2].correctExact, 100)
        << "an uninformative descriptor must not decode the route (Viterbi)";
}

}  // namespace
}  // namespace camploc::localize
