// Stage 1 through the camera path: a map surveyed from rendered BGR
// images localizing frames that went through the YUYV 4:2:2 encoding and
// decoding every V4L2 camera of ours delivers (hal::convertBgrToYuyv, then
// hal::convertYuyv, the code the V4L2 driver runs), in lock-step, no device.
//
// The survey and the drive are rendered in memory by the camp simulator at
// the bench's settings (tests/qemu-bench/scenarios/21-v4l2-daemon.prepare: the
// survey 10 images per place along the tracks, overcast, no noise; the drive
// the route `short` at 10 Hz, 8 m/s, 2 s stops), here at 320x120.
//
// `CameraPath.Diagnosis` prints which part of the conversion and which part
// of the descriptor moves the answer, and asserts the diagnosis
// (docs/topological.md, "Through the camera path"); the second test asserts
// the fix.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <camploc/hal/pixel_convert.h>
#include <camploc/hal/v4l2_output.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/sim/drive.h>
#include <camploc/sim/renderer.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/survey.h>
#include <camploc/topological/topo_map.h>
#include <camploc/topological/topo_model.h>

namespace camploc {
namespace {

/// What the V4L2 driver hands out for a camera that sent `bgr` as YUYV.
cv::Mat yuyvRoundTrip(const cv::Mat& bgr) {
    std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(bgr.cols) * bgr.rows * 2);
    EXPECT_TRUE(hal::convertBgrToYuyv(bgr, yuyv).ok());
    Result<cv::Mat> back = hal::convertYuyv(yuyv, bgr.cols, bgr.rows, 0, hal::OutputFormat::kBgr8);
    EXPECT_TRUE(back.ok());
    return back ? *back : cv::Mat();
}

/// Parts of the YUYV round trip, applied one at a time in floating point
/// (the same BT.601 matrix as hal::convertBgrToYuyv, or the full-range one
/// of JPEG), to find which one moves the descriptor.
struct Degradation {
    bool quantiseLuma = false;
    bool quantiseChroma = false;
    bool subsampleChroma = false;  ///< 4:2:2: a pixel pair shares its mean chroma
    bool fullRange = false;        ///< Y 0..255 instead of 16..235
};

cv::Mat degrade(const cv::Mat& bgr, const Degradation& d) {
    const cv::Matx34f limited(0.098f, 0.504f, 0.257f, 16.0f,     //
                              0.439f, -0.291f, -0.148f, 128.0f,  //
                              -0.071f, -0.368f, 0.439f, 128.0f);
    const cv::Matx34f full(0.114f, 0.587f, 0.299f, 0.0f,          //
                           0.5f, -0.331264f, -0.168736f, 128.0f,  //
                           -0.081312f, -0.418688f, 0.5f, 128.0f);
    const cv::Matx34f& m = d.fullRange ? full : limited;
    cv::Mat f, yuv;
    bgr.convertTo(f, CV_32FC3);
    cv::transform(f, yuv, m);
    const auto q = [](float v) { return std::clamp(std::round(v), 0.0f, 255.0f); };
    for (int r = 0; r < yuv.rows; ++r) {
        auto* p = yuv.ptr<cv::Vec3f>(r);
        for (int c = 0; c + 1 < yuv.cols; c += 2) {
            for (int k = 0; k < 2; ++k) {
                if (d.quantiseLuma) {
                    p[c + k][0] = q(p[c + k][0]);
                }
            }
            if (d.subsampleChroma) {
                for (int ch = 1; ch < 3; ++ch) {
                    const float mean = 0.5f * (p[c][ch] + p[c + 1][ch]);
                    p[c][ch] = p[c + 1][ch] = mean;
                }
            }
            for (int k = 0; k < 2; ++k) {
                if (d.quantiseChroma) {
                    p[c + k][1] = q(p[c + k][1]);
                    p[c + k][2] = q(p[c + k][2]);
                }
            }
        }
    }
    const cv::Matx33f a(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                        m(2, 2));
    const cv::Matx33f ai = a.inv();
    const cv::Vec3f offset = -(ai * cv::Vec3f(m(0, 3), m(1, 3), m(2, 3)));
    const cv::Matx34f inverse(ai(0, 0), ai(0, 1), ai(0, 2), offset[0],  //
                              ai(1, 0), ai(1, 1), ai(1, 2), offset[1],  //
                              ai(2, 0), ai(2, 1), ai(2, 2), offset[2]);
    cv::Mat back, out;
    cv::transform(yuv, back, inverse);
    back.convertTo(out, CV_8UC3);  // rounds and saturates
    return out;
}

/// The rendered camp: survey images and drive frames with their place index.
struct Camp {
    std::unique_ptr<sim::Scene> scene;
    std::unique_ptr<localize::SiteDescription> site;
    std::vector<cv::Mat> survey;
    std::vector<int> surveyPlace;
    std::vector<cv::Mat> drive;
    std::vector<int> drivePlace;  ///< -1 outside every place
};

const Camp& camp() {
    static const std::unique_ptr<Camp> c = [] {
        auto out = std::make_unique<Camp>();
        out->scene = sim::loadScene(std::string(CAMPLOC_SOURCE_DIR) +
                                    "/config/sites/sample-camp.scene.yaml");
        out->site = std::make_unique<localize::SiteDescription>(out->scene->siteDescription());
        const sim::Renderer renderer(*out->scene,
                                     sim::CameraModel::withFieldOfView(320, 120, 90.0));
        sim::SurveyOptions o;
        o.imagesPerPlace = 10;
        o.sampling = sim::PlaceSampling::kDrive;
        o.gridImages = false;
        o.seed = 1;
        o.varyNothing();
        for (const sim::SurveyTask& t : sim::planSurvey(*out->scene, o)) {
            out->survey.push_back(renderer.render(*t.image.pose, t.conditions, t.seed));
            out->surveyPlace.push_back(static_cast<int>(*out->site->indexOfId(t.image.placeId)));
        }
        sim::DriveOptions d;
        d.route = out->scene->routes.at("short");
        d.rateHz = 10;
        d.speedMps = 8;
        d.dwellS = 2;
        d.seed = 1;
        Result<std::vector<sim::DriveFrame>> frames =
            sim::planDrive(*out->scene, renderer.camera(), d);
        EXPECT_TRUE(frames.ok());
        for (std::size_t i = 0; i < frames->size(); ++i) {
            const sim::DriveFrame& f = (*frames)[i];
            out->drive.push_back(renderer.render(f.pose, f.conditions, sim::deriveSeed(d.seed, i)));
            const std::optional<std::size_t> idx =
                f.placeId >= 0 ? out->site->indexOfId(f.placeId) : std::nullopt;
            out->drivePlace.push_back(idx ? static_cast<int>(*idx) : -1);
        }
        return out;
    }();
    return *c;
}

std::vector<cv::Mat> mapImages(const std::vector<cv::Mat>& in, cv::Mat (*f)(const cv::Mat&)) {
    std::vector<cv::Mat> out;
    out.reserve(in.size());
    for (const cv::Mat& m : in) {
        out.push_back(f(m));
    }
    return out;
}

localize::TopoModel train(const std::vector<cv::Mat>& images, const std::vector<int>& place,
                          const localize::TopoTrainOptions& o, std::size_t placeCount) {
    std::vector<localize::DescriptorConfig> configs;
    for (const std::string& n : o.descriptors) {
        configs.push_back(*localize::parseDescriptorName(n));
    }
    Result<std::vector<Eigen::MatrixXd>> raw = localize::extractDescriptors(
        configs, images.size(), [&](std::size_t i) -> Result<cv::Mat> { return images[i]; }, 2);
    EXPECT_TRUE(raw.ok());
    Result<localize::TopoModel> m = localize::trainTopoModel(*raw, place, placeCount, o);
    EXPECT_TRUE(m.ok()) << m.error().message;
    return std::move(m).value();
}

/// Stage 1 on a drive: frames inside a place that ML and the HMM name right,
/// and frames the model calls outliers.
struct Score {
    int frames = 0;
    int mlRight = 0;
    int hmmRight = 0;
    int outliers = 0;
    double ml() const { return frames ? static_cast<double>(mlRight) / frames : 0.0; }
    double hmm() const { return frames ? static_cast<double>(hmmRight) / frames : 0.0; }
    std::string text() const {
        return fmt::format("ML {:5.1f} %  HMM {:5.1f} %  outliers {:3d} of {}", 100 * ml(),
                           100 * hmm(), outliers, frames);
    }
};

/// The share of the drive's frames inside a place that the best constant
/// answer (always the place with most frames) names right: an accuracy floor
/// must stand clearly above it.
double constantAnswerShare() {
    const Camp& c = camp();
    std::map<int, int> frames;
    int inside = 0;
    for (const int place : c.drivePlace) {
        if (place >= 0) {
            ++frames[place];
            ++inside;
        }
    }
    int best = 0;
    for (const auto& [place, n] : frames) {
        best = std::max(best, n);
    }
    return inside ? static_cast<double>(best) / inside : 0.0;
}

/// Margin an accuracy floor keeps above the best constant answer.
constexpr double kFloorMarginOverConstant = 0.1;

Score scoreLogLikelihoods(const localize::TopoModel& model,
                          const std::vector<std::vector<double>>& lls) {
    const Camp& c = camp();
    localize::TopoLocalizer hmm(model, localize::placeGraph(*c.site), {});
    Score s;
    for (std::size_t i = 0; i < lls.size(); ++i) {
        Result<PlaceBelief> b = hmm.update(lls[i]);
        EXPECT_TRUE(b.ok());
        if (c.drivePlace[i] < 0) {
            continue;
        }
        ++s.frames;
        const PlaceBelief ml = localize::classifyMaximumLikelihood(lls[i]);
        s.mlRight += ml.bestIndex == c.drivePlace[i];
        s.hmmRight += !b->lost && b->bestIndex == c.drivePlace[i];
        s.outliers += model.isOutlier(lls[i]);
    }
    return s;
}

Score score(const localize::TopoModel& model, const std::vector<cv::Mat>& frames) {
    std::vector<std::vector<double>> lls;
    for (const cv::Mat& f : frames) {
        Result<std::vector<double>> ll = model.logLikelihoods(f);
        EXPECT_TRUE(ll.ok());
        lls.push_back(*ll);
    }
    return scoreLogLikelihoods(model, lls);
}

localize::TopoTrainOptions optionsFor(const std::string& spec, double floorFraction = 1e-3) {
    localize::TopoTrainOptions o;
    o.gmm.floorFraction = floorFraction;
    o.descriptors.clear();
    Result<std::vector<localize::FusionPart>> parts = localize::parseFusion(spec);
    EXPECT_TRUE(parts.ok()) << spec;
    if (parts) {
        for (const localize::FusionPart& p : *parts) {
            o.descriptors.push_back(p.descriptor);
            o.weights.push_back(p.weight);
        }
    }
    return o;
}

TEST(CameraPath, Diagnosis) {
    const Camp& c = camp();
    const std::size_t places = c.site->placeCount();
    const std::vector<cv::Mat> rt = mapImages(c.drive, yuyvRoundTrip);

    // The round trip's pixel error.
    double mad = 0;
    for (std::size_t i = 0; i < rt.size(); ++i) {
        cv::Mat d;
        cv::absdiff(rt[i], c.drive[i], d);
        const cv::Scalar m = cv::mean(d);
        mad += (m[0] + m[1] + m[2]) / 3.0 / static_cast<double>(rt.size());
    }
    fmt::print("YUYV round trip of the drive: mean absolute difference {:.3f} levels\n", mad);

    const std::string hsv = "colour-hist-1x1-hsv-norm";
    const localize::TopoModel model = train(c.survey, c.surveyPlace, optionsFor(hsv), places);
    const Score plain = score(model, c.drive);
    const Score yuyv = score(model, rt);
    fmt::print("{}: rendered frames {}\n{}: YUYV frames     {}\n", hsv, plain.text(), hsv,
               yuyv.text());

    // Which part of the conversion.
    const std::vector<std::pair<std::string, Degradation>> parts = {
        {"float round trip, nothing rounded", {}},
        {"luma rounded (limited range)", {.quantiseLuma = true}},
        {"chroma rounded", {.quantiseChroma = true}},
        {"chroma 4:2:2, not rounded", {.subsampleChroma = true}},
        {"chroma 4:2:2 and rounded", {.quantiseChroma = true, .subsampleChroma = true}},
        {"all (limited range)",
         {.quantiseLuma = true, .quantiseChroma = true, .subsampleChroma = true}},
        {"all (full range)",
         {.quantiseLuma = true,
          .quantiseChroma = true,
          .subsampleChroma = true,
          .fullRange = true}},
    };
    std::vector<Score> partScores;
    for (const auto& [name, d] : parts) {
        std::vector<cv::Mat> frames;
        for (const cv::Mat& f : c.drive) {
            frames.push_back(degrade(f, d));
        }
        partScores.push_back(score(model, frames));
        fmt::print("  {:<36} {}\n", name, partScores.back().text());
    }
    EXPECT_NEAR(partScores[0].hmm(), plain.hmm(), 0.02) << "the float round trip alone is exact";
    EXPECT_GT(partScores[1].hmm(), plain.hmm() - 0.1) << "luma rounding costs little (5 points)";
    EXPECT_NEAR(partScores[3].hmm(), plain.hmm(), 0.02) << "4:2:2 siting alone costs nothing";
    EXPECT_LT(partScores[2].hmm(), 0.05) << "rounding the chroma to 8 bits is the cause";

    // Which band of the descriptor: the rendered frame's histogram with one
    // band (256 bins) taken from its YUYV round trip.
    const localize::DescriptorConfig cfg = *localize::parseDescriptorName(hsv);
    std::vector<std::vector<double>> rawPlain, rawRt;
    for (std::size_t i = 0; i < rt.size(); ++i) {
        rawPlain.push_back(*localize::computeDescriptor(cfg, c.drive[i]));
        rawRt.push_back(*localize::computeDescriptor(cfg, rt[i]));
    }
    const char* bands[] = {"hue", "saturation", "value"};
    std::vector<Score> bandScores;
    for (int band = 0; band < 3; ++band) {
        std::vector<std::vector<double>> lls;
        for (std::size_t i = 0; i < rt.size(); ++i) {
            std::vector<double> mixed = rawPlain[i];
            std::copy(rawRt[i].begin() + band * cfg.bins, rawRt[i].begin() + (band + 1) * cfg.bins,
                      mixed.begin() + band * cfg.bins);
            lls.push_back(model.logLikelihoodsFromRaw({mixed}));
        }
        bandScores.push_back(scoreLogLikelihoods(model, lls));
        fmt::print("  only the {:<10} band from YUYV:    {}\n", bands[band],
                   bandScores.back().text());
    }
    EXPECT_LT(bandScores[0].hmm(), 0.05) << "the hue band alone loses every frame";

    // Other descriptors, and -soft (default variance floor, and 0.1).
    for (const auto& [spec, floor] : std::vector<std::pair<std::string, double>>{
             {"colour-hist-1x1", 1e-3},
             {"colour-hist-1x1-b32-hsv-norm", 1e-3},
             {"hog", 1e-3},
             {"colour-hist-1x1-hsv-norm:0.1+hog:0.1", 1e-3},
             {"colour-hist-1x1-hsv-norm", 0.1},
             {"colour-hist-1x1-soft", 1e-3},
             {"colour-hist-1x1-hsv-norm-soft", 1e-3},
             {"colour-hist-1x1-hsv-norm-soft", 0.1},
             {"colour-hist-1x1-hsv-norm-soft:0.1+hog:0.1", 0.1}}) {
        const localize::TopoModel m =
            train(c.survey, c.surveyPlace, optionsFor(spec, floor), places);
        fmt::print("{} (variance floor {:g}):\n  rendered {}\n  YUYV     {}\n", spec, floor,
                   score(m, c.drive).text(), score(m, rt).text());
    }
    // Measured: 65.8 % -> 0.0 % (HMM), every YUYV frame an outlier.
    // The floor was 0.5, only 6.5 points above the best constant answer
    // (always the place with most frames: 43.5 % of this drive's frames).
    constexpr double kRenderedFloor = 0.6;
    EXPECT_GT(plain.hmm(), kRenderedFloor) << "rendered frames localize (measured 65.8 %)";
    fmt::print("the best constant answer names {:.1f} % of the drive's frames right\n",
               100 * constantAnswerShare());
    EXPECT_GE(kRenderedFloor, constantAnswerShare() + kFloorMarginOverConstant)
        << "the floor must stand clearly above the best constant answer ("
        << 100 * constantAnswerShare() << " %)";
    EXPECT_LT(yuyv.hmm(), 0.05) << "the finding: YUYV frames do not (measured 0 %)";
}

// The fix: -soft (hue only where the chroma makes it measurable, smoothed
// bins) with the variance floor at 0.1 of the pooled variance. Measured at
// 320x120: rendered 82.0 %, YUYV 83.9 % (HMM); ML 82.6 / 83.2 %.
TEST(CameraPath, SoftHistogramLocalizesYuyvFramesAsWellAsRenderedOnes) {
    const Camp& c = camp();
    const std::vector<cv::Mat> rt = mapImages(c.drive, yuyvRoundTrip);
    const localize::TopoModel m =
        train(c.survey, c.surveyPlace, optionsFor("colour-hist-1x1-hsv-norm-soft", 0.1),
              c.site->placeCount());
    const Score plain = score(m, c.drive);
    const Score yuyv = score(m, rt);
    fmt::print("colour-hist-1x1-hsv-norm-soft, floor 0.1: rendered {}; YUYV {}\n", plain.text(),
               yuyv.text());
    constexpr double kRenderedFloor = 0.7;
    EXPECT_GE(plain.hmm(), kRenderedFloor) << "rendered frames (measured 82.0 %)";
    EXPECT_GE(kRenderedFloor, constantAnswerShare() + kFloorMarginOverConstant)
        << "the floor must stand clearly above the best constant answer ("
        << 100 * constantAnswerShare() << " %)";
    EXPECT_NEAR(yuyv.hmm(), plain.hmm(), 0.05)
        << "YUYV frames within 5 points of rendered ones (measured 83.9 vs 82.0 %)";
    EXPECT_NEAR(yuyv.ml(), plain.ml(), 0.05) << "ML too (measured 83.2 vs 82.6 %)";
    EXPECT_EQ(yuyv.outliers, 0) << "no YUYV frame is an outlier";
}

}  // namespace
}  // namespace camploc
