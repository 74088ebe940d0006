// Evaluation of stage 2 on posed public datasets; see geometric_eval.h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/localize/geometric_eval.h>

namespace camploc::localize {

namespace {

std::vector<double> readNumbers(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error(fmt::format("{}: cannot open", path.string()));
    }
    std::vector<double> out;
    std::string token;
    while (in >> token) {
        try {
            std::size_t used = 0;
            out.push_back(std::stod(token, &used));
            if (used != token.size()) {
                throw std::invalid_argument(token);
            }
        } catch (const std::exception&) {
            throw std::runtime_error(
                fmt::format("{}: expected a number, found '{}'", path.string(), token));
        }
    }
    return out;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) {
        return std::nan("");
    }
    std::sort(v.begin(), v.end());
    // Linear interpolation between closest ranks.
    const double pos = p * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

std::vector<SitePose> levelPoses(const std::vector<cv::Matx33d>& r,
                                 const std::vector<cv::Vec3d>& centres) {
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (const cv::Matx33d& m : r) {
        up += Eigen::Vector3d(-m(0, 1), -m(1, 1), -m(2, 1));
    }
    if (up.norm() < 1e-9) {
        throw std::runtime_error("levelPoses: camera up axes cancel out; no vertical");
    }
    up.normalize();
    Eigen::Vector3d east = Eigen::Vector3d::UnitX() - up.x() * up;
    if (east.norm() < 1e-3) {
        east = Eigen::Vector3d::UnitY() - up.y() * up;
    }
    east.normalize();
    const Eigen::Vector3d north = up.cross(east);
    std::vector<SitePose> out;
    for (std::size_t i = 0; i < r.size(); ++i) {
        const Eigen::Vector3d c(centres[i][0], centres[i][1], centres[i][2]);
        const Eigen::Vector3d f(r[i](0, 2), r[i](1, 2), r[i](2, 2));
        SitePose p;
        p.xEastM = c.dot(east);
        p.yNorthM = c.dot(north);
        p.yawRad = std::atan2(f.dot(north), f.dot(east));
        out.push_back(p);
    }
    return out;
}

PosedDataset loadStrechaFountain(const std::filesystem::path& folder, double downscale) {
    if (!(downscale > 0 && downscale <= 1)) {
        throw std::runtime_error(fmt::format("downscale must be in (0, 1], got {}", downscale));
    }
    PosedDataset d;
    d.name = "strecha-fountain-P11";
    d.downscale = downscale;
    std::vector<cv::Matx33d> rs;
    std::vector<cv::Vec3d> cs;
    for (int i = 0;; ++i) {
        const std::string stem = fmt::format("{:04d}.jpg", i);
        const auto cam = folder / "gt_dense_cameras" / (stem + ".camera");
        if (!std::filesystem::exists(cam)) {
            break;
        }
        const std::vector<double> v = readNumbers(cam);
        if (v.size() != 26) {
            throw std::runtime_error(
                fmt::format("{}: expected 26 numbers (K, distortion, R, t, size), found {}",
                            cam.string(), v.size()));
        }
        if (i == 0) {
            d.intrinsics = CameraIntrinsics{v[0], v[4], v[2], v[5]}.scaled(downscale);
        }
        rs.emplace_back(v[12], v[13], v[14], v[15], v[16], v[17], v[18], v[19], v[20]);
        cs.emplace_back(v[21], v[22], v[23]);
        d.images.push_back({folder / "images" / stem, {}});
    }
    if (d.images.size() < 3) {
        throw std::runtime_error(
            fmt::format("{}: expected gt_dense_cameras/NNNN.jpg.camera files (found {})",
                        folder.string(), d.images.size()));
    }
    const auto poses = levelPoses(rs, cs);
    for (std::size_t i = 0; i < poses.size(); ++i) {
        d.images[i].pose = poses[i];
    }
    return d;
}

PosedDataset loadKittiSequence(const std::filesystem::path& folder) {
    PosedDataset d;
    d.name = "kitti-" + folder.filename().string();
    const std::vector<double> calib = readNumbers(folder / "calib.txt");
    if (calib.size() < 12) {
        throw std::runtime_error(
            fmt::format("{}: expected a 3x4 projection matrix", (folder / "calib.txt").string()));
    }
    d.intrinsics = CameraIntrinsics{calib[0], calib[5], calib[2], calib[6]};
    const std::vector<double> p = readNumbers(folder / "poses.txt");
    if (p.empty() || p.size() % 12 != 0) {
        throw std::runtime_error(fmt::format("{}: expected 12 numbers per line, found {} numbers",
                                             (folder / "poses.txt").string(), p.size()));
    }
    std::vector<cv::Matx33d> rs;
    std::vector<cv::Vec3d> cs;
    for (std::size_t i = 0; i < p.size() / 12; ++i) {
        const double* m = &p[i * 12];
        rs.emplace_back(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
        cs.emplace_back(m[3], m[7], m[11]);
        d.images.push_back({folder / "image_l" / fmt::format("{:06d}.png", i), {}});
    }
    const auto poses = levelPoses(rs, cs);
    for (std::size_t i = 0; i < poses.size(); ++i) {
        d.images[i].pose = poses[i];
    }
    return d;
}

std::vector<std::pair<std::vector<int>, std::vector<int>>> leaveOneOutFolds(int n) {
    std::vector<std::pair<std::vector<int>, std::vector<int>>> folds;
    for (int q = 0; q < n; ++q) {
        std::vector<int> refs;
        for (int i = 0; i < n; ++i) {
            if (i != q) {
                refs.push_back(i);
            }
        }
        folds.push_back({refs, {q}});
    }
    return folds;
}

std::vector<std::pair<std::vector<int>, std::vector<int>>> alternateFolds(int n) {
    std::vector<int> refs, queries;
    for (int i = 0; i < n; ++i) {
        (i % 2 == 0 ? refs : queries).push_back(i);
    }
    return {{refs, queries}};
}

std::vector<EvalSample> evaluatePosedDataset(
    const PosedDataset& data,
    const std::vector<std::pair<std::vector<int>, std::vector<int>>>& folds,
    const FeatureOptions& features, const LocalizeOptions& options, const EvalProgress& progress) {
    const int n = static_cast<int>(data.images.size());
    std::vector<ImageFeatures> feats(n);
    int total = n;
    for (const auto& f : folds) {
        total += static_cast<int>(f.second.size());
    }
    int done = 0;
    for (int i = 0; i < n; ++i) {
        cv::Mat img = cv::imread(data.images[i].image.string(), cv::IMREAD_GRAYSCALE);
        if (img.empty()) {
            throw std::runtime_error(
                fmt::format("{}: cannot read image", data.images[i].image.string()));
        }
        if (data.downscale < 1.0) {
            cv::resize(img, img, cv::Size(), data.downscale, data.downscale, cv::INTER_AREA);
        }
        Result<ImageFeatures> f = extractFeatures(img, features);
        if (!f) {
            throw std::runtime_error(
                fmt::format("{}: {}", data.images[i].image.string(), f.error().message));
        }
        feats[i] = std::move(f.value());
        if (progress) {
            progress(++done, total);
        }
    }
    std::vector<EvalSample> out;
    for (const auto& [refs, queries] : folds) {
        std::vector<ReferenceView> views;
        for (int r : refs) {
            ReferenceView v;
            v.pose = data.images[r].pose;
            v.cell = r;
            v.headingBin = 0;
            v.features = feats[r];
            views.push_back(std::move(v));
        }
        const GeometricModel model(std::move(views), data.intrinsics, ModelOptions{});
        for (int q : queries) {
            EvalSample s;
            s.image = q;
            s.truth = data.images[q].pose;
            double best = std::numeric_limits<double>::infinity();
            for (int r : refs) {
                const double dist = std::hypot(data.images[r].pose.xEastM - s.truth.xEastM,
                                               data.images[r].pose.yNorthM - s.truth.yNorthM);
                if (dist < best) {
                    best = dist;
                    s.nearestReference = r;
                }
            }
            const auto t0 = std::chrono::steady_clock::now();
            const Result<GeometricFix> fix =
                localizeGeometric(model, feats[q], data.intrinsics, options);
            s.stageMs =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            if (!fix) {
                s.refusal = fix.error().message;
            } else {
                s.fix = true;
                s.answeredReference = fix->cell;
                const SitePose& est = fix->pose ? *fix->pose : fix->binPose;
                s.continuous = fix->pose.has_value();
                s.estimate = est;
                s.positionErrorM =
                    std::hypot(est.xEastM - s.truth.xEastM, est.yNorthM - s.truth.yNorthM);
                s.headingErrorDeg = std::abs(radToDeg(wrapAngleRad(est.yawRad - s.truth.yawRad)));
                s.positionSigmaM = est.positionSigmaM();
                s.headingSigmaDeg = radToDeg(est.yawSigmaRad());
            }
            out.push_back(std::move(s));
            if (progress) {
                progress(++done, total);
            }
        }
    }
    return out;
}

EvalSummary summarize(const std::vector<EvalSample>& samples) {
    EvalSummary s;
    std::vector<double> pos, yaw, ms;
    for (const EvalSample& e : samples) {
        ++s.queries;
        ms.push_back(e.stageMs);
        if (!e.fix) {
            continue;
        }
        ++s.fixes;
        s.continuous += e.continuous;
        s.nearestReferenceChosen += e.answeredReference == e.nearestReference;
        pos.push_back(e.positionErrorM);
        yaw.push_back(e.headingErrorDeg);
    }
    s.medianPositionErrorM = percentile(pos, 0.5);
    s.p90PositionErrorM = percentile(pos, 0.9);
    s.medianHeadingErrorDeg = percentile(yaw, 0.5);
    s.p90HeadingErrorDeg = percentile(yaw, 0.9);
    s.medianStageMs = percentile(ms, 0.5);
    return s;
}

}  // namespace camploc::localize
