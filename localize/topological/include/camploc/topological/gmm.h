// Gaussian mixture models fitted by expectation-maximisation (equation 4.1),
// evaluated in the log domain.
#pragma once

#include <vector>

#include <Eigen/Core>

#include <camploc/core/binary_io.h>
#include <camploc/core/result.h>

namespace camploc::localize {

enum class CovarianceType { kDiagonal, kFull };

struct GmmOptions {
    int components = 3;        ///< fixed number of components (capped by the sample count)
    bool chooseByBic = false;  ///< choose 1..maxComponents by the Bayesian information criterion
    int maxComponents = 6;
    CovarianceType covariance = CovarianceType::kDiagonal;
    /// Variance floor per dimension = floorFraction * the variance of all the
    /// training data in that dimension (pooled over places, passed to fit), so
    /// a place with one image or a constant dimension stays a proper density.
    double floorFraction = 1e-3;
    int maxIterations = 200;
    double tolerance = 1e-7;  ///< stop when the mean log-likelihood gains less
};

/// log(sum(exp(v))) without overflow or underflow; -inf for an empty or
/// all -inf input.
double logSumExp(const double* v, std::size_t n);
inline double logSumExp(const std::vector<double>& v) {
    return logSumExp(v.data(), v.size());
}

class GaussianMixture {
public:
    GaussianMixture() = default;

    /// Fits by EM on the rows of `samples`. Seeding is deterministic (the
    /// sample nearest the mean, then farthest-point, then k-means), so the
    /// same data always gives the same model. `pooledVariance` (per
    /// dimension; empty = the samples' own) sets the variance floor.
    static Result<GaussianMixture> fit(const Eigen::MatrixXd& samples, const GmmOptions& options,
                                       const Eigen::VectorXd& pooledVariance = {});

    /// Builds a mixture from given parameters (diagonal: one variance vector
    /// per component, as rows of `variances`). Throws std::invalid_argument
    /// on inconsistent sizes or non-positive variances.
    static GaussianMixture diagonal(std::vector<double> weights, Eigen::MatrixXd means,
                                    Eigen::MatrixXd variances);
    static GaussianMixture full(std::vector<double> weights, Eigen::MatrixXd means,
                                std::vector<Eigen::MatrixXd> covariances);

    /// Natural-log density at x (log-sum-exp over components).
    double logLikelihood(const Eigen::VectorXd& x) const;
    /// Sum of logLikelihood over the rows.
    double totalLogLikelihood(const Eigen::MatrixXd& samples) const;
    int componentCount() const { return static_cast<int>(weights_.size()); }
    int dimension() const { return static_cast<int>(means_.cols()); }
    CovarianceType covariance() const { return type_; }
    const std::vector<double>& weights() const { return weights_; }
    const Eigen::MatrixXd& means() const { return means_; }
    /// Diagonal mixtures: component variances as rows.
    const Eigen::MatrixXd& variances() const { return variances_; }
    /// Full mixtures: component covariance matrices.
    const std::vector<Eigen::MatrixXd>& covariances() const { return covariances_; }
    /// log w_k + log N(x; mu_k, Sigma_k).
    double weightedComponentLogDensity(int k, const Eigen::VectorXd& x) const;
    /// Number of free parameters (for BIC).
    double parameterCount() const;

    void write(ByteWriter& w) const;
    static GaussianMixture read(ByteReader& r);

private:
    void prepare();  ///< caches log weights, log normalisers, inverse factors

    CovarianceType type_ = CovarianceType::kDiagonal;
    std::vector<double> weights_;
    Eigen::MatrixXd means_;                     ///< k x d
    Eigen::MatrixXd variances_;                 ///< k x d (diagonal)
    std::vector<Eigen::MatrixXd> covariances_;  ///< full
    // caches
    std::vector<double> logNorm_;              ///< log w_k - 0.5 (d log 2pi + log det)
    Eigen::MatrixXd invVariances_;             ///< diagonal
    std::vector<Eigen::MatrixXd> invFactors_;  ///< full: L^-1 with Sigma = L L^T
};

}  // namespace camploc::localize
