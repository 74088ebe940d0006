// Principal component analysis of training descriptors (section 4.1.4).
#pragma once

#include <Eigen/Core>

#include <camploc/core/result.h>
#include <camploc/localize/map_file.h>

namespace camploc::localize {

/// An immutable PCA basis: mean and orthonormal components (one per row).
class PcaBasis {
public:
    PcaBasis() = default;
    PcaBasis(Eigen::VectorXd mean, Eigen::MatrixXd components, Eigen::VectorXd eigenvalues);

    /// Fits on the rows of `samples` (one descriptor per row) with cv::PCA.
    /// Keeps min(requested, samples - 1, dimension) components: with fewer
    /// training images than dimensions (the dissertation's polar camp, 383
    /// images for a 768-value descriptor) the basis is limited to the span of
    /// the data instead of failing; `requested` <= 0 keeps that maximum.
    /// Errors: fewer than 2 samples, or non-finite values.
    static Result<PcaBasis> fit(const Eigen::MatrixXd& samples, int requested);

    int inputSize() const { return static_cast<int>(mean_.size()); }
    int outputSize() const { return static_cast<int>(components_.rows()); }
    Eigen::VectorXd project(const Eigen::VectorXd& x) const { return components_ * (x - mean_); }
    Eigen::VectorXd backProject(const Eigen::VectorXd& y) const {
        return mean_ + components_.transpose() * y;
    }
    const Eigen::VectorXd& mean() const { return mean_; }
    const Eigen::MatrixXd& components() const { return components_; }
    const Eigen::VectorXd& eigenvalues() const { return eigenvalues_; }

    void write(ByteWriter& w) const;
    static PcaBasis read(ByteReader& r);

private:
    Eigen::VectorXd mean_;
    Eigen::MatrixXd components_;  ///< outputSize x inputSize
    Eigen::VectorXd eigenvalues_;
};

}  // namespace camploc::localize
