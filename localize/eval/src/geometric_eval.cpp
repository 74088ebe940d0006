// Evaluation of stage 2 on posed public datasets; see geometric_eval.h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/statistics.h>
#include <camploc/core/yaml.h>
#include <camploc/eval/geometric_eval.h>
#include <camploc/mapping/survey.h>

namespace camploc::localize {

namespace {

/// Every whitespace-separated number of a file. With `skipLabels`, tokens
/// ending in ':' are skipped: KITTI's own calib.txt starts each line with
/// its matrix's name ("P0: 707.09 0 601.89 ...").
std::vector<double> readNumbers(const std::filesystem::path& path, bool skipLabels = false) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error(fmt::format("{}: cannot open", path.string()));
    }
    std::vector<double> out;
    std::string token;
    while (in >> token) {
        if (skipLabels && token.size() > 1 && token.back() == ':') {
            continue;
        }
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

struct PoseError {
    double positionM = 0;
    double headingDeg = 0;
};

PoseError poseError(const SitePose& estimate, const SitePose& truth) {
    return {std::hypot(estimate.xEastM - truth.xEastM, estimate.yNorthM - truth.yNorthM),
            std::abs(radToDeg(wrapAngleRad(estimate.yawRad - truth.yawRad)))};
}

/// localizeGeometric with its single-thread wall time in milliseconds.
Result<GeometricFix> timedLocalize(const GeometricModel& model, const ImageFeatures& query,
                                   const CameraIntrinsics& k, const LocalizeOptions& options,
                                   double* ms) {
    const auto t0 = std::chrono::steady_clock::now();
    Result<GeometricFix> fix = localizeGeometric(model, query, k, options);
    *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return fix;
}

/// The error percentiles both summaries report (EvalSummary, GridSummary).
template <typename Summary>
void setErrorPercentiles(Summary& s, const std::vector<double>& positionM,
                         const std::vector<double>& headingDeg, const std::vector<double>& ms) {
    s.medianPositionErrorM = quantile(positionM, 0.5);
    s.p90PositionErrorM = quantile(positionM, 0.9);
    s.medianHeadingErrorDeg = quantile(headingDeg, 0.5);
    s.p90HeadingErrorDeg = quantile(headingDeg, 0.9);
    s.medianStageMs = quantile(ms, 0.5);
}

/// The features of every image, read in grey and passed through `prepare`
/// (index, image: a resize, added noise) first; each image counts one step
/// of `done` for `progress`. An unreadable image or a failed extraction
/// throws, naming the image.
std::vector<ImageFeatures> extractAllFeatures(const std::vector<PosedImage>& images,
                                              const FeatureOptions& features,
                                              const std::function<void(int, cv::Mat&)>& prepare,
                                              int& done, int total, const EvalProgress& progress) {
    std::vector<ImageFeatures> feats(images.size());
    for (std::size_t i = 0; i < images.size(); ++i) {
        const std::string name = images[i].image.string();
        cv::Mat img = cv::imread(name, cv::IMREAD_GRAYSCALE);
        if (img.empty()) {
            throw std::runtime_error(fmt::format("{}: cannot read image", name));
        }
        prepare(static_cast<int>(i), img);
        Result<ImageFeatures> f = extractFeatures(img, features);
        if (!f) {
            throw std::runtime_error(fmt::format("{}: {}", name, f.error().message));
        }
        feats[i] = std::move(f.value());
        if (progress) {
            progress(++done, total);
        }
    }
    return feats;
}

/// What both evaluations record of a fix: the pose (continuous, else the
/// cell-and-bin pose) and its error against the truth.
template <typename Sample>
void setPoseAndError(Sample& s, const GeometricFix& fix) {
    s.continuous = fix.pose.has_value();
    s.estimate = fix.pose ? *fix.pose : fix.binPose;
    const PoseError err = poseError(s.estimate, s.truth);
    s.positionErrorM = err.positionM;
    s.headingErrorDeg = err.headingDeg;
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

static PosedDataset loadStrechaFountainOrThrow(const std::filesystem::path& folder,
                                               double downscale) {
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

Result<PosedDataset> loadStrechaFountain(const std::filesystem::path& folder, double downscale) {
    // The readers below throw on the first bad line or file (ConfigError,
    // std::runtime_error); the loader's callers get a Result like the rest.
    try {
        return loadStrechaFountainOrThrow(folder, downscale);
    } catch (const std::exception& e) {
        return fail(ErrorCode::kInvalidArgument, e.what());
    }
}

static PosedDataset loadKittiSequenceOrThrow(const std::filesystem::path& folder) {
    PosedDataset d;
    d.name = "kitti-" + folder.filename().string();
    d.levelCameras = true;
    const std::vector<double> calib = readNumbers(folder / "calib.txt", true);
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

Result<PosedDataset> loadKittiSequence(const std::filesystem::path& folder) {
    // The readers below throw on the first bad line or file (ConfigError,
    // std::runtime_error); the loader's callers get a Result like the rest.
    try {
        return loadKittiSequenceOrThrow(folder);
    } catch (const std::exception& e) {
        return fail(ErrorCode::kInvalidArgument, e.what());
    }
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
    int total = static_cast<int>(data.images.size());
    for (const auto& f : folds) {
        total += static_cast<int>(f.second.size());
    }
    int done = 0;
    const std::vector<ImageFeatures> feats = extractAllFeatures(
        data.images, features,
        [&](int, cv::Mat& img) {
            if (data.downscale < 1.0) {
                cv::resize(img, img, cv::Size(), data.downscale, data.downscale, cv::INTER_AREA);
            }
        },
        done, total, progress);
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
            const Result<GeometricFix> fix =
                timedLocalize(model, feats[q], data.intrinsics, options, &s.stageMs);
            if (!fix) {
                s.refusal = fix.error().message;
            } else {
                s.fix = true;
                s.answeredReference = fix->cell;
                setPoseAndError(s, *fix);
                s.positionSigmaM = s.estimate.positionSigmaM();
                s.headingSigmaDeg = radToDeg(s.estimate.yawSigmaRad());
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
    setErrorPercentiles(s, pos, yaw, ms);
    return s;
}

// ---------------------------------------------------------------------------
// Grid evaluation

static GridDataset loadSurveyGridOrThrow(const std::filesystem::path& surveyFolder,
                                         const std::string& grid) {
    const SurveyManifest manifest = loadSurveyManifest(surveyFolder / "manifest.csv");
    GridDataset d;
    d.name = grid;
    std::set<std::string> names;
    int headings = 0;
    for (const SurveyImage& img : manifest.images) {
        if (!img.gridLabel) {
            continue;
        }
        names.insert(img.gridLabel->grid);
        if (img.gridLabel->grid != grid) {
            continue;
        }
        if (!img.pose) {
            throw std::runtime_error(fmt::format("{}: grid image {} has no pose",
                                                 (surveyFolder / "manifest.csv").string(),
                                                 img.image.string()));
        }
        d.images.push_back({manifest.imagePath(img), *img.pose});
        d.cells.push_back(img.gridLabel->cell);
        d.headingBins.push_back(img.gridLabel->headingBin);
        headings = std::max(headings, img.gridLabel->headingBin + 1);
    }
    if (d.images.empty()) {
        std::string list;
        for (const std::string& n : names) {
            list += (list.empty() ? "" : ", ") + n;
        }
        throw std::runtime_error(fmt::format("{}: no images of grid '{}' (grids present: {})",
                                             (surveyFolder / "manifest.csv").string(), grid,
                                             list.empty() ? "none" : list));
    }
    // Bin k's yaw: binZero + k * width, with binZero the circular mean of the
    // labelled poses' offsets (the survey's grids start at east).
    d.bins.binWidthRad = 2.0 * std::numbers::pi / headings;
    double s = 0, c = 0;
    for (std::size_t i = 0; i < d.images.size(); ++i) {
        const double off = d.images[i].pose.yawRad - d.headingBins[i] * d.bins.binWidthRad;
        s += std::sin(off);
        c += std::cos(off);
    }
    d.bins.binZeroYawRad = std::atan2(s, c);

    const std::filesystem::path camPath = surveyFolder / "camera.yaml";
    YamlMap top = loadYamlFile(camPath);
    YamlMap cam = top.required("camera").asMap();
    cam.ignore("model");
    cam.ignore("width_px");
    cam.ignore("height_px");
    cam.ignore("height_m");
    cam.ignore("pitch_deg");
    d.intrinsics = parseCameraIntrinsics(cam);
    cam.finish();
    return d;
}

Result<GridDataset> loadSurveyGrid(const std::filesystem::path& surveyFolder,
                                   const std::string& grid) {
    // The readers below throw on the first bad line or file (ConfigError,
    // std::runtime_error); the loader's callers get a Result like the rest.
    try {
        return loadSurveyGridOrThrow(surveyFolder, grid);
    } catch (const std::exception& e) {
        return fail(ErrorCode::kInvalidArgument, e.what());
    }
}

std::vector<std::pair<std::vector<int>, std::vector<int>>> stratifiedFolds(
    const std::vector<int>& cells, const std::vector<int>& headingBins, int k, std::uint64_t seed) {
    if (k < 2 || cells.size() != headingBins.size()) {
        throw std::runtime_error(
            fmt::format("stratifiedFolds: need k >= 2 and one heading per cell label (k = {})", k));
    }
    std::map<std::pair<int, int>, std::vector<int>> groups;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        groups[{cells[i], headingBins[i]}].push_back(static_cast<int>(i));
    }
    std::mt19937_64 rng(seed);
    std::vector<int> fold(cells.size(), 0);
    // The deal continues across the groups of a cell, so a cell with fewer
    // than k images per heading still spreads over all folds.
    std::map<int, int> next;
    for (auto& [key, members] : groups) {
        std::shuffle(members.begin(), members.end(), rng);
        int& n = next[key.first];
        for (int i : members) {
            fold[i] = n++ % k;
        }
    }
    std::vector<std::pair<std::vector<int>, std::vector<int>>> out(k);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        for (int f = 0; f < k; ++f) {
            (f == fold[i] ? out[f].second : out[f].first).push_back(static_cast<int>(i));
        }
    }
    return out;
}

cv::Mat addGaussianNoise(const cv::Mat& image, double variance, std::uint64_t seed) {
    cv::Mat f;
    image.convertTo(f, CV_32F, 1.0 / 255.0);
    cv::Mat noise(f.size(), f.type());
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, std::sqrt(variance));
    f += noise;
    cv::Mat out;
    f.convertTo(out, CV_8U, 255.0);  // saturating: clips to [0, 255]
    return out;
}

std::vector<GridSample> evaluateGrid(const GridDataset& data, const GridEvalOptions& grid,
                                     const FeatureOptions& features, const LocalizeOptions& options,
                                     const EvalProgress& progress) {
    const int n = static_cast<int>(data.images.size());
    const auto folds = stratifiedFolds(data.cells, data.headingBins, grid.folds, grid.seed);
    const int total = 2 * n;
    int done = 0;
    const std::vector<ImageFeatures> feats = extractAllFeatures(
        data.images, features,
        [&](int i, cv::Mat& img) {
            if (grid.noiseVariance > 0) {
                img = addGaussianNoise(img, grid.noiseVariance, grid.seed * 1000003u + i);
            }
        },
        done, total, progress);
    std::vector<GridSample> out;
    for (std::size_t fi = 0; fi < folds.size(); ++fi) {
        const auto& [refs, queries] = folds[fi];
        std::vector<ReferenceView> views;
        for (int r : refs) {
            ReferenceView v;
            v.pose = data.images[r].pose;
            v.cell = data.cells[r];
            v.headingBin = data.headingBins[r];
            v.features = feats[r];
            views.push_back(std::move(v));
        }
        const GeometricModel model(std::move(views), data.intrinsics, grid.model, data.bins);
        for (int q : queries) {
            GridSample s;
            s.image = q;
            s.fold = static_cast<int>(fi);
            s.cell = data.cells[q];
            s.headingBin = data.headingBins[q];
            s.truth = data.images[q].pose;
            const Result<GeometricFix> fix =
                timedLocalize(model, feats[q], data.intrinsics, options, &s.stageMs);
            if (!fix) {
                s.refusal = fix.error().message;
            } else {
                s.fix = true;
                s.estimatedCell = fix->cell;
                s.estimatedHeadingBin = fix->headingBin.value_or(-1);
                s.voteCell = fix->voteCell;
                s.poseCell = fix->poseCell.value_or(-1);
                s.cellClusteredMatches = fix->cellClusteredMatches;
                s.secondCellClusteredMatches = fix->secondCellClusteredMatches;
                for (const VerifiedView& v : fix->verified) {
                    s.verifiedViews +=
                        fmt::format("{}{}:{}:{}:{}", s.verifiedViews.empty() ? "" : " ",
                                    model.views()[v.view].cell, v.inliers, v.rotationInliers,
                                    v.rotationOnly ? 'r' : 't');
                }
                setPoseAndError(s, *fix);
            }
            out.push_back(std::move(s));
            if (progress) {
                progress(++done, total);
            }
        }
    }
    return out;
}

GridSummary summarizeGrid(const std::vector<GridSample>& samples) {
    GridSummary s;
    std::vector<double> pos, yaw, ms;
    int loc = 0, vote = 0, ori = 0;
    for (const GridSample& e : samples) {
        ++s.queries;
        ms.push_back(e.stageMs);
        if (!e.fix) {
            continue;
        }
        ++s.fixes;
        s.continuous += e.continuous;
        loc += e.estimatedCell == e.cell;
        vote += e.voteCell == e.cell;
        ori += e.estimatedHeadingBin == e.headingBin;
        pos.push_back(e.positionErrorM);
        yaw.push_back(e.headingErrorDeg);
    }
    const double q = std::max(1, s.queries);
    s.locationAccuracy = loc / q;
    s.voteLocationAccuracy = vote / q;
    s.orientationAccuracy = ori / q;
    setErrorPercentiles(s, pos, yaw, ms);
    return s;
}

}  // namespace camploc::localize
