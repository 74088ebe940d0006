#include <algorithm>
#include <charconv>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <camploc/core/frame.h>
#include <camploc/topological/descriptor.h>

namespace camploc::localize {
namespace {

bool parseInt(std::string_view s, int& out) {
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
}

std::vector<std::string_view> splitDash(std::string_view s) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t dash = s.find('-', start);
        parts.push_back(s.substr(start, dash - start));
        if (dash == std::string_view::npos) {
            break;
        }
        start = dash + 1;
    }
    return parts;
}

/// Bands of the image in descriptor order: grey, or R, G, B (or H, S, V).
std::vector<cv::Mat> bandsOf(const DescriptorConfig& c, const cv::Mat& image) {
    std::vector<cv::Mat> bands;
    if (!c.colour) {
        cv::Mat grey;
        if (image.channels() == 3) {
            cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
        } else {
            grey = image;
        }
        bands.push_back(grey);
        return bands;
    }
    cv::Mat bgr;
    if (image.channels() == 1) {
        cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    } else {
        bgr = image;
    }
    std::vector<cv::Mat> split;
    if (c.hsv) {
        cv::Mat hsv;
        cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV_FULL);  // hue over 0..255
        cv::split(hsv, split);
        return split;
    }
    cv::split(bgr, split);
    return {split[2], split[1], split[0]};
}

/// max(B, G, R) - min(B, G, R) of each pixel (grey images: 0).
cv::Mat chromaOf(const cv::Mat& image) {
    if (image.channels() != 3) {
        return cv::Mat::zeros(image.size(), CV_8UC1);
    }
    std::vector<cv::Mat> ch;
    cv::split(image, ch);
    cv::Mat hi = cv::max(cv::max(ch[0], ch[1]), ch[2]);
    cv::Mat lo = cv::min(cv::min(ch[0], ch[1]), ch[2]);
    return hi - lo;
}

/// The image area-averaged to at most 160 pixels wide (sensor noise averages
/// out instead of smearing every histogram peak) and scaled so its 95th grey
/// percentile becomes 230 (gain clamped to [1/4, 4]; a black image is left
/// alone).
cv::Mat exposureNormalised(const cv::Mat& full) {
    cv::Mat image = full;
    if (full.cols > 160) {
        const double f = 160.0 / full.cols;
        cv::resize(full, image,
                   cv::Size(160, std::max(1, static_cast<int>(std::lround(full.rows * f)))), 0, 0,
                   cv::INTER_AREA);
    }
    cv::Mat grey;
    if (image.channels() == 3) {
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else {
        grey = image;
    }
    const int histSize[] = {256};
    const float range[] = {0.0f, 256.0f};
    const float* ranges[] = {range};
    const int channels[] = {0};
    cv::Mat hist;
    cv::calcHist(&grey, 1, channels, cv::Mat(), hist, 1, histSize, ranges);
    const double target = 0.95 * static_cast<double>(grey.total());
    double cumulative = 0.0;
    int p95 = 255;
    for (int v = 0; v < 256; ++v) {
        cumulative += hist.at<float>(v);
        if (cumulative >= target) {
            p95 = v;
            break;
        }
    }
    if (p95 <= 0) {
        return image;
    }
    const double gain = std::clamp(230.0 / p95, 0.25, 4.0);
    cv::Mat out;
    image.convertTo(out, CV_8U, gain);  // saturating
    return out;
}

// -soft (see descriptor.h): the histogram smoothing, in grey levels, and the
// chroma (max - min of B, G, R, in levels) below which a pixel has no hue
// and from which its hue counts fully. A camera's colour is only good to a
// level or two: YUYV's 8-bit chroma alone moves B by up to 1 level and R by
// 0.8, which turns the 2-4 level tint of overcast snow from cyan to green.
constexpr double kSoftSigmaLevels = 4.0;
constexpr double kHueChromaFromLevels = 8.0;
constexpr double kHueChromaFullLevels = 32.0;

/// Spreads each bin's mass over its neighbours with a Gaussian of `sigmaBins`
/// (mass-preserving: reflected at the ends, wrapped around for hue).
void smoothHistogram(std::vector<double>& h, double sigmaBins, bool circular) {
    if (sigmaBins < 0.25) {
        return;
    }
    const int n = static_cast<int>(h.size());
    const int radius = static_cast<int>(std::ceil(3.0 * sigmaBins));
    std::vector<double> k(static_cast<std::size_t>(2 * radius + 1));
    double sum = 0.0;
    for (int d = -radius; d <= radius; ++d) {
        k[static_cast<std::size_t>(d + radius)] = std::exp(-0.5 * d * d / (sigmaBins * sigmaBins));
        sum += k[static_cast<std::size_t>(d + radius)];
    }
    std::vector<double> out(h.size(), 0.0);
    for (int i = 0; i < n; ++i) {
        if (h[static_cast<std::size_t>(i)] == 0.0) {
            continue;
        }
        for (int d = -radius; d <= radius; ++d) {
            int j = i + d;
            if (circular) {
                j = ((j % n) + n) % n;
            } else {
                while (j < 0 || j >= n) {
                    j = j < 0 ? -j - 1 : 2 * n - 1 - j;
                }
            }
            out[static_cast<std::size_t>(j)] +=
                h[static_cast<std::size_t>(i)] * k[static_cast<std::size_t>(d + radius)] / sum;
        }
    }
    h = std::move(out);
}

void histogramDescriptor(const DescriptorConfig& c, const cv::Mat& imageIn,
                         std::vector<double>& out) {
    const cv::Mat image = c.normalise ? exposureNormalised(imageIn) : imageIn;
    const std::vector<cv::Mat> bands = bandsOf(c, image);
    const cv::Mat chroma = c.soft && c.hsv ? chromaOf(image) : cv::Mat();
    const int histSize[] = {c.bins};
    const float range[] = {0.0f, 256.0f};
    const float* ranges[] = {range};
    const int channels[] = {0};
    for (int r = 0; r < c.gridRows; ++r) {
        const int y0 = r * image.rows / c.gridRows;
        const int y1 = (r + 1) * image.rows / c.gridRows;
        for (int col = 0; col < c.gridCols; ++col) {
            const int x0 = col * image.cols / c.gridCols;
            const int x1 = (col + 1) * image.cols / c.gridCols;
            const cv::Rect cell(x0, y0, x1 - x0, y1 - y0);
            const double pixels = static_cast<double>(cell.area());
            for (std::size_t bi = 0; bi < bands.size(); ++bi) {
                cv::Mat roi = bands[bi](cell);
                std::vector<double> h(static_cast<std::size_t>(c.bins), 0.0);
                const bool hue = c.soft && c.hsv && bi == 0;
                if (hue) {
                    // Each pixel's hue counts by how measurable it is; the rest
                    // of its unit of mass is spread over every hue bin.
                    const cv::Mat cellChroma = chroma(cell);
                    double spread = 0.0;
                    for (int y = 0; y < roi.rows; ++y) {
                        const std::uint8_t* hueRow = roi.ptr<std::uint8_t>(y);
                        const std::uint8_t* chromaRow = cellChroma.ptr<std::uint8_t>(y);
                        for (int x = 0; x < roi.cols; ++x) {
                            const double w =
                                std::clamp((chromaRow[x] - kHueChromaFromLevels) /
                                               (kHueChromaFullLevels - kHueChromaFromLevels),
                                           0.0, 1.0);
                            h[static_cast<std::size_t>(hueRow[x] * c.bins / 256)] += w;
                            spread += 1.0 - w;
                        }
                    }
                    for (double& v : h) {
                        v += spread / c.bins;
                    }
                } else {
                    cv::Mat hist;
                    cv::calcHist(&roi, 1, channels, cv::Mat(), hist, 1, histSize, ranges);
                    for (int b = 0; b < c.bins; ++b) {
                        h[static_cast<std::size_t>(b)] = hist.at<float>(b);
                    }
                }
                if (c.soft) {
                    smoothHistogram(h, kSoftSigmaLevels * c.bins / 256.0, c.hsv && bi == 0);
                }
                for (int b = 0; b < c.bins; ++b) {
                    out.push_back(h[static_cast<std::size_t>(b)] / pixels);
                }
            }
        }
    }
}

void huDescriptor(const DescriptorConfig& c, const cv::Mat& image, std::vector<double>& out) {
    for (const cv::Mat& band : bandsOf(c, image)) {
        const cv::Moments m = cv::moments(band, false);
        double hu[7];
        cv::HuMoments(m, hu);
        for (double h : hu) {
            // Log scale; a moment of exactly zero (a flat image) maps to 0.
            out.push_back(h == 0.0 ? 0.0 : (h > 0 ? -1.0 : 1.0) * std::log10(std::abs(h)));
        }
    }
}

cv::Mat greyOf(const cv::Mat& image) {
    cv::Mat grey;
    if (image.channels() == 3) {
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    } else {
        grey = image;
    }
    return grey;
}

void eigenimageInput(const DescriptorConfig& c, const cv::Mat& image, std::vector<double>& out) {
    cv::Mat small;
    cv::resize(greyOf(image), small, cv::Size(c.widthPx, c.heightPx), 0, 0, cv::INTER_AREA);
    for (int y = 0; y < small.rows; ++y) {
        for (int x = 0; x < small.cols; ++x) {
            out.push_back(small.at<std::uint8_t>(y, x) / 255.0);
        }
    }
}

void thumbnailDescriptor(const DescriptorConfig& c, const cv::Mat& image,
                         std::vector<double>& out) {
    cv::Mat small;
    cv::resize(greyOf(image), small, cv::Size(c.widthPx, c.heightPx), 0, 0, cv::INTER_AREA);
    small.convertTo(small, CV_64F, 1.0 / 255.0);
    for (int py = 0; py < c.heightPx; py += c.patchPx) {
        for (int px = 0; px < c.widthPx; px += c.patchPx) {
            const cv::Rect patch(px, py, std::min(c.patchPx, c.widthPx - px),
                                 std::min(c.patchPx, c.heightPx - py));
            cv::Scalar mean, stddev;
            cv::meanStdDev(small(patch), mean, stddev);
            const double scale = stddev[0] > 1e-6 ? 1.0 / stddev[0] : 0.0;
            small(patch) = (small(patch) - mean[0]) * scale;
        }
    }
    for (int y = 0; y < small.rows; ++y) {
        for (int x = 0; x < small.cols; ++x) {
            out.push_back(small.at<double>(y, x));
        }
    }
}

/// HOG geometry of a configuration: window = the whole downscaled image,
/// blocks of 2 x 2 cells moved one cell at a time, 9 orientation bins.
cv::HOGDescriptor hogOf(const DescriptorConfig& c) {
    const int cell = c.patchPx;
    return cv::HOGDescriptor(cv::Size(c.widthPx, c.heightPx), cv::Size(2 * cell, 2 * cell),
                             cv::Size(cell, cell), cv::Size(cell, cell), 9);
}

void hogDescriptor(const DescriptorConfig& c, const cv::Mat& image, std::vector<double>& out) {
    cv::Mat small;
    cv::resize(greyOf(image), small, cv::Size(c.widthPx, c.heightPx), 0, 0, cv::INTER_AREA);
    std::vector<float> values;
    hogOf(c).compute(small, values);
    out.assign(values.begin(), values.end());
}

}  // namespace

int DescriptorConfig::size() const {
    const int bands = colour ? 3 : 1;
    switch (kind) {
        case DescriptorKind::kHistogram:
            return gridRows * gridCols * bins * bands;
        case DescriptorKind::kHuMoments:
            return 7 * bands;
        case DescriptorKind::kEigenimage:
        case DescriptorKind::kThumbnail:
            return widthPx * heightPx;
        case DescriptorKind::kHog: {
            const int blocksX = widthPx / patchPx - 1;
            const int blocksY = heightPx / patchPx - 1;
            return blocksX * blocksY * 4 * 9;
        }
    }
    return 0;
}

std::string DescriptorConfig::name() const {
    switch (kind) {
        case DescriptorKind::kHistogram: {
            std::string n =
                fmt::format("{}-hist-{}x{}", colour ? "colour" : "grey", gridRows, gridCols);
            const int defaultBins = (gridRows >= 3 || gridCols >= 3) ? 128 : 256;
            if (bins != defaultBins) {
                n += fmt::format("-b{}", bins);
            }
            if (hsv) {
                n += "-hsv";
            }
            if (normalise) {
                n += "-norm";
            }
            if (soft) {
                n += "-soft";
            }
            return n;
        }
        case DescriptorKind::kHuMoments:
            return colour ? "hu-rgb" : "hu-grey";
        case DescriptorKind::kEigenimage:
            return "eigenimages";
        case DescriptorKind::kThumbnail:
            return "thumbnail";
        case DescriptorKind::kHog: {
            std::string n = "hog";
            if (widthPx != 128 || heightPx != 48) {
                n += fmt::format("-{}x{}", widthPx, heightPx);
            }
            if (patchPx != 16) {
                n += fmt::format("-c{}", patchPx);
            }
            return n;
        }
    }
    return "?";
}

Result<DescriptorConfig> parseDescriptorName(const std::string& nameIn) {
    std::string name = nameIn;
    if (name == "colour-hist-1x1-64" || name == "color-hist-1x1-64") {
        name = "colour-hist-1x1-b64";
    }
    DescriptorConfig c;
    if (name == "hu-grey" || name == "hu-gray") {
        c.kind = DescriptorKind::kHuMoments;
        c.colour = false;
        return c;
    }
    if (name == "hu-rgb") {
        c.kind = DescriptorKind::kHuMoments;
        c.colour = true;
        return c;
    }
    if (name == "eigenimages") {
        c.kind = DescriptorKind::kEigenimage;
        c.colour = false;
        c.widthPx = 32;
        c.heightPx = 12;
        return c;
    }
    if (name == "thumbnail") {
        c.kind = DescriptorKind::kThumbnail;
        c.colour = false;
        c.widthPx = 32;
        c.heightPx = 16;
        c.patchPx = 8;
        return c;
    }
    const std::vector<std::string_view> parts = splitDash(name);
    const auto bad = [&](std::string_view why) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("descriptor '{}': {} (known: {})", nameIn, why,
                                fmt::join(standardDescriptorNames(), ", ")));
    };
    if (parts[0] == "hog") {
        c.kind = DescriptorKind::kHog;
        c.colour = false;
        c.widthPx = 128;
        c.heightPx = 48;
        c.patchPx = 16;
        for (std::size_t i = 1; i < parts.size(); ++i) {
            const std::size_t x = parts[i].find('x');
            if (!parts[i].empty() && parts[i][0] == 'c' &&
                parseInt(parts[i].substr(1), c.patchPx) && c.patchPx >= 2 && c.patchPx <= 256) {
            } else if (x != std::string_view::npos && parseInt(parts[i].substr(0, x), c.widthPx) &&
                       parseInt(parts[i].substr(x + 1), c.heightPx) && c.widthPx >= 4 &&
                       c.heightPx >= 4 && c.widthPx <= 1024 && c.heightPx <= 1024) {
            } else {
                return bad(fmt::format(
                    "unknown hog option '{}' (expected WxH with 4..1024, or cN with N in 2..256)",
                    parts[i]));
            }
        }
        if (c.widthPx % c.patchPx != 0 || c.heightPx % c.patchPx != 0 ||
            c.widthPx < 2 * c.patchPx || c.heightPx < 2 * c.patchPx) {
            return bad("hog: width and height must be multiples of the cell, at least 2 cells");
        }
        return c;
    }
    if (parts.size() < 3 || parts[1] != "hist") {
        return bad("unknown descriptor");
    }
    if (parts[0] == "grey" || parts[0] == "gray") {
        c.colour = false;
    } else if (parts[0] == "colour" || parts[0] == "color") {
        c.colour = true;
    } else {
        return bad("expected grey or colour");
    }
    const std::size_t x = parts[2].find('x');
    if (x == std::string_view::npos || !parseInt(parts[2].substr(0, x), c.gridRows) ||
        !parseInt(parts[2].substr(x + 1), c.gridCols) || c.gridRows < 1 || c.gridCols < 1 ||
        c.gridRows > 16 || c.gridCols > 16) {
        return bad("expected a grid RxC with 1..16 rows and columns");
    }
    c.bins = (c.gridRows >= 3 || c.gridCols >= 3) ? 128 : 256;
    for (std::size_t i = 3; i < parts.size(); ++i) {
        if (parts[i] == "hsv") {
            c.hsv = true;
        } else if (parts[i] == "norm") {
            c.normalise = true;
        } else if (parts[i] == "soft") {
            c.soft = true;
        } else if (!parts[i].empty() && parts[i][0] == 'b' &&
                   parseInt(parts[i].substr(1), c.bins) && c.bins >= 2 && c.bins <= 256) {
        } else {
            return bad(fmt::format(
                "unknown option '{}' (expected bN with N in 2..256, hsv, norm or soft)", parts[i]));
        }
    }
    if (c.hsv && !c.colour) {
        return bad("hsv needs a colour histogram");
    }
    return c;
}

std::vector<std::string> standardDescriptorNames() {
    return {"grey-hist-1x1", "colour-hist-1x1",    "grey-hist-2x2", "colour-hist-2x2",
            "grey-hist-3x3", "colour-hist-3x3",    "hu-grey",       "hu-rgb",
            "eigenimages",   "colour-hist-1x1-64", "thumbnail",     "hog"};
}

Result<std::vector<double>> computeDescriptor(const DescriptorConfig& c, const cv::Mat& image) {
    if (Status s = checkFrameImage(image, "descriptor"); !s) {
        return s.error();
    }
    if (c.kind == DescriptorKind::kHistogram &&
        (image.rows < c.gridRows || image.cols < c.gridCols)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("descriptor {}: image {}x{} is smaller than the grid", c.name(),
                                image.cols, image.rows));
    }
    std::vector<double> out;
    out.reserve(static_cast<std::size_t>(c.size()));
    switch (c.kind) {
        case DescriptorKind::kHistogram:
            histogramDescriptor(c, image, out);
            break;
        case DescriptorKind::kHuMoments:
            huDescriptor(c, image, out);
            break;
        case DescriptorKind::kEigenimage:
            eigenimageInput(c, image, out);
            break;
        case DescriptorKind::kThumbnail:
            thumbnailDescriptor(c, image, out);
            break;
        case DescriptorKind::kHog:
            hogDescriptor(c, image, out);
            break;
    }
    return out;
}

}  // namespace camploc::localize
