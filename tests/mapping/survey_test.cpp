#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <camploc/mapping/survey.h>

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;

std::filesystem::path tempDir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() /
             ("camploc-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

TEST(Survey, RoundTripsPosesAndGridLabels) {
    std::vector<SurveyImage> images(2);
    images[0].image = "train/000001.png";
    images[0].placeId = 4;
    images[0].pose = SitePose{12.5, -3.25, degToRad(90.0)};
    images[0].conditions = "overcast;noise";
    images[1].image = "grid/g1/00.png";
    images[1].placeId = 1;
    images[1].pose = SitePose{1.0, 2.0, degToRad(-135.0)};
    images[1].gridLabel = SurveyGridLabel{"garage-1ft", 13, 5};
    const auto dir = tempDir("survey");
    saveSurveyManifest(images, dir / "manifest.csv");
    const SurveyManifest m = loadSurveyManifest(dir / "manifest.csv");
    ASSERT_EQ(m.images.size(), 2u);
    EXPECT_EQ(m.imagePath(m.images[0]), dir / "train/000001.png");
    ASSERT_TRUE(m.images[0].pose.has_value());
    EXPECT_NEAR(m.images[0].pose->xEastM, 12.5, 1e-6);
    EXPECT_NEAR(radToDeg(m.images[0].pose->yawRad), 90.0, 1e-6);
    EXPECT_EQ(m.images[0].conditions, "overcast;noise");
    EXPECT_FALSE(m.images[0].gridLabel.has_value());
    ASSERT_TRUE(m.images[1].gridLabel.has_value());
    EXPECT_EQ(m.images[1].gridLabel->grid, "garage-1ft");
    EXPECT_EQ(m.images[1].gridLabel->cell, 13);
    EXPECT_EQ(m.images[1].gridLabel->headingBin, 5);
    EXPECT_NEAR(radToDeg(m.images[1].pose->yawRad), -135.0, 1e-6);
    std::filesystem::remove_all(dir);
}

TEST(Survey, BadLinesNameFileLineAndColumn) {
    const auto dir = tempDir("survey-bad");
    {
        std::ofstream f(dir / "m.csv");
        f << kSurveyManifestHeader << "\n"
          << "a.png,1,,,,,,,\n"
          << "b.png,1,1.0,2.0,abc,,,,\n";
    }
    try {
        loadSurveyManifest(dir / "m.csv");
        FAIL() << "expected a parse error on line 3";
    } catch (const std::runtime_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("m.csv:3: yaw_deg: expected a number"));
        EXPECT_THAT(e.what(), HasSubstr("found 'abc'"));
    }
    {
        std::ofstream f(dir / "h.csv");
        f << "image,place\n";
    }
    EXPECT_THROW(loadSurveyManifest(dir / "h.csv"), std::runtime_error);
    std::filesystem::remove_all(dir);
}

TEST(Survey, RefusesFieldsThatWouldNeedQuoting) {
    std::vector<SurveyImage> images(1);
    images[0].image = "a,b.png";
    EXPECT_THROW(formatSurveyManifest(images), std::invalid_argument);
}

}  // namespace
}  // namespace camploc::localize
