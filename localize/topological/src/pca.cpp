#include <camploc/topological/pca.h>

// OpenCV's Eigen bridge must come after Eigen's own headers (pca.h).
#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace camploc::localize {

PcaBasis::PcaBasis(Eigen::VectorXd mean, Eigen::MatrixXd components, Eigen::VectorXd eigenvalues)
    : mean_(std::move(mean)),
      components_(std::move(components)),
      eigenvalues_(std::move(eigenvalues)) {}

namespace {

// Fixes each component's sign (largest coefficient positive) so the basis is
// reproducible whatever the eigen solver returns.
void fixSigns(Eigen::MatrixXd& components) {
    for (Eigen::Index i = 0; i < components.rows(); ++i) {
        Eigen::Index arg = 0;
        components.row(i).cwiseAbs().maxCoeff(&arg);
        if (components(i, arg) < 0) {
            components.row(i) *= -1.0;
        }
    }
}

}  // namespace

Result<PcaBasis> PcaBasis::fit(const Eigen::MatrixXd& samples, int requested) {
    const Eigen::Index n = samples.rows();
    const Eigen::Index d = samples.cols();
    if (n < 2 || d < 1) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("PCA needs at least 2 training descriptors, got {}", n));
    }
    if (!samples.allFinite()) {
        return fail(ErrorCode::kInvalidArgument, "PCA: training descriptors contain NaN or inf");
    }
    const int maxComponents = static_cast<int>(std::min<Eigen::Index>(n - 1, d));
    const int k = requested <= 0 ? maxComponents : std::min(requested, maxComponents);
    cv::Mat data;
    cv::eigen2cv(samples, data);
    const cv::PCA pca(data, cv::Mat(), cv::PCA::DATA_AS_ROW, k);
    Eigen::MatrixXd components;
    Eigen::MatrixXd mean;
    Eigen::MatrixXd values;
    cv::cv2eigen(pca.eigenvectors, components);
    cv::cv2eigen(pca.mean, mean);
    cv::cv2eigen(pca.eigenvalues, values);
    fixSigns(components);
    return PcaBasis(mean.row(0).transpose(), components, values.col(0));
}

Result<PcaBasis> PcaBasis::fitDiscriminant(const Eigen::MatrixXd& samples,
                                           const std::vector<int>& labels, int pcaComponents,
                                           int requested, double shrinkage) {
    if (static_cast<Eigen::Index>(labels.size()) != samples.rows()) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("discriminant: {} labels for {} descriptors", labels.size(),
                                samples.rows()));
    }
    int classes = 0;
    for (int l : labels) {
        if (l < 0) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("discriminant: label {} is negative", l));
        }
        classes = std::max(classes, l + 1);
    }
    if (classes < 2) {
        return fail(ErrorCode::kInvalidArgument, "discriminant: needs at least 2 classes");
    }
    Result<PcaBasis> pca = fit(samples, pcaComponents);
    if (!pca) {
        return pca.error();
    }
    // In the PCA space (its mean is the origin): class means, within- and
    // between-class scatter.
    const Eigen::MatrixXd y =
        (samples.rowwise() - pca->mean().transpose()) * pca->components().transpose();
    const Eigen::Index k = y.cols();
    Eigen::MatrixXd means = Eigen::MatrixXd::Zero(classes, k);
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(classes);
    for (Eigen::Index i = 0; i < y.rows(); ++i) {
        means.row(labels[static_cast<std::size_t>(i)]) += y.row(i);
        counts(labels[static_cast<std::size_t>(i)]) += 1.0;
    }
    int present = 0;
    for (int c = 0; c < classes; ++c) {
        if (counts(c) > 0) {
            means.row(c) /= counts(c);
            ++present;
        }
    }
    if (present < 2) {
        return fail(ErrorCode::kInvalidArgument, "discriminant: needs at least 2 classes");
    }
    Eigen::MatrixXd centred = y;
    for (Eigen::Index i = 0; i < y.rows(); ++i) {
        centred.row(i) -= means.row(labels[static_cast<std::size_t>(i)]);
    }
    const double n = static_cast<double>(y.rows());
    Eigen::MatrixXd within = centred.transpose() * centred / n;
    const Eigen::MatrixXd weightedMeans = means.array().colwise() * counts.array().sqrt();
    const Eigen::MatrixXd between = weightedMeans.transpose() * weightedMeans / n;
    within.diagonal().array() +=
        std::max(shrinkage, 0.0) * within.trace() / static_cast<double>(k) + 1e-12;
    // Eigen's symmetric-definite solver rather than cv::LDA: cv::LDA solves
    // the non-symmetric Sw^-1 Sb with no regularisation, which is unstable
    // when a place's images span fewer dimensions than the PCA keeps; this
    // one also returns directions scaled to V^T Sw V = I.
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(between, within);
    if (solver.info() != Eigen::Success) {
        return fail(ErrorCode::kInvalidArgument, "discriminant: the eigen solver failed");
    }
    const int maxOut = static_cast<int>(std::min<Eigen::Index>(present - 1, k));
    const int m = requested <= 0 ? maxOut : std::min(requested, maxOut);
    // Ascending eigenvalues: the last m columns, largest first.
    Eigen::MatrixXd directions(k, m);
    Eigen::VectorXd values(m);
    for (int j = 0; j < m; ++j) {
        directions.col(j) = solver.eigenvectors().col(k - 1 - j);
        values(j) = solver.eigenvalues()(k - 1 - j);
    }
    Eigen::MatrixXd components = directions.transpose() * pca->components();
    fixSigns(components);
    return PcaBasis(pca->mean(), components, values);
}

void PcaBasis::write(ByteWriter& w) const {
    w.u64(static_cast<std::uint64_t>(components_.rows()));
    w.u64(static_cast<std::uint64_t>(mean_.size()));
    w.f64s(mean_.data(), static_cast<std::size_t>(mean_.size()));
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = components_;
    w.f64s(rm.data(), static_cast<std::size_t>(rm.size()));
    w.f64s(eigenvalues_.data(), static_cast<std::size_t>(eigenvalues_.size()));
}

PcaBasis PcaBasis::read(ByteReader& r) {
    const std::uint64_t k = r.count(100000, "PCA components");
    const std::uint64_t d = r.count(10000000, "PCA input size");
    if (!r.ok() || (k + 1) * d * 8 > r.remaining()) {
        r.setError("PCA basis: truncated");
        return {};
    }
    Eigen::VectorXd mean(static_cast<Eigen::Index>(d));
    r.f64s(mean.data(), d);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(
        static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d));
    r.f64s(rm.data(), k * d);
    Eigen::VectorXd values(static_cast<Eigen::Index>(k));
    r.f64s(values.data(), k);
    if (r.ok() && (!mean.allFinite() || !rm.allFinite())) {
        r.setError("PCA basis: non-finite values");
    }
    return PcaBasis(mean, Eigen::MatrixXd(rm), values);
}

}  // namespace camploc::localize
