// Scene loading: the sample camp, the dissertation's second map, and errors.
#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/core/yaml.h>
#include <camploc/sim/scene.h>
#include <camploc/site/site.h>

#include "sim_test_util.h"

namespace camploc::sim {
namespace {

using testing::sampleCamp;
using testing::sourceDir;

TEST(SimScene, SampleCampHasAbout26PlacesWithTheRequiredTags) {
    const Scene& scene = sampleCamp();
    EXPECT_EQ(scene.name, "sample-camp");
    EXPECT_NEAR(scene.origin.latitudeDeg, 75.10, 1e-9);
    EXPECT_NEAR(scene.origin.longitudeDeg, -42.32, 1e-9);
    EXPECT_NEAR(scene.origin.heightM, 2900.0, 1e-9);
    EXPECT_GE(scene.places.size(), 24u) << "expected about 26 places";
    EXPECT_LE(scene.places.size(), 28u) << "expected about 26 places";
    auto count = [&](const std::string& tag) {
        return std::count_if(scene.places.begin(), scene.places.end(),
                             [&](const ScenePlace& p) { return p.place.hasTag(tag); });
    };
    EXPECT_GE(count("fuel"), 1) << "expected a fuel station";
    EXPECT_GE(count("garage"), 1) << "expected a garage";
    EXPECT_GE(count("unload"), 1) << "expected an unload station";
    EXPECT_GE(count("main-dome"), 1) << "expected the main dome";
    EXPECT_GE(count("runway"), 1) << "expected the runway edge";
    EXPECT_GE(count("route"), 4) << "expected flag-lined routes";
    EXPECT_EQ(count("restricted"), 3) << "tent city, snow-gathering site, drill trench";
    for (const char* name : {"tent-city", "snow-gathering", "drill-trench"}) {
        const ScenePlace* p = scene.placeByName(name);
        ASSERT_NE(p, nullptr) << name;
        EXPECT_TRUE(p->place.hasTag("restricted")) << name << " should be restricted";
    }
    EXPECT_GT(scene.faces.size(), 500u) << "expected a full camp of structures";
}

TEST(SimScene, SampleCampHasTheDissertationsThreeGrids) {
    const Scene& scene = sampleCamp();
    std::vector<std::pair<const ScenePlace*, const localize::SurveyGrid*>> grids;
    for (const ScenePlace& p : scene.places) {
        for (const localize::SurveyGrid& g : p.place.grids) {
            grids.emplace_back(&p, &g);
        }
    }
    ASSERT_EQ(grids.size(), 3u) << "garage 1 ft, garage 3 ft, open-snow 1 ft";
    int indoor1ft = 0, indoor3ft = 0, outdoor1ft = 0;
    for (const auto& [p, g] : grids) {
        EXPECT_EQ(g->rows, 4) << g->name;
        EXPECT_EQ(g->cols, 5) << g->name;
        EXPECT_EQ(g->headings, 8) << g->name;
        const bool oneFoot = std::abs(g->spacingM - 0.3048) < 1e-9;
        const bool threeFeet = std::abs(g->spacingM - 0.9144) < 1e-9;
        EXPECT_TRUE(oneFoot || threeFeet) << g->name << " spacing " << g->spacingM;
        if (p->indoor && p->place.hasTag("garage")) {
            indoor1ft += oneFoot;
            indoor3ft += threeFeet;
        } else if (!p->indoor && p->place.hasTag("open-snow")) {
            outdoor1ft += oneFoot;
        }
        for (int cell = 0; cell < g->cellCount(); ++cell) {
            EXPECT_EQ(scene.placeIdAt(g->cellCentreM(cell)), p->place.id)
                << g->name << " cell " << cell << " should lie in its place";
        }
    }
    EXPECT_EQ(indoor1ft, 1) << "expected a 1 ft grid inside the garage";
    EXPECT_EQ(indoor3ft, 1) << "expected a 3 ft grid inside the garage";
    EXPECT_EQ(outdoor1ft, 1) << "expected a 1 ft grid on open snow";
}

TEST(SimScene, SampleCampSiteDescriptionIsConnectedAndRoundTrips) {
    const localize::SiteDescription site = sampleCamp().siteDescription();
    const std::vector<int> hops = site.hopDistances(0);
    for (std::size_t i = 0; i < hops.size(); ++i) {
        EXPECT_GE(hops[i], 0) << site.places()[i].name << " is unreachable";
    }
    const localize::SiteDescription back =
        localize::parseSiteDescription(localize::formatSiteDescription(site), "round-trip");
    ASSERT_EQ(back.placeCount(), site.placeCount());
    EXPECT_EQ(back.edges().size(), site.edges().size());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        EXPECT_EQ(back.places()[i].name, site.places()[i].name);
        EXPECT_EQ(back.places()[i].tags, site.places()[i].tags);
        EXPECT_EQ(back.places()[i].grids.size(), site.places()[i].grids.size());
        ASSERT_TRUE(back.places()[i].centroidM.has_value());
        EXPECT_NEAR((*back.places()[i].centroidM - *site.places()[i].centroidM).norm(), 0.0, 1e-6);
    }
}

TEST(SimScene, EveryNamedRouteUsesAdjacentPlacesExceptKidnappings) {
    const Scene& scene = sampleCamp();
    const localize::SiteDescription site = scene.siteDescription();
    ASSERT_FALSE(scene.routes.empty());
    for (const auto& [name, stops] : scene.routes) {
        for (std::size_t i = 1; i < stops.size(); ++i) {
            const bool teleport = stops[i].front() == '*';
            const std::string to = teleport ? stops[i].substr(1) : stops[i];
            const std::size_t a = *site.indexOfName(
                stops[i - 1].front() == '*' ? stops[i - 1].substr(1) : stops[i - 1]);
            const std::size_t b = *site.indexOfName(to);
            const int d = site.hopDistances(a)[b];
            if (teleport) {
                EXPECT_GE(d, 2) << "route " << name << ": kidnapping to " << to
                                << " should not be adjacent";
            } else {
                EXPECT_EQ(d, 1) << "route " << name << ": " << stops[i - 1] << " -> " << to
                                << " should be adjacent";
            }
        }
    }
}

TEST(SimScene, UnknownKeyIsAnErrorNamingFileLineAndKey) {
    const std::string text =
        "site:\n"
        "  name: t\n"
        "  origin: {latitude_deg: 75, longitude_deg: -42, height_m: 0}\n"
        "places:\n"
        "  - {id: 1, name: a, rect_m: [0, 0, 10, 10], colour: [1, 2, 3]}\n";
    try {
        (void)parseScene(text, "bad.scene.yaml");
        FAIL() << "expected a ConfigError for the unknown key 'colour'";
    } catch (const ConfigError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("bad.scene.yaml:5"), std::string::npos) << msg;
        EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
    }
}

TEST(SimScene, UnknownMaterialAndBadValuesAreErrors) {
    const std::string head =
        "site:\n"
        "  name: t\n"
        "  origin: {latitude_deg: 75, longitude_deg: -42, height_m: 0}\n";
    const std::string places = "places:\n  - {id: 1, name: a, rect_m: [0, 0, 10, 10]}\n";
    EXPECT_THROW((void)parseScene(head +
                                      "structures:\n  - {type: box, centre_m: [1, 1], size_m: "
                                      "[1, 1, 1], material: nope}\n" +
                                      places,
                                  "m.yaml"),
                 ConfigError);
    EXPECT_THROW((void)parseScene(head + "materials:\n  x: {texture: marble}\n" + places, "t.yaml"),
                 ConfigError);
    EXPECT_THROW((void)parseScene(head + "places:\n  - {id: 1, name: a}\n", "p.yaml"), ConfigError)
        << "a place without a region must be refused";
    EXPECT_THROW((void)parseScene(head + places + "edges: [[1, 7]]\n", "e.yaml"), ConfigError)
        << "an edge to an unknown place must be refused";
}

// The dissertation's second map, reconstructed from Table 4.4: consecutive
// places on a route are adjacent; a starred place was reached by teleport.
TEST(SimScene, DissertationMap2MatchesTheRoutesOfTable44) {
    const localize::SiteDescription site =
        localize::loadSiteDescription(sourceDir() / "config/sites/dissertation-map2.site.yaml");
    EXPECT_EQ(site.placeCount(), 26u) << "the second map has 26 places";
    const std::vector<std::vector<std::string>> routes = {
        {"O343C", "O343D", "O343B", "O343D", "HALLWAY 1", "3BH1", "HALLWAY 2", "HALLWAY 3",
         "HALLWAY 2", "O320"},
        {"O343C", "O343D", "O343B", "O343D", "HALLWAY 1", "O337", "HALLWAY 1", "3BH1", "O334",
         "3BH1", "CATWALK3", "ELEVATOR", "1P2", "ENTRY WAY", "BACK DOOR", "PATIO", "BACK DOOR",
         "ENTRY WAY"},
        {"HALLWAY 3", "HALLWAY 2", "O326",      "HALLWAY 2", "O317",      "HALLWAY 2", "O318",
         "HALLWAY 2", "O320",      "HALLWAY 2", "O327",      "HALLWAY 2", "3BH1",      "HALLWAY 1",
         "O337",      "HALLWAY 1", "O344W",     "HALLWAY 1", "O345",      "HALLWAY 1", "O343D",
         "O343C",     "O343D",     "O343B",     "O343D",     "HALLWAY 1", "3BH1",      "CATWALK3",
         "ELEVATOR",  "1P2",       "ENTRY WAY", "BACK DOOR", "PATIO",     "WALKWAY 1", "WALKWAY 2",
         "WALKWAY 3", "WALKWAY 4"},
        {"O343C", "O343D", "O343B", "O343D", "HALLWAY 1", "*1P2", "ENTRY WAY", "BACK DOOR", "PATIO",
         "BACK DOOR"},
        {"O327", "HALLWAY 2", "O317", "HALLWAY 2", "O327", "O327", "*BACK DOOR", "PATIO",
         "BACK DOOR", "ENTRY WAY", "1P2", "ELEVATOR", "CATWALK3", "3BH1", "HALLWAY 2", "O327"},
        {"PATIO", "WALKWAY 1", "WALKWAY 2", "WALKWAY 3", "WALKWAY 4", "WALKWAY 3", "WALKWAY 2",
         "WALKWAY 1", "PATIO"},
    };
    std::set<std::pair<std::size_t, std::size_t>> expected;
    auto index = [&](std::string name) {
        if (name.front() == '*') {
            name.erase(0, 1);
        }
        const auto i = site.indexOfName(name);
        EXPECT_TRUE(i.has_value()) << "place '" << name << "' missing";
        return i.value_or(0);
    };
    for (const auto& r : routes) {
        for (std::size_t i = 1; i < r.size(); ++i) {
            const std::size_t a = index(r[i - 1]);
            const std::size_t b = index(r[i]);
            if (r[i].front() == '*') {
                EXPECT_GE(site.hopDistances(a)[b], 2)
                    << r[i - 1] << " -> " << r[i] << " is a kidnapping, not an edge";
            } else if (a != b) {
                expected.insert({std::min(a, b), std::max(a, b)});
                EXPECT_EQ(site.hopDistances(a)[b], 1) << r[i - 1] << " -> " << r[i];
            }
        }
    }
    EXPECT_EQ(site.edges().size(), expected.size())
        << "every edge should come from a route of Table 4.4";
}

}  // namespace
}  // namespace camploc::sim
