#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <camploc/localize/gmm.h>
#include <camploc/localize/pca.h>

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
