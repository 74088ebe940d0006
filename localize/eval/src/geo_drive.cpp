#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <camploc/core/statistics.h>
#include <camploc/eval/geo_drive.h>
#include <camploc/localizer/localizer.h>

namespace camploc::localize {

const char* toString(PositionSource s) {
    switch (s) {
        case PositionSource::kTriangulated:
            return "triangulated";
        case PositionSource::kReference:
            return "reference";
        case PositionSource::kStandpoint:
            return "standpoint";
        case PositionSource::kResected:
            return "resected";
        case PositionSource::kNone:
            break;
    }
    return "none";
}

Result<GeoDriveReport> evaluateGeoDrive(const SiteMap& map, const GeoDriveInput& input,
                                        const FeatureOptions& features,
                                        const LocalizeOptions& options, int every,
                                        const ProgressFn& progress) {
    GeoDriveReport report;
    const SiteDescription& site = *map.site;
    const std::size_t total = input.truth.size();
    const std::size_t step = static_cast<std::size_t>(std::max(1, every));
    for (std::size_t i = 0; i < total; i += step) {
        if (progress) {
            progress("frame", i + 1, total);
        }
        const std::optional<GroundTruth>& truthOf = input.truth[i];
        const std::optional<std::size_t> place =
            truthOf ? site.indexOfId(truthOf->placeId) : std::nullopt;
        if (!place || map.geometric[*place] == nullptr) {
            ++report.skipped;
            continue;
        }
        const GeometricModel& model = *map.geometric[*place];
        Result<cv::Mat> image = input.load(i);
        if (!image) {
            return image.error();
        }
        // The survey camera, scaled to the frame's width (as the daemon does
        // when neither the configuration nor the stream gives intrinsics).
        const CameraIntrinsics k = queryIntrinsicsFor(std::nullopt, model, image->cols);
        GeoDriveSample s;
        s.frame = i;
        s.placeId = truthOf->placeId;
        const SitePose& truth = truthOf->pose;
        s.truth = truth;
        s.nearestViewM = std::numeric_limits<double>::infinity();
        for (const ReferenceView& v : model.views()) {
            s.nearestViewM = std::min(s.nearestViewM, std::hypot(v.pose.xEastM - truth.xEastM,
                                                                 v.pose.yNorthM - truth.yNorthM));
        }
        Result<GeometricFix> fix = localizeGeometricImage(model, *image, features, k, options);
        if (!fix) {
            s.refusal = fix.error().message;
        } else if (!fix->pose) {
            s.refusal = fix->note;
        } else {
            const SitePose& p = *fix->pose;
            s.fix = true;
            s.source = fix->positionSource;
            s.verified = static_cast<int>(fix->verified.size());
            s.estimate = p;
            for (const VerifiedView& v : fix->verified) {
                s.rotationOnly += v.rotationOnly;
                s.bestInliers = std::max(s.bestInliers, v.inliers);
                const SitePose& rp = model.views()[static_cast<std::size_t>(v.view)].pose;
                s.views += fmt::format(
                    "{}{}@{:.2f};{:.2f};{:.1f}:{}/{}{}t{:.1f}y{:.1f}", s.views.empty() ? "" : " ",
                    v.view, rp.xEastM, rp.yNorthM, radToDeg(rp.yawRad), v.inliers, v.matches,
                    v.rotationOnly ? "r" : "", radToDeg(v.tiltRad), radToDeg(v.yawRad));
            }
            s.positionErrorM = std::hypot(p.xEastM - truth.xEastM, p.yNorthM - truth.yNorthM);
            s.headingErrorDeg = std::abs(radToDeg(wrapAngleRad(p.yawRad - truth.yawRad)));
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(
                p.covariance.block<2, 2>(0, 0));
            s.positionSigmaM = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
            s.headingSigmaDeg = radToDeg(std::sqrt(std::max(0.0, p.covariance(2, 2))));
        }
        report.samples.push_back(std::move(s));
    }
    return report;
}

std::string geoDriveTableHeader() {
    return "| poses | count | position error median / p90 | sigma median | "
           "within 1 / 3 sigma | heading error median / p90 | heading within 3 sigma |\n"
           "|---|---|---|---|---|---|---|";
}

std::string geoDriveTableRow(const std::string& name,
                             const std::vector<const GeoDriveSample*>& rows) {
    if (rows.empty()) {
        return fmt::format("| {} | 0 | - | - | - | - | - |", name);
    }
    std::vector<double> pe, he, ps;
    int p1 = 0, p3 = 0, h3 = 0;
    for (const GeoDriveSample* s : rows) {
        pe.push_back(s->positionErrorM);
        he.push_back(s->headingErrorDeg);
        ps.push_back(s->positionSigmaM);
        p1 += s->positionErrorM <= s->positionSigmaM;
        p3 += s->positionErrorM <= 3.0 * s->positionSigmaM;
        h3 += s->headingErrorDeg <= 3.0 * s->headingSigmaDeg;
    }
    const double n = std::max<double>(1.0, static_cast<double>(rows.size()));
    return fmt::format(
        "| {} | {} | {:.2f} / {:.2f} m | {:.2f} m | {:.1f} % / {:.1f} % | "
        "{:.2f} / {:.2f} deg | {:.1f} % |",
        name, rows.size(), quantile(pe, 0.5), quantile(pe, 0.9), quantile(ps, 0.5), 100.0 * p1 / n,
        100.0 * p3 / n, quantile(he, 0.5), quantile(he, 0.9), 100.0 * h3 / n);
}

std::string geoDriveCsv(const std::vector<GeoDriveSample>& samples) {
    std::string csv =
        "frame,place_id,fix,source,verified,rotation_only,best_inliers,position_error_m,"
        "heading_error_deg,position_sigma_m,heading_sigma_deg,nearest_view_m,truth_x_m,truth_y_"
        "m,"
        "truth_yaw_deg,est_x_m,est_y_m,est_yaw_deg,views,refusal\n";
    for (const GeoDriveSample& s : samples) {
        std::string why = s.refusal;
        std::replace(why.begin(), why.end(), ',', ';');
        csv += fmt::format(
            "{},{},{},{},{},{},{},{:.4f},{:.3f},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f},{:.2f},"
            "{:.3f},{:.3f},{:.2f},{},{}\n",
            s.frame, s.placeId, s.fix ? 1 : 0, toString(s.source), s.verified, s.rotationOnly,
            s.bestInliers, s.positionErrorM, s.headingErrorDeg, s.positionSigmaM, s.headingSigmaDeg,
            s.nearestViewM, s.truth.xEastM, s.truth.yNorthM, radToDeg(s.truth.yawRad),
            s.estimate.xEastM, s.estimate.yNorthM, radToDeg(s.estimate.yawRad), s.views, why);
    }
    return csv;
}

}  // namespace camploc::localize
