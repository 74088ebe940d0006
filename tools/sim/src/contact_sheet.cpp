#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <camploc/sim/contact_sheet.h>

namespace camploc::sim {

double bestViewYawRad(const Renderer& renderer, const Eigen::Vector2d& atM) {
    double bestYaw = 0.0;
    int best = -1;
    for (int k = 0; k < 16; ++k) {
        SitePose p;
        p.xEastM = atM.x();
        p.yNorthM = atM.y();
        p.yawRad = wrapAngleRad(2 * std::numbers::pi * k / 16);
        const int n = renderer.facesInView(p);
        if (n > best) {
            best = n;
            bestYaw = p.yawRad;
        }
    }
    return bestYaw;
}

Result<cv::Mat> makeContactSheet(const Renderer& renderer, const std::vector<ContactTile>& tiles,
                                 int columns, double scale, std::uint64_t seed) {
    if (tiles.empty() || columns < 1 || !(scale > 0.05 && scale <= 4)) {
        return fail(ErrorCode::kInvalidArgument,
                    "contact sheet: need at least one tile, columns >= 1 and scale in (0.05, 4]");
    }
    const CameraModel& cam = renderer.camera();
    const int tw = static_cast<int>(std::lround(cam.widthPx * scale));
    const int th = static_cast<int>(std::lround(cam.heightPx * scale));
    const int label = 18;
    const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
    cv::Mat sheet(rows * (th + label + 4) + 4, columns * (tw + 4) + 4, CV_8UC3,
                  cv::Scalar(40, 40, 40));
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const ScenePlace* place = renderer.scene().placeByName(tiles[i].placeName);
        if (place == nullptr) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("contact sheet: no place named '{}'", tiles[i].placeName));
        }
        Result<Conditions> cond = parseConditions(tiles[i].conditions);
        if (!cond.ok()) {
            return cond.error();
        }
        SitePose pose;
        pose.xEastM = place->place.centroidM->x();
        pose.yNorthM = place->place.centroidM->y();
        pose.yawRad = bestViewYawRad(renderer, *place->place.centroidM);
        const cv::Mat img = renderer.render(pose, *cond, deriveSeed(seed, i));
        cv::Mat small;
        cv::resize(img, small, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
        const int col = static_cast<int>(i) % columns;
        const int row = static_cast<int>(i) / columns;
        const cv::Rect r(4 + col * (tw + 4), 4 + row * (th + label + 4), tw, th);
        small.copyTo(sheet(r));
        cv::putText(sheet, fmt::format("{} [{}]", tiles[i].placeName, tiles[i].conditions),
                    {r.x + 2, r.y + th + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                    cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
    }
    return sheet;
}

}  // namespace camploc::sim
