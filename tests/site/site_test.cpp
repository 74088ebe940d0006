#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/core/yaml.h>
#include <camploc/site/site.h>

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;

const char* kSite = R"(site:
  name: test-camp
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
places:
  - {id: 1, name: garage, tags: [garage], centroid_m: [0, 0],
     grids: [{name: g1, origin_m: [1, 2], spacing_m: 0.3048, rows: 4, cols: 5, headings: 8}]}
  - {id: 2, name: fuel, tags: [fuel], extent_m: [[0, 0], [4, 0], [4, 3]]}
  - {id: 3, name: tents, tags: [restricted]}
  - {id: 7, name: dome}
edges:
  - [1, 2]
  - [2, 3]
  - [3, 7]
)";

std::string errorOf(const std::string& text) {
    try {
        parseSiteDescription(text, "site.yaml");
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Site, ParsesPlacesTagsGridsAndAdjacency) {
    const SiteDescription s = parseSiteDescription(kSite, "site.yaml");
    EXPECT_EQ(s.name(), "test-camp");
    EXPECT_NEAR(s.origin().latitudeDeg, 75.1, 1e-12);
    ASSERT_EQ(s.placeCount(), 4u);
    EXPECT_TRUE(s.places()[2].hasTag("restricted"));
    EXPECT_EQ(s.indexOfId(7), 3u);
    EXPECT_EQ(s.indexOfName("fuel"), 1u);
    EXPECT_FALSE(s.indexOfId(99).has_value());
    EXPECT_EQ(s.neighbours(1), (std::vector<std::size_t>{0, 2}));
    ASSERT_EQ(s.places()[0].grids.size(), 1u);
    const SurveyGrid& g = s.places()[0].grids[0];
    EXPECT_EQ(g.cellCount(), 20);
    EXPECT_NEAR(g.cellCentreM(6).x(), 1 + 0.3048, 1e-12) << "cell 6 is row 1, col 1";
    EXPECT_NEAR(g.cellCentreM(6).y(), 2 + 0.3048, 1e-12);
    EXPECT_DOUBLE_EQ(g.headingYawDeg(3), 135.0);
}

TEST(Site, SignedEdgeDistanceIsPositiveInsideAndNegativeOutside) {
    Place p;
    p.extentM = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
    const auto at = [&](double x, double y) { return *p.signedEdgeDistanceM({x, y}); };
    EXPECT_NEAR(at(10, 5), 5.0, 1e-4) << "centre of a 20 x 10 m box: 5 m to the long sides";
    EXPECT_NEAR(at(2, 5), 2.0, 1e-4) << "2 m in from the west side";
    EXPECT_NEAR(at(20, 3), 0.0, 1e-4) << "on the east side";
    EXPECT_NEAR(at(23, 14), -5.0, 1e-4) << "3 m east and 4 m north of the corner: 5 m outside";
    p.extentM.pop_back();
    p.extentM.pop_back();
    EXPECT_FALSE(p.signedEdgeDistanceM({1, 1}).has_value()) << "two corners are not an extent";
}

TEST(Site, HopDistancesAreBreadthFirst) {
    const SiteDescription s = parseSiteDescription(kSite, "site.yaml");
    EXPECT_EQ(s.hopDistances(0), (std::vector<int>{0, 1, 2, 3}));
    EXPECT_EQ(s.hopDistances(2), (std::vector<int>{2, 1, 0, 1}));
}

TEST(Site, RoundTripsThroughItsTextFormat) {
    const SiteDescription a = parseSiteDescription(kSite, "site.yaml");
    const SiteDescription b = parseSiteDescription(formatSiteDescription(a), "again.yaml");
    ASSERT_EQ(b.placeCount(), a.placeCount());
    EXPECT_EQ(b.edges(), a.edges());
    EXPECT_EQ(b.places()[1].extentM.size(), 3u);
    EXPECT_EQ(b.places()[0].grids[0].name, "g1");
    EXPECT_NEAR(b.places()[0].grids[0].spacingM, 0.3048, 1e-12);
    EXPECT_EQ(formatSiteDescription(b), formatSiteDescription(a)) << "formatting must be stable";
}

TEST(Site, RejectsBadDescriptionsWithAClearMessage) {
    std::string dupId = kSite;
    dupId.replace(dupId.find("id: 7"), 5, "id: 3");
    EXPECT_THAT(errorOf(dupId), HasSubstr("id 3 is used twice"));

    std::string badEdge = kSite;
    badEdge.replace(badEdge.find("[3, 7]"), 6, "[3, 9]");
    EXPECT_THAT(errorOf(badEdge), HasSubstr("edge [3, 9] names a place id that does not exist"));

    std::string badLat = kSite;
    badLat.replace(badLat.find("75.1"), 4, "95.1");
    EXPECT_THAT(errorOf(badLat),
                HasSubstr("site.origin.latitude_deg: expected a number in [-90, 90]"));

    std::string unknown = kSite;
    unknown.replace(unknown.find("tags: [fuel]"), 12, "tag: [fuel]");
    EXPECT_THAT(errorOf(unknown), HasSubstr("unknown key 'tag'"));
}

// A site of two places with the given extents (flow sequences of corners)
// and optional centroids.
std::string twoPlaces(const std::string& extentA, const std::string& extentB,
                      const std::string& centroidA = "") {
    return "site:\n  name: t\n  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: "
           "2900}\nplaces:\n  - {id: 1, name: bay-1, extent_m: " +
           extentA + (centroidA.empty() ? "" : ", centroid_m: " + centroidA) +
           "}\n  - {id: 2, name: bay-2, extent_m: " + extentB + "}\nedges:\n  - [1, 2]\n";
}

TEST(Site, AdjacentExtentsThatShareAnEdgeLoad) {
    // Garage bays side by side: they touch along x = 4 (one corner 5 mm off,
    // within the 1 cm tolerance), and a concave L next to a square.
    EXPECT_EQ(errorOf(twoPlaces("[[0, 0], [4, 0], [4, 6], [0, 6]]",
                                "[[4, 0], [8, 0], [8, 6], [4.005, 6]]", "[2, 3]")),
              "(no error)");
    EXPECT_EQ(errorOf(twoPlaces("[[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]",
                                "[[2, 2], [6, 2], [6, 6], [2, 6]]")),
              "(no error)");
}

TEST(Site, OverlappingExtentsAreRefusedNamingBothPlaces) {
    EXPECT_THAT(
        errorOf(twoPlaces("[[0, 0], [4, 0], [4, 6], [0, 6]]", "[[3, 0], [8, 0], [8, 6], [3, 6]]")),
        HasSubstr("places 'bay-1' and 'bay-2': extents overlap (6 m^2 shared"));
    // One inside the other, and a concave extent whose notch the other fills
    // only partly (overlapping its arm).
    EXPECT_THAT(errorOf(twoPlaces("[[0, 0], [10, 0], [10, 10], [0, 10]]",
                                  "[[2, 2], [3, 2], [3, 3], [2, 3]]")),
                HasSubstr("places 'bay-1' and 'bay-2': extents overlap"));
    EXPECT_THAT(errorOf(twoPlaces("[[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]]",
                                  "[[1, 1], [5, 1], [5, 5], [1, 5]]")),
                HasSubstr("places 'bay-1' and 'bay-2': extents overlap"));
}

TEST(Site, DegenerateExtentsAreRefusedNamingThePlace) {
    // A bow-tie: corners not in order around the polygon.
    EXPECT_THAT(errorOf(twoPlaces("[[0, 0], [4, 0], [0, 6], [4, 6]]",
                                  "[[10, 0], [14, 0], [14, 6], [10, 6]]")),
                HasSubstr("place 'bay-1': extent crosses itself (edges 2 and 4"));
    // Zero area: three corners on one line.
    EXPECT_THAT(errorOf(twoPlaces("[[0, 0], [2, 0], [4, 0]]", "[[10, 0], [14, 0], [14, 6]]")),
                HasSubstr("place 'bay-1': extent has zero area"));
    // The centroid outside its extent.
    EXPECT_THAT(errorOf(twoPlaces("[[0, 0], [4, 0], [4, 6], [0, 6]]",
                                  "[[10, 0], [14, 0], [14, 6], [10, 6]]", "[12, 3]")),
                HasSubstr("place 'bay-1': centroid [12, 3] is outside its extent (8 m from its "
                          "edge)"));
}

}  // namespace
}  // namespace camploc::localize
