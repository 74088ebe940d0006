// The camp map's place labels (tools/camploc/camp_map_drawing.h): on the
// sample camp, as `camploc replay report --png` and `camploc route --png`
// draw it, no two labels overlap and every label stays on the image.
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <camploc/sim/scene.h>

#include "camp_map_drawing.h"

namespace camploc::tools {
namespace {

localize::SiteDescription sampleCamp() {
    return sim::loadScene(CAMPLOC_SAMPLE_SCENE)->siteDescription();
}

std::string describe(const PlaceLabel& l) {
    return fmt::format("place {} '{}' at ({}, {}) {}x{}", l.placeId, l.texts.front().text, l.box.x,
                       l.box.y, l.box.width, l.box.height);
}

void expectDisjointAndInside(const std::vector<PlaceLabel>& labels, cv::Size canvas,
                             const LabelStyle& style) {
    const cv::Rect inside(cv::Point(0, 0), canvas);
    for (std::size_t i = 0; i < labels.size(); ++i) {
        for (const PlaceLabel& other : labels) {
            if (other.placeId == labels[i].placeId && !labels[i].moved) {
                continue;  // the usual label may touch its own dot, a moved one not
            }
            EXPECT_EQ((labels[i].box & centreDot(other.anchor, style)).area(), 0)
                << describe(labels[i]) << ": expected clear of place " << other.placeId << "'s dot";
        }
        EXPECT_EQ((labels[i].box & inside).area(), labels[i].box.area())
            << describe(labels[i]) << ": expected inside the " << canvas.width << "x"
            << canvas.height << " image";
        for (std::size_t j = i + 1; j < labels.size(); ++j) {
            EXPECT_EQ((labels[i].box & labels[j].box).area(), 0)
                << "expected disjoint labels: " << describe(labels[i]) << " and "
                << describe(labels[j]);
        }
    }
}

TEST(CampMapLabels, ReplayReportMapLabelsDoNotOverlap) {
    const localize::SiteDescription site = sampleCamp();
    const CampCanvas canvas = fittedCanvas(siteBounds(site), 1000, 50, 60);
    cv::Mat img(canvas.size, CV_8UC3, cv::Scalar(255, 255, 255));
    const LabelStyle style{
        true, 3, cv::Scalar(160, 120, 60), false, cv::Scalar(110, 110, 110), std::nullopt};
    const std::vector<PlaceLabel> labels = drawPlaceLabels(img, site, canvas.px, style);
    ASSERT_EQ(labels.size(), site.places().size()) << "every sample camp place has a centre";
    expectDisjointAndInside(labels, canvas.size, style);
    // A label whose usual place is free stays there: up and right of its dot.
    EXPECT_EQ(labels.front().texts.front().origin, labels.front().anchor + cv::Point(5, -5))
        << describe(labels.front());
    // The garage bays (20 and 21) sit 12 m apart: one of them had to move.
    const auto bay = [&](int id) {
        for (const PlaceLabel& l : labels) {
            if (l.placeId == id) {
                return l;
            }
        }
        ADD_FAILURE() << "no label for place " << id;
        return PlaceLabel{};
    };
    EXPECT_EQ((bay(20).box & bay(21).box).area(), 0)
        << describe(bay(20)) << " and " << describe(bay(21));
    EXPECT_EQ(placeLabels(site, canvas.px, style, canvas.size).size(), labels.size())
        << "drawPlaceLabels draws the labels of placeLabels";
}

TEST(CampMapLabels, RouteMapLabelsDoNotOverlap) {
    const localize::SiteDescription site = sampleCamp();
    // The default scale and a larger one; at 2 px per m the names are wider
    // than the places are apart and some must overlap.
    for (const double pxPerM : {4.0, 6.0}) {
        SCOPED_TRACE(fmt::format("{} px per m", pxPerM));
        const CampCanvas canvas = scaledCanvas(siteBounds(site), pxPerM, 12.0, 46, 40);
        const LabelStyle style{false,
                               2,
                               cv::Scalar(90, 90, 90),
                               true,
                               cv::Scalar(50, 50, 50),
                               cv::Scalar(20, 20, 150)};
        const std::vector<PlaceLabel> labels = placeLabels(site, canvas.px, style, canvas.size);
        ASSERT_EQ(labels.size(), site.places().size());
        for (const PlaceLabel& l : labels) {
            ASSERT_EQ(l.texts.size(), 2u) << "the id and the name";
        }
        expectDisjointAndInside(labels, canvas.size, style);
    }
}

}  // namespace
}  // namespace camploc::tools
