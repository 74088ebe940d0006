// The renderer. Geometry: every face is a textured plane, so its image is the
// texture warped by the plane-to-image homography H = K [R u | R v | R (o - c)];
// OpenCV's warpPerspective does that warp (bilinear, fixed-point, so the same
// on every machine) and fillConvexPoly masks the face's clipped outline.
// Faces are composited far to near after back-face culling; ground faces
// (pads, floors) go first. The snow plane itself is warped from a tileable
// relief texture and faded with distance. Occlusion is exact: a per-pixel
// inverse-depth buffer (1/z is affine in pixel coordinates on a plane);
// drawing far to near only keeps overdraw low.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Core>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/sim/random.h>
#include <camploc/sim/renderer.h>

namespace camploc::sim {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kNearM = 0.05;
constexpr double kMaxDistanceM = 400.0;
constexpr double kHazePerM = 0.0015;   // clear-air extinction: distant things pale out
constexpr double kGroundFadeM = 35.0;  // ground relief fades into flat snow with distance
constexpr double kDistanceBinsPerOctave = 100.0;  // ground distance bin = 100 log2(1 + d)
constexpr int kDistanceBins = 1100;               // up to 2^11 - 1 = 2047 m
constexpr std::uint16_t kSkyBin = 0xFFFF;

// BGR light colour reaching a surface with normal n (site frame).
struct Lighting {
    bool clear = false;
    Vector3d sunDir = Vector3d::UnitZ();  // towards the sun
    cv::Vec3d ambient{0.82, 0.82, 0.82};
    cv::Vec3d sun{0, 0, 0};
    cv::Vec3d interior{0.92, 0.97, 1.0};
    cv::Vec3d fogBgr{236, 236, 234};
    cv::Vec3d skyHorizonBgr{236, 236, 234};
    cv::Vec3d skyZenithBgr{212, 212, 210};
    double extinctionPerM = kHazePerM;

    cv::Vec3d light(const Vector3d& n) const {
        if (!clear) {
            const double k = 0.86 + 0.1 * n.z();
            return ambient * (k / 0.82);
        }
        const double d = std::max(0.0, n.dot(sunDir));
        return ambient + sun * d;
    }
};

Lighting makeLighting(const Conditions& c) {
    Lighting l;
    l.extinctionPerM = kHazePerM + c.fogPerM;
    if (c.sky == Sky::kClear) {
        l.clear = true;
        const double el = degToRad(c.sunElevationDeg);
        const double az = degToRad(c.sunAzimuthDeg);  // clockwise from north
        l.sunDir = Vector3d(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
        // Blue skylight in the shadows, a sun that warms as it sinks.
        l.ambient = {0.62, 0.56, 0.50};
        const double warm = std::clamp(1.0 - c.sunElevationDeg / 30.0, 0.0, 1.0);
        l.sun = cv::Vec3d(0.78 - 0.18 * warm, 0.86 - 0.06 * warm, 0.9);
        // The camera's auto-exposure lifts a low-sun scene part of the way
        // back towards the brightness of snow under a high sun.
        const cv::Vec3d flat = l.light(Vector3d::UnitZ());
        const double lum = 0.114 * flat[0] + 0.587 * flat[1] + 0.299 * flat[2];
        const double gain = std::clamp(0.88 / lum, 1.0, 1.35);
        l.ambient *= gain;
        l.sun *= gain;
        l.skyHorizonBgr = {238, 228, 214};
        l.skyZenithBgr = {200, 140, 80};
        l.fogBgr = {238, 232, 224};
    }
    if (c.fogPerM > 0.0) {
        // Blowing snow brightens and greys the sky.
        const double k = std::clamp(c.fogPerM / 0.05, 0.0, 1.0);
        l.skyZenithBgr = l.skyZenithBgr * (1 - k) + cv::Vec3d(228, 228, 226) * k;
        l.skyHorizonBgr = l.skyHorizonBgr * (1 - k) + cv::Vec3d(236, 236, 234) * k;
        l.fogBgr = l.fogBgr * (1 - k) + cv::Vec3d(236, 236, 234) * k;
    }
    return l;
}

// Sutherland-Hodgman clip of a camera-frame polygon against z >= near.
std::vector<Vector3d> clipNear(const std::vector<Vector3d>& poly) {
    std::vector<Vector3d> out;
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3d& a = poly[i];
        const Vector3d& b = poly[(i + 1) % n];
        const bool aIn = a.z() >= kNearM;
        const bool bIn = b.z() >= kNearM;
        if (aIn) {
            out.push_back(a);
        }
        if (aIn != bIn) {
            const double t = (kNearM - a.z()) / (b.z() - a.z());
            out.push_back(a + t * (b - a));
        }
    }
    return out;
}

// Warps a tiling texture into an image region: dst(x, y) = tex(H^-1 (x, y))
// with the texture repeated. warpPerspective's BORDER_WRAP takes OpenCV's
// slow per-pixel border path for every texel outside the first tile, so the
// coordinates are wrapped here and remap samples inside the texture.
void warpTiled(const cv::Mat& tex, const cv::Mat& M, cv::Size size, cv::Mat& dst) {
    cv::Mat inv;
    cv::invert(M, inv);
    const double* h = inv.ptr<double>();
    cv::Mat mapX(size, CV_32F), mapY(size, CV_32F);
    const double w = tex.cols, hgt = tex.rows;
    for (int r = 0; r < size.height; ++r) {
        float* mx = mapX.ptr<float>(r);
        float* my = mapY.ptr<float>(r);
        for (int c = 0; c < size.width; ++c) {
            const double z = h[6] * c + h[7] * r + h[8];
            if (!(z > 1e-12)) {  // beyond the plane's horizon: masked out anyway
                mx[c] = 0.0f;
                my[c] = 0.0f;
                continue;
            }
            double x = (h[0] * c + h[1] * r + h[2]) / z;
            double y = (h[3] * c + h[4] * r + h[5]) / z;
            x -= std::floor(x / w) * w;
            y -= std::floor(y / hgt) * hgt;
            mx[c] = static_cast<float>(x);
            my[c] = static_cast<float>(y);
        }
    }
    cv::remap(tex, dst, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_WRAP);
}

struct DrawItem {
    const Face* face;
    double distanceM;
};

/// A face as the image sees it: its polygon in camera coordinates clipped to
/// the near plane, projected to pixels, and the bounds of those pixels.
struct FaceOutline {
    std::vector<Vector2d> px;  ///< fewer than 3 when too little is in front of the camera
    double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
};

FaceOutline outlineOf(const Face& f, const CameraPose& cam, const CameraModel& camera) {
    std::vector<Vector3d> pc;
    pc.reserve(f.polygonM.size());
    for (const Vector2d& ab : f.polygonM) {
        pc.push_back(cam.toCamera(f.pointM(ab)));
    }
    const std::vector<Vector3d> clipped = clipNear(pc);
    FaceOutline o;
    if (clipped.size() < 3) {
        return o;
    }
    o.px.reserve(clipped.size());
    for (const Vector3d& p : clipped) {
        const Vector2d q(camera.fxPx * p.x() / p.z() + camera.cxPx,
                         camera.fyPx * p.y() / p.z() + camera.cyPx);
        o.px.push_back(q);
        o.minX = std::min(o.minX, q.x());
        o.maxX = std::max(o.maxX, q.x());
        o.minY = std::min(o.minY, q.y());
        o.maxY = std::max(o.maxY, q.y());
    }
    return o;
}

}  // namespace

std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (index + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

std::uint64_t imageHash(const cv::Mat& image) {
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&h](std::uint64_t v) {
        for (int i = 0; i < 8; ++i) {
            h ^= (v >> (8 * i)) & 0xFF;
            h *= 1099511628211ULL;
        }
    };
    mix(static_cast<std::uint64_t>(image.rows));
    mix(static_cast<std::uint64_t>(image.cols));
    mix(static_cast<std::uint64_t>(image.type()));
    const std::size_t rowBytes = image.cols * image.elemSize();
    for (int r = 0; r < image.rows; ++r) {
        const uchar* p = image.ptr(r);
        for (std::size_t i = 0; i < rowBytes; ++i) {
            h ^= p[i];
            h *= 1099511628211ULL;
        }
    }
    return h;
}

Renderer::Renderer(const Scene& scene, CameraModel camera) : scene_(scene), camera_(camera) {
    camera_.validate();
    // Ground distance and ray elevation per pixel do not depend on x, y or
    // yaw (no roll), so they are computed once.
    const CameraPose pose = CameraPose::fromSitePose(SitePose{}, camera_);
    const Matrix3d camToWorld = pose.worldToCamera.transpose();
    groundDistanceM_ = cv::Mat(camera_.heightPx, camera_.widthPx, CV_32F);
    rayUpness_ = cv::Mat(camera_.heightPx, camera_.widthPx, CV_32F);
    groundInvDepth_ = cv::Mat(camera_.heightPx, camera_.widthPx, CV_32F);
    groundBin_ = cv::Mat(camera_.heightPx, camera_.widthPx, CV_16U);
    groundTextureWeight_ = cv::Mat(camera_.heightPx, camera_.widthPx, CV_32F);
    horizonRow_ = camera_.heightPx;
    for (int r = 0; r < camera_.heightPx; ++r) {
        for (int c = 0; c < camera_.widthPx; ++c) {
            const Vector3d dc((c - camera_.cxPx) / camera_.fxPx, (r - camera_.cyPx) / camera_.fyPx,
                              1.0);
            const Vector3d dw = camToWorld * dc;
            const double horiz = std::hypot(dw.x(), dw.y());
            rayUpness_.at<float>(r, c) = static_cast<float>(std::atan2(dw.z(), horiz));
            float dist = -1.0f;
            if (dw.z() < -1e-9) {
                dist = static_cast<float>(camera_.heightM / -dw.z() * horiz);
                horizonRow_ = std::min(horizonRow_, r);
            }
            groundDistanceM_.at<float>(r, c) = dist;
            groundBin_.at<std::uint16_t>(r, c) =
                dist < 0 ? kSkyBin
                         : static_cast<std::uint16_t>(std::min<long>(
                               kDistanceBins - 1,
                               std::lround(kDistanceBinsPerOctave * std::log2(1.0 + dist))));
            groundTextureWeight_.at<float>(r, c) =
                dist < 0 ? 0.0f : static_cast<float>(std::exp(-dist / kGroundFadeM));
            // dc has z = 1, so the ray parameter to the ground is the camera-frame depth.
            groundInvDepth_.at<float>(r, c) =
                dw.z() < -1e-9 ? static_cast<float>(-dw.z() / camera_.heightM) : 0.0f;
        }
    }
}

int Renderer::facesInView(const SitePose& pose) const {
    const CameraPose cam = CameraPose::fromSitePose(pose, camera_);
    int count = 0;
    for (const Face& f : scene_.faces) {
        const Vector3d toFace = f.originM - cam.centreM;
        if (!f.twoSided && f.normal().dot(toFace) >= 0) {
            continue;
        }
        const FaceOutline o = outlineOf(f, cam, camera_);
        if (o.px.size() < 3) {
            continue;
        }
        if (o.maxX >= -0.5 && o.minX <= camera_.widthPx - 0.5 && o.maxY >= -0.5 &&
            o.minY <= camera_.heightPx - 0.5) {
            ++count;
        }
    }
    return count;
}

cv::Mat Renderer::renderClean(const SitePose& pose) const {
    return render(pose, Conditions{}, 0);
}

cv::Mat Renderer::render(const SitePose& pose, const Conditions& cond, std::uint64_t seed) const {
    const int W = camera_.widthPx;
    const int H = camera_.heightPx;
    const Lighting light = makeLighting(cond);
    const CameraPose cam = CameraPose::fromSitePose(pose, camera_);
    cv::Mat img(H, W, CV_8UC3);

    // --- sky: colour by ray elevation ---
    {
        cv::Mat t;
        rayUpness_.convertTo(t, CV_32F, 1.0 / (0.5 * std::numbers::pi));
        cv::Mat tc;
        cv::max(t, 0.0, tc);
        cv::Mat tSqrt;
        cv::sqrt(tc, tSqrt);  // most of the colour change happens near the horizon
        std::vector<cv::Mat> ch(3);
        for (int k = 0; k < 3; ++k) {
            tSqrt.convertTo(ch[k], CV_8U, light.skyZenithBgr[k] - light.skyHorizonBgr[k],
                            light.skyHorizonBgr[k]);
        }
        // convertTo saturates negative spans to 0; handle a zenith darker than the horizon.
        for (int k = 0; k < 3; ++k) {
            if (light.skyZenithBgr[k] < light.skyHorizonBgr[k]) {
                cv::Mat v;
                tSqrt.convertTo(v, CV_32F, light.skyZenithBgr[k] - light.skyHorizonBgr[k],
                                light.skyHorizonBgr[k]);
                v.convertTo(ch[k], CV_8U);
            }
        }
        cv::merge(ch, img);
    }

    // --- snow ground: tileable relief shaded by the light, warped by the
    // ground homography, faded to flat snow and into the haze with distance ---
    if (horizonRow_ < H) {
        const cv::Mat& grad = scene_.groundGradient;
        const int n = grad.rows;
        cv::Mat tile(n, n, CV_8UC3);
        const cv::Scalar& snowBgr = scene_.ground.colourBgr;
        cv::Vec3d flatLight = light.light(Vector3d::UnitZ());
        for (int r = 0; r < n; ++r) {
            const cv::Vec2f* g = grad.ptr<cv::Vec2f>(r);
            const float* alb = scene_.groundAlbedo.ptr<float>(r);
            cv::Vec3b* out = tile.ptr<cv::Vec3b>(r);
            for (int c = 0; c < n; ++c) {
                const Vector3d nrm = Vector3d(-g[c][0], -g[c][1], 1.0).normalized();
                const cv::Vec3d l = light.light(nrm);
                for (int k = 0; k < 3; ++k) {
                    out[c][k] = cv::saturate_cast<uchar>(snowBgr[k] * l[k] * alb[c]);
                }
            }
        }
        // Ground texel (s, t) is at x = ox + s * mpp, y = oy - t * mpp; the
        // tile origin follows the camera so coordinates stay small.
        const double tileM = scene_.groundTileM;
        const double mpp = tileM / n;
        const double ox = std::floor(cam.centreM.x() / tileM) * tileM;
        const double oy = std::floor(cam.centreM.y() / tileM) * tileM;
        Matrix3d K;
        K << camera_.fxPx, 0, camera_.cxPx, 0, camera_.fyPx, camera_.cyPx, 0, 0, 1;
        Matrix3d P;
        P.col(0) = cam.worldToCamera * Vector3d(mpp, 0, 0);
        P.col(1) = cam.worldToCamera * Vector3d(0, -mpp, 0);
        P.col(2) = cam.worldToCamera * (Vector3d(ox, oy, 0) - cam.centreM);
        Matrix3d T = Matrix3d::Identity();
        T(1, 2) = -horizonRow_;
        const Matrix3d M = T * K * P;
        cv::Mat Mcv;
        cv::eigen2cv(M, Mcv);
        const cv::Rect roi(0, horizonRow_, W, H - horizonRow_);
        cv::Mat warped;
        warpTiled(tile, Mcv, roi.size(), warped);
        // Per pixel: out = ((tex - flat) * w + flat) * (1 - f) + fog * f, with
        // w = exp(-d / fade) (precomputed) and f = 1 - exp(-extinction * d)
        // from a table over log-spaced distance bins.
        std::vector<float> fogTable(kDistanceBins);
        for (int i = 0; i < kDistanceBins; ++i) {
            const double d = std::exp2(i / kDistanceBinsPerOctave) - 1.0;
            fogTable[i] = static_cast<float>(1.0 - std::exp(-light.extinctionPerM * d));
        }
        const float flatBgr[3] = {static_cast<float>(snowBgr[0] * flatLight[0]),
                                  static_cast<float>(snowBgr[1] * flatLight[1]),
                                  static_cast<float>(snowBgr[2] * flatLight[2])};
        const float fogBgr[3] = {static_cast<float>(light.fogBgr[0]),
                                 static_cast<float>(light.fogBgr[1]),
                                 static_cast<float>(light.fogBgr[2])};
        for (int r = 0; r < roi.height; ++r) {
            const std::uint16_t* bin = groundBin_.ptr<std::uint16_t>(r + horizonRow_);
            const float* wTex = groundTextureWeight_.ptr<float>(r + horizonRow_);
            const cv::Vec3b* src = warped.ptr<cv::Vec3b>(r);
            cv::Vec3b* dst = img.ptr<cv::Vec3b>(r + horizonRow_);
            for (int c = 0; c < W; ++c) {
                if (bin[c] == kSkyBin) {
                    continue;
                }
                const float w = wTex[c];
                const float f = fogTable[bin[c]];
                for (int k = 0; k < 3; ++k) {
                    const float v =
                        ((src[c][k] - flatBgr[k]) * w + flatBgr[k]) * (1.0f - f) + fogBgr[k] * f;
                    dst[c][k] = cv::saturate_cast<uchar>(v);
                }
            }
        }
    }

    // --- faces, far to near, with a depth buffer (inverse depth; 0 = sky) ---
    cv::Mat invDepth = groundInvDepth_.clone();
    std::vector<DrawItem> items;
    items.reserve(256);
    for (const Face& f : scene_.faces) {
        const Vector3d c = f.centroidM();
        const double d = (c - cam.centreM).norm();
        if (d > kMaxDistanceM + 50.0) {
            continue;
        }
        if (!f.twoSided && f.normal().dot(f.originM - cam.centreM) >= 0) {
            continue;
        }
        items.push_back({&f, d});
    }
    std::stable_sort(items.begin(), items.end(), [](const DrawItem& a, const DrawItem& b) {
        if (a.face->onGround != b.face->onGround) {
            return a.face->onGround;
        }
        return a.distanceM > b.distanceM;
    });
    Matrix3d K;
    K << camera_.fxPx, 0, camera_.cxPx, 0, camera_.fyPx, camera_.cyPx, 0, 0, 1;
    const cv::Rect imageRect(0, 0, W, H);
    std::vector<cv::Point> pts;
    for (const DrawItem& item : items) {
        const Face& f = *item.face;
        const FaceOutline outline = outlineOf(f, cam, camera_);
        if (outline.px.size() < 3) {
            continue;
        }
        const cv::Rect box = cv::Rect(cv::Point(static_cast<int>(std::floor(outline.minX)),
                                                static_cast<int>(std::floor(outline.minY))),
                                      cv::Point(static_cast<int>(std::ceil(outline.maxX)) + 1,
                                                static_cast<int>(std::ceil(outline.maxY)) + 1)) &
                             imageRect;
        if (box.width <= 0 || box.height <= 0) {
            continue;
        }
        // Fog and lighting are per face (at its centroid distance).
        const double fog = 1.0 - std::exp(-light.extinctionPerM * item.distanceM);
        if (fog > 0.995) {
            continue;
        }
        const Material& mat = scene_.materials[f.material];
        Vector3d nrm = f.normal();
        if (nrm.dot(f.originM - cam.centreM) > 0) {
            nrm = -nrm;  // a two-sided face seen from behind
        }
        const cv::Vec3d l = mat.interior ? light.interior : light.light(nrm);

        // Texture level: about one texel per pixel at the face's distance.
        const cv::Mat& tex0 = mat.levels.front();
        const double mppU0 = mat.stretch ? f.widthM / tex0.cols : mat.repeatUM / tex0.cols;
        const double ratio = item.distanceM / (camera_.fxPx * mppU0);
        int level = 0;
        while (level + 1 < static_cast<int>(mat.levels.size()) &&
               ratio >= std::pow(2.0, level + 1)) {
            ++level;
        }
        const cv::Mat& tex = mat.levels[level];
        const double mppU = mat.stretch ? f.widthM / tex.cols : mat.repeatUM / tex.cols;
        const double mppV = mat.stretch ? f.heightM / tex.rows : mat.repeatVM / tex.rows;
        Matrix3d P;
        P.col(0) = cam.worldToCamera * f.uAxis * mppU;
        P.col(1) = cam.worldToCamera * f.vAxis * mppV;
        P.col(2) = cam.worldToCamera * (f.originM - cam.centreM);
        Matrix3d T = Matrix3d::Identity();
        T(0, 2) = -box.x;
        T(1, 2) = -box.y;
        const Matrix3d M = T * K * P;
        cv::Mat Mcv;
        cv::eigen2cv(M, Mcv);
        cv::Mat warped;
        if (mat.stretch) {
            cv::warpPerspective(tex, warped, Mcv, box.size(), cv::INTER_LINEAR,
                                cv::BORDER_REPLICATE);
        } else {
            warpTiled(tex, Mcv, box.size(), warped);
        }
        cv::Matx34f tr = cv::Matx34f::zeros();
        for (int k = 0; k < 3; ++k) {
            tr(k, k) = static_cast<float>(l[k] * mat.albedo * (1 - fog));
            tr(k, 3) = static_cast<float>(light.fogBgr[k] * fog);
        }
        cv::transform(warped, warped, tr);
        cv::Mat mask(box.size(), CV_8U, cv::Scalar(0));
        pts.clear();
        for (const Vector2d& q : outline.px) {
            // fillConvexPoly with 4 fractional bits: pixel centres at integers.
            pts.emplace_back(static_cast<int>(std::lround((q.x() - box.x) * 16.0)),
                             static_cast<int>(std::lround((q.y() - box.y) * 16.0)));
        }
        cv::fillConvexPoly(mask, pts, cv::Scalar(255), cv::LINE_8, 4);
        // Depth test: on a plane n.X = d (camera frame), 1/z is affine in the
        // pixel coordinates, so each pixel's inverse depth costs two additions.
        const Vector3d nc = cam.worldToCamera * f.normal();
        const double dc = nc.dot(cam.worldToCamera * (f.originM - cam.centreM));
        if (std::abs(dc) < 1e-12) {
            continue;  // seen edge-on
        }
        const double a = nc.x() / (camera_.fxPx * dc);
        const double b = nc.y() / (camera_.fyPx * dc);
        const double c0 =
            (nc.z() - nc.x() * camera_.cxPx / camera_.fxPx - nc.y() * camera_.cyPx / camera_.fyPx) /
            dc;
        for (int r = 0; r < box.height; ++r) {
            const uchar* m = mask.ptr<uchar>(r);
            const cv::Vec3b* src = warped.ptr<cv::Vec3b>(r);
            float* depth = invDepth.ptr<float>(box.y + r);
            cv::Vec3b* dst = img.ptr<cv::Vec3b>(box.y + r);
            double iz = a * box.x + b * (box.y + r) + c0;
            for (int col = 0; col < box.width; ++col, iz += a) {
                if (m[col] != 0 && iz > depth[box.x + col]) {
                    depth[box.x + col] = static_cast<float>(iz);
                    dst[box.x + col] = src[col];
                }
            }
        }
    }

    // --- exposure and flat light: out = gain * (contrast * in + (1 - contrast) * grey) ---
    const double gain = std::pow(2.0, cond.exposureEv);
    if (gain != 1.0 || cond.contrast != 1.0) {
        const double grey = 232.0;
        img.convertTo(img, -1, gain * cond.contrast, gain * (1.0 - cond.contrast) * grey);
    }

    // --- blowing-snow streaks: short bright lines along the wind ---
    if (cond.streaks > 0) {
        std::mt19937_64 rng(deriveSeed(seed, 1));
        cv::Mat overlay(H, W, CV_8U, cv::Scalar(0));
        const double wind = 0.15 * (2 * uniform01(rng) - 1);
        for (int i = 0; i < cond.streaks; ++i) {
            const cv::Point2d p(uniform01(rng) * W, uniform01(rng) * H);
            const double len = 8 + 40 * uniform01(rng);
            const double a = wind + 0.1 * (2 * uniform01(rng) - 1);
            const cv::Point2d q = p + cv::Point2d(len * std::cos(a), len * std::sin(a));
            cv::line(overlay, cv::Point(static_cast<int>(p.x * 16), static_cast<int>(p.y * 16)),
                     cv::Point(static_cast<int>(q.x * 16), static_cast<int>(q.y * 16)),
                     cv::Scalar(110 + 100 * uniform01(rng)),
                     1 + static_cast<int>(2 * uniform01(rng)), cv::LINE_AA, 4);
        }
        cv::Mat overlay3;
        cv::cvtColor(overlay, overlay3, cv::COLOR_GRAY2BGR);
        // in + (255 - in) * alpha: lighten towards white.
        cv::Mat inv = cv::Scalar::all(255) - img;
        cv::Mat add;
        cv::multiply(inv, overlay3, add, 1.0 / 255.0);
        img += add;
    }

    // --- motion blur: a line kernel ---
    if (cond.motionBlurPx >= 1.0 && cond.motionBlurAngleDeg == 0.0) {
        // Horizontal smear (the rover turning): a box filter along rows.
        const int len = static_cast<int>(std::lround(cond.motionBlurPx));
        cv::blur(img, img, cv::Size(len, 1), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    } else if (cond.motionBlurPx >= 1.0) {
        const int len = static_cast<int>(std::lround(cond.motionBlurPx));
        const int size = len % 2 == 1 ? len : len + 1;
        cv::Mat k(size, size, CV_32F, cv::Scalar(0));
        const double a = degToRad(cond.motionBlurAngleDeg);
        const cv::Point2d centre(0.5 * (size - 1), 0.5 * (size - 1));
        const cv::Point2d dir(std::cos(a), -std::sin(a));
        const cv::Point2d a0 = centre - dir * (0.5 * (len - 1));
        const cv::Point2d a1 = centre + dir * (0.5 * (len - 1));
        cv::line(
            k, cv::Point(static_cast<int>(std::lround(a0.x)), static_cast<int>(std::lround(a0.y))),
            cv::Point(static_cast<int>(std::lround(a1.x)), static_cast<int>(std::lround(a1.y))),
            cv::Scalar(1.0), 1, cv::LINE_8);
        const double s = cv::sum(k)[0];
        if (s > 0) {
            k /= s;
            cv::filter2D(img, img, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
        }
    }

    // --- sensor noise: Gaussian, variance on [0, 1] intensities ---
    if (cond.noiseVariance > 0.0) {
        cv::RNG cvRng(deriveSeed(seed, 2));
        cv::Mat noise(H, W, CV_32FC3);
        cvRng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0),
                   cv::Scalar::all(255.0 * std::sqrt(cond.noiseVariance)));
        cv::Mat f;
        img.convertTo(f, CV_32FC3);
        f += noise;
        f.convertTo(img, CV_8UC3);
    }
    return img;
}

}  // namespace camploc::sim
