#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <camploc/topological/descriptor.h>

namespace camploc::localize {
namespace {

DescriptorConfig parse(const std::string& name) {
    Result<DescriptorConfig> c = parseDescriptorName(name);
    EXPECT_TRUE(c.ok()) << name << ": " << (c.ok() ? "" : c.error().message);
    return c.ok() ? *c : DescriptorConfig{};
}

TEST(Descriptor, SizesMatchTables42And43) {
    const std::pair<const char*, int> expected[] = {{"grey-hist-1x1", 256},
                                                    {"colour-hist-1x1", 768},
                                                    {"grey-hist-2x2", 1024},
                                                    {"colour-hist-2x2", 3072},
                                                    {"grey-hist-3x3", 1152},
                                                    {"colour-hist-3x3", 3456},
                                                    {"hu-grey", 7},
                                                    {"hu-rgb", 21},
                                                    {"colour-hist-1x1-64", 192}};
    const cv::Mat image(240, 640, CV_8UC3, cv::Scalar(10, 80, 200));
    for (const auto& [name, size] : expected) {
        const DescriptorConfig c = parse(name);
        EXPECT_EQ(c.size(), size) << name << ": expected size " << size;
        Result<std::vector<double>> d = computeDescriptor(c, image);
        ASSERT_TRUE(d.ok()) << name;
        EXPECT_EQ(static_cast<int>(d->size()), size) << name << ": computed length";
    }
    // Eigenimages: 20 components after the map builder's PCA (Table 4.3).
    EXPECT_EQ(parse("eigenimages").defaultComponents(), 20);
    EXPECT_EQ(parse("grey-hist-3x3").defaultComponents(), 25);
    EXPECT_EQ(parse("hu-rgb").defaultComponents(), 0) << "Hu moments are not reduced";
}

TEST(Descriptor, NamesRoundTripAndBadNamesAreErrors) {
    for (const std::string& n : standardDescriptorNames()) {
        const DescriptorConfig c = parse(n);
        EXPECT_EQ(parse(c.name()).name(), c.name()) << n;
    }
    EXPECT_EQ(parse("colour-hist-2x3-b32-hsv").size(), 2 * 3 * 32 * 3);
    for (const char* bad : {"hist", "grey-hist-0x1", "grey-hist-1x1-b1", "grey-hist-1x1-hsv",
                            "blue-hist-1x1", "colour-hist-1x1-q"}) {
        Result<DescriptorConfig> c = parseDescriptorName(bad);
        EXPECT_FALSE(c.ok()) << bad << " should be refused";
        if (!c.ok()) {
            EXPECT_NE(c.error().message.find(bad), std::string::npos)
                << "message should name the descriptor: " << c.error().message;
        }
    }
}

TEST(Descriptor, GreyHistogramKnownValues) {
    const cv::Mat image(240, 640, CV_8UC1, cv::Scalar(100));
    Result<std::vector<double>> d = computeDescriptor(parse("grey-hist-1x1"), image);
    ASSERT_TRUE(d.ok());
    EXPECT_DOUBLE_EQ((*d)[100], 1.0) << "all pixels are 100: bin 100 holds the whole mass";
    double sum = 0;
    for (double v : *d) {
        sum += v;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12) << "histograms are normalised to 1";
    // 3x3 with 128 bins: each cell's band has its mass in bin 100 / 2 = 50.
    Result<std::vector<double>> g = computeDescriptor(parse("grey-hist-3x3"), image);
    ASSERT_TRUE(g.ok());
    for (int cell = 0; cell < 9; ++cell) {
        EXPECT_DOUBLE_EQ((*g)[static_cast<std::size_t>(cell * 128 + 50)], 1.0) << "cell " << cell;
    }
}

TEST(Descriptor, HistogramDoesNotDependOnImageSize) {
    cv::Mat small(60, 160, CV_8UC3);
    cv::randu(small, 0, 255);
    cv::Mat big;
    cv::resize(small, big, cv::Size(640, 240), 0, 0, cv::INTER_NEAREST);
    const DescriptorConfig c = parse("colour-hist-2x2");
    Result<std::vector<double>> a = computeDescriptor(c, small);
    Result<std::vector<double>> b = computeDescriptor(c, big);
    ASSERT_TRUE(a.ok() && b.ok());
    for (std::size_t i = 0; i < a->size(); ++i) {
        ASSERT_NEAR((*a)[i], (*b)[i], 1e-12) << "bin " << i << " differs between sizes";
    }
}

TEST(Descriptor, ColourHistogramBandsAreRgbOrder) {
    const cv::Mat image(30, 40, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
    Result<std::vector<double>> d = computeDescriptor(parse("colour-hist-1x1"), image);
    ASSERT_TRUE(d.ok());
    EXPECT_DOUBLE_EQ((*d)[30], 1.0) << "red band first";
    EXPECT_DOUBLE_EQ((*d)[256 + 20], 1.0) << "green band second";
    EXPECT_DOUBLE_EQ((*d)[512 + 10], 1.0) << "blue band third";
    Result<std::vector<double>> d64 = computeDescriptor(parse("colour-hist-1x1-64"), image);
    ASSERT_TRUE(d64.ok());
    EXPECT_DOUBLE_EQ((*d64)[30 / 4], 1.0) << "64 bins: 4 grey levels per bin";
}

cv::Mat shapeImage(double angleDeg, double scale) {
    cv::Mat base(400, 400, CV_8UC1, cv::Scalar(0));
    cv::ellipse(base, cv::Point(200, 200), cv::Size(60, 25), 0, 0, 360, cv::Scalar(200), -1);
    cv::rectangle(base, cv::Rect(230, 170, 40, 20), cv::Scalar(120), -1);
    cv::Mat out;
    const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(200, 200), angleDeg, scale);
    cv::warpAffine(base, out, m, base.size(), cv::INTER_LINEAR);
    return out;
}

TEST(Descriptor, HuMomentsInvariantToRotationAndScale) {
    const DescriptorConfig c = parse("hu-grey");
    Result<std::vector<double>> ref = computeDescriptor(c, shapeImage(0, 1.0));
    ASSERT_TRUE(ref.ok());
    for (auto [angle, scale] : {std::pair{37.0, 1.0}, std::pair{90.0, 1.0}, std::pair{0.0, 1.6},
                                std::pair{-120.0, 0.7}}) {
        Result<std::vector<double>> d = computeDescriptor(c, shapeImage(angle, scale));
        ASSERT_TRUE(d.ok());
        // The first four (log10) moments are well conditioned; the higher ones
        // are tiny differences of large terms and sensitive to resampling.
        for (int i = 0; i < 4; ++i) {
            EXPECT_NEAR((*d)[static_cast<std::size_t>(i)], (*ref)[static_cast<std::size_t>(i)],
                        0.05)
                << "log10 Hu moment " << i + 1 << " at angle " << angle << " scale " << scale;
        }
    }
    // Known value: the first Hu moment of a uniform disc is 1 / (2 pi), so the
    // descriptor's -sign(h) log10|h| is -log10(1 / (2 pi)) = 0.798 for intensity 1 (independent of
    // the radius; grey-level moments scale as 1 / intensity).
    cv::Mat disc(300, 300, CV_8UC1, cv::Scalar(0));
    cv::circle(disc, cv::Point(150, 150), 100, cv::Scalar(1), -1);
    Result<std::vector<double>> h = computeDescriptor(c, disc);
    ASSERT_TRUE(h.ok());
    EXPECT_NEAR((*h)[0], -std::log10(1.0 / (2.0 * M_PI)), 0.002) << "disc's first Hu moment";
    EXPECT_EQ(computeDescriptor(parse("hu-rgb"), disc)->size(), 21u);
}

TEST(Descriptor, ThumbnailIsPatchNormalised) {
    cv::Mat image(120, 160, CV_8UC1);
    cv::randu(image, 0, 255);
    const DescriptorConfig c = parse("thumbnail");
    Result<std::vector<double>> a = computeDescriptor(c, image);
    cv::Mat brighter;
    image.convertTo(brighter, CV_8U, 0.5, 60);  // contrast and brightness change
    Result<std::vector<double>> b = computeDescriptor(c, brighter);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->size(), 512u);
    double maxDiff = 0;
    for (std::size_t i = 0; i < a->size(); ++i) {
        maxDiff = std::max(maxDiff, std::abs((*a)[i] - (*b)[i]));
    }
    // Not exact: the halved contrast is re-quantised to 8 bits before
    // normalisation (measured 0.14).
    EXPECT_LT(maxDiff, 0.25) << "patch normalisation should cancel an affine brightness change";
}

TEST(Descriptor, NormalisedHistogramIgnoresExposureAndSensorNoise) {
    // A snow scene: bright ground and sky, a dark and a coloured structure.
    cv::Mat scene(240, 640, CV_8UC3, cv::Scalar(205, 200, 196));
    cv::rectangle(scene, cv::Rect(0, 0, 640, 90), cv::Scalar(190, 180, 170), cv::FILLED);
    cv::rectangle(scene, cv::Rect(100, 70, 120, 60), cv::Scalar(40, 40, 150), cv::FILLED);
    cv::rectangle(scene, cv::Rect(400, 80, 80, 40), cv::Scalar(60, 50, 40), cv::FILLED);
    cv::Mat brighter;
    scene.convertTo(brighter, CV_8U, 1.2);  // +0.26 stops
    cv::Mat noisy = scene.clone();
    cv::Mat noise(scene.size(), CV_16SC3);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(14));  // variance 0.003 on [0, 1]
    cv::Mat wide;
    scene.convertTo(wide, CV_16SC3);
    wide += noise;
    wide.convertTo(noisy, CV_8U);
    // Earth mover's distance between the band histograms, in bins: how far
    // the mass moved (the L1 distance of the cumulative histograms).
    const auto emd = [](const std::vector<double>& a, const std::vector<double>& b) {
        double total = 0.0;
        for (std::size_t band = 0; band < 3; ++band) {
            double ca = 0.0, cb = 0.0;
            for (std::size_t i = band * 256; i < (band + 1) * 256; ++i) {
                ca += a[i];
                cb += b[i];
                total += std::abs(ca - cb);
            }
        }
        return total;
    };
    const DescriptorConfig plain = parse("colour-hist-1x1");
    const DescriptorConfig norm = parse("colour-hist-1x1-norm");
    EXPECT_TRUE(norm.normalise);
    EXPECT_EQ(norm.name(), "colour-hist-1x1-norm");
    EXPECT_EQ(parse("colour-hist-1x1-hsv-norm").name(), "colour-hist-1x1-hsv-norm");
    EXPECT_EQ(norm.size(), plain.size());
    const std::vector<double> p0 = *computeDescriptor(plain, scene);
    const std::vector<double> n0 = *computeDescriptor(norm, scene);
    const double plainGain = emd(p0, *computeDescriptor(plain, brighter));
    const double normGain = emd(n0, *computeDescriptor(norm, brighter));
    EXPECT_GT(plainGain, 60.0) << "a gain moves the plain peaks by tens of bins in each band";
    EXPECT_LT(normGain, 4.0) << "the normalised peaks should move by about a bin at most";
    const double plainNoise = emd(p0, *computeDescriptor(plain, noisy));
    const double normNoise = emd(n0, *computeDescriptor(norm, noisy));
    // Measured: 14.5 vs 25.2 bins; part of what remains is the noise raising
    // the 95th percentile, so the gain.
    EXPECT_LT(normNoise, 0.7 * plainNoise)
        << "averaging should keep the normalised peaks less smeared by noise (plain " << plainNoise
        << " bins)";
}

TEST(Descriptor, SoftHistogramIgnoresTheHueOfGreyPixelsAndSmoothsBins) {
    const DescriptorConfig soft = parse("colour-hist-1x1-hsv-norm-soft");
    EXPECT_TRUE(soft.soft);
    EXPECT_EQ(soft.name(), "colour-hist-1x1-hsv-norm-soft");
    EXPECT_EQ(parse("grey-hist-2x2-b64-soft").name(), "grey-hist-2x2-b64-soft");
    EXPECT_EQ(soft.size(), 768);
    // Overcast snow as rendered: a tint of 2 levels (hue cyan), and the same
    // snow after YUYV (R 1 lower, B 1 lower: hue 160 instead of 180 degrees).
    const cv::Mat snow(60, 160, CV_8UC3, cv::Scalar(227, 227, 225));
    const cv::Mat snowYuyv(60, 160, CV_8UC3, cv::Scalar(226, 227, 224));
    const DescriptorConfig hard = parse("colour-hist-1x1-hsv-norm");
    const auto l1 = [](const std::vector<double>& a, const std::vector<double>& b, int from,
                       int to) {
        double d = 0;
        for (int i = from; i < to; ++i) {
            d += std::abs(a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]);
        }
        return d;
    };
    const std::vector<double> h0 = *computeDescriptor(hard, snow);
    const std::vector<double> h1 = *computeDescriptor(hard, snowYuyv);
    EXPECT_NEAR(l1(h0, h1, 0, 256), 2.0, 1e-9) << "without -soft the whole hue mass moves";
    const std::vector<double> s0 = *computeDescriptor(soft, snow);
    const std::vector<double> s1 = *computeDescriptor(soft, snowYuyv);
    EXPECT_LT(l1(s0, s1, 0, 256), 1e-9) << "a chroma of 2 levels has no hue: flat either way";
    EXPECT_NEAR(s0[10], 1.0 / 256, 1e-12) << "grey pixels spread evenly over the hue bins";
    // Saturation and value peaks one level apart overlap under the 4-level
    // smoothing (a Gaussian's L1 change for a shift of sigma / 4 is about 0.2).
    EXPECT_LT(l1(s0, s1, 256, 768), 0.5) << "smoothed S and V bands barely move";
    EXPECT_GT(l1(h0, h1, 256, 768), 1.9) << "unsmoothed, a one-level shift moves a whole peak";
    // Every band still sums to 1, also at the ends (mass reflected) and for
    // strongly coloured pixels, whose hue counts fully.
    const cv::Mat red(60, 160, CV_8UC3, cv::Scalar(0, 0, 255));
    const std::vector<double> r = *computeDescriptor(soft, red);
    for (int band = 0; band < 3; ++band) {
        double sum = 0;
        for (int i = 0; i < 256; ++i) {
            sum += r[static_cast<std::size_t>(256 * band + i)];
        }
        EXPECT_NEAR(sum, 1.0, 1e-9) << "band " << band;
    }
    EXPECT_GT(r[0], r[128] * 100) << "a saturated red counts at hue 0 (wrapped around)";
    EXPECT_NEAR(r[2], r[254], 1e-12) << "hue smoothing wraps around symmetrically";
}

TEST(Descriptor, HogSizeNamesAndGradientOrientation) {
    EXPECT_EQ(parse("hog").size(), 7 * 2 * 4 * 9) << "128x48, cells of 16: 7 x 2 blocks";
    EXPECT_EQ(parse("hog").defaultComponents(), 25);
    EXPECT_EQ(parse("hog-64x32-c8").size(), 7 * 3 * 4 * 9);
    EXPECT_EQ(parse("hog-128x48-c16").name(), "hog") << "default parameters print short";
    EXPECT_EQ(parse("hog-64x32-c8").name(), "hog-64x32-c8");
    for (const char* bad : {"hog-10x48", "hog-128x48-c0", "hog-16x16-c16", "hog-x"}) {
        EXPECT_FALSE(parseDescriptorName(bad).ok()) << bad << " should be refused";
    }
    // Vertical stripes vs horizontal stripes: every gradient of the first is
    // horizontal (0 degrees, shared by bins 0 and 8 of 9 over 0..180), of the
    // second vertical (90 degrees, bin 4).
    cv::Mat vertical(120, 320, CV_8UC1, cv::Scalar(30));
    cv::Mat horizontal(120, 320, CV_8UC1, cv::Scalar(30));
    for (int k = 0; k < 320; k += 20) {
        cv::rectangle(vertical, cv::Rect(k, 0, 10, 120), cv::Scalar(220), -1);
    }
    for (int k = 0; k < 120; k += 20) {
        cv::rectangle(horizontal, cv::Rect(0, k, 320, 10), cv::Scalar(220), -1);
    }
    const DescriptorConfig c = parse("hog");
    const std::vector<double> v = *computeDescriptor(c, vertical);
    const std::vector<double> h = *computeDescriptor(c, horizontal);
    ASSERT_EQ(static_cast<int>(v.size()), c.size());
    double vBin0 = 0, vBin4 = 0, hBin0 = 0, hBin4 = 0;
    for (std::size_t i = 0; i < v.size(); i += 9) {
        vBin0 += v[i];
        vBin4 += v[i + 4];
        hBin0 += h[i];
        hBin4 += h[i + 4];
    }
    EXPECT_GT(vBin0, 5 * vBin4) << "vertical edges: horizontal gradients";
    EXPECT_GT(hBin4, 5 * hBin0) << "horizontal edges: vertical gradients";
    // Block normalisation: halving the contrast barely changes it.
    cv::Mat dim;
    vertical.convertTo(dim, CV_8U, 0.5);
    const std::vector<double> d = *computeDescriptor(c, dim);
    double maxDiff = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        maxDiff = std::max(maxDiff, std::abs(v[i] - d[i]));
    }
    EXPECT_LT(maxDiff, 0.02) << "HOG blocks are contrast-normalised";
}

TEST(Descriptor, BadImagesAreErrors) {
    EXPECT_FALSE(computeDescriptor(parse("grey-hist-1x1"), cv::Mat()).ok());
    EXPECT_FALSE(computeDescriptor(parse("grey-hist-1x1"), cv::Mat(10, 10, CV_32FC1)).ok());
    EXPECT_FALSE(computeDescriptor(parse("grey-hist-3x3"), cv::Mat(2, 2, CV_8UC1)).ok());
}

}  // namespace
}  // namespace camploc::localize
