#include <camploc/localize/pca.h>

// OpenCV's Eigen bridge must come after Eigen's own headers (pca.h).
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

namespace camploc::localize {

PcaBasis::PcaBasis(Eigen::VectorXd mean, Eigen::MatrixXd components, Eigen::VectorXd eigenvalues)
    : mean_(std::move(mean)),
      components_(std::move(components)),
      eigenvalues_(std::move(eigenvalues)) {}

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
    // Fix each component's sign (largest coefficient positive) so the basis is
    // reproducible whatever the eigen solver returns.
    for (Eigen::Index i = 0; i < components.rows(); ++i) {
        Eigen::Index arg = 0;
        components.row(i).cwiseAbs().maxCoeff(&arg);
        if (components(i, arg) < 0) {
            components.row(i) *= -1.0;
        }
    }
    return PcaBasis(mean.row(0).transpose(), components, values.col(0));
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
