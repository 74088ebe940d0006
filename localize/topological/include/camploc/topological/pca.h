// Principal component analysis of training descriptors (section 4.1.4), and
// Fisher's linear discriminant on top of it (beyond the dissertation): both
// are a linear projection, mean and one component per row.
#pragma once

#include <vector>

#include <Eigen/Core>

#include <camploc/core/binary_io.h>
#include <camploc/core/result.h>

namespace camploc::localize {

/// An immutable linear projection y = components * (x - mean). From fit()
/// the components are the orthonormal principal axes; from
/// fitDiscriminant() they are Fisher's discriminant directions (not
/// orthonormal, so backProject() is only the inverse of a PCA basis). The map
/// file stores either the same way.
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

    /// PCA to `pcaComponents` (as fit()), then the linear discriminant of the
    /// classes `labels` (one per row, 0..classes-1): the directions that
    /// maximise the spread of the class means against the spread within the
    /// classes, scaled so the within-class covariance is the identity. Keeps
    /// min(requested, classes - 1, PCA components) of them; `requested` <= 0
    /// keeps that maximum. The within-class scatter is regularised by
    /// `shrinkage` x its mean eigenvalue so a class of one image or a
    /// constant direction cannot make it singular. Eigenvalues are the
    /// between- to within-class variance ratios, largest first.
    /// Errors: as fit(), fewer than 2 classes, a label out of range.
    static Result<PcaBasis> fitDiscriminant(const Eigen::MatrixXd& samples,
                                            const std::vector<int>& labels, int pcaComponents,
                                            int requested, double shrinkage = 1e-3);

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
