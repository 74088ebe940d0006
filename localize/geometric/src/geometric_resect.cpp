// Resection of the query from points triangulated between posed references;
// see resectFromPosedViews in geometric.h.
#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>

#include <camploc/geometric/geometric.h>

#include "geometric_impl.h"

namespace camploc::localize {

namespace {

// World (site) frame: x east, y north, z up, the references' cameras at z = 0.
// Camera frame: x right, y down, z forward. A level camera with yaw psi (CCW
// from east) has world-to-camera rotation rows right, down, forward.
cv::Matx33d levelRotation(double yawRad) {
    const double c = std::cos(yawRad), s = std::sin(yawRad);
    return {s, -c, 0.0, 0.0, 0.0, -1.0, c, s, 0.0};
}

cv::Matx34d projection(const CameraIntrinsics& k, const SitePose& pose) {
    const cv::Matx33d r = levelRotation(pose.yawRad);
    const cv::Vec3d centre(pose.xEastM, pose.yNorthM, 0.0);
    const cv::Vec3d t = -(r * centre);
    cv::Matx34d rt;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            rt(i, j) = r(i, j);
        }
        rt(i, 3) = t[i];
    }
    return k.matrix() * rt;
}

// World point x in the frame of a level camera at (cx, cy, 0) with yaw.
cv::Vec3d inLevelCamera(double cx, double cy, double yawRad, const cv::Point3d& x) {
    return levelRotation(yawRad) * cv::Vec3d(x.x - cx, x.y - cy, x.z);
}

// Pixel of world point x seen by a level camera at (cx, cy, 0) with yaw; false
// behind the camera.
bool projectLevel(const CameraIntrinsics& k, double cx, double cy, double yawRad,
                  const cv::Point3d& x, cv::Point2d& px) {
    const cv::Vec3d c = inLevelCamera(cx, cy, yawRad, x);
    if (c[2] <= 1e-6) {
        return false;
    }
    px = {k.fxPx * c[0] / c[2] + k.cxPx, k.fyPx * c[1] / c[2] + k.cyPx};
    return true;
}

// d(pixel)/d(world point) of a level camera at (cx, cy, 0) with yaw.
Eigen::Matrix<double, 2, 3> projectionJacobian(const CameraIntrinsics& k, double cx, double cy,
                                               double yawRad, const cv::Point3d& x) {
    const cv::Vec3d c = inLevelCamera(cx, cy, yawRad, x);
    Eigen::Matrix<double, 2, 3> dPixel;
    dPixel << k.fxPx / c[2], 0.0, -k.fxPx * c[0] / (c[2] * c[2]), 0.0, k.fyPx / c[2],
        -k.fyPx * c[1] / (c[2] * c[2]);
    Eigen::Matrix3d rot;
    cv::cv2eigen(levelRotation(yawRad), rot);
    return dPixel * rot;
}

// Planar (x, y, yaw) reprojection residuals for cv::LMSolver, Jacobian by
// central differences (three parameters; the analytic form adds code, not
// accuracy). OpenCV's resection estimates all six degrees of freedom, while
// the camera here is level at the references' height, which makes the
// position better conditioned along the line of the references.
class PlanarReprojection : public cv::LMSolver::Callback {
public:
    PlanarReprojection(const CameraIntrinsics& k, const std::vector<cv::Point3d>& world,
                       const std::vector<cv::Point2d>& px)
        : k_(k), world_(world), px_(px) {}

    bool residuals(const double* p, double* out) const {
        for (std::size_t i = 0; i < world_.size(); ++i) {
            cv::Point2d q;
            if (!projectLevel(k_, p[0], p[1], p[2], world_[i], q)) {
                return false;
            }
            out[2 * i] = q.x - px_[i].x;
            out[2 * i + 1] = q.y - px_[i].y;
        }
        return true;
    }

    bool compute(cv::InputArray param, cv::OutputArray err, cv::OutputArray jac) const override {
        const cv::Mat p = param.getMat();
        const double x[3] = {p.at<double>(0), p.at<double>(1), p.at<double>(2)};
        const int m = 2 * static_cast<int>(world_.size());
        err.create(m, 1, CV_64F);
        cv::Mat e = err.getMat();
        if (!residuals(x, e.ptr<double>())) {
            return false;
        }
        if (jac.needed()) {
            jac.create(m, 3, CV_64F);
            cv::Mat j = jac.getMat();
            std::vector<double> plus(m), minus(m);
            for (int c = 0; c < 3; ++c) {
                const double h = c < 2 ? 1e-4 : 1e-6;
                double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
                xp[c] += h;
                xm[c] -= h;
                if (!residuals(xp, plus.data()) || !residuals(xm, minus.data())) {
                    return false;
                }
                for (int r = 0; r < m; ++r) {
                    j.at<double>(r, c) = (plus[r] - minus[r]) / (2.0 * h);
                }
            }
        }
        return true;
    }

private:
    const CameraIntrinsics& k_;
    const std::vector<cv::Point3d>& world_;
    const std::vector<cv::Point2d>& px_;
};

struct Triangulated {
    cv::Point3d world;
    double parallaxRad = 0.0;
    /// The point's covariance per unit pixel variance in the two references:
    /// (A^T A)^-1, A the 4x3 Jacobian of both projections.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

}  // namespace

Result<Resection> resectFromPosedViews(const std::vector<PosedMatches>& references,
                                       const CameraIntrinsics& referenceIntrinsics,
                                       const std::vector<cv::Point2f>& queryPx,
                                       const CameraIntrinsics& queryIntrinsics,
                                       const ResectionOptions& o) {
    if (!referenceIntrinsics.valid() || !queryIntrinsics.valid()) {
        return fail(ErrorCode::kInvalidArgument, "resection: invalid intrinsics");
    }
    for (const PosedMatches& r : references) {
        if (r.features == nullptr) {
            return fail(ErrorCode::kInvalidArgument, "resection: a reference without features");
        }
    }
    // Per query keypoint, the point (from any pair) with the widest angle
    // between its rays. Only the keypoints of a reference that the query
    // matched are matched against the other reference (a few dozen rows
    // instead of the whole view: on KITTI's 1500 keypoints that is most of
    // the cost).
    std::map<int, Triangulated> points;
    int pairs = 0;
    cv::BFMatcher matcher(cv::NORM_L2);
    // Each reference is the train side of up to pairedWith pairs (and more
    // as a neighbour of others): its descriptors as floats once, not per pair.
    std::vector<cv::Mat> trainFloat;
    trainFloat.reserve(references.size());
    for (const PosedMatches& r : references) {
        trainFloat.push_back(floatDescriptors(r.features->descriptors));
    }
    for (std::size_t s = 0; s < references.size(); ++s) {
        const PosedMatches& rs = references[s];
        if (rs.matches.empty()) {
            continue;
        }
        std::vector<int> rows;  // rs's matched keypoints, ascending, once each
        for (const auto& [q, k] : rs.matches) {
            if (k >= 0 && k < rs.features->descriptors.rows) {
                rows.push_back(k);
            }
        }
        std::sort(rows.begin(), rows.end());
        rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
        if (rows.empty()) {
            continue;
        }
        const cv::Mat& all = trainFloat[s];
        cv::Mat subsetFloat(static_cast<int>(rows.size()), all.cols, all.type());
        for (std::size_t i = 0; i < rows.size(); ++i) {
            all.row(rows[i]).copyTo(subsetFloat.row(static_cast<int>(i)));
        }
        // The pairedWith nearest other references at least minBaselineM away.
        std::vector<std::pair<double, std::size_t>> others;
        for (std::size_t t = 0; t < references.size(); ++t) {
            const SitePose& pt = references[t].pose;
            const double d = std::hypot(rs.pose.xEastM - pt.xEastM, rs.pose.yNorthM - pt.yNorthM);
            if (t != s && d >= o.minBaselineM && references[t].features->descriptors.rows >= 2) {
                others.emplace_back(d, t);
            }
        }
        std::sort(others.begin(), others.end());
        if (static_cast<int>(others.size()) > o.pairedWith) {
            others.resize(static_cast<std::size_t>(std::max(0, o.pairedWith)));
        }
        std::map<int, Triangulated> ofS;  // rs keypoint -> point
        for (const auto& [distance, t] : others) {
            const PosedMatches& rt = references[t];
            const SitePose& ps = rs.pose;
            const SitePose& pt = rt.pose;
            ++pairs;
            std::vector<std::vector<cv::DMatch>> knn;
            matcher.knnMatch(subsetFloat, trainFloat[t], knn, 2);
            std::vector<int> ks;
            std::vector<cv::Point2d> xs, xt;
            for (const auto& m : knn) {
                if (m.size() == 2 && m[0].distance < o.ratio * m[1].distance) {
                    ks.push_back(rows[m[0].queryIdx]);
                    xs.emplace_back(rs.features->keypoints[rows[m[0].queryIdx]].pt);
                    xt.emplace_back(rt.features->keypoints[m[0].trainIdx].pt);
                }
            }
            if (ks.empty()) {
                continue;
            }
            cv::Mat h;
            cv::triangulatePoints(projection(referenceIntrinsics, ps),
                                  projection(referenceIntrinsics, pt), xs, xt, h);
            h.convertTo(h, CV_64F);
            for (std::size_t i = 0; i < ks.size(); ++i) {
                const int col = static_cast<int>(i);
                const double w = h.at<double>(3, col);
                if (std::abs(w) < 1e-12) {
                    continue;
                }
                const cv::Point3d x(h.at<double>(0, col) / w, h.at<double>(1, col) / w,
                                    h.at<double>(2, col) / w);
                cv::Point2d r1, r2;
                if (!projectLevel(referenceIntrinsics, ps.xEastM, ps.yNorthM, ps.yawRad, x, r1) ||
                    !projectLevel(referenceIntrinsics, pt.xEastM, pt.yNorthM, pt.yawRad, x, r2) ||
                    cv::norm(r1 - xs[i]) > o.thresholdPx || cv::norm(r2 - xt[i]) > o.thresholdPx) {
                    continue;
                }
                const Eigen::Vector3d d1 =
                    Eigen::Vector3d(x.x - ps.xEastM, x.y - ps.yNorthM, x.z).normalized();
                const Eigen::Vector3d d2 =
                    Eigen::Vector3d(x.x - pt.xEastM, x.y - pt.yNorthM, x.z).normalized();
                const double parallax = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
                if (parallax < degToRad(o.minParallaxDeg)) {
                    continue;
                }
                Eigen::Matrix<double, 4, 3> a;
                a.topRows<2>() =
                    projectionJacobian(referenceIntrinsics, ps.xEastM, ps.yNorthM, ps.yawRad, x);
                a.bottomRows<2>() =
                    projectionJacobian(referenceIntrinsics, pt.xEastM, pt.yNorthM, pt.yawRad, x);
                const Triangulated tri{x, parallax, (a.transpose() * a).inverse()};
                auto [it, inserted] = ofS.try_emplace(ks[i], tri);
                if (!inserted && parallax > it->second.parallaxRad) {
                    it->second = tri;
                }
            }
        }
        for (const auto& [q, k] : rs.matches) {
            auto it = ofS.find(k);
            if (it == ofS.end()) {
                continue;
            }
            auto [pt, inserted] = points.try_emplace(q, it->second);
            if (!inserted && it->second.parallaxRad > pt->second.parallaxRad) {
                pt->second = it->second;
            }
        }
    }
    if (pairs == 0) {
        return fail(
            ErrorCode::kUnavailable,
            fmt::format("resection: no two references {:.1f} m apart or more", o.minBaselineM));
    }
    const int need = std::max(6, o.minPoints);
    if (static_cast<int>(points.size()) < need) {
        return fail(
            ErrorCode::kUnavailable,
            fmt::format("resection: {} 2D-3D correspondences (need {})", points.size(), need));
    }
    std::vector<cv::Point3d> world;
    std::vector<Eigen::Matrix3d> pointCovariance;
    std::vector<cv::Point2d> px;
    for (const auto& [q, t] : points) {
        if (q < 0 || q >= static_cast<int>(queryPx.size())) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("resection: query keypoint {} out of range", q));
        }
        world.push_back(t.world);
        pointCovariance.push_back(t.covariance);
        px.emplace_back(queryPx[q]);
    }
    cv::Mat rvec, tvec;
    std::vector<int> inl;
    const bool found =
        cv::solvePnPRansac(world, px, queryIntrinsics.matrix(), cv::noArray(), rvec, tvec, false,
                           200, static_cast<float>(o.thresholdPx), 0.999, inl, cv::SOLVEPNP_AP3P);
    if (!found || static_cast<int>(inl.size()) < need) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("resection: {} of {} points consistent (need {})", inl.size(),
                                world.size(), need));
    }
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    // The camera's down axis (row 1 of world-to-camera) against world down.
    const double tilt = std::acos(std::clamp(-r(1, 2), -1.0, 1.0));
    if (tilt > degToRad(o.maxTiltDeg)) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("resection: the free fit tilts the camera by {:.0f} deg (at most "
                                "{:.0f})",
                                radToDeg(tilt), o.maxTiltDeg));
    }
    const cv::Vec3d centre = -(r.t() * cv::Vec3d(tvec));
    cv::Mat param = (cv::Mat_<double>(3, 1) << centre[0], centre[1], std::atan2(r(2, 1), r(2, 0)));
    std::vector<cv::Point3d> w;
    std::vector<cv::Point2d> p;
    for (int i : inl) {
        w.push_back(world[i]);
        p.push_back(px[i]);
    }
    // The fit is unweighted: weighting each point by the covariance below
    // made the estimate worse on both the demo (0.42 -> 0.48 m median) and
    // KITTI (0.012 -> 0.023 m), so that covariance is used only for the
    // pose's uncertainty (a sandwich estimate).
    auto callback = cv::makePtr<PlanarReprojection>(queryIntrinsics, w, p);
    cv::Ptr<cv::LMSolver> lm = cv::LMSolver::create(callback, 50);
    lm->run(param);
    cv::Mat err, jac;
    if (!callback->compute(param, err, jac)) {
        return fail(ErrorCode::kUnavailable,
                    "resection: the planar fit put points behind the camera");
    }
    // Each inlier's pixel covariance in the query: the keypoint noise plus
    // the triangulated point's own uncertainty projected into the query
    // (short survey baselines leave far points uncertain in depth).
    const double var = o.pixelSigmaPx * o.pixelSigmaPx;
    const double yaw = param.at<double>(2);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();    // J^T J
    Eigen::Matrix3d mid = Eigen::Matrix3d::Zero();  // J^T C J
    double chi2 = 0.0;                              // residuals in the metric of C
    double sse = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        const int row = 2 * static_cast<int>(i);
        Eigen::Matrix<double, 2, 3> ji;
        for (int c = 0; c < 3; ++c) {
            ji(0, c) = jac.at<double>(row, c);
            ji(1, c) = jac.at<double>(row + 1, c);
        }
        const Eigen::Vector2d e(err.at<double>(row), err.at<double>(row + 1));
        const Eigen::Matrix<double, 2, 3> jx = projectionJacobian(
            queryIntrinsics, param.at<double>(0), param.at<double>(1), yaw, w[i]);
        const Eigen::Matrix2d c =
            var * (Eigen::Matrix2d::Identity() + jx * pointCovariance[inl[i]] * jx.transpose());
        h += ji.transpose() * ji;
        mid += ji.transpose() * c * ji;
        chi2 += e.dot(c.ldlt().solve(e));
        sse += e.squaredNorm();
    }
    // Chi-square per degree of freedom scales the covariance up when the
    // scatter exceeds the model, never down.
    const int m = err.rows;
    const double scale = std::max(chi2 / std::max(1, m - 3), 1.0);
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(h);
    if (lu.rank() < 3) {
        return fail(ErrorCode::kUnavailable, "resection: the points do not fix x, y and yaw");
    }
    const Eigen::Matrix3d hInv = lu.inverse();
    Resection out;
    out.pose.xEastM = param.at<double>(0);
    out.pose.yNorthM = param.at<double>(1);
    out.pose.yawRad = wrapAngleRad(yaw);
    out.pose.covariance = scale * hInv * mid * hInv;
    if (!out.pose.covariance.allFinite() || !std::isfinite(out.pose.xEastM) ||
        !std::isfinite(out.pose.yNorthM) || !std::isfinite(out.pose.yawRad)) {
        return fail(ErrorCode::kUnavailable, "resection: the fit did not converge");
    }
    out.points = static_cast<int>(world.size());
    out.inliers = static_cast<int>(inl.size());
    out.rmsPx = std::sqrt(sse / std::max<std::size_t>(1, w.size()));
    return out;
}

}  // namespace camploc::localize
