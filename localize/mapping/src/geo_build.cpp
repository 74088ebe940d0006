#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <thread>

#include <fmt/format.h>

#include <camploc/core/parallel.h>
#include <camploc/core/pose.h>
#include <camploc/core/yaml.h>
#include <camploc/mapping/geo_build.h>
#include <camploc/mapping/topo_build.h>

namespace camploc::localize {

namespace {

/// Free posed views get cell labels from here on, clear of any grid's cells.
constexpr int kFreeViewCellBase = 1'000'000;

/// One image chosen as a reference view of a place.
struct PlannedView {
    std::size_t image = 0;  ///< survey index
    int cell = 0;
    int headingBin = 0;
};

struct PlannedPlace {
    std::vector<PlannedView> views;
    HeadingBins bins;
    int maxFeatures = 0;
};

/// Chooses the views of one place (survey indices of its posed images) and
/// labels them.
PlannedPlace planPlace(const SurveyManifest& survey, const Place& place,
                       const std::vector<std::size_t>& images, const FeatureOptions& features,
                       const ModelOptions& model) {
    PlannedPlace out;
    // Grid cells of successive grids of the place get consecutive labels.
    std::map<std::string, int> gridOffset;
    int offset = 0;
    for (const SurveyGrid& g : place.grids) {
        gridOffset[g.name] = offset;
        offset += g.cellCount();
    }
    const int headings = place.grids.empty() ? 0 : place.grids.front().headings;
    if (headings > 0) {
        out.bins.binZeroYawRad = 0.0;
        out.bins.binWidthRad = 2.0 * std::numbers::pi / headings;
    }
    std::vector<SitePose> poses;
    poses.reserve(images.size());
    for (std::size_t i : images) {
        poses.push_back(*survey.images[i].pose);
    }
    const std::vector<std::size_t> chosen = samplePosesFarthest(poses, model.maxViewsPerPlace);
    std::vector<std::size_t> order(chosen.begin(), chosen.end());
    std::sort(order.begin(), order.end());  // keep survey order inside the model
    for (std::size_t k : order) {
        const std::size_t i = images[k];
        const SurveyImage& img = survey.images[i];
        PlannedView v;
        v.image = i;
        const auto grid = img.gridLabel ? gridOffset.find(img.gridLabel->grid) : gridOffset.end();
        const bool sameBins =
            grid != gridOffset.end() &&
            std::find_if(place.grids.begin(), place.grids.end(), [&](const SurveyGrid& g) {
                return g.name == img.gridLabel->grid && g.headings == headings;
            }) != place.grids.end();
        if (grid != gridOffset.end()) {
            v.cell = grid->second + img.gridLabel->cell;
        } else {
            v.cell = kFreeViewCellBase + static_cast<int>(k);
        }
        if (sameBins) {
            v.headingBin = img.gridLabel->headingBin;
        } else if (headings > 0) {
            // A free view (or a grid with another bin count) in a grid place:
            // the bin its yaw falls in, so the 45-degree answer stays meaningful.
            const double turns = img.pose->yawRad / out.bins.binWidthRad;
            v.headingBin =
                ((static_cast<int>(std::lround(turns)) % headings) + headings) % headings;
        } else {
            v.headingBin = 0;
        }
        out.views.push_back(v);
    }
    out.maxFeatures = features.maxFeatures;
    if (model.maxKeypointsPerPlace > 0 && !out.views.empty()) {
        const int perView =
            std::max(1, model.maxKeypointsPerPlace / static_cast<int>(out.views.size()));
        out.maxFeatures = out.maxFeatures > 0 ? std::min(out.maxFeatures, perView) : perView;
    }
    return out;
}

/// cv::SIFT's nfeatures keeps keypoints tied with the last one, so it can
/// return a few more: keep the `count` strongest (ties by index) for a hard cap.
ImageFeatures strongestKeypoints(ImageFeatures f, int count) {
    if (count <= 0 || f.keypoints.size() <= static_cast<std::size_t>(count)) {
        return f;
    }
    std::vector<int> order(f.keypoints.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = static_cast<int>(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return f.keypoints[static_cast<std::size_t>(a)].response >
               f.keypoints[static_cast<std::size_t>(b)].response;
    });
    order.resize(static_cast<std::size_t>(count));
    std::sort(order.begin(), order.end());
    ImageFeatures out;
    out.widthPx = f.widthPx;
    out.heightPx = f.heightPx;
    out.descriptors = cv::Mat(count, f.descriptors.cols, f.descriptors.type());
    for (int k = 0; k < count; ++k) {
        out.keypoints.push_back(f.keypoints[static_cast<std::size_t>(order[k])]);
        f.descriptors.row(order[k]).copyTo(out.descriptors.row(k));
    }
    return out;
}

}  // namespace

std::vector<std::size_t> samplePosesFarthest(const std::vector<SitePose>& poses, int count,
                                             double yawWeightMPerRad) {
    const std::size_t n = poses.size();
    std::vector<std::size_t> picked;
    if (count <= 0 || static_cast<std::size_t>(count) >= n) {
        picked.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            picked[i] = i;
        }
        return picked;
    }
    auto dist = [&](std::size_t a, std::size_t b) {
        const double dx = poses[a].xEastM - poses[b].xEastM;
        const double dy = poses[a].yNorthM - poses[b].yNorthM;
        const double dyaw = std::abs(wrapAngleRad(poses[a].yawRad - poses[b].yawRad));
        return std::hypot(dx, dy) + yawWeightMPerRad * dyaw;
    };
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    std::vector<bool> taken(n, false);
    std::size_t next = 0;
    for (int k = 0; k < count; ++k) {
        picked.push_back(next);
        taken[next] = true;
        std::size_t best = n;
        double bestD = -1.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (taken[i]) {
                continue;
            }
            nearest[i] = std::min(nearest[i], dist(i, next));
            if (nearest[i] > bestD) {
                bestD = nearest[i];
                best = i;
            }
        }
        if (best == n) {
            break;
        }
        next = best;
    }
    return picked;
}

Result<std::vector<std::unique_ptr<GeometricModel>>> buildGeometricModels(
    const SurveyManifest& survey, const SiteDescription& site, const CameraIntrinsics& intrinsics,
    const FeatureOptions& features, const ModelOptions& model, const ProgressFn& progress) {
    if (!intrinsics.valid()) {
        return fail(ErrorCode::kInvalidArgument,
                    "geometric models: camera intrinsics need " + intrinsicsBoundsText());
    }
    // Posed images per place.
    std::vector<std::vector<std::size_t>> byPlace(site.placeCount());
    for (std::size_t i = 0; i < survey.images.size(); ++i) {
        const SurveyImage& img = survey.images[i];
        const std::optional<std::size_t> p = site.indexOfId(img.placeId);
        if (!p) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("survey image {}: place_id {} is not in site '{}'",
                                    img.image.string(), img.placeId, site.name()));
        }
        if (img.pose) {
            byPlace[*p].push_back(i);
        }
    }
    std::vector<PlannedPlace> plans(site.placeCount());
    struct Job {
        std::size_t place = 0;
        std::size_t view = 0;
    };
    std::vector<Job> jobs;
    for (std::size_t p = 0; p < site.placeCount(); ++p) {
        if (byPlace[p].empty()) {
            continue;
        }
        plans[p] = planPlace(survey, site.places()[p], byPlace[p], features, model);
        for (std::size_t v = 0; v < plans[p].views.size(); ++v) {
            jobs.push_back({p, v});
        }
    }
    // Extraction, in parallel over images: each job writes only its own slot.
    std::vector<std::vector<ImageFeatures>> extracted(site.placeCount());
    for (std::size_t p = 0; p < site.placeCount(); ++p) {
        extracted[p].resize(plans[p].views.size());
    }
    const int threads =
        static_cast<int>(std::max(1u, std::min(std::thread::hardware_concurrency(), 64u)));
    const Status extractedAll = parallelFor(
        jobs.size(), threads,
        [&](std::size_t j) -> Status {
            const Job& job = jobs[j];
            const PlannedPlace& plan = plans[job.place];
            const std::size_t surveyIndex = plan.views[job.view].image;
            std::optional<Error> failed;
            Result<cv::Mat> image = loadSurveyImage(survey, surveyIndex);
            if (!image) {
                failed = image.error();
            } else {
                FeatureOptions fo = features;
                fo.maxFeatures = plan.maxFeatures;
                Result<ImageFeatures> f = extractFeatures(*image, fo);
                if (f) {
                    extracted[job.place][job.view] =
                        strongestKeypoints(std::move(f).value(), plan.maxFeatures);
                } else {
                    failed = f.error();
                    failed->message =
                        fmt::format("{}: {}", survey.imagePath(survey.images[surveyIndex]).string(),
                                    failed->message);
                }
            }
            if (failed) {
                return *failed;
            }
            return {};
        },
        [&](std::size_t d, std::size_t total) {
            if (progress) {
                progress("geometric: SIFT", d, total);
            }
        });
    if (!extractedAll) {
        return extractedAll.error();
    }
    if (progress) {
        progress("geometric: SIFT", jobs.size(), jobs.size());
    }
    std::vector<std::unique_ptr<GeometricModel>> out(site.placeCount());
    std::size_t built = 0;
    const std::size_t toBuild = static_cast<std::size_t>(std::count_if(
        plans.begin(), plans.end(), [](const PlannedPlace& pl) { return !pl.views.empty(); }));
    for (std::size_t p = 0; p < site.placeCount(); ++p) {
        const PlannedPlace& plan = plans[p];
        if (plan.views.empty()) {
            continue;
        }
        std::vector<ReferenceView> views(plan.views.size());
        for (std::size_t v = 0; v < plan.views.size(); ++v) {
            const SurveyImage& img = survey.images[plan.views[v].image];
            views[v].pose = *img.pose;
            views[v].pose.covariance = Eigen::Matrix3d::Zero();
            views[v].cell = plan.views[v].cell;
            views[v].headingBin = plan.views[v].headingBin;
            views[v].features = std::move(extracted[p][v]);
        }
        try {
            out[p] =
                std::make_unique<GeometricModel>(std::move(views), intrinsics, model, plan.bins);
        } catch (const std::exception& e) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("geometric model of place {} ({}): {}", site.places()[p].id,
                                    site.places()[p].name, e.what()));
        }
        if (progress) {
            progress("geometric: models", ++built, toBuild);
        }
    }
    return out;
}

SurveyCamera loadSurveyCamera(const std::filesystem::path& path) {
    YamlMap top = loadYamlFile(path);
    YamlMap cam = top.required("camera").asMap();
    SurveyCamera c;
    if (std::optional<YamlValue> m = cam.optional("model")) {
        if (m->asString() != "pinhole") {
            m->fail("pinhole (the only model without distortion)");
        }
    }
    c.widthPx = static_cast<int>(cam.required("width_px").asInt(1, 100000));
    c.heightPx = static_cast<int>(cam.required("height_px").asInt(1, 100000));
    c.intrinsics = parseCameraIntrinsics(cam);
    cam.ignore("height_m");
    cam.ignore("pitch_deg");
    cam.finish();
    top.finish();
    return c;
}

}  // namespace camploc::localize
