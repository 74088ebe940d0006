// Internal: the databases and search index of a GeometricModel.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

#include <camploc/localize/geometric.h>

namespace camploc::localize {

struct GeometricModel::Impl {
    static constexpr std::uint8_t kLocation = 1;
    static constexpr std::uint8_t kOrientation = 2;

    /// Descriptors of one (cell, heading) group of one database, for the
    /// linear scan; entries index the union arrays below.
    struct Group {
        cv::Mat descriptors;
        std::vector<int> entries;
    };

    std::vector<int> viewCellIndex;              ///< per view: index into cells()
    std::vector<std::vector<int>> cellHeadings;  ///< per cell index: heading bins, ascending
    /// groups[0]: location database, groups[1]: orientation database, keyed
    /// by (cell index, heading bin).
    std::map<std::pair<int, int>, Group> groups[2];

    // The union of both databases, in one FLANN kd-tree index.
    cv::Mat allDescriptors;
    std::vector<int> entryView;
    std::vector<int> entryKeypoint;
    std::vector<std::uint8_t> entryFlags;
    /// cv::flann::Index::knnSearch is not const; the index is only read.
    mutable std::unique_ptr<cv::flann::Index> index;

    void build(const std::vector<ReferenceView>& views, std::size_t cellCount);
};

}  // namespace camploc::localize
