// Stage 2 geometric localization; see geometric.h and docs/geometric.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/frame.h>
#include <camploc/geometric/geometric.h>

#include "geometric_impl.h"

namespace camploc::localize {

// ---------------------------------------------------------------------------
// Features

Result<ImageFeatures> extractFeatures(const cv::Mat& image, const FeatureOptions& options) {
    if (Status s = checkFrameImage(image, "extractFeatures"); !s) {
        return s.error();
    }
    if (!(options.downscale > 0.0 && options.downscale <= 1.0)) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("extractFeatures: downscale must be in (0, 1], got {}", options.downscale));
    }
    cv::Mat grey;
    if (image.channels() == 3) {
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else {
        grey = image;
    }
    if (options.downscale < 1.0) {
        cv::Mat small;
        cv::resize(grey, small, cv::Size(), options.downscale, options.downscale, cv::INTER_AREA);
        grey = small;
    }
    if (options.preSmoothSigmaPx > 0.0) {
        cv::Mat smooth;
        cv::GaussianBlur(grey, smooth, cv::Size(0, 0), options.preSmoothSigmaPx);
        grey = smooth;
    }
    ImageFeatures out;
    out.widthPx = image.cols;
    out.heightPx = image.rows;
    // cv::SIFT::create is cheap relative to detection; creating it per call
    // keeps this function free of shared mutable state.
    if (options.octaveLayers < 1 || options.octaveLayers > 8) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("extractFeatures: octaveLayers must be in [1, 8], got {}",
                                options.octaveLayers));
    }
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(std::max(0, options.maxFeatures),
                                              options.octaveLayers, options.contrastThreshold);
    sift->detectAndCompute(grey, cv::noArray(), out.keypoints, out.descriptors);
    if (options.downscale < 1.0) {
        const float inv = static_cast<float>(1.0 / options.downscale);
        for (cv::KeyPoint& k : out.keypoints) {
            k.pt = (k.pt + cv::Point2f(0.5f, 0.5f)) * inv - cv::Point2f(0.5f, 0.5f);
            k.size *= inv;
        }
    }
    if (out.descriptors.empty()) {
        out.descriptors = cv::Mat(0, 128, CV_32F);
    }
    return out;
}

// ---------------------------------------------------------------------------
// Hough clustering

namespace {

// One vote: a bin (reference view, x, y, orientation, scale) and the match.
// Votes are collected in a flat vector and sorted, not hashed into a map of
// vectors: the map's per-bin allocations were the larger cost of the
// clustering step.
struct Vote {
    std::array<int, 5> key;  // view, x, y, orientation, scale
    int queryIndex;
    int match;
    bool operator<(const Vote& o) const {
        return key != o.key ? key < o.key : queryIndex < o.queryIndex;
    }
};

// The two nearest bin indices of a continuous bin coordinate.
std::array<int, 2> nearestBins(double b) {
    const int lo = static_cast<int>(std::floor(b - 0.5));
    return {lo, lo + 1};
}

}  // namespace

std::vector<bool> clusterSupportedMatches(const std::vector<VoteMatch>& matches,
                                          const ClusterOptions& options) {
    std::vector<bool> supported(matches.size(), false);
    if (matches.empty()) {
        return supported;
    }
    const int orientationBins =
        std::max(1, static_cast<int>(std::lround(360.0 / options.orientationBinDeg)));
    std::vector<Vote> votes;
    votes.reserve(matches.size() * 16);
    for (std::size_t i = 0; i < matches.size(); ++i) {
        const VoteMatch& m = matches[i];
        const double qSize = std::max(1e-3, static_cast<double>(m.query.size));
        const double scale = std::max(1e-6, static_cast<double>(m.reference.size)) / qSize;
        // OpenCV keypoint angles are degrees in image coordinates (y down).
        double dThetaDeg = static_cast<double>(m.reference.angle) - m.query.angle;
        dThetaDeg = std::fmod(std::fmod(dThetaDeg, 360.0) + 360.0, 360.0);
        const double dTheta = degToRad(dThetaDeg);
        // Where the query image centre lands in the reference image under the
        // similarity transform this match predicts.
        const double vx = m.queryCentreXPx - m.query.pt.x;
        const double vy = m.queryCentreYPx - m.query.pt.y;
        const double c = std::cos(dTheta), s = std::sin(dTheta);
        const double px = m.reference.pt.x + scale * (c * vx - s * vy);
        const double py = m.reference.pt.y + scale * (s * vx + c * vy);
        const double locBin = std::max(1.0, options.locationBinFraction * m.referenceMaxDimPx);
        const auto bx = nearestBins(px / locBin);
        const auto by = nearestBins(py / locBin);
        const auto bo = nearestBins(dThetaDeg / options.orientationBinDeg);
        const auto bs = nearestBins(std::log2(scale) / options.scaleBinLog2);
        for (int x : bx) {
            for (int y : by) {
                for (int o : bo) {
                    const int ow = ((o % orientationBins) + orientationBins) % orientationBins;
                    for (int sc : bs) {
                        votes.push_back(
                            {{m.referenceView, x, y, ow, sc}, m.queryIndex, static_cast<int>(i)});
                    }
                }
            }
        }
    }
    // Runs of one bin, sorted by query keypoint: count distinct query
    // keypoints; a bin with at least minClusterSize supports its matches.
    std::sort(votes.begin(), votes.end());
    for (std::size_t a = 0; a < votes.size();) {
        std::size_t b = a;
        int distinct = 0;
        while (b < votes.size() && votes[b].key == votes[a].key) {
            distinct += b == a || votes[b].queryIndex != votes[b - 1].queryIndex;
            ++b;
        }
        if (distinct >= options.minClusterSize) {
            for (std::size_t j = a; j < b; ++j) {
                supported[votes[j].match] = true;
            }
        }
        a = b;
    }
    return supported;
}

// ---------------------------------------------------------------------------
// Relative pose

double yawChangeRad(const cv::Matx33d& r) {
    // Second camera's forward axis in first-camera coordinates: R^T e_z.
    const double fx = r(2, 0), fz = r(2, 2);
    // Turning right (towards +x) is clockwise seen from above.
    return -std::atan2(fx, fz);
}

Result<RelativePose> estimateRelativePose(const std::vector<cv::Point2f>& firstPx,
                                          const CameraIntrinsics& first,
                                          const std::vector<cv::Point2f>& secondPx,
                                          const CameraIntrinsics& second, double thresholdPx,
                                          int minInliers) {
    RelativePoseOptions o;
    o.thresholdPx = thresholdPx;
    o.minInliers = minInliers;
    return estimateRelativePose(firstPx, first, secondPx, second, o);
}

namespace {

int cvMethod(RansacMethod m) {
    switch (m) {
        case RansacMethod::kUsacFast:
            return cv::USAC_FAST;
        case RansacMethod::kUsacAccurate:
            return cv::USAC_ACCURATE;
        case RansacMethod::kRansac:
            break;
    }
    return cv::RANSAC;
}

// How many correspondences (normalised coordinates) a pure rotation explains
// within `thr`. A camera that stands where the reference stood leaves no
// parallax, so a rotation explains nearly every match; a camera a step away
// loses the near points. The rotation is estimated robustly: RANSAC on
// two-point samples (two bearings fix a rotation), each hypothesis and the
// final refit by orthogonal Procrustes (SVD of the bearings' correlation),
// with a fixed seed so the count is deterministic. (OpenCV has no
// pure-rotation estimator; the closed form is a few lines.)
int pureRotationInliers(const std::vector<cv::Point2d>& p1, const std::vector<cv::Point2d>& p2,
                        double thr, int maxIterations, cv::Matx33d& rotation) {
    const int n = static_cast<int>(p1.size());
    if (n < 3) {
        return 0;
    }
    std::vector<Eigen::Vector3d> b1(n), b2(n);
    for (int i = 0; i < n; ++i) {
        b1[i] = Eigen::Vector3d(p1[i].x, p1[i].y, 1.0).normalized();
        b2[i] = Eigen::Vector3d(p2[i].x, p2[i].y, 1.0).normalized();
    }
    auto fit = [&](const std::vector<int>& idx) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        for (int i : idx) {
            m += b2[i] * b1[i].transpose();
        }
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
        return Eigen::Matrix3d(svd.matrixU() * d * svd.matrixV().transpose());
    };
    auto inliersOf = [&](const Eigen::Matrix3d& r, std::vector<int>* out) {
        int count = 0;
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector3d x = r * Eigen::Vector3d(p1[i].x, p1[i].y, 1.0);
            if (x.z() > 0 && std::hypot(x.x() / x.z() - p2[i].x, x.y() / x.z() - p2[i].y) <= thr) {
                ++count;
                if (out != nullptr) {
                    out->push_back(i);
                }
            }
        }
        return count;
    };
    cv::RNG rng(0x5eed);
    int best = 0;
    Eigen::Matrix3d bestR = Eigen::Matrix3d::Identity();
    int needed = maxIterations;
    for (int it = 0; it < needed && it < maxIterations; ++it) {
        const int i = rng.uniform(0, n);
        int j = rng.uniform(0, n - 1);
        j += j >= i;
        const Eigen::Matrix3d r = fit({i, j});
        const int count = inliersOf(r, nullptr);
        if (count > best) {
            best = count;
            bestR = r;
            // Adaptive stop at 99.9% confidence of one all-inlier sample.
            const double w = static_cast<double>(best) / n;
            const double miss = 1.0 - w * w;
            needed =
                miss <= 0.0 ? 0 : static_cast<int>(std::ceil(std::log(0.001) / std::log(miss)));
        }
    }
    for (int pass = 0; pass < 2 && best >= 3; ++pass) {
        std::vector<int> idx;
        inliersOf(bestR, &idx);
        const Eigen::Matrix3d r = fit(idx);
        const int count = inliersOf(r, nullptr);
        if (count < best) {
            break;
        }
        best = count;
        bestR = r;
    }
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
            rotation(a, b) = bestR(a, b);
        }
    }
    return best;
}

}  // namespace

Result<RelativePose> estimateRelativePose(const std::vector<cv::Point2f>& firstPx,
                                          const CameraIntrinsics& first,
                                          const std::vector<cv::Point2f>& secondPx,
                                          const CameraIntrinsics& second,
                                          const RelativePoseOptions& options) {
    const double thresholdPx = options.thresholdPx;
    const int minInliers = options.minInliers;
    if (firstPx.size() != secondPx.size()) {
        return fail(ErrorCode::kInvalidArgument, "estimateRelativePose: point counts differ");
    }
    if (!first.valid() || !second.valid()) {
        return fail(ErrorCode::kInvalidArgument, "estimateRelativePose: invalid intrinsics");
    }
    const int n = static_cast<int>(firstPx.size());
    if (n < std::max(5, minInliers)) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("only {} matched points (need {})", n, std::max(5, minInliers)));
    }
    // Normalised coordinates let the two views have different intrinsics.
    std::vector<cv::Point2d> p1(n), p2(n);
    for (int i = 0; i < n; ++i) {
        p1[i] = {(firstPx[i].x - first.cxPx) / first.fxPx,
                 (firstPx[i].y - first.cyPx) / first.fyPx};
        p2[i] = {(secondPx[i].x - second.cxPx) / second.fxPx,
                 (secondPx[i].y - second.cyPx) / second.fyPx};
    }
    const double thr = thresholdPx / (0.5 * (second.fxPx + second.fyPx));
    cv::Mat maskE;
    const int method = cvMethod(options.method);
    const int iters = std::max(10, options.maxIterations);
    cv::Mat e = cv::findEssentialMat(p1, p2, 1.0, cv::Point2d(0, 0), method, options.confidence,
                                     thr, iters, maskE);
    if (e.empty() || e.rows < 3) {
        return fail(ErrorCode::kUnavailable, "essential matrix RANSAC found no model");
    }
    e = e.rowRange(0, 3).clone();
    cv::Mat rMat, tMat;
    cv::Mat maskPose = maskE.clone();
    const int poseInliers =
        cv::recoverPose(e, p1, p2, rMat, tMat, 1.0, cv::Point2d(0, 0), maskPose);
    const int eInliers = cv::countNonZero(maskE);

    cv::Mat maskH;
    const cv::Mat h = cv::findHomography(p1, p2, method, thr, maskH, iters, options.confidence);
    const int hInliers = h.empty() ? 0 : cv::countNonZero(maskH);

    RelativePose out;
    bool rotationOnly = false;
    cv::Matx33d rRot;
    if (!h.empty() && hInliers >= 0.85 * eInliers) {
        // A homography that is (up to scale) a rotation means no measurable
        // translation: the second camera stands where the first stood.
        cv::Mat w, u, vt;
        cv::SVDecomp(h, w, u, vt);
        const double s1 = w.at<double>(0), s3 = w.at<double>(2);
        if (s1 > 0.0 && s3 / s1 > 0.9) {
            cv::Mat rr = u * vt;
            if (cv::determinant(rr) < 0) {
                rr = -rr;
            }
            rRot = cv::Matx33d(rr);
            rotationOnly = true;
        }
    }
    if (rotationOnly) {
        out.rotation = rRot;
        out.translation = cv::Vec3d(0, 0, 0);
        out.inliers = hInliers;
        out.rotationOnly = true;
        maskH.reshape(1, 1).copyTo(out.inlierMask);
    } else {
        out.rotation = cv::Matx33d(rMat);
        out.translation = cv::Vec3d(tMat);
        out.inliers = poseInliers;
        maskPose.reshape(1, 1).copyTo(out.inlierMask);
    }
    if (out.inliers < minInliers) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("only {} RANSAC inliers (need {})", out.inliers, minInliers));
    }
    if (options.pureRotation) {
        out.rotationInliers =
            pureRotationInliers(p1, p2, thr, std::min(iters, 200), out.pureRotation);
    }
    return out;
}

// ---------------------------------------------------------------------------
// The model

namespace {

// Fraction of `query` rows passing the ratio test against `train` (rows >= 1).
double matchedFraction(const cv::Mat& query, const cv::Mat& train, double ratio) {
    if (query.rows == 0 || train.rows == 0) {
        return 0.0;
    }
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(floatDescriptors(query), floatDescriptors(train), knn,
                     std::min(2, train.rows));
    int matched = 0;
    for (const auto& m : knn) {
        if (m.size() == 2 && m[0].distance < ratio * m[1].distance) {
            ++matched;
        } else if (m.size() == 1 && train.rows == 1) {
            // One keypoint in the database: no second neighbour to compare.
            ++matched;
        }
    }
    return static_cast<double>(matched) / query.rows;
}

void appendRows(cv::Mat& dst, const cv::Mat& rows) {
    if (dst.empty()) {
        dst = rows.clone();
    } else {
        cv::vconcat(dst, rows, dst);
    }
}

}  // namespace

GeometricModel::GeometricModel(std::vector<ReferenceView> views, CameraIntrinsics intrinsics,
                               ModelOptions options, HeadingBins headingBins, DatabaseFlags flags)
    : views_(std::move(views)),
      intrinsics_(intrinsics),
      options_(options),
      headingBins_(headingBins),
      impl_(std::make_unique<Impl>()) {
    if (!intrinsics_.valid()) {
        throw std::invalid_argument("GeometricModel: camera intrinsics need " +
                                    intrinsicsBoundsText());
    }
    if (views_.empty()) {
        throw std::invalid_argument("GeometricModel: a place needs at least one reference view");
    }
    for (std::size_t v = 0; v < views_.size(); ++v) {
        const ImageFeatures& f = views_[v].features;
        if ((f.descriptors.type() != CV_32F && f.descriptors.type() != CV_8U) ||
            (f.descriptors.rows > 0 && f.descriptors.cols != 128) ||
            static_cast<std::size_t>(f.descriptors.rows) != f.keypoints.size()) {
            throw std::invalid_argument(fmt::format(
                "GeometricModel: view {} needs one 128-value SIFT descriptor per keypoint", v));
        }
        if (f.widthPx <= 0 || f.heightPx <= 0) {
            throw std::invalid_argument(
                fmt::format("GeometricModel: view {} has no image size", v));
        }
    }
    for (ReferenceView& v : views_) {
        if (v.features.descriptors.type() != CV_8U) {
            cv::Mat bytes;  // convertTo rounds and saturates
            v.features.descriptors.convertTo(bytes, CV_8U);
            v.features.descriptors = bytes;
        }
    }
    std::set<int> cellSet;
    for (const ReferenceView& v : views_) {
        cellSet.insert(v.cell);
    }
    cells_.assign(cellSet.begin(), cellSet.end());
    Impl& im = *impl_;
    im.viewCellIndex.resize(views_.size());
    for (std::size_t v = 0; v < views_.size(); ++v) {
        im.viewCellIndex[v] = static_cast<int>(
            std::lower_bound(cells_.begin(), cells_.end(), views_[v].cell) - cells_.begin());
    }
    if (flags == DatabaseFlags::kCompute && !options_.selectionRule) {
        for (ReferenceView& v : views_) {
            v.inLocationDb = v.inOrientationDb = v.features.descriptors.rows > 0;
        }
    }
    if (flags == DatabaseFlags::kCompute && options_.selectionRule) {
        std::vector<cv::Mat> locDb(cells_.size());
        std::map<std::pair<int, int>, cv::Mat> oriDb;
        for (std::size_t v = 0; v < views_.size(); ++v) {
            ReferenceView& view = views_[v];
            const cv::Mat& d = view.features.descriptors;
            cv::Mat& loc = locDb[im.viewCellIndex[v]];
            view.inLocationDb =
                d.rows > 0 && (loc.empty() || matchedFraction(d, loc, options_.ratio) <
                                                  options_.locationMatchFraction);
            if (view.inLocationDb) {
                appendRows(loc, d);
            }
            cv::Mat& ori = oriDb[{im.viewCellIndex[v], view.headingBin}];
            view.inOrientationDb =
                d.rows > 0 && (ori.empty() || matchedFraction(d, ori, options_.ratio) <
                                                  options_.orientationMatchFraction);
            if (view.inOrientationDb) {
                appendRows(ori, d);
            }
        }
    }
    im.build(views_, cells_.size());
}

GeometricModel::~GeometricModel() = default;
GeometricModel::GeometricModel(GeometricModel&&) noexcept = default;
GeometricModel& GeometricModel::operator=(GeometricModel&&) noexcept = default;

std::size_t GeometricModel::locationDbKeypoints() const {
    std::size_t n = 0;
    for (const ReferenceView& v : views_) {
        n += v.inLocationDb ? v.features.keypoints.size() : 0;
    }
    return n;
}

std::size_t GeometricModel::orientationDbKeypoints() const {
    std::size_t n = 0;
    for (const ReferenceView& v : views_) {
        n += v.inOrientationDb ? v.features.keypoints.size() : 0;
    }
    return n;
}

void GeometricModel::Impl::build(std::vector<ReferenceView>& views, std::size_t cellCount) {
    cellHeadings.assign(cellCount, {});
    cellCentreM.assign(cellCount, cv::Point2d(0, 0));
    std::vector<int> cellViews(cellCount, 0);
    for (std::size_t v = 0; v < views.size(); ++v) {
        cellCentreM[viewCellIndex[v]] += cv::Point2d(views[v].pose.xEastM, views[v].pose.yNorthM);
        ++cellViews[viewCellIndex[v]];
    }
    for (std::size_t c = 0; c < cellCount; ++c) {
        cellCentreM[c] /= std::max(1, cellViews[c]);
    }
    // A cell answer's position is uniform over the distance to the nearest
    // view of another cell. With free posed views (a survey drive) each view
    // is its own cell and a camera sees its scene from anywhere along the
    // tracks, so the winning view says little more than "in this place" (on
    // the demo drive the cell answers were 9.4 m median off with the
    // nearest-view variance's sigma of about 1 m): there the variance is at
    // least the spread of the place's views about their mean.
    double spreadVar = 0.0;
    if (cellCount == views.size() && views.size() > 1) {
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (const ReferenceView& v : views) {
            mean += Eigen::Vector2d(v.pose.xEastM, v.pose.yNorthM);
        }
        mean /= static_cast<double>(views.size());
        double spread = 0.0;
        for (const ReferenceView& v : views) {
            spread += (Eigen::Vector2d(v.pose.xEastM, v.pose.yNorthM) - mean).squaredNorm();
        }
        spreadVar = spread / (2.0 * static_cast<double>(views.size()));
    }
    cellAnswerVar.assign(cellCount, 1.0);
    for (std::size_t c = 0; c < cellCount; ++c) {
        const Eigen::Vector2d centre(cellCentreM[c].x, cellCentreM[c].y);
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t v = 0; v < views.size(); ++v) {
            if (static_cast<std::size_t>(viewCellIndex[v]) != c) {
                nearest = std::min(
                    nearest,
                    (Eigen::Vector2d(views[v].pose.xEastM, views[v].pose.yNorthM) - centre).norm());
            }
        }
        const double var = std::isfinite(nearest) ? nearest * nearest / 12.0 : 1.0;
        cellAnswerVar[c] = std::max(var, spreadVar);
    }
    for (int db = 0; db < 2; ++db) {
        groups[db].clear();
    }
    std::vector<cv::Mat> parts;
    std::vector<std::pair<std::size_t, int>> firstRow;  // (view, its first entry)
    for (std::size_t v = 0; v < views.size(); ++v) {
        const ReferenceView& view = views[v];
        const int cellIndex = viewCellIndex[v];
        auto& hs = cellHeadings[cellIndex];
        if (std::find(hs.begin(), hs.end(), view.headingBin) == hs.end()) {
            hs.push_back(view.headingBin);
        }
        const std::uint8_t flags = static_cast<std::uint8_t>(
            (view.inLocationDb ? kLocation : 0) | (view.inOrientationDb ? kOrientation : 0));
        if (flags == 0 || view.features.descriptors.rows == 0) {
            continue;
        }
        const int first = static_cast<int>(entryView.size());
        for (int k = 0; k < view.features.descriptors.rows; ++k) {
            entryView.push_back(static_cast<int>(v));
            entryKeypoint.push_back(k);
            entryFlags.push_back(flags);
        }
        parts.push_back(view.features.descriptors);
        firstRow.emplace_back(v, first);
        for (int db = 0; db < 2; ++db) {
            if ((flags & (db == 0 ? kLocation : kOrientation)) == 0) {
                continue;
            }
            Group& g = groups[db][{cellIndex, view.headingBin}];
            for (int k = 0; k < view.features.descriptors.rows; ++k) {
                g.entries.push_back(first + k);
            }
        }
    }
    for (auto& hs : cellHeadings) {
        std::sort(hs.begin(), hs.end());
    }
    if (!parts.empty()) {
        cv::vconcat(parts, allDescriptors);
        parts.clear();
        // One copy of the descriptors: each view's become its rows of the union.
        for (const auto& [v, first] : firstRow) {
            cv::Mat& d = views[v].features.descriptors;
            d = allDescriptors.rowRange(first, first + d.rows);
        }
        // vconcat's result is continuous and CV_8U, so the matrix is one
        // block the kd-trees can point into; it is never reassigned.
        const cvflann::Matrix<std::uint8_t> data(allDescriptors.ptr<std::uint8_t>(),
                                                 allDescriptors.rows, allDescriptors.cols);
        index = std::make_unique<FlannIndex>(data, cvflann::KDTreeIndexParams(4));
        index->buildIndex();
    }
}

cv::Mat GeometricModel::Impl::descriptors(const Group& g) const {
    if (g.entries.empty()) {
        return cv::Mat(0, 128, CV_8U);
    }
    const int first = g.entries.front();
    const int last = g.entries.back();
    if (last - first + 1 == static_cast<int>(g.entries.size())) {
        return allDescriptors.rowRange(first, last + 1);
    }
    cv::Mat out(static_cast<int>(g.entries.size()), allDescriptors.cols, allDescriptors.type());
    for (std::size_t i = 0; i < g.entries.size(); ++i) {
        allDescriptors.row(g.entries[i]).copyTo(out.row(static_cast<int>(i)));
    }
    return out;
}

}  // namespace camploc::localize
