// Internal: the databases and search index of a GeometricModel.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/flann/flann_base.hpp>

#include <camploc/geometric/geometric.h>

#include "descriptor_index.h"

namespace camploc::localize {

/// Descriptors as floats for cv::BFMatcher: the model keeps bytes (for the
/// memory and the kd-trees), but OpenCV's brute-force NORM_L2 on bytes is
/// several times slower than on floats (geometric_benchmark BM_BruteForceMatch),
/// so brute-force matching converts first. A float matrix is returned as is.
inline cv::Mat floatDescriptors(const cv::Mat& d) {
    if (d.type() == CV_32F) {
        return d;
    }
    cv::Mat f;
    d.convertTo(f, CV_32F);
    return f;
}

struct GeometricModel::Impl {
    static constexpr std::uint8_t kLocation = 1;
    static constexpr std::uint8_t kOrientation = 2;

    /// One (cell, heading) group of one database, for the linear scan:
    /// entries index the union arrays below, ascending. The group holds no
    /// descriptors of its own (every copy of a place's descriptors costs a
    /// few megabytes of the daemon's memory); descriptors() reads them from
    /// allDescriptors.
    struct Group {
        std::vector<int> entries;
    };
    /// A group's descriptors, one row per entry: a view of allDescriptors
    /// when the entries are consecutive (a view's rows are), else a copy.
    cv::Mat descriptors(const Group& g) const;

    std::vector<int> viewCellIndex;        ///< per view: index into cells()
    std::vector<cv::Point2d> cellCentreM;  ///< per cell index: mean of its views' positions
    /// Per cell index: the position variance (each axis) of that cell's
    /// answer, from the cell layout alone (build()).
    std::vector<double> cellAnswerVar;
    std::vector<std::vector<int>> cellHeadings;  ///< per cell index: heading bins, ascending
    /// groups[0]: location database, groups[1]: orientation database, keyed
    /// by (cell index, heading bin).
    std::map<std::pair<int, int>, Group> groups[2];

    // The union of both databases, in one FLANN kd-tree index. It is the only
    // copy of these descriptors: build() points each view's descriptors at
    // its rows.
    cv::Mat allDescriptors;
    std::vector<int> entryView;
    std::vector<int> entryKeypoint;
    std::vector<std::uint8_t> entryFlags;
    /// The kd-trees over allDescriptors, which they point into. OpenCV's
    /// own cvflann::Index rather than its cv::flann::Index wrapper, because
    /// the wrapper clones its input: one more copy of every descriptor
    /// (18 MB with the sample camp's map as floats, a quarter as bytes).
    /// knnSearch is not const; the index is only read.
    /// Over bytes (GeometricModel's descriptors); its distances are floats.
    /// ByteL2 instead of cvflann::L2<uchar>, and queried with
    /// knnSearchSorted: the same neighbours, faster (descriptor_index.h).
    using FlannIndex = cvflann::Index<ByteL2>;
    mutable std::unique_ptr<FlannIndex> index;

    /// Fills the groups and the index; afterwards the descriptors of each view
    /// in a database are a view of its rows of allDescriptors.
    void build(std::vector<ReferenceView>& views, std::size_t cellCount);
};

}  // namespace camploc::localize
