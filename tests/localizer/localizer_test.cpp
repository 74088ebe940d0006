// The Localizer on a synthetic two-place map: which place stage 2 runs on,
// what it publishes, the one mapping from settings to the stages' options,
// and that the inline path (localize()) and the daemon's step-by-step path
// decide the same.
#include <functional>
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <camploc/localizer/localizer.h>

#include "synthetic_map.h"

namespace camploc::localize {
namespace {

using testing::buildSyntheticMap;
using testing::SyntheticCamp;

MonotonicNs fixedClock() {
    return 0;
}

Localizer::Options lowGate() {
    Localizer::Options o;
    o.settings.detectOutliers = false;
    o.stage2ConfidenceAbove = 0.6;
    return o;
}

Frame frameOf(const cv::Mat& image, std::uint64_t sequence) {
    Frame f;
    f.image = image;
    f.captureNs = static_cast<MonotonicNs>(sequence) * kNsPerSecond / 5;
    f.sequence = sequence;
    return f;
}

/// The synthetic map, built once for the suite. OpenCV runs single-threaded
/// so that the results do not depend on its thread pool.
class LocalizerTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        cv::setNumThreads(1);
        camp_ = std::make_unique<SyntheticCamp>();
        map_ = buildSyntheticMap(*camp_);
    }
    static void TearDownTestSuite() {
        map_.reset();
        camp_.reset();
    }
    void SetUp() override { ASSERT_NE(map_, nullptr) << "the synthetic map builds"; }

    static inline std::unique_ptr<SyntheticCamp> camp_;
    static inline std::shared_ptr<const SiteMap> map_;
    const SyntheticCamp& camp = *camp_;
    const std::shared_ptr<const SiteMap>& map = map_;
};

TEST(StageOptions, FollowTheSettings) {
    LocalizerSettings s;
    s.classifier = ClassifierKind::kMaximumLikelihood;
    s.detectOutliers = false;
    s.stage2MaxFeatures = 321;
    s.stage2FeatureDownscale = 0.75;
    s.stage2MinAgreeingViews = 3;
    s.stage2Resection = false;
    const StageOptions o = stageOptions(s);
    EXPECT_EQ(o.stage1.classifier, ClassifierKind::kMaximumLikelihood);
    EXPECT_FALSE(o.stage1.detectOutliers);
    EXPECT_EQ(o.features.maxFeatures, 321);
    EXPECT_DOUBLE_EQ(o.features.downscale, 0.75);
    EXPECT_EQ(o.stage2.minAgreeingViews, 3);
    EXPECT_EQ(o.stage2.positionSolve, LocalizeOptions::PositionSolve::kBearings)
        << "without resection the pose comes from the agreeing views' bearings";
    s.stage2Resection = true;
    EXPECT_EQ(stageOptions(s).stage2.positionSolve, LocalizeOptions::PositionSolve::kResectionOnly);
    EXPECT_FALSE(stageOptions(s).stage2.deadlineNs.has_value())
        << "the deadline is the request's, set when it runs";
}

TEST_F(LocalizerTest, QueryIntrinsicsAreTheConfiguredOnesOrTheSurveysScaled) {
    const GeometricModel& model = *map->geometric[0];
    const CameraIntrinsics configured{500.0, 501.0, 320.0, 120.0};
    EXPECT_EQ(queryIntrinsicsFor(configured, model, 640), configured);
    EXPECT_EQ(queryIntrinsicsFor(std::nullopt, model, 640), model.intrinsics().forWidth(640))
        << "without configured intrinsics, the survey camera's scaled to the frame's width";
    EXPECT_NEAR(queryIntrinsicsFor(std::nullopt, model, 640).fxPx, 320.0, 1.0)
        << "the survey's 160 px focal length at 320 px wide, about doubled at 640 px";
    EXPECT_EQ(queryIntrinsicsFor(CameraIntrinsics{}, model, 160), model.intrinsics().forWidth(160))
        << "invalid configured intrinsics fall back to the survey's";
}

TEST_F(LocalizerTest, Stage2RunsOnTheConfidentPlaceThatHasAModel) {
    Localizer loc(map, lowGate());
    std::optional<PlaceBelief> belief;
    for (int i = 0; i < 4; ++i) {
        Result<PlaceBelief> b = loc.observe(camp.texturedView(i % 2, 0, 2.0 + i, 300 + i));
        ASSERT_TRUE(b.ok()) << b.error().message;
        belief = *b;
    }
    ASSERT_EQ(belief->bestIndex, 0) << "four textured frames: the textured place";
    ASSERT_GE(belief->confidence, 0.6);
    EXPECT_EQ(loc.stage2Place(belief), std::optional<std::size_t>(0));

    PlaceBelief unsure = *belief;
    unsure.confidence = 0.5;
    EXPECT_FALSE(loc.stage2Place(unsure)) << "below the confidence gate, no stage 2";
    PlaceBelief lost = *belief;
    lost.lost = true;
    EXPECT_FALSE(loc.stage2Place(lost)) << "a lost belief gets no stage 2";
    PlaceBelief blue = *belief;
    blue.bestIndex = 1;
    EXPECT_FALSE(loc.stage2Place(blue)) << "the blue place has no geometric model";
    EXPECT_FALSE(loc.stage2Place(std::nullopt)) << "no belief, no stage 2";

    Localizer::Options off = lowGate();
    off.settings.stage2 = false;
    EXPECT_FALSE(Localizer(map, off).stage2Place(belief)) << "stage 2 switched off";
}

TEST_F(LocalizerTest, InlineAndStepByStepDecideTheSame) {
    Localizer inlined(map, lowGate());
    Localizer stepwise(map, lowGate());
    int fixes = 0;
    for (int i = 0; i < 8; ++i) {
        const Frame frame = frameOf(camp.texturedView(i % 2, i / 4 % 2, 2.0 + i, 300 + i), i);
        const LocalizerResult r = inlined.localize(frame, {}, fixedClock);
        ASSERT_TRUE(r.belief) << "stage 1 works on frame " << i;

        Result<PlaceBelief> b = stepwise.observe(frame.image);
        ASSERT_TRUE(b.ok());
        EXPECT_EQ(b->bestIndex, r.belief->bestIndex) << "frame " << i;
        EXPECT_DOUBLE_EQ(b->confidence, r.belief->confidence) << "frame " << i;
        const std::optional<std::size_t> place = stepwise.stage2Place(*b);
        ASSERT_EQ(place.has_value(), r.stage2.has_value()) << "frame " << i;
        if (!place) {
            continue;
        }
        const Stage2Outcome o = runStage2(stepwise.stage2Request(*place, frame), {}, fixedClock);
        std::optional<PoseEstimate> pose;
        const Stage2Verdict v = stepwise.judge(*b, o, &pose);
        ASSERT_TRUE(r.verdict);
        EXPECT_EQ(v, *r.verdict) << "frame " << i;
        ASSERT_EQ(pose.has_value(), r.pose.has_value()) << "frame " << i;
        if (pose) {
            ++fixes;
            EXPECT_EQ(pose->origin, r.pose->origin) << "frame " << i;
            EXPECT_DOUBLE_EQ(pose->pose.xEastM, r.pose->pose.xEastM) << "frame " << i;
            EXPECT_DOUBLE_EQ(pose->pose.yawRad, r.pose->pose.yawRad) << "frame " << i;
            EXPECT_EQ(pose->captureNs, frame.captureNs)
                << "a pose carries its own frame's capture time";
            EXPECT_GT(pose->inliers, 0) << "frame " << i;
            EXPECT_TRUE(pose->geodetic) << "the pose is converted to geodetic coordinates";
        }
    }
    EXPECT_GE(fixes, 4) << "stage 2 fixes most textured frames of the synthetic place";
}

TEST_F(LocalizerTest, JudgesRefusalsAndFixesOfAPlaceTheBeliefHasLeft) {
    const Localizer loc(map, lowGate());
    PlaceBelief textured;
    textured.bestIndex = 0;
    textured.confidence = 0.9;
    Stage2Outcome refused;
    refused.placeIndex = 0;
    refused.fix = fail(ErrorCode::kUnavailable, "no geometric fix: too few matches");
    std::optional<PoseEstimate> pose;
    EXPECT_EQ(loc.judge(textured, refused, &pose), Stage2Verdict::kRefused);
    EXPECT_FALSE(pose);

    // A real fix of the textured place, judged against a belief that moved on.
    const Frame frame = frameOf(camp.texturedView(0, 0, 2.0, 300), 1);
    const Stage2Outcome o = runStage2(loc.stage2Request(0, frame), {}, fixedClock);
    ASSERT_TRUE(o.fix.ok()) << o.fix.error().message;
    PlaceBelief moved = textured;
    moved.bestIndex = 1;
    EXPECT_EQ(loc.judge(moved, o, &pose), Stage2Verdict::kStale)
        << "a fix of a place the belief has left is not published";
    EXPECT_FALSE(pose);
    EXPECT_EQ(loc.judge(textured, o, &pose), Stage2Verdict::kFix);
    EXPECT_TRUE(pose);
    EXPECT_EQ(loc.judge(std::nullopt, o, &pose), Stage2Verdict::kFix)
        << "a tick without a new belief publishes a late fix";
}

TEST_F(LocalizerTest, ACopyKeepsTheBeliefAndResetForgetsIt) {
    Localizer a(map, lowGate());
    for (int i = 0; i < 4; ++i) {
        ASSERT_TRUE(a.observe(camp.blueView(i % 2, 0, 1.0 + i, 400 + i)).ok());
    }
    Localizer b(a);
    const cv::Mat next = camp.blueView(1, 0, 2.5, 450);
    Result<PlaceBelief> fromA = a.observe(next);
    Result<PlaceBelief> fromB = b.observe(next);
    ASSERT_TRUE(fromA.ok() && fromB.ok());
    EXPECT_EQ(fromA->bestIndex, 1);
    EXPECT_DOUBLE_EQ(fromA->confidence, fromB->confidence)
        << "the copy carries the belief: the same frame gives the same answer";
    Localizer fresh(map, lowGate());
    Result<PlaceBelief> fromFresh = fresh.observe(next);
    b.reset();
    Result<PlaceBelief> afterReset = b.observe(next);
    ASSERT_TRUE(fromFresh.ok() && afterReset.ok());
    EXPECT_DOUBLE_EQ(afterReset->confidence, fromFresh->confidence)
        << "after reset the belief restarts as a new localizer's";
}

}  // namespace
}  // namespace camploc::localize
