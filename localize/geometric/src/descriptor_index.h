// Internal: the distance and the k-nearest result set of GeometricModel's
// kd-trees over byte SIFT descriptors. Both give exactly the answers of
// OpenCV's own cvflann::L2<uchar> and cvflann::Index::knnSearch (the same
// neighbours, distances and order; tests/geometric/descriptor_index_test.cpp),
// faster: geometric_benchmark BM_IndexKnn, rows own:1 against own:0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/flann.hpp>

namespace camploc::localize {

/// Squared Euclidean distance of byte vectors, for cvflann's kd-trees. It
/// replaces cvflann::L2<uchar>, whose scalar loop converts every byte to a
/// float: here 16 bytes at a time in integers, with OpenCV's universal
/// intrinsics (v_absdiff, v_dotprod_expand). The result is the same number:
/// a sum of at most 128 squares of bytes (< 2^24) is exact both as an
/// integer and in cvflann's float accumulator.
struct ByteL2 {
    using is_kdtree_distance = cvflann::True;
    using is_vector_space_distance = cvflann::True;
    using ElementType = std::uint8_t;
    using ResultType = float;
    using CentersType = float;

    /// `worstDist` is the early exit of cvflann's distances; the full sum is
    /// at least as large, so ignoring it changes no comparison. The kd-tree
    /// search calls this with two byte pointers; the rest of cvflann (its
    /// other index types, instantiated with cvflann::Index) with other
    /// iterators, which take cvflann::L2's plain loop.
    template <typename Iterator1, typename Iterator2>
    ResultType operator()(Iterator1 a, Iterator2 b, std::size_t size,
                          ResultType /*worstDist*/ = -1) const {
        if constexpr (std::is_convertible_v<Iterator1, const std::uint8_t*> &&
                      std::is_convertible_v<Iterator2, const std::uint8_t*>) {
            return bytes(a, b, size);
        } else {
            ResultType sum = 0;
            for (std::size_t i = 0; i < size; ++i) {
                const ResultType d = static_cast<ResultType>(a[i] - b[i]);
                sum += d * d;
            }
            return sum;
        }
    }

    static ResultType bytes(const std::uint8_t* a, const std::uint8_t* b, std::size_t size) {
        std::size_t i = 0;
        std::uint32_t sum = 0;
#if CV_SIMD128
        cv::v_uint32x4 acc = cv::v_setzero_u32();
        for (; i + 16 <= size; i += 16) {
            const cv::v_uint8x16 d = cv::v_absdiff(cv::v_load(a + i), cv::v_load(b + i));
            acc = cv::v_dotprod_expand(d, d, acc);
        }
        sum = cv::v_reduce_sum(acc);
#endif
        for (; i < size; ++i) {
            const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
            sum += static_cast<std::uint32_t>(d * d);
        }
        return static_cast<ResultType>(sum);
    }

    /// One dimension's share, as cvflann::L2 (the tree's split values are floats).
    template <typename U, typename V>
    ResultType accum_dist(const U& a, const V& b, int /*dim*/) const {
        return (a - b) * (a - b);
    }
};

/// The k nearest neighbours of one query, kept sorted by (distance, index)
/// in the caller's output row. cvflann::Index::knnSearch keeps them in a
/// std::set (KNNUniqueResultSet: a node allocation per candidate); this is
/// the same order, the same bound (worstDist: the k-th distance once full,
/// else the largest float) and so the same search, in a fixed array. The
/// kd-trees never offer one point twice (they mark checked points), so
/// there is no duplicate test.
class SortedKnnRow final : public cvflann::ResultSet<float> {
public:
    explicit SortedKnnRow(int k) : k_(k) {}

    /// Starts a query; `indices` and `dists` hold k values each.
    void reset(int* indices, float* dists) {
        indices_ = indices;
        dists_ = dists;
        count_ = 0;
        worst_ = std::numeric_limits<float>::max();
    }

    bool full() const override { return count_ == k_; }
    float worstDist() const override { return worst_; }

    void addPoint(float dist, int index) override {
        if (dist >= worst_) {
            return;
        }
        int i = count_;
        while (i > 0 &&
               (dists_[i - 1] > dist || (dists_[i - 1] == dist && indices_[i - 1] > index))) {
            --i;
        }
        if (count_ < k_) {
            ++count_;
        }
        for (int j = count_ - 1; j > i; --j) {
            dists_[j] = dists_[j - 1];
            indices_[j] = indices_[j - 1];
        }
        dists_[i] = dist;
        indices_[i] = index;
        if (count_ == k_) {
            worst_ = dists_[k_ - 1];
        }
    }

private:
    int k_;
    int* indices_ = nullptr;
    float* dists_ = nullptr;
    int count_ = 0;
    float worst_ = std::numeric_limits<float>::max();
};

/// cvflann::Index::knnSearch with SortedKnnRow: row r of `indices` and
/// `dists` (k columns) gets query row r's neighbours, nearest first.
template <typename Index>
void knnSearchSorted(Index& index, const cvflann::Matrix<typename Index::ElementType>& queries,
                     cvflann::Matrix<int>& indices, cvflann::Matrix<float>& dists, int k,
                     const cvflann::SearchParams& params) {
    SortedKnnRow row(k);
    for (std::size_t r = 0; r < queries.rows; ++r) {
        row.reset(indices[r], dists[r]);
        index.findNeighbors(row, queries[r], params);
    }
}

}  // namespace camploc::localize
