#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <fmt/format.h>

#include <camploc/topological/gmm.h>

namespace camploc::localize {

double logSumExp(const double* v, std::size_t n) {
    double m = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
        m = std::max(m, v[i]);
    }
    if (!std::isfinite(m)) {
        return m;
    }
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        s += std::exp(v[i] - m);
    }
    return m + std::log(s);
}

namespace {

constexpr double kLog2Pi = 1.8378770664093453;  // log(2 pi)

/// Deterministic seeding: the sample nearest the mean, then repeatedly the
/// sample farthest from the chosen ones, refined by a few k-means passes.
Eigen::MatrixXd seedMeans(const Eigen::MatrixXd& x, int k, const Eigen::VectorXd& scale) {
    const Eigen::Index n = x.rows();
    const Eigen::RowVectorXd mean = x.colwise().mean();
    const auto dist = [&](Eigen::Index i, const Eigen::RowVectorXd& c) {
        return ((x.row(i) - c).array().square() * scale.transpose().array()).sum();
    };
    Eigen::MatrixXd centres(k, x.cols());
    Eigen::Index first = 0;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) {
        const double d = dist(i, mean);
        if (d < best) {
            best = d;
            first = i;
        }
    }
    centres.row(0) = x.row(first);
    Eigen::VectorXd minDist(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        minDist(i) = dist(i, centres.row(0));
    }
    for (int c = 1; c < k; ++c) {
        Eigen::Index far = 0;
        minDist.maxCoeff(&far);
        centres.row(c) = x.row(far);
        for (Eigen::Index i = 0; i < n; ++i) {
            minDist(i) = std::min(minDist(i), dist(i, centres.row(c)));
        }
    }
    std::vector<int> label(static_cast<std::size_t>(n), 0);
    for (int iter = 0; iter < 10; ++iter) {
        for (Eigen::Index i = 0; i < n; ++i) {
            double bd = std::numeric_limits<double>::infinity();
            for (int c = 0; c < k; ++c) {
                const double d = dist(i, centres.row(c));
                if (d < bd) {
                    bd = d;
                    label[static_cast<std::size_t>(i)] = c;
                }
            }
        }
        Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, x.cols());
        Eigen::VectorXd counts = Eigen::VectorXd::Zero(k);
        for (Eigen::Index i = 0; i < n; ++i) {
            sums.row(label[static_cast<std::size_t>(i)]) += x.row(i);
            counts(label[static_cast<std::size_t>(i)]) += 1.0;
        }
        for (int c = 0; c < k; ++c) {
            if (counts(c) > 0) {
                centres.row(c) = sums.row(c) / counts(c);
            }
        }
    }
    return centres;
}

Result<GaussianMixture> fitFixed(const Eigen::MatrixXd& x, int kRequested, const GmmOptions& o,
                                 const Eigen::VectorXd& floor) {
    const Eigen::Index n = x.rows();
    const Eigen::Index d = x.cols();
    int k = static_cast<int>(std::min<Eigen::Index>(kRequested, n));
    const Eigen::VectorXd scale = floor.cwiseInverse();
    Eigen::MatrixXd means = seedMeans(x, k, scale);
    std::vector<double> weights(static_cast<std::size_t>(k), 1.0 / k);
    Eigen::MatrixXd vars(k, d);
    Eigen::VectorXd globalVar =
        ((x.rowwise() - x.colwise().mean()).array().square().colwise().sum() /
         static_cast<double>(n))
            .transpose();
    for (int c = 0; c < k; ++c) {
        vars.row(c) = globalVar.cwiseMax(floor).transpose();
    }
    std::vector<Eigen::MatrixXd> covs;
    if (o.covariance == CovarianceType::kFull) {
        for (int c = 0; c < k; ++c) {
            covs.push_back(Eigen::MatrixXd(vars.row(c).transpose().asDiagonal()));
        }
    }
    Eigen::MatrixXd logResp(n, k);
    double previous = -std::numeric_limits<double>::infinity();
    GaussianMixture model;
    for (int iter = 0; iter < std::max(1, o.maxIterations); ++iter) {
        model = o.covariance == CovarianceType::kFull
                    ? GaussianMixture::full(weights, means, covs)
                    : GaussianMixture::diagonal(weights, means, vars);
        if (k == 1 && n == 1) {
            break;
        }
        // E-step in the log domain, through the mixture's own evaluation so the
        // E-step and logLikelihood() can never disagree.
        double total = 0.0;
        Eigen::VectorXd lr(k);
        for (Eigen::Index i = 0; i < n; ++i) {
            const Eigen::VectorXd xi = x.row(i).transpose();
            for (int c = 0; c < k; ++c) {
                lr(c) = model.weightedComponentLogDensity(c, xi);
            }
            const double lse = logSumExp(lr.data(), static_cast<std::size_t>(k));
            logResp.row(i) = (lr.array() - lse).transpose();
            total += lse;
        }
        const double mean = total / static_cast<double>(n);
        if (iter > 0 && mean - previous < o.tolerance) {
            break;
        }
        previous = mean;
        // M-step.
        const Eigen::MatrixXd resp = logResp.array().exp();
        std::vector<int> keep;
        for (int c = 0; c < k; ++c) {
            if (resp.col(c).sum() > 1e-6) {
                keep.push_back(c);
            }
        }
        const int k2 = static_cast<int>(keep.size());
        Eigen::MatrixXd newMeans(k2, d);
        Eigen::MatrixXd newVars(k2, d);
        std::vector<double> newWeights(static_cast<std::size_t>(k2));
        std::vector<Eigen::MatrixXd> newCovs;
        for (int j = 0; j < k2; ++j) {
            const Eigen::VectorXd r = resp.col(keep[static_cast<std::size_t>(j)]);
            const double nk = r.sum();
            newWeights[static_cast<std::size_t>(j)] = nk / static_cast<double>(n);
            const Eigen::RowVectorXd mu = (r.transpose() * x) / nk;
            newMeans.row(j) = mu;
            const Eigen::MatrixXd centred = x.rowwise() - mu;
            if (o.covariance == CovarianceType::kFull) {
                Eigen::MatrixXd cov = (centred.transpose() * r.asDiagonal() * centred) / nk;
                cov.diagonal() += floor;
                newCovs.push_back(cov);
                newVars.row(j) = cov.diagonal().transpose();
            } else {
                const Eigen::RowVectorXd var =
                    (r.transpose() * centred.array().square().matrix()) / nk;
                newVars.row(j) = var.cwiseMax(floor.transpose());
            }
        }
        k = k2;
        means = newMeans;
        vars = newVars;
        weights = newWeights;
        covs = newCovs;
        logResp.resize(n, k);
    }
    return model;
}

}  // namespace

Result<GaussianMixture> GaussianMixture::fit(const Eigen::MatrixXd& samples,
                                             const GmmOptions& options,
                                             const Eigen::VectorXd& pooledVariance) {
    const Eigen::Index n = samples.rows();
    const Eigen::Index d = samples.cols();
    if (n < 1 || d < 1) {
        return fail(ErrorCode::kInvalidArgument, "GMM: no training samples");
    }
    if (!samples.allFinite()) {
        return fail(ErrorCode::kInvalidArgument, "GMM: training samples contain NaN or inf");
    }
    if (options.components < 1 || options.maxComponents < 1 || options.floorFraction <= 0.0) {
        return fail(ErrorCode::kInvalidArgument,
                    "GMM: components and max components must be >= 1, floor fraction > 0");
    }
    Eigen::VectorXd base = pooledVariance;
    if (base.size() != d) {
        base = ((samples.rowwise() - samples.colwise().mean()).array().square().colwise().sum() /
                static_cast<double>(n))
                   .transpose();
    }
    // A dimension constant in all the data still needs a positive floor.
    const double fallback = std::max(base.maxCoeff(), 1.0) * 1e-12;
    Eigen::VectorXd floor = (base * options.floorFraction).cwiseMax(fallback);
    if (!options.chooseByBic) {
        return fitFixed(samples, options.components, options, floor);
    }
    Result<GaussianMixture> best = fitFixed(samples, 1, options, floor);
    double bestBic = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= std::min<Eigen::Index>(options.maxComponents, n); ++k) {
        Result<GaussianMixture> m = fitFixed(samples, k, options, floor);
        if (!m) {
            return m;
        }
        const double bic = -2.0 * m->totalLogLikelihood(samples) +
                           m->parameterCount() * std::log(static_cast<double>(n));
        if (bic < bestBic) {
            bestBic = bic;
            best = std::move(m);
        }
    }
    return best;
}

GaussianMixture GaussianMixture::diagonal(std::vector<double> weights, Eigen::MatrixXd means,
                                          Eigen::MatrixXd variances) {
    if (weights.empty() || means.rows() != static_cast<Eigen::Index>(weights.size()) ||
        variances.rows() != means.rows() || variances.cols() != means.cols() ||
        !(variances.array() > 0.0).all()) {
        throw std::invalid_argument("GMM: inconsistent diagonal mixture parameters");
    }
    GaussianMixture m;
    m.type_ = CovarianceType::kDiagonal;
    m.weights_ = std::move(weights);
    m.means_ = std::move(means);
    m.variances_ = std::move(variances);
    m.prepare();
    return m;
}

GaussianMixture GaussianMixture::full(std::vector<double> weights, Eigen::MatrixXd means,
                                      std::vector<Eigen::MatrixXd> covariances) {
    if (weights.empty() || means.rows() != static_cast<Eigen::Index>(weights.size()) ||
        covariances.size() != weights.size()) {
        throw std::invalid_argument("GMM: inconsistent full mixture parameters");
    }
    GaussianMixture m;
    m.type_ = CovarianceType::kFull;
    m.weights_ = std::move(weights);
    m.means_ = std::move(means);
    m.variances_.resize(m.means_.rows(), m.means_.cols());
    for (std::size_t k = 0; k < covariances.size(); ++k) {
        if (covariances[k].rows() != m.means_.cols() || covariances[k].cols() != m.means_.cols()) {
            throw std::invalid_argument("GMM: covariance size does not match the mean");
        }
        m.variances_.row(static_cast<Eigen::Index>(k)) = covariances[k].diagonal().transpose();
    }
    m.covariances_ = std::move(covariances);
    m.prepare();
    return m;
}

void GaussianMixture::prepare() {
    const Eigen::Index d = means_.cols();
    const int k = componentCount();
    logNorm_.assign(static_cast<std::size_t>(k), 0.0);
    double wsum = 0.0;
    for (double w : weights_) {
        wsum += w;
    }
    if (type_ == CovarianceType::kDiagonal) {
        invVariances_ = variances_.cwiseInverse();
        for (int c = 0; c < k; ++c) {
            const double logDet = variances_.row(c).array().log().sum();
            logNorm_[static_cast<std::size_t>(c)] =
                std::log(weights_[static_cast<std::size_t>(c)] / wsum) -
                0.5 * (static_cast<double>(d) * kLog2Pi + logDet);
        }
        return;
    }
    invFactors_.clear();
    for (int c = 0; c < k; ++c) {
        Eigen::LLT<Eigen::MatrixXd> llt(covariances_[static_cast<std::size_t>(c)]);
        if (llt.info() != Eigen::Success) {
            throw std::invalid_argument("GMM: covariance is not positive definite");
        }
        const Eigen::MatrixXd l = llt.matrixL();
        invFactors_.push_back(
            l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d)));
        const double logDet = 2.0 * l.diagonal().array().log().sum();
        logNorm_[static_cast<std::size_t>(c)] =
            std::log(weights_[static_cast<std::size_t>(c)] / wsum) -
            0.5 * (static_cast<double>(d) * kLog2Pi + logDet);
    }
}

double GaussianMixture::weightedComponentLogDensity(int c, const Eigen::VectorXd& x) const {
    const auto cs = static_cast<std::size_t>(c);
    if (type_ == CovarianceType::kDiagonal) {
        const double m =
            ((x.transpose() - means_.row(c)).array().square() * invVariances_.row(c).array()).sum();
        return logNorm_[cs] - 0.5 * m;
    }
    const Eigen::VectorXd z =
        invFactors_[cs].triangularView<Eigen::Lower>() * (x - means_.row(c).transpose());
    return logNorm_[cs] - 0.5 * z.squaredNorm();
}

double GaussianMixture::logLikelihood(const Eigen::VectorXd& x) const {
    double buf[64];
    std::vector<double> heap;
    double* v = buf;
    const int k = componentCount();
    if (k > 64) {
        heap.resize(static_cast<std::size_t>(k));
        v = heap.data();
    }
    for (int c = 0; c < k; ++c) {
        v[c] = weightedComponentLogDensity(c, x);
    }
    return logSumExp(v, static_cast<std::size_t>(k));
}

double GaussianMixture::totalLogLikelihood(const Eigen::MatrixXd& samples) const {
    double total = 0.0;
    for (Eigen::Index i = 0; i < samples.rows(); ++i) {
        total += logLikelihood(samples.row(i).transpose());
    }
    return total;
}

double GaussianMixture::parameterCount() const {
    const double k = componentCount();
    const double d = dimension();
    const double perCov = type_ == CovarianceType::kFull ? d * (d + 1) / 2 : d;
    return (k - 1) + k * d + k * perCov;
}

void GaussianMixture::write(ByteWriter& w) const {
    w.u8(type_ == CovarianceType::kFull ? 1 : 0);
    w.u64(weights_.size());
    w.u64(static_cast<std::uint64_t>(means_.cols()));
    w.f64s(weights_.data(), weights_.size());
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mu = means_;
    w.f64s(mu.data(), static_cast<std::size_t>(mu.size()));
    if (type_ == CovarianceType::kDiagonal) {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> v = variances_;
        w.f64s(v.data(), static_cast<std::size_t>(v.size()));
    } else {
        for (const Eigen::MatrixXd& c : covariances_) {
            w.f64s(c.data(), static_cast<std::size_t>(c.size()));  // symmetric: order irrelevant
        }
    }
}

GaussianMixture GaussianMixture::read(ByteReader& r) {
    const std::uint8_t type = r.u8();
    const std::uint64_t k = r.count(10000, "mixture components");
    const std::uint64_t d = r.count(100000, "mixture dimension");
    if (!r.ok()) {
        return {};
    }
    if (type > 1 || k == 0 || d == 0) {
        r.setError(
            fmt::format("mixture: bad header (type {}, {} components, dimension {})", type, k, d));
        return {};
    }
    const std::uint64_t perCov = type == 1 ? d * d : d;
    if ((1 + d + perCov) * k * 8 > r.remaining()) {
        r.setError("mixture: truncated");
        return {};
    }
    std::vector<double> weights(k);
    r.f64s(weights.data(), k);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mu(
        static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d));
    r.f64s(mu.data(), k * d);
    bool valid = mu.allFinite();
    for (double w : weights) {
        valid = valid && std::isfinite(w) && w > 0.0;
    }
    try {
        if (type == 0) {
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> v(
                static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d));
            r.f64s(v.data(), k * d);
            if (valid && v.allFinite()) {
                return diagonal(weights, Eigen::MatrixXd(mu), Eigen::MatrixXd(v));
            }
        } else {
            std::vector<Eigen::MatrixXd> covs;
            for (std::uint64_t c = 0; c < k; ++c) {
                Eigen::MatrixXd m(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
                r.f64s(m.data(), d * d);
                valid = valid && m.allFinite();
                covs.push_back(m);
            }
            if (valid) {
                return full(weights, Eigen::MatrixXd(mu), covs);
            }
        }
    } catch (const std::invalid_argument& e) {
        r.setError(e.what());
        return {};
    }
    r.setError("mixture: non-finite or non-positive parameters");
    return {};
}

}  // namespace camploc::localize
