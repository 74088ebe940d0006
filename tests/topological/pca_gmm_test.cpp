#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <camploc/topological/gmm.h>
#include <camploc/topological/pca.h>

namespace camploc::localize {
namespace {

TEST(Pca, ReconstructsDataFromItsSubspace) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::MatrixXd basis = Eigen::MatrixXd::NullaryExpr(3, 10, [&] { return g(rng); });
    const Eigen::MatrixXd coeff = Eigen::MatrixXd::NullaryExpr(200, 3, [&] { return g(rng); });
    Eigen::MatrixXd x = coeff * basis;
    x.rowwise() += Eigen::RowVectorXd::LinSpaced(10, 1.0, 5.0);
    Result<PcaBasis> pca = PcaBasis::fit(x, 3);
    ASSERT_TRUE(pca.ok()) << pca.error().message;
    EXPECT_EQ(pca->outputSize(), 3);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
        const Eigen::VectorXd xi = x.row(i).transpose();
        worst = std::max(worst, (pca->backProject(pca->project(xi)) - xi).norm());
    }
    EXPECT_LT(worst, 1e-9) << "data of rank 3 must be reconstructed exactly from 3 components";
    const Eigen::MatrixXd c = pca->components();
    EXPECT_LT((c * c.transpose() - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-9)
        << "components must be orthonormal";
}

TEST(Pca, FewerImagesThanDimensionsIsGuarded) {
    // The dissertation's polar camp: a 768-value descriptor, far fewer images.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Eigen::MatrixXd x = Eigen::MatrixXd::NullaryExpr(12, 768, [&] { return u(rng); });
    Result<PcaBasis> pca = PcaBasis::fit(x, 25);
    ASSERT_TRUE(pca.ok()) << pca.error().message;
    EXPECT_EQ(pca->outputSize(), 11) << "at most samples - 1 components";
    EXPECT_FALSE(PcaBasis::fit(x.topRows(1), 25).ok()) << "one sample cannot define a basis";
}

TEST(Pca, DiscriminantFindsTheDirectionThatSeparatesTheClasses) {
    // Three classes in 6-D whose means differ in dimensions 1 and 2 only
    // (spread 1), under noise of standard deviation 10 in dimension 0 and 0.5
    // elsewhere. PCA's first axis is the noise; the discriminant's must not be.
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 1.0);
    const int perClass = 300;
    Eigen::MatrixXd x(3 * perClass, 6);
    std::vector<int> labels;
    const double means[3][2] = {{0.0, 0.0}, {2.0, 0.0}, {1.0, 2.0}};
    for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < perClass; ++i) {
            const int r = c * perClass + i;
            x(r, 0) = 10.0 * g(rng);
            for (int j = 1; j < 6; ++j) {
                x(r, j) = 0.5 * g(rng);
            }
            x(r, 1) += means[c][0];
            x(r, 2) += means[c][1];
            labels.push_back(c);
        }
    }
    Result<PcaBasis> pca = PcaBasis::fit(x, 2);
    ASSERT_TRUE(pca.ok()) << pca.error().message;
    EXPECT_GT(std::abs(pca->components()(0, 0)), 0.99) << "PCA's first axis is the noise";

    Result<PcaBasis> lda = PcaBasis::fitDiscriminant(x, labels, 6, 5);
    ASSERT_TRUE(lda.ok()) << lda.error().message;
    ASSERT_EQ(lda->outputSize(), 2) << "at most classes - 1 discriminants";
    ASSERT_EQ(lda->inputSize(), 6);
    EXPECT_GE(lda->eigenvalues()(0), lda->eigenvalues()(1)) << "largest ratio first";
    for (int k = 0; k < 2; ++k) {
        const Eigen::VectorXd d = lda->components().row(k).transpose();
        EXPECT_LT(std::abs(d(0)) / d.norm(), 0.05)
            << "discriminant " << k << " must ignore the noise dimension, got " << d.transpose();
        EXPECT_GT(d.segment(1, 2).norm() / d.norm(), 0.95)
            << "discriminant " << k << " must lie in the class-mean plane, got " << d.transpose();
    }
    auto projectAll = [&](const PcaBasis& b) {
        Eigen::MatrixXd y(x.rows(), b.outputSize());
        for (Eigen::Index i = 0; i < x.rows(); ++i) {
            y.row(i) = b.project(x.row(i).transpose()).transpose();
        }
        return y;
    };
    const Eigen::MatrixXd y = projectAll(*lda);
    // Without shrinkage the within-class covariance of the projection is the
    // identity (the solver's scaling). (The default shrinkage adds 1e-3 of
    // the mean variance, 17 here, to the 0.25 of the class-mean plane.)
    Result<PcaBasis> exact = PcaBasis::fitDiscriminant(x, labels, 6, 5, 0.0);
    ASSERT_TRUE(exact.ok()) << exact.error().message;
    const Eigen::MatrixXd ye = projectAll(*exact);
    Eigen::MatrixXd within = Eigen::MatrixXd::Zero(2, 2);
    for (int c = 0; c < 3; ++c) {
        const Eigen::MatrixXd yc = ye.middleRows(c * perClass, perClass);
        const Eigen::MatrixXd centred = yc.rowwise() - yc.colwise().mean();
        within += centred.transpose() * centred;
    }
    within /= static_cast<double>(x.rows());
    EXPECT_LT((within - Eigen::MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff(), 1e-6)
        << "within-class covariance must be the identity, got\n"
        << within;
    // Nearest class mean on the discriminants separates the classes far
    // better than on PCA's two axes.
    auto nearestMeanAccuracy = [&](const Eigen::MatrixXd& z) {
        Eigen::MatrixXd m(3, z.cols());
        for (int c = 0; c < 3; ++c) {
            m.row(c) = z.middleRows(c * perClass, perClass).colwise().mean();
        }
        int right = 0;
        for (Eigen::Index i = 0; i < z.rows(); ++i) {
            Eigen::Index best = 0;
            (m.rowwise() - z.row(i)).rowwise().squaredNorm().minCoeff(&best);
            right += best == labels[static_cast<std::size_t>(i)] ? 1 : 0;
        }
        return static_cast<double>(right) / static_cast<double>(z.rows());
    };
    const Eigen::MatrixXd zPca = projectAll(*pca);
    // The best constant answer, always the most frequent class, is right on
    // a third of the points (three classes of perClass points); the floor
    // 0.9 stands at least 0.3 above it. Measured: 0.98 (PCA's axes 0.45).
    std::map<int, int> perLabel;
    int mostFrequent = 0;
    for (int l : labels) {
        mostFrequent = std::max(mostFrequent, ++perLabel[l]);
    }
    const double constant = static_cast<double>(mostFrequent) / static_cast<double>(x.rows());
    EXPECT_GE(0.9, constant + 0.3)
        << "the floor must stand clearly above the best constant answer (" << constant << ")";
    EXPECT_GT(nearestMeanAccuracy(y), 0.9) << "the classes are 4 noise deviations apart";
    EXPECT_LT(nearestMeanAccuracy(zPca), 0.75) << "PCA keeps the noise axis";
}

TEST(Pca, DiscriminantRejectsBadLabels) {
    const Eigen::MatrixXd x = Eigen::MatrixXd::Random(10, 4);
    EXPECT_FALSE(PcaBasis::fitDiscriminant(x, std::vector<int>(9, 0), 4, 2).ok())
        << "one label per row";
    EXPECT_FALSE(PcaBasis::fitDiscriminant(x, std::vector<int>(10, 0), 4, 2).ok())
        << "one class has no discriminant";
    std::vector<int> bad(10, 1);
    bad[3] = -1;
    EXPECT_FALSE(PcaBasis::fitDiscriminant(x, bad, 4, 2).ok()) << "negative label";
}

Eigen::MatrixXd sampleMixture(int n, std::mt19937& rng) {
    // 30% N((0, 0), diag(1, 0.25)), 70% N((5, -3), diag(0.5, 2)).
    std::normal_distribution<double> g(0.0, 1.0);
    std::bernoulli_distribution first(0.3);
    Eigen::MatrixXd x(n, 2);
    for (int i = 0; i < n; ++i) {
        if (first(rng)) {
            x.row(i) << g(rng) * 1.0, g(rng) * 0.5;
        } else {
            x.row(i) << 5 + g(rng) * std::sqrt(0.5), -3 + g(rng) * std::sqrt(2.0);
        }
    }
    return x;
}

TEST(Gmm, EmRecoversAKnownMixture) {
    std::mt19937 rng(11);
    const Eigen::MatrixXd x = sampleMixture(4000, rng);
    GmmOptions o;
    o.components = 2;
    Result<GaussianMixture> m = GaussianMixture::fit(x, o);
    ASSERT_TRUE(m.ok()) << m.error().message;
    ASSERT_EQ(m->componentCount(), 2);
    const int a = m->means()(0, 0) < m->means()(1, 0) ? 0 : 1;  // the component near the origin
    const int b = 1 - a;
    EXPECT_NEAR(m->weights()[static_cast<std::size_t>(a)], 0.3, 0.03) << "weight of component 1";
    EXPECT_NEAR(m->means()(a, 0), 0.0, 0.1);
    EXPECT_NEAR(m->means()(a, 1), 0.0, 0.1);
    EXPECT_NEAR(m->means()(b, 0), 5.0, 0.1);
    EXPECT_NEAR(m->means()(b, 1), -3.0, 0.1);
    EXPECT_NEAR(m->variances()(a, 0), 1.0, 0.15);
    EXPECT_NEAR(m->variances()(a, 1), 0.25, 0.04);
    EXPECT_NEAR(m->variances()(b, 0), 0.5, 0.07);
    EXPECT_NEAR(m->variances()(b, 1), 2.0, 0.25);
    // Same data, same model: seeding is deterministic.
    Result<GaussianMixture> again = GaussianMixture::fit(x, o);
    EXPECT_DOUBLE_EQ(again->means()(0, 0), m->means()(0, 0));
}

TEST(Gmm, BicChoosesTheTrueComponentCount) {
    std::mt19937 rng(5);
    const Eigen::MatrixXd x = sampleMixture(2000, rng);
    GmmOptions o;
    o.chooseByBic = true;
    o.maxComponents = 5;
    Result<GaussianMixture> m = GaussianMixture::fit(x, o);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->componentCount(), 2) << "BIC should choose 2 components for a 2-component mixture";
}

TEST(Gmm, FullCovarianceRecoversCorrelation) {
    std::mt19937 rng(9);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::MatrixXd x(3000, 2);
    for (int i = 0; i < 3000; ++i) {
        const double u = g(rng), v = g(rng);
        x.row(i) << u, 0.8 * u + 0.6 * v;  // unit variances, correlation 0.8
    }
    GmmOptions o;
    o.components = 1;
    o.covariance = CovarianceType::kFull;
    Result<GaussianMixture> m = GaussianMixture::fit(x, o);
    ASSERT_TRUE(m.ok());
    EXPECT_NEAR(m->covariances()[0](0, 1), 0.8, 0.05) << "off-diagonal covariance";
    EXPECT_NEAR(m->covariances()[0](1, 1), 1.0, 0.07);
}

TEST(Gmm, LogLikelihoodMatchesTheFormulaAndNeverUnderflows) {
    const GaussianMixture m =
        GaussianMixture::diagonal({0.5, 0.5}, (Eigen::MatrixXd(2, 1) << -1.0, 1.0).finished(),
                                  (Eigen::MatrixXd(2, 1) << 1.0, 1.0).finished());
    const auto pdf = [](double x, double mu) {
        return std::exp(-0.5 * (x - mu) * (x - mu)) / std::sqrt(2 * M_PI);
    };
    const double x = 0.3;
    EXPECT_NEAR(m.logLikelihood(Eigen::VectorXd::Constant(1, x)),
                std::log(0.5 * pdf(x, -1) + 0.5 * pdf(x, 1)), 1e-12);
    // 1e4 standard deviations away: the density underflows in linear space,
    // the log-density must stay finite and exact.
    const double far = m.logLikelihood(Eigen::VectorXd::Constant(1, 1e4));
    EXPECT_TRUE(std::isfinite(far)) << "log-likelihood must not underflow to -inf";
    EXPECT_NEAR(far, -0.5 * (1e4 - 1) * (1e4 - 1) - 0.5 * std::log(2 * M_PI) + std::log(0.5),
                1e-6 * 5e7);
}

TEST(Gmm, OneSampleGivesAProperDensity) {
    GmmOptions o;
    o.components = 3;
    const Eigen::MatrixXd x = (Eigen::MatrixXd(1, 2) << 1.0, 2.0).finished();
    const Eigen::VectorXd pooled = Eigen::Vector2d(4.0, 9.0);
    Result<GaussianMixture> m = GaussianMixture::fit(x, o, pooled);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(m->componentCount(), 1) << "components are capped by the sample count";
    EXPECT_NEAR(m->variances()(0, 0), 4.0 * o.floorFraction, 1e-12) << "variance floor";
}

TEST(LogSumExp, HandlesExtremes) {
    const std::vector<double> v{-1e308, -1e308 + 1e292, -1e308};
    EXPECT_TRUE(std::isfinite(logSumExp(v)));
    EXPECT_NEAR(logSumExp(std::vector<double>{-1000.0, -1000.0}), -1000.0 + std::log(2.0), 1e-12);
    EXPECT_EQ(logSumExp(std::vector<double>{}), -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace camploc::localize
