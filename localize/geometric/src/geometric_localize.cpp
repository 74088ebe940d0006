// Stage 2 localization of one query image inside a place; see geometric.h.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/features2d.hpp>

#include <camploc/geometric/geometric.h>

#include "geometric_impl.h"

namespace camploc::localize {

namespace {

using Impl = GeometricModel::Impl;

/// An accepted match of query keypoint `query` to union entry `entry`.
struct Accepted {
    int query;
    int entry;
};

// Linear scan (the dissertation's search) of one cell in one database: per
// heading group a nearest neighbour; the second neighbour of the ratio test is
// the nearest from a different heading of the cell, or the second nearest when
// the cell has one heading only (see docs/geometric.md). `query`: CV_32F.
void linearMatchCell(const Impl& im, int db, int cellIndex, const cv::Mat& query, double ratio,
                     std::vector<Accepted>& out) {
    std::vector<const Impl::Group*> groups;
    std::vector<cv::Mat> descriptors;  // per group
    std::vector<int> headings;
    for (int h : im.cellHeadings[cellIndex]) {
        auto it = im.groups[db].find({cellIndex, h});
        if (it != im.groups[db].end() && !it->second.entries.empty()) {
            groups.push_back(&it->second);
            descriptors.push_back(floatDescriptors(im.descriptors(it->second)));
            headings.push_back(h);
        }
    }
    if (groups.empty()) {
        return;
    }
    cv::BFMatcher matcher(cv::NORM_L2);
    if (groups.size() == 1) {
        const Impl::Group& g = *groups[0];
        if (descriptors[0].rows < 2) {
            return;
        }
        std::vector<std::vector<cv::DMatch>> knn;
        matcher.knnMatch(query, descriptors[0], knn, 2);
        for (const auto& m : knn) {
            if (m.size() == 2 && m[0].distance < ratio * m[1].distance) {
                out.push_back({m[0].queryIdx, g.entries[m[0].trainIdx]});
            }
        }
        return;
    }
    const int n = query.rows;
    std::vector<float> best(n, std::numeric_limits<float>::infinity());
    std::vector<float> second(n, std::numeric_limits<float>::infinity());
    std::vector<int> bestEntry(n, -1);
    std::vector<std::vector<cv::DMatch>> perGroup(groups.size());
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        std::vector<cv::DMatch> m;
        matcher.match(query, descriptors[gi], m);
        perGroup[gi] = std::move(m);
    }
    // best over groups, second = best over the other groups (headings differ).
    for (int q = 0; q < n; ++q) {
        std::size_t bestGroup = 0;
        for (std::size_t gi = 0; gi < groups.size(); ++gi) {
            const cv::DMatch& m = perGroup[gi][q];
            if (m.distance < best[q]) {
                best[q] = m.distance;
                bestGroup = gi;
                bestEntry[q] = groups[gi]->entries[m.trainIdx];
            }
        }
        for (std::size_t gi = 0; gi < groups.size(); ++gi) {
            if (gi != bestGroup) {
                second[q] = std::min(second[q], perGroup[gi][q].distance);
            }
        }
        if (bestEntry[q] >= 0 && best[q] < ratio * second[q]) {
            out.push_back({q, bestEntry[q]});
        }
    }
}

struct KnnResult {
    cv::Mat indices;  // CV_32S, rows = query keypoints
    cv::Mat dists;    // CV_32F squared L2
};

// The indexed search: per cell, the first and second neighbours of the linear
// scan's rule read off one global k-nearest-neighbour list. When a cell's
// second neighbour is not in the list its distance is at least the list's
// last, so accepting on that bound never accepts what the scan would reject.
void indexedMatchCells(const Impl& im, const std::vector<ReferenceView>& views,
                       const KnnResult& knn, int db, int onlyCell, double ratio,
                       std::vector<std::vector<Accepted>>& outPerCell) {
    const std::uint8_t flag = db == 0 ? Impl::kLocation : Impl::kOrientation;
    const double r2 = ratio * ratio;
    const int k = knn.indices.cols;
    struct State {
        int entry = -1;
        float d1 = 0;
        int heading = 0;
        bool haveSecond = false;
        float d2 = 0;
    };
    // Per-cell state in a flat array with a list of the cells touched by the
    // current query keypoint (cheaper than a hash map per keypoint).
    std::vector<State> states(im.cellHeadings.size());
    std::vector<int> touched;
    for (int q = 0; q < knn.indices.rows; ++q) {
        for (int c : touched) {
            states[c] = State{};
        }
        touched.clear();
        const int* idx = knn.indices.ptr<int>(q);
        const float* dist = knn.dists.ptr<float>(q);
        float last = 0.0f;
        for (int j = 0; j < k; ++j) {
            const int e = idx[j];
            if (e < 0 || e >= static_cast<int>(im.entryView.size())) {
                continue;
            }
            last = std::max(last, dist[j]);
            if ((im.entryFlags[e] & flag) == 0) {
                continue;
            }
            const int v = im.entryView[e];
            const int c = im.viewCellIndex[v];
            if (onlyCell >= 0 && c != onlyCell) {
                continue;
            }
            State& s = states[c];
            const int heading = views[v].headingBin;
            if (s.entry < 0) {
                s.entry = e;
                s.d1 = dist[j];
                s.heading = heading;
                touched.push_back(c);
            } else if (!s.haveSecond) {
                const bool singleHeading = im.cellHeadings[c].size() == 1;
                if (singleHeading || heading != s.heading) {
                    s.haveSecond = true;
                    s.d2 = dist[j];
                }
            }
        }
        for (int c : touched) {
            const State& s = states[c];
            const float d2 = s.haveSecond ? s.d2 : last;
            if (s.d1 < r2 * d2) {
                outPerCell[c].push_back({q, s.entry});
            }
        }
    }
}

VoteMatch toVote(const std::vector<ReferenceView>& views, const Impl& im,
                 const ImageFeatures& query, const Accepted& a) {
    const int v = im.entryView[a.entry];
    const ReferenceView& view = views[v];
    VoteMatch m;
    m.query = query.keypoints[a.query];
    m.reference = view.features.keypoints[im.entryKeypoint[a.entry]];
    m.referenceView = v;
    m.queryIndex = a.query;
    m.referenceMaxDimPx = std::max(view.features.widthPx, view.features.heightPx);
    m.queryCentreXPx = 0.5 * query.widthPx;
    m.queryCentreYPx = 0.5 * query.heightPx;
    return m;
}

struct Scored {
    int supported = 0;  ///< distinct query keypoints in clusters
    std::unordered_map<int, int> perView;
    std::unordered_map<int, int> perHeading;
};

Scored scoreMatches(const std::vector<ReferenceView>& views, const Impl& im,
                    const ImageFeatures& query, const std::vector<Accepted>& accepted,
                    const ClusterOptions& cluster) {
    std::vector<VoteMatch> votes;
    votes.reserve(accepted.size());
    for (const Accepted& a : accepted) {
        votes.push_back(toVote(views, im, query, a));
    }
    const std::vector<bool> ok = clusterSupportedMatches(votes, cluster);
    Scored s;
    std::vector<char> seen(query.keypoints.size(), 0);
    std::unordered_map<int, std::vector<char>> seenHeading;
    for (std::size_t i = 0; i < votes.size(); ++i) {
        if (!ok[i]) {
            continue;
        }
        const int q = votes[i].queryIndex;
        const int v = votes[i].referenceView;
        ++s.perView[v];
        if (!seen[q]) {
            seen[q] = 1;
            ++s.supported;
        }
        auto& sh = seenHeading[views[v].headingBin];
        if (sh.empty()) {
            sh.assign(query.keypoints.size(), 0);
        }
        if (!sh[q]) {
            sh[q] = 1;
            ++s.perHeading[views[v].headingBin];
        }
    }
    return s;
}

bool pastDeadline(const LocalizeOptions& o) {
    return o.deadlineNs && o.now && o.now() >= *o.deadlineNs;
}

double circularMean(const std::vector<double>& anglesRad, const std::vector<double>& weights) {
    double s = 0, c = 0;
    for (std::size_t i = 0; i < anglesRad.size(); ++i) {
        s += weights[i] * std::sin(anglesRad[i]);
        c += weights[i] * std::cos(anglesRad[i]);
    }
    return std::atan2(s, c);
}

struct Verified {
    VerifiedView summary;
    double standpointYawRad = 0.0;           ///< the query's yaw by the pure rotation
    std::optional<Eigen::Vector2d> bearing;  ///< unit, site frame, reference -> query
    PosedMatches posed;  ///< the reference's pose and the query's ratio-test matches to it

    Eigen::Vector2d refPos() const { return {posed.pose.xEastM, posed.pose.yNorthM}; }
};

/// `queryFloat`: the query's descriptors as CV_32F (floatDescriptors).
std::optional<Verified> verifyView(const GeometricModel& model, int v, const ImageFeatures& query,
                                   const cv::Mat& queryFloat,
                                   const CameraIntrinsics& queryIntrinsics,
                                   const LocalizeOptions& o, std::string& why) {
    const ReferenceView& view = model.views()[v];
    if (view.features.descriptors.rows < 2 || queryFloat.rows < 2) {
        why = "too few keypoints";
        return std::nullopt;
    }
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(queryFloat, floatDescriptors(view.features.descriptors), knn, 2);
    std::vector<cv::Point2f> refPts, qPts;
    std::vector<std::pair<int, int>> matched;  // (query keypoint, reference keypoint)
    for (const auto& m : knn) {
        if (m.size() == 2 && m[0].distance < o.ratio * m[1].distance) {
            matched.emplace_back(m[0].queryIdx, m[0].trainIdx);
            qPts.push_back(query.keypoints[m[0].queryIdx].pt);
            refPts.push_back(view.features.keypoints[m[0].trainIdx].pt);
        }
    }
    RelativePoseOptions ro;
    ro.thresholdPx = o.ransacThresholdPx;
    ro.minInliers = o.minInliers;
    ro.method = o.ransac;
    ro.maxIterations = o.ransacMaxIterations;
    ro.confidence = o.ransacConfidence;
    ro.pureRotation = o.standpointCells > 0;
    Result<RelativePose> rel =
        estimateRelativePose(refPts, model.intrinsics(), qPts, queryIntrinsics, ro);
    if (!rel) {
        why = rel.error().message;
        return std::nullopt;
    }
    const cv::Matx33d& r = rel->rotation;
    // The vertical (camera y) axis of the reference in query coordinates.
    const double tilt = std::acos(std::clamp(r(1, 1), -1.0, 1.0));
    if (o.maxTiltDeg >= 0.0 && tilt > degToRad(o.maxTiltDeg)) {
        why = fmt::format("relative rotation tilts the vertical by {:.0f} deg (at most {:.0f})",
                          radToDeg(tilt), o.maxTiltDeg);
        return std::nullopt;
    }
    if (o.requireFieldOverlap && rel->rotationOnly) {
        const CameraIntrinsics& k = model.intrinsics();
        const double halfFovs = std::atan((k.cxPx + 0.5) / k.fxPx) +
                                std::atan((queryIntrinsics.cxPx + 0.5) / queryIntrinsics.fxPx);
        const double turn = std::abs(yawChangeRad(r));
        if (turn >= halfFovs) {
            why = fmt::format(
                "relative yaw {:.0f} deg leaves the fields of view (sum of halves "
                "{:.0f} deg) without overlap",
                radToDeg(turn), radToDeg(halfFovs));
            return std::nullopt;
        }
    }
    Verified out;
    out.summary.view = v;
    out.summary.matches = static_cast<int>(qPts.size());
    out.summary.tiltRad = tilt;
    out.summary.inliers = rel->inliers;
    out.summary.rotationOnly = rel->rotationOnly;
    out.summary.rotationInliers = rel->rotationInliers;
    out.standpointYawRad = wrapAngleRad(view.pose.yawRad + yawChangeRad(rel->pureRotation));
    out.summary.yawRad = wrapAngleRad(view.pose.yawRad + yawChangeRad(rel->rotation));
    out.posed.pose = view.pose;
    out.posed.features = &view.features;
    out.posed.matches = std::move(matched);
    if (!rel->rotationOnly) {
        const cv::Vec3d c = -(rel->rotation.t() * rel->translation);  // query centre, ref camera
        const double horiz = std::hypot(c[0], c[2]);
        if (horiz > 0.3) {
            const Eigen::Vector2d fwd(std::cos(view.pose.yawRad), std::sin(view.pose.yawRad));
            const Eigen::Vector2d right(std::sin(view.pose.yawRad), -std::cos(view.pose.yawRad));
            out.bearing = (c[0] * right + c[2] * fwd).normalized();
        }
    }
    return out;
}

// Position from verified references: bearings constrain the query to lines
// through the references, rotation-only views to the reference itself, and a
// weak prior towards the references' weighted mean resolves what bearings
// leave free (references on one line, as along a road). Linear least squares
// in information form; the covariance is the inverse information scaled by
// the residual variance.
SitePose solvePose(const std::vector<Verified>& ok, double priorWeight,
                   const Eigen::Matrix2d& aprioriCov) {
    std::vector<double> yaws, weights;
    double wSum = 0;
    double wMax = 0;
    for (const Verified& v : ok) {
        wMax = std::max(wMax, static_cast<double>(v.summary.inliers));
    }
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Verified& v : ok) {
        const double w = v.summary.inliers / wMax;
        yaws.push_back(v.summary.yawRad);
        weights.push_back(w);
        mean += w * v.refPos();
        wSum += w;
    }
    mean /= wSum;
    Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    int dof = 0;
    std::vector<Eigen::Matrix2d> projectors;
    for (std::size_t i = 0; i < ok.size(); ++i) {
        Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
        if (ok[i].bearing) {
            p -= *ok[i].bearing * ok[i].bearing->transpose();
            dof += 1;
        } else {
            dof += 2;
        }
        projectors.push_back(p);
        a += weights[i] * p;
        b += weights[i] * p * ok[i].refPos();
    }
    // The prior acts only along directions the bearings leave weak (an
    // eigenvalue of the bearing information below priorWeight * total
    // weight), lifting them to that level, so well-triangulated positions are
    // not pulled towards the references.
    const double floorInfo = priorWeight * wSum;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a);
    Eigen::Matrix2d prior = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 2; ++k) {
        const double lift = floorInfo - eig.eigenvalues()(k);
        if (lift > 0) {
            prior += lift * eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
        }
    }
    a += prior;
    b += prior * mean;
    const Eigen::Vector2d pos = a.ldlt().solve(b);
    double resid = (pos - mean).dot(prior * (pos - mean));
    for (std::size_t i = 0; i < ok.size(); ++i) {
        resid += weights[i] * (projectors[i] * (pos - ok[i].refPos())).squaredNorm();
    }
    const double sigma2 = std::max(resid / std::max(1, dof - 2), 0.02 * 0.02);
    SitePose pose;
    pose.xEastM = pos.x();
    pose.yNorthM = pos.y();
    pose.yawRad = wrapAngleRad(circularMean(yaws, weights));
    Eigen::Matrix2d cov = sigma2 * a.inverse();
    // With fewer than two constraints beyond the two unknowns the residual
    // says nothing (two bearings always meet, and wrong matches give
    // confident wrong bearings: docs/geometric.md, survey drives), so the
    // a-priori uncertainty of the cell answer is added.
    if (dof - 2 < 2) {
        cov += aprioriCov;
    }
    pose.covariance.block<2, 2>(0, 0) = cov;
    double yawVar = 0;
    for (std::size_t i = 0; i < yaws.size(); ++i) {
        yawVar += weights[i] * std::pow(wrapAngleRad(yaws[i] - pose.yawRad), 2);
    }
    yawVar /= wSum;
    pose.covariance(2, 2) =
        std::max(yawVar / static_cast<double>(yaws.size()), std::pow(degToRad(0.5), 2));
    return pose;
}

// The cell nearest the continuous position; with CellDecision::kPose it is
// the answer (the bin answer moves to its centre; the heading bin stays the
// vote cell's, from its orientation database).
GeometricFix finishPose(GeometricFix fix, const GeometricModel& model, const LocalizeOptions& o) {
    const Impl& im = model.impl();
    const std::size_t cellCount = model.cells().size();
    const SitePose& pose = *fix.pose;
    std::size_t nearest = 0;
    for (std::size_t c = 1; c < cellCount; ++c) {
        const cv::Point2d p(pose.xEastM, pose.yNorthM);
        if (cv::norm(im.cellCentreM[c] - p) < cv::norm(im.cellCentreM[nearest] - p)) {
            nearest = c;
        }
    }
    fix.poseCell = model.cells()[nearest];
    if (o.cellDecision == CellDecision::kPose) {
        fix.cell = *fix.poseCell;
        fix.cellFromPose = true;
        fix.binPose.xEastM = im.cellCentreM[nearest].x;
        fix.binPose.yNorthM = im.cellCentreM[nearest].y;
    }
    return fix;
}

// The resected pose of the agreeing views (LocalizeOptions::positionSolve), if
// it exists and agrees with their heading. Each verified view is paired with
// the place's views nearest to it that look the same way (the survey's
// neighbours), which triangulate its keypoints without the query.
Result<SitePose> resectAgreeing(const std::vector<Verified>& ok, const GeometricModel& model,
                                const ImageFeatures& query, const CameraIntrinsics& queryIntrinsics,
                                const LocalizeOptions& o) {
    if (o.positionSolve == LocalizeOptions::PositionSolve::kBearings || ok.empty()) {
        return fail(ErrorCode::kUnavailable, "resection off");
    }
    const auto& views = model.views();
    std::vector<PosedMatches> refs;
    std::vector<double> yaws, weights;
    std::vector<char> used(views.size(), 0);
    for (const Verified& v : ok) {
        refs.push_back(v.posed);
        used[v.summary.view] = 1;
        yaws.push_back(v.summary.yawRad);
        weights.push_back(v.summary.inliers);
    }
    for (const Verified& v : ok) {
        std::vector<std::pair<double, int>> near;
        for (std::size_t w = 0; w < views.size(); ++w) {
            const SitePose& p = views[w].pose;
            const double d =
                std::hypot(p.xEastM - v.posed.pose.xEastM, p.yNorthM - v.posed.pose.yNorthM);
            if (!used[w] && d >= o.resect.minBaselineM && d <= o.resect.maxPartnerDistanceM &&
                std::abs(wrapAngleRad(p.yawRad - v.posed.pose.yawRad)) <=
                    degToRad(o.resect.maxPartnerYawDeg)) {
                near.emplace_back(d, static_cast<int>(w));
            }
        }
        std::sort(near.begin(), near.end());
        for (std::size_t i = 0; i < near.size() && static_cast<int>(i) < o.resect.partners; ++i) {
            const int w = near[i].second;
            used[w] = 1;
            PosedMatches pm;
            pm.pose = views[w].pose;
            pm.features = &views[w].features;
            refs.push_back(std::move(pm));
        }
    }
    std::vector<cv::Point2f> px;
    px.reserve(query.keypoints.size());
    for (const cv::KeyPoint& k : query.keypoints) {
        px.push_back(k.pt);
    }
    Result<Resection> r =
        resectFromPosedViews(refs, model.intrinsics(), px, queryIntrinsics, o.resect);
    if (!r) {
        return r.error();
    }
    const double off = std::abs(wrapAngleRad(r->pose.yawRad - circularMean(yaws, weights)));
    if (off > degToRad(o.consensusYawDeg)) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("resection: heading {:.0f} deg off the verified views' (at most "
                                "{:.0f})",
                                radToDeg(off), o.consensusYawDeg));
    }
    return r->pose;
}

}  // namespace

Result<GeometricFix> localizeGeometric(const GeometricModel& model, const ImageFeatures& query,
                                       const CameraIntrinsics& queryIntrinsics,
                                       const LocalizeOptions& o) {
    const Impl& im = model.impl();
    const auto& views = model.views();
    if (!queryIntrinsics.valid()) {
        return fail(ErrorCode::kInvalidArgument, "localizeGeometric: invalid query intrinsics");
    }
    if (static_cast<std::size_t>(query.descriptors.rows) != query.keypoints.size() ||
        (query.descriptors.rows > 0 &&
         (query.descriptors.cols != 128 ||
          (query.descriptors.type() != CV_32F && query.descriptors.type() != CV_8U)))) {
        return fail(ErrorCode::kInvalidArgument,
                    "localizeGeometric: query needs one 128-value descriptor per keypoint");
    }
    const int nq = static_cast<int>(query.keypoints.size());
    if (nq < o.minQueryKeypoints) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("no geometric fix: only {} keypoints in the image (need {}); "
                                "whiteout, a blank wall or a covered lens?",
                                nq, o.minQueryKeypoints));
    }
    // The model's descriptors are bytes (GeometricModel): the kd-trees take
    // the query's as bytes, brute-force matching as floats (floatDescriptors);
    // both give the same distances as before (see GeometricModel).
    cv::Mat queryBytes;
    query.descriptors.convertTo(queryBytes, CV_8U);
    const cv::Mat queryFloat = floatDescriptors(query.descriptors);
    const std::size_t cellCount = model.cells().size();
    // --- location stage ---
    std::vector<std::vector<Accepted>> locAccepted(cellCount);
    KnnResult knn;
    if (o.search == SearchMode::kIndexed) {
        if (!im.index) {
            return fail(ErrorCode::kUnavailable, "no geometric fix: the place has no keypoints");
        }
        const int k = std::clamp(o.indexNeighbours, 2, static_cast<int>(im.entryView.size()));
        const cv::Mat& q = queryBytes;  // continuous: convertTo allocated it
        knn.indices.create(q.rows, k, CV_32S);
        knn.dists.create(q.rows, k, CV_32F);
        const cvflann::Matrix<std::uint8_t> queries(
            const_cast<std::uint8_t*>(q.ptr<std::uint8_t>()), q.rows, q.cols);
        cvflann::Matrix<int> indices(knn.indices.ptr<int>(), q.rows, k);
        cvflann::Matrix<float> dists(knn.dists.ptr<float>(), q.rows, k);
        knnSearchSorted(*im.index, queries, indices, dists, k,
                        cvflann::SearchParams(o.indexChecks));
        indexedMatchCells(im, views, knn, 0, -1, o.ratio, locAccepted);
    } else {
        for (std::size_t c = 0; c < cellCount; ++c) {
            if (pastDeadline(o)) {
                return fail(ErrorCode::kTimeout,
                            fmt::format("no geometric fix: time budget ran out in the location "
                                        "search after {} of {} cells",
                                        c, cellCount));
            }
            linearMatchCell(im, 0, static_cast<int>(c), queryFloat, o.ratio, locAccepted[c]);
        }
    }
    // Cluster the cells in decreasing order of raw matches and stop once a
    // cell's raw matches cannot beat the second best clustered count: a
    // cell's clustered matches never exceed its raw matches, so the winner
    // and the runner-up are the same as when clustering every cell.
    std::vector<std::pair<int, int>> byRaw;  // (raw matches, cell index)
    for (std::size_t c = 0; c < cellCount; ++c) {
        byRaw.emplace_back(static_cast<int>(locAccepted[c].size()), static_cast<int>(c));
    }
    std::sort(byRaw.begin(), byRaw.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    std::vector<Scored> cellScores(cellCount);
    int bestCell = -1, bestScore = 0, secondScore = 0;
    // The continuous stage ranks views of every clustered cell, so at least
    // maxVerifyViews cells are clustered when it will run, and standpointCells
    // for the standpoint search (it verifies one view in each of that many).
    const int minScored = o.continuous ? std::max(o.maxVerifyViews, o.standpointCells) : 0;
    int scored = 0;
    for (const auto& [raw, cell] : byRaw) {
        if (raw <= secondScore && scored >= minScored) {
            break;
        }
        ++scored;
        const std::size_t c = static_cast<std::size_t>(cell);
        cellScores[c] = scoreMatches(views, im, query, locAccepted[c], o.cluster);
        const int s = cellScores[c].supported;
        if (s > bestScore) {
            secondScore = bestScore;
            bestScore = s;
            bestCell = static_cast<int>(c);
        } else if (s > secondScore) {
            secondScore = s;
        }
    }
    if (bestCell < 0 || bestScore < o.minClusteredMatches) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("no geometric fix: best cell has {} clustered matches (need {})",
                                bestScore, o.minClusteredMatches));
    }
    GeometricFix fix;
    fix.queryKeypoints = nq;
    fix.cell = model.cells()[bestCell];
    fix.voteCell = fix.cell;
    fix.cellClusteredMatches = bestScore;
    fix.secondCellClusteredMatches = secondScore;
    // The cell answer: the cell's centre, its precomputed variance.
    fix.binPose.xEastM = im.cellCentreM[bestCell].x;
    fix.binPose.yNorthM = im.cellCentreM[bestCell].y;
    fix.binPose.covariance(0, 0) = im.cellAnswerVar[bestCell];
    fix.binPose.covariance(1, 1) = im.cellAnswerVar[bestCell];
    auto yawOfBestView = [&](std::optional<int> heading) {
        int bestView = -1, bestN = -1;
        for (const auto& [v, n] : cellScores[bestCell].perView) {
            if ((!heading || views[v].headingBin == *heading) && n > bestN) {
                bestN = n;
                bestView = v;
            }
        }
        return bestView >= 0 ? views[bestView].pose.yawRad : 0.0;
    };
    fix.binPose.yawRad = yawOfBestView(std::nullopt);
    fix.binPose.covariance(2, 2) = std::pow(std::numbers::pi, 2) / 3.0;  // unknown: uniform
    if (pastDeadline(o)) {
        fix.budgetExhausted = true;
        fix.note =
            "time budget ran out after the location stage: heading and continuous pose skipped";
        return fix;
    }
    // --- orientation stage ---
    std::vector<Accepted> oriAccepted;
    if (o.search == SearchMode::kIndexed) {
        std::vector<std::vector<Accepted>> per(cellCount);
        indexedMatchCells(im, views, knn, 1, bestCell, o.ratio, per);
        oriAccepted = std::move(per[bestCell]);
    } else {
        linearMatchCell(im, 1, bestCell, queryFloat, o.ratio, oriAccepted);
    }
    const Scored ori = scoreMatches(views, im, query, oriAccepted, o.cluster);
    int bestHeadingN = 0;
    for (const auto& [h, n] : ori.perHeading) {
        if (n > bestHeadingN || (n == bestHeadingN && fix.headingBin && h < *fix.headingBin)) {
            bestHeadingN = n;
            fix.headingBin = h;
        }
    }
    fix.headingClusteredMatches = bestHeadingN;
    if (fix.headingBin) {
        const HeadingBins& hb = model.headingBins();
        if (hb.binWidthRad > 0) {
            fix.binPose.yawRad = wrapAngleRad(hb.binZeroYawRad + *fix.headingBin * hb.binWidthRad);
            fix.binPose.covariance(2, 2) = hb.binWidthRad * hb.binWidthRad / 12.0;
        } else {
            fix.binPose.yawRad = yawOfBestView(fix.headingBin);
        }
    }
    if (!o.continuous) {
        return fix;
    }
    if (pastDeadline(o)) {
        fix.budgetExhausted = true;
        fix.note = "time budget ran out after the orientation stage: continuous pose skipped";
        return fix;
    }
    // --- continuous pose: verify the best-supported views ---
    std::unordered_map<int, int> viewScore = cellScores[bestCell].perView;
    for (std::size_t c = 0; c < cellCount; ++c) {
        for (const auto& [v, n] : cellScores[c].perView) {
            viewScore[v] = std::max(viewScore[v], n);
        }
    }
    for (const auto& [v, n] : ori.perView) {
        viewScore[v] = std::max(viewScore[v], n);
    }
    std::vector<std::pair<int, int>> ranked;  // (score, view)
    for (const auto& [v, n] : viewScore) {
        if (n >= o.cluster.minClusterSize) {
            ranked.emplace_back(n, v);
        }
    }
    std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
    });
    const bool standpointSearch = o.standpointCells > 0;
    // Standpoint search: the best-supported view of each cell, best first,
    // the next view of a cell when its view fails verification, until
    // standpointCells cells have a verified view (at most twice as many tries).
    const int maxTries = standpointSearch ? 2 * o.standpointCells : o.maxVerifyViews;
    std::vector<char> cellVerified(cellCount, 0);
    int cellsVerified = 0;
    std::vector<Verified> ok;
    std::string lastWhy;
    int tried = 0;
    for (const auto& [score, v] : ranked) {
        if (tried >= maxTries || (standpointSearch && cellsVerified >= o.standpointCells)) {
            break;
        }
        if (standpointSearch && cellVerified[im.viewCellIndex[v]]) {
            continue;
        }
        if (pastDeadline(o)) {
            fix.budgetExhausted = true;
            fix.note = fmt::format("time budget ran out after verifying {} views", tried);
            break;
        }
        ++tried;
        std::string why;
        if (auto verified = verifyView(model, v, query, queryFloat, queryIntrinsics, o, why)) {
            cellsVerified += cellVerified[im.viewCellIndex[v]] == 0;
            cellVerified[im.viewCellIndex[v]] = 1;
            ok.push_back(*verified);
            fix.verified.push_back(verified->summary);
        } else {
            lastWhy = fmt::format("view {}: {}", v, why);
        }
        // Early exit: enough verified rotation-only views agree on the
        // heading (each view agrees with itself, so agreeingViews = 1 stops
        // at the first). Only rotation-only views count: their position is
        // the reference's, so more views add nothing, while views with a
        // baseline give bearings and the position needs all of them (on
        // Strecha the early exit over all views doubled the median position
        // error).
        if (!standpointSearch && o.agreeingViews > 0 &&
            static_cast<int>(ok.size()) >= o.agreeingViews) {
            const double tol = degToRad(o.agreeYawDeg);
            int best = 0;
            for (const Verified& a : ok) {
                int n = 0;
                for (const Verified& b : ok) {
                    n += a.summary.rotationOnly && b.summary.rotationOnly &&
                         std::abs(wrapAngleRad(a.summary.yawRad - b.summary.yawRad)) <= tol;
                }
                best = std::max(best, n);
            }
            if (best >= o.agreeingViews) {
                break;
            }
        }
    }
    if (ok.empty()) {
        if (fix.note.empty()) {
            fix.note = fmt::format("no continuous pose: no view passed geometric verification ({})",
                                   lastWhy.empty() ? "no candidate views" : lastWhy);
        }
        return fix;
    }
    if (!standpointSearch) {
        // Heading consensus (LocalizeOptions::consensusYawDeg).
        const double tol = degToRad(o.consensusYawDeg);
        std::vector<Verified> best;
        int bestInliers = -1;
        for (const Verified& a : ok) {
            std::vector<Verified> agree;
            int inliers = 0;
            for (const Verified& b : ok) {
                if (std::abs(wrapAngleRad(a.summary.yawRad - b.summary.yawRad)) <= tol) {
                    agree.push_back(b);
                    inliers += b.summary.inliers;
                }
            }
            if (agree.size() > best.size() ||
                (agree.size() == best.size() && inliers > bestInliers)) {
                best = std::move(agree);
                bestInliers = inliers;
            }
        }
        fix.agreeingViews = static_cast<int>(best.size());
        // A resected pose carries its own check (the points triangulated
        // between references agree with the query's pixels), so it does not
        // need minAgreeingViews.
        Result<SitePose> resected = resectAgreeing(best, model, query, queryIntrinsics, o);
        if (resected) {
            fix.pose = *resected;
            fix.positionSource = PositionSource::kResected;
            return finishPose(std::move(fix), model, o);
        }
        if (o.positionSolve == LocalizeOptions::PositionSolve::kResectionOnly) {
            fix.note = "no continuous pose: " + resected.error().message;
            return fix;
        }
        if (fix.agreeingViews < o.minAgreeingViews) {
            fix.note = fmt::format(
                "no continuous pose: {} verified view{}, at most {} agreeing on the heading within "
                "{:.0f} deg (need {}){}",
                ok.size(), ok.size() == 1 ? "" : "s", fix.agreeingViews, o.consensusYawDeg,
                o.minAgreeingViews,
                o.positionSolve != LocalizeOptions::PositionSolve::kBearings
                    ? "; " + resected.error().message
                    : "");
            return fix;
        }
        ok = std::move(best);
    } else {
        fix.agreeingViews = static_cast<int>(ok.size());
    }
    const Verified* standpoint = nullptr;
    if (standpointSearch) {
        for (const Verified& v : ok) {
            if (v.summary.rotationInliers >= o.minInliers &&
                (standpoint == nullptr ||
                 v.summary.rotationInliers > standpoint->summary.rotationInliers)) {
                standpoint = &v;
            }
        }
    }
    SitePose pose;
    if (standpoint != nullptr) {
        // The query stands where that reference stood: its position (with the
        // cell answer's uncertainty, uniform over the distance to the nearest
        // other cell) and the heading of its pure rotation.
        pose.xEastM = standpoint->refPos().x();
        pose.yNorthM = standpoint->refPos().y();
        pose.yawRad = standpoint->standpointYawRad;
        pose.covariance.block<2, 2>(0, 0) = fix.binPose.covariance.block<2, 2>(0, 0);
        pose.covariance(2, 2) = std::pow(degToRad(0.5), 2);
        fix.positionSource = PositionSource::kStandpoint;
    } else {
        pose = solvePose(ok, o.interpolationPriorWeight, fix.binPose.covariance.block<2, 2>(0, 0));
        if (ok.size() >= 2) {
            fix.positionSource = PositionSource::kTriangulated;
        } else {
            fix.positionSource = PositionSource::kReference;
            pose.covariance.block<2, 2>(0, 0) = fix.binPose.covariance.block<2, 2>(0, 0);
        }
    }
    fix.pose = pose;
    return finishPose(std::move(fix), model, o);
}

Result<GeometricFix> localizeGeometricImage(const GeometricModel& model, const cv::Mat& image,
                                            const FeatureOptions& features,
                                            const CameraIntrinsics& queryIntrinsics,
                                            const LocalizeOptions& options) {
    Result<ImageFeatures> f = extractFeatures(image, features);
    if (!f) {
        return f.error();
    }
    if (pastDeadline(options)) {
        return fail(ErrorCode::kTimeout,
                    "no geometric fix: time budget ran out during SIFT extraction");
    }
    return localizeGeometric(model, *f, queryIntrinsics, options);
}

}  // namespace camploc::localize
