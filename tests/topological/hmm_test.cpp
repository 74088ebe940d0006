#include <cmath>
#include <deque>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include <camploc/site/site.h>
#include <camploc/topological/hmm.h>

namespace camploc::localize {
namespace {

using Graph = std::vector<std::vector<std::size_t>>;

Graph graphFromEdges(std::size_t n, const std::vector<std::pair<std::size_t, std::size_t>>& edges) {
    Graph g(n);
    for (auto [a, b] : edges) {
        g[a].push_back(b);
        g[b].push_back(a);
    }
    return g;
}

std::vector<int> bfs(const Graph& g, std::size_t from) {
    std::vector<int> d(g.size(), -1);
    std::deque<std::size_t> q{from};
    d[from] = 0;
    while (!q.empty()) {
        const std::size_t u = q.front();
        q.pop_front();
        for (std::size_t v : g[u]) {
            if (d[v] < 0) {
                d[v] = d[u] + 1;
                q.push_back(v);
            }
        }
    }
    return d;
}

/// Dense reference of section 4.1.2: Table 4.1 totals shared among the places
/// at each distance (>= 4 and unreachable share the floor), rows normalised.
std::vector<std::vector<double>> denseReference(const Graph& g) {
    const double table[] = {1.000, 0.607, 0.135, 0.011, 0.001};
    std::vector<std::vector<double>> t(g.size(), std::vector<double>(g.size()));
    for (std::size_t i = 0; i < g.size(); ++i) {
        const std::vector<int> d = bfs(g, i);
        std::map<int, int> count;
        for (int v : d) {
            ++count[v < 0 || v >= 4 ? 4 : v];
        }
        double sum = 0.0;
        for (auto [dist, c] : count) {
            sum += table[dist];
        }
        for (std::size_t j = 0; j < g.size(); ++j) {
            const int dist = d[j] < 0 || d[j] >= 4 ? 4 : d[j];
            t[i][j] = table[dist] / count[dist] / sum;
        }
    }
    return t;
}

void expectMatchesReference(const Graph& g, const std::string& what) {
    const TransitionModel model(g, TransitionOptions{});
    const auto ref = denseReference(g);
    for (std::size_t i = 0; i < g.size(); ++i) {
        double rowSum = 0.0;
        for (std::size_t j = 0; j < g.size(); ++j) {
            // Table 4.1 is rounded to 3 decimals; the model uses the exact Gaussian.
            EXPECT_NEAR(model.probability(i, j), ref[i][j], 6e-4 * std::max(1.0, ref[i][j] * 10))
                << what << ": P(" << j << " | " << i << ")";
            rowSum += model.probability(i, j);
        }
        EXPECT_NEAR(rowSum, 1.0, 1e-12) << what << ": row " << i << " must be normalised";
    }
}

TEST(Transitions, ShellWeightsAreTable41) {
    const TransitionModel m(Graph(3), TransitionOptions{});
    const double table[] = {1.000, 0.607, 0.135, 0.011, 0.001};
    for (int d = 0; d <= 6; ++d) {
        EXPECT_NEAR(m.shellWeight(d), table[std::min(d, 4)], 5e-4) << "distance " << d;
    }
    EXPECT_EQ(m.floorDistance(), 4);
}

TEST(Transitions, SmallGraphEqualsTable41) {
    // A hub with four neighbours, a tail and an isolated place.
    const Graph g = graphFromEdges(9, {{0, 1}, {0, 2}, {0, 3}, {0, 4}, {4, 5}, {5, 6}, {6, 7}});
    expectMatchesReference(g, "small graph");
    const TransitionModel m(g, TransitionOptions{});
    // Row of the hub: distance 0 -> 1 place, 1 -> 4 places, 2 -> {5}, 3 -> {6},
    // >= 4 -> {7, 8 (unreachable)}.
    const double sum = 1.0 + 0.60653 + 0.13534 + 0.01111 + 0.001;
    EXPECT_NEAR(m.probability(0, 0), 1.0 / sum, 1e-4);
    EXPECT_NEAR(m.probability(0, 1), 0.60653 / 4 / sum, 1e-4) << "the 0.607 total is shared by 4";
    EXPECT_NEAR(m.probability(0, 5), 0.13534 / sum, 1e-4);
    EXPECT_NEAR(m.probability(0, 8), 0.001 / 2 / sum, 1e-6) << "floor shared by far places";
}

TEST(Transitions, DissertationSecondMapEqualsTable41) {
    // The second map of Figure 4.2, reconstructed from the routes of Table 4.4
    // (consecutive places are adjacent; '*' marks a teleport, not an edge).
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
         "ELEVATOR",  "1P2",       "ENTRY WAY", "BACK DOOR", "PATIO"},
        {"O343C", "O343D", "O343B", "O343D", "HALLWAY 1", "*1P2", "ENTRY WAY", "BACK DOOR", "PATIO",
         "BACK DOOR"},
        {"O327", "HALLWAY 2", "O317", "HALLWAY 2", "O327", "O327", "*BACK DOOR", "PATIO",
         "BACK DOOR", "ENTRY WAY", "1P2", "ELEVATOR", "CATWALK3", "3BH1", "HALLWAY 2", "O327"},
        {"PATIO", "WALKWAY 1", "WALKWAY 2", "WALKWAY 3", "WALKWAY 4", "WALKWAY 3", "WALKWAY 2",
         "WALKWAY 1", "PATIO"},
        {"WALKWAY 4", "1P2"},  // Figure 4.2: the walkways lead back to the entry, 1P2
    };
    std::map<std::string, std::size_t> index;
    std::set<std::pair<std::size_t, std::size_t>> edges;
    for (const auto& route : routes) {
        std::size_t prev = SIZE_MAX;
        for (std::string name : route) {
            const bool teleport = name[0] == '*';
            if (teleport) {
                name = name.substr(1);
            }
            const std::size_t id = index.emplace(name, index.size()).first->second;
            if (prev != SIZE_MAX && prev != id && !teleport) {
                edges.insert({std::min(prev, id), std::max(prev, id)});
            }
            prev = id;
        }
    }
    ASSERT_GE(index.size(), 24u) << "places of the second map";
    const Graph g = graphFromEdges(index.size(), {edges.begin(), edges.end()});
    expectMatchesReference(g, "dissertation map 2");
}

TEST(Transitions, DissertationMap2SiteFileEqualsTable41) {
    const SiteDescription site = loadSiteDescription(std::string(CAMPLOC_SOURCE_DIR) +
                                                     "/config/sites/dissertation-map2.site.yaml");
    ASSERT_EQ(site.placeCount(), 26u) << "the second map has 26 places";
    Graph g(site.placeCount());
    for (std::size_t i = 0; i < site.placeCount(); ++i) {
        g[i] = site.neighbours(i);
    }
    expectMatchesReference(g, "dissertation-map2.site.yaml");
    const TransitionModel fromSite = TransitionModel::fromSite(site, TransitionOptions{});
    const TransitionModel fromGraph(g, TransitionOptions{});
    for (std::size_t i = 0; i < g.size(); ++i) {
        for (std::size_t j = 0; j < g.size(); ++j) {
            ASSERT_DOUBLE_EQ(fromSite.probability(i, j), fromGraph.probability(i, j));
        }
    }
}

TEST(Transitions, SparsePredictionEqualsDenseProduct) {
    std::mt19937 rng(1);
    std::vector<std::pair<std::size_t, std::size_t>> edges;
    for (std::size_t i = 0; i + 1 < 60; ++i) {
        edges.push_back({i, i + 1});
    }
    edges.push_back({5, 40});
    const Graph g = graphFromEdges(60, edges);
    const TransitionModel m(g, TransitionOptions{});
    std::vector<double> belief(60);
    std::uniform_real_distribution<double> u(0, 1);
    double s = 0;
    for (double& b : belief) {
        s += (b = u(rng));
    }
    for (double& b : belief) {
        b /= s;
    }
    std::vector<double> pred;
    m.predict(belief, pred);
    for (std::size_t j = 0; j < 60; ++j) {
        double dense = 0;
        for (std::size_t i = 0; i < 60; ++i) {
            dense += belief[i] * m.probability(i, j);
        }
        EXPECT_NEAR(pred[j], dense, 1e-14) << "place " << j;
    }
}

/// A chain of places; the log-likelihood of the true place is `gap` nats above
/// the others, with noise so single frames are sometimes wrong.
struct Synthetic {
    std::vector<int> truth;
    std::vector<std::vector<double>> ll;
};

Synthetic makeSequence(std::size_t places, const std::vector<int>& route, int framesPerPlace,
                       double gap, double noise, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, noise);
    Synthetic s;
    for (int p : route) {
        for (int f = 0; f < framesPerPlace; ++f) {
            std::vector<double> ll(places);
            for (std::size_t j = 0; j < places; ++j) {
                ll[j] = -1e5 + g(rng) + (static_cast<int>(j) == p ? gap : 0.0);  // very negative
            }
            s.truth.push_back(p);
            s.ll.push_back(ll);
        }
    }
    return s;
}

/// The best constant answer's score on a sequence: the frames of its most
/// frequent true place (what always naming that place gets right).
int bestConstantCorrect(const std::vector<int>& truth) {
    std::map<int, int> count;
    int best = 0;
    for (int p : truth) {
        best = std::max(best, ++count[p]);
    }
    return best;
}

Graph chain(std::size_t n) {
    std::vector<std::pair<std::size_t, std::size_t>> e;
    for (std::size_t i = 0; i + 1 < n; ++i) {
        e.push_back({i, i + 1});
    }
    return graphFromEdges(n, e);
}

TEST(ForwardFilter, ConvergesAndRecoversAfterATeleport) {
    const std::size_t n = 20;
    const TransitionModel t(chain(n), TransitionOptions{});
    // Walk 0..9, then teleport to 17 and walk back to 14.
    const std::vector<int> route{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 17, 16, 15, 14};
    const Synthetic s = makeSequence(n, route, 4, 3.0, 1.5, 42);
    ForwardFilter filter(t, FilterOptions{});
    int mlCorrect = 0, hmmCorrect = 0, firstCorrect = -1, teleportRecovery = -1;
    const std::size_t teleportFrame = 10 * 4;
    for (std::size_t k = 0; k < s.ll.size(); ++k) {
        Result<PlaceBelief> b = filter.update(Observation{&s.ll[k], false});
        ASSERT_TRUE(b.ok());
        for (double lp : b->logPosterior) {
            ASSERT_TRUE(std::isfinite(lp)) << "posterior underflowed at frame " << k;
        }
        const bool ok = b->bestIndex == s.truth[k];
        hmmCorrect += ok;
        mlCorrect += classifyMaximumLikelihood(s.ll[k]).bestIndex == s.truth[k];
        if (ok && firstCorrect < 0) {
            firstCorrect = static_cast<int>(k);
        }
        if (k >= teleportFrame && ok && teleportRecovery < 0) {
            teleportRecovery = static_cast<int>(k - teleportFrame);
        }
    }
    EXPECT_GE(firstCorrect, 0);
    EXPECT_LE(firstCorrect, 3) << "global localization within 4 frames";
    EXPECT_GE(teleportRecovery, 0);
    EXPECT_LE(teleportRecovery, 3) << "kidnapped-robot recovery within 4 frames";
    // Single frames are right about half the time here (measured: ML 28 of
    // 56, HMM 42 of 56; the HMM lags a frame or two at each place change).
    EXPECT_GE(hmmCorrect, mlCorrect + 10) << "the HMM must clearly beat ML on a noisy sequence";
    // The floor, 70% of the frames, stands far above the best constant
    // answer (always the most frequent place: 4 of 56 frames, one visit);
    // checked here with a margin of a quarter of the frames.
    const int floor = static_cast<int>(0.7 * static_cast<double>(s.ll.size()));
    const int constant = bestConstantCorrect(s.truth);
    EXPECT_GE(floor, constant + static_cast<int>(s.ll.size()) / 4)
        << "the floor " << floor << " must stand clearly above the best constant answer ("
        << constant << " of " << s.ll.size() << " frames)";
    EXPECT_GE(hmmCorrect, floor) << "HMM correct on " << hmmCorrect << " of " << s.ll.size()
                                 << " frames (measured 42)";
}

TEST(ForwardFilter, OutlierFramesOnlyPredictAndAreLost) {
    const TransitionModel t(chain(5), TransitionOptions{});
    ForwardFilter f(t, FilterOptions{});
    const std::vector<double> ll{-10, -10, 0, -10, -10};
    for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(f.update(Observation{&ll, false}).ok());
    }
    const std::vector<double> junk{-1e9, -1e9, -1e9, -1e9, -5e8};
    Result<PlaceBelief> b = f.update(Observation{&junk, true});
    ASSERT_TRUE(b.ok());
    EXPECT_TRUE(b->lost) << "an outlier frame must be reported lost";
    EXPECT_EQ(b->bestIndex, 2) << "an outlier must not move the belief";
    const std::vector<double> shortLl{0, 0};
    EXPECT_FALSE(f.update(Observation{&shortLl, false}).ok()) << "wrong size is an error";
}

TEST(NaiveBayes, DoesNotCollapseToMlByUnderflow) {
    // Likelihoods around exp(-1e5): zero in double precision, so the
    // dissertation's linear-domain naive Bayes reduced to ML.
    const std::size_t n = 10;
    const Synthetic s = makeSequence(n, {3, 3, 3, 3, 3}, 4, 1.5, 1.0, 3);
    NaiveBayesFilter nb(n);
    int nbCorrect = 0, mlCorrect = 0;
    for (std::size_t k = 0; k < s.ll.size(); ++k) {
        Result<PlaceBelief> b = nb.update(s.ll[k]);
        ASSERT_TRUE(b.ok());
        nbCorrect += b->bestIndex == 3;
        mlCorrect += classifyMaximumLikelihood(s.ll[k]).bestIndex == 3;
    }
    // The sequence stays in place 3 by design (it tests the accumulation of
    // evidence, not tracking), so the best constant answer, always place 3,
    // is right on every frame and no floor on nbCorrect can stand above it.
    // The floor below only says the filter settles; what shows it
    // accumulates evidence is the margin over single-frame ML on the same
    // likelihoods (measured: naive Bayes 18, ML 11 of 20 frames).
    const int constant = bestConstantCorrect(s.truth);
    ASSERT_EQ(constant, static_cast<int>(s.ll.size()))
        << "the sequence is no longer one place: give nbCorrect a floor above the best constant "
           "answer ("
        << constant << " of " << s.ll.size() << " frames)";
    EXPECT_GE(nbCorrect, mlCorrect + 4)
        << "accumulated evidence must clearly beat single frames (naive Bayes " << nbCorrect
        << ", ML " << mlCorrect << " of " << s.ll.size() << "; measured 18 and 11)";
    EXPECT_GE(nbCorrect, 15) << "naive Bayes should settle on place 3 within 5 of 20 frames";
}

TEST(Viterbi, DecodesBetterThanMlAndMatchesTheRoute) {
    const std::size_t n = 30;
    const TransitionModel t(chain(n), TransitionOptions{});
    std::vector<int> route;
    for (int p = 0; p < 30; ++p) {
        route.push_back(p);
    }
    const Synthetic s = makeSequence(n, route, 3, 2.5, 1.5, 8);
    Result<std::vector<int>> path = viterbiDecode(t, s.ll);
    ASSERT_TRUE(path.ok());
    int v = 0, ml = 0;
    for (std::size_t k = 0; k < s.ll.size(); ++k) {
        v += (*path)[k] == s.truth[k];
        ml += classifyMaximumLikelihood(s.ll[k]).bestIndex == s.truth[k];
    }
    EXPECT_GT(v, ml) << "offline decoding must beat ML";
    EXPECT_GE(v, static_cast<int>(0.9 * static_cast<double>(s.ll.size())))
        << "Viterbi frames correct (measured 83 of 90)";
}

}  // namespace
}  // namespace camploc::localize
