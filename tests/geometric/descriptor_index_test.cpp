// The kd-tree search of GeometricModel (localize/src/descriptor_index.h)
// against OpenCV's own: ByteL2 and knnSearchSorted must give exactly what
// cvflann::L2<uchar> and cvflann::Index::knnSearch give, neighbour for
// neighbour, so that swapping them changed no answer of stage 2.
#include "descriptor_index.h"

#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

namespace {

using camploc::localize::ByteL2;
using camploc::localize::knnSearchSorted;
using camploc::localize::SortedKnnRow;

// SIFT-like byte descriptors: most values small, some large, in clusters so
// that near neighbours exist (as for views of one place), and a few exact
// duplicates so that equal distances occur.
cv::Mat descriptorRows(int rows, int seed) {
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    cv::Mat centres(24, 128, CV_8U);
    for (int r = 0; r < centres.rows; ++r) {
        for (int c = 0; c < 128; ++c) {
            centres.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(
                rng.uniform(0.0, 1.0) < 0.2 ? rng.uniform(0, 256) : rng.uniform(0, 40));
        }
    }
    cv::Mat out(rows, 128, CV_8U);
    for (int r = 0; r < rows; ++r) {
        if (r % 17 == 5 && r > 0) {
            out.row(r - 1).copyTo(out.row(r));
            continue;
        }
        const int centre = rng.uniform(0, centres.rows);
        for (int c = 0; c < 128; ++c) {
            const int v = centres.at<std::uint8_t>(centre, c) + rng.uniform(-12, 13);
            out.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(v);
        }
    }
    return out;
}

TEST(DescriptorIndex, ByteL2IsTheExactSquaredDistance) {
    const cv::Mat d = descriptorRows(64, 1);
    const cvflann::L2<std::uint8_t> reference;
    const ByteL2 own;
    for (int i = 0; i < d.rows; ++i) {
        for (int j = 0; j < d.rows; ++j) {
            const std::uint8_t* a = d.ptr<std::uint8_t>(i);
            const std::uint8_t* b = d.ptr<std::uint8_t>(j);
            double exact = 0.0;
            for (int c = 0; c < 128; ++c) {
                exact += (a[c] - b[c]) * (a[c] - b[c]);
            }
            ASSERT_EQ(own(a, b, 128), static_cast<float>(exact))
                << "rows " << i << ", " << j << ": expected the exact sum of squares";
            ASSERT_EQ(own(a, b, 128), reference(a, b, 128))
                << "rows " << i << ", " << j << ": expected cvflann::L2<uchar>'s value";
        }
    }
    // Lengths that are not a multiple of 16 take the scalar tail.
    const std::uint8_t* a = d.ptr<std::uint8_t>(0);
    const std::uint8_t* b = d.ptr<std::uint8_t>(1);
    for (const std::size_t n : {0U, 1U, 15U, 17U, 100U}) {
        EXPECT_EQ(own(a, b, n), reference(a, b, n)) << "length " << n;
    }
    // The largest possible distance is still exact.
    std::vector<std::uint8_t> zeros(128, 0), full(128, 255);
    EXPECT_EQ(own(zeros.data(), full.data(), 128), 128.0f * 255 * 255);
}

TEST(DescriptorIndex, SortedKnnRowKeepsTheKSmallestByDistanceThenIndex) {
    SortedKnnRow row(3);
    int idx[3];
    float dist[3];
    row.reset(idx, dist);
    EXPECT_FALSE(row.full());
    EXPECT_EQ(row.worstDist(), std::numeric_limits<float>::max());
    row.addPoint(5.0f, 10);
    row.addPoint(2.0f, 11);
    row.addPoint(5.0f, 3);  // equal distance: the lower index first
    ASSERT_TRUE(row.full());
    EXPECT_EQ(row.worstDist(), 5.0f);
    row.addPoint(5.0f, 1);  // not closer than the worst: refused
    row.addPoint(1.0f, 12);
    EXPECT_EQ(idx[0], 12);
    EXPECT_EQ(idx[1], 11);
    EXPECT_EQ(idx[2], 3) << "expected index 10 (equal distance, higher index) to drop out";
    EXPECT_EQ(dist[0], 1.0f);
    EXPECT_EQ(dist[1], 2.0f);
    EXPECT_EQ(dist[2], 5.0f);
    EXPECT_EQ(row.worstDist(), 5.0f);
}

// The whole search, as stage 2 runs it (4 randomised kd-trees, limited
// checks) and with more checks than points: the same neighbours in the same order with the
// same distances as OpenCV's index and its knnSearch.
TEST(DescriptorIndex, SearchGivesOpenCvsNeighboursExactly) {
    cv::Mat data = descriptorRows(6000, 2);
    cv::Mat queries = descriptorRows(300, 3);
    data.row(7).copyTo(queries.row(0));  // a query equal to a point of the index
    const cvflann::Matrix<std::uint8_t> dataM(data.ptr<std::uint8_t>(), data.rows, data.cols);
    const cvflann::Matrix<std::uint8_t> queryM(queries.ptr<std::uint8_t>(), queries.rows,
                                               queries.cols);
    for (const int checks : {16, 64, 20000}) {
        for (const int k : {2, 24}) {
            // Both indexes build their random trees from the same seed.
            cvflann::seed_random(7);
            cvflann::Index<cvflann::L2<std::uint8_t>> reference(dataM,
                                                                cvflann::KDTreeIndexParams(4));
            reference.buildIndex();
            cvflann::seed_random(7);
            cvflann::Index<ByteL2> own(dataM, cvflann::KDTreeIndexParams(4));
            own.buildIndex();

            cv::Mat refIdx(queries.rows, k, CV_32S), ownIdx(queries.rows, k, CV_32S);
            cv::Mat refDist(queries.rows, k, CV_32F), ownDist(queries.rows, k, CV_32F);
            cvflann::Matrix<int> ri(refIdx.ptr<int>(), queries.rows, k);
            cvflann::Matrix<float> rd(refDist.ptr<float>(), queries.rows, k);
            cvflann::Matrix<int> oi(ownIdx.ptr<int>(), queries.rows, k);
            cvflann::Matrix<float> od(ownDist.ptr<float>(), queries.rows, k);
            reference.knnSearch(queryM, ri, rd, k, cvflann::SearchParams(checks));
            knnSearchSorted(own, queryM, oi, od, k, cvflann::SearchParams(checks));
            int differing = 0;
            for (int r = 0; r < queries.rows; ++r) {
                for (int c = 0; c < k; ++c) {
                    differing += refIdx.at<int>(r, c) != ownIdx.at<int>(r, c) ||
                                 refDist.at<float>(r, c) != ownDist.at<float>(r, c);
                }
            }
            EXPECT_EQ(differing, 0) << "checks " << checks << ", k " << k
                                    << ": expected every neighbour and distance of "
                                       "cvflann::Index::knnSearch";
            EXPECT_EQ(ownIdx.at<int>(0, 0), 7) << "expected the query equal to row 7 to find it";
            EXPECT_EQ(ownDist.at<float>(0, 0), 0.0f);
        }
    }
}

}  // namespace
