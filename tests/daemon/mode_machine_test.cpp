#include <gtest/gtest.h>

#include <camploc/daemon/mode_machine.h>

namespace camploc::daemon {
namespace {

ModeInputs belief(double confidence, bool fix = true) {
    ModeInputs in;
    in.haveBelief = true;
    in.confidence = confidence;
    in.geometricFix = fix;
    return in;
}

TEST(ModeMachine, StartsLocalizesThenTracks) {
    ModeMachine m;
    EXPECT_EQ(m.mode(), LocalizerMode::kStarting);
    EXPECT_EQ(m.update(ModeInputs{}), LocalizerMode::kStarting) << "no belief yet: still starting";
    EXPECT_EQ(m.update(belief(0.95)), LocalizerMode::kLocalizing)
        << "one confident tick is not enough";
    EXPECT_EQ(m.update(belief(0.95)), LocalizerMode::kTracking);
    EXPECT_EQ(m.update(belief(0.95, false)), LocalizerMode::kTopologicalOnly)
        << "without a geometric fix the rover is localized topologically only";
    EXPECT_EQ(m.update(belief(0.95, true)), LocalizerMode::kTracking);
}

TEST(ModeMachine, LosesAfterSustainedDoubtAndRecovers) {
    ModeMachine m;
    m.update(belief(0.9));
    m.update(belief(0.9));
    ASSERT_EQ(m.mode(), LocalizerMode::kTracking);
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(m.update(belief(0.2)), LocalizerMode::kTracking) << "tick " << i << " of doubt";
    }
    EXPECT_EQ(m.update(belief(0.2)), LocalizerMode::kLost) << "5 unconfident ticks make it lost";
    EXPECT_EQ(m.update(belief(0.9)), LocalizerMode::kLost);
    EXPECT_EQ(m.update(belief(0.9)), LocalizerMode::kTracking);
    ModeInputs lost = belief(0.99);
    lost.beliefLost = true;
    for (int i = 0; i < 5; ++i) {
        m.update(lost);
    }
    EXPECT_EQ(m.mode(), LocalizerMode::kLost) << "an explicit lost belief counts against";
}

TEST(ModeMachine, CameraLossDegradesAndResetRelocalizes) {
    ModeMachine m;
    m.update(belief(0.9));
    m.update(belief(0.9));
    ModeInputs noCamera;
    noCamera.cameraHealthy = false;
    EXPECT_EQ(m.update(noCamera), LocalizerMode::kDegraded);
    EXPECT_EQ(m.update(ModeInputs{}), LocalizerMode::kLocalizing) << "camera back: relocalize";
    m.update(belief(0.9));
    m.update(belief(0.9));
    ASSERT_EQ(m.mode(), LocalizerMode::kTracking);
    m.reset();
    EXPECT_EQ(m.mode(), LocalizerMode::kLocalizing);
    EXPECT_EQ(toString(m.mode()), "localizing");
    EXPECT_GE(m.transitions(), 6u);
}

}  // namespace
}  // namespace camploc::daemon
