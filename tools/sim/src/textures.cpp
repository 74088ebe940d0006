// Procedural textures. Randomness comes from std::mt19937_64 seeded from the
// spec, and only integer draws and uniform_int/bernoulli-free arithmetic on
// its raw output are used, so the pixels do not depend on the standard
// library's distribution implementations.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/sim/random.h>
#include <camploc/sim/textures.h>

namespace camploc::sim {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
    return lo + (hi - lo) * uniform01(rng);
}
int uniformInt(std::mt19937_64& rng, int lo, int hi) {  // [lo, hi]
    return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
}

cv::Scalar scale(const cv::Scalar& c, double f) {
    return {c[0] * f, c[1] * f, c[2] * f};
}

// Adds zero-mean grain of the given amplitude (8-bit levels), per pixel.
void addGrain(cv::Mat& img, double amplitude, std::mt19937_64& rng) {
    cv::RNG cvRng(rng());
    cv::Mat grain(img.size(), CV_16SC3);
    cvRng.fill(grain, cv::RNG::UNIFORM, cv::Scalar::all(-amplitude), cv::Scalar::all(amplitude));
    cv::Mat wide;
    img.convertTo(wide, CV_16SC3);
    wide += grain;
    wide.convertTo(img, CV_8UC3);
}

cv::Mat solid(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    addGrain(img, 6, rng);
    return img;
}

cv::Mat snow(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat f(s.heightPx, s.widthPx, CV_32F, cv::Scalar(0));
    // Tileable ripples: integer wave numbers along both axes.
    for (int k = 0; k < 12; ++k) {
        const int kx = uniformInt(rng, 1, 6);
        const int ky = uniformInt(rng, -2, 2);
        const double phase = uniform(rng, 0, 2 * std::numbers::pi);
        const double amp = uniform(rng, 0.3, 1.0) / (1 + k / 4.0);
        for (int r = 0; r < f.rows; ++r) {
            float* row = f.ptr<float>(r);
            for (int c = 0; c < f.cols; ++c) {
                row[c] += static_cast<float>(
                    amp * std::sin(2 * std::numbers::pi *
                                       (kx * c / double(f.cols) + ky * r / double(f.rows)) +
                                   phase));
            }
        }
    }
    cv::Mat img(f.size(), CV_8UC3);
    for (int r = 0; r < f.rows; ++r) {
        for (int c = 0; c < f.cols; ++c) {
            const double v = 1.0 + 0.025 * f.at<float>(r, c);
            img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uchar>(s.colourBgr[0] * v),
                                                cv::saturate_cast<uchar>(s.colourBgr[1] * v),
                                                cv::saturate_cast<uchar>(s.colourBgr[2] * v));
        }
    }
    addGrain(img, 4, rng);
    return img;
}

cv::Mat canvas(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3);
    for (int r = 0; r < img.rows; ++r) {
        for (int c = 0; c < img.cols; ++c) {
            const double weave = 0.04 * ((r % 4 < 2) ^ (c % 4 < 2) ? 1 : -1);
            img.at<cv::Vec3b>(r, c) =
                cv::Vec3b(cv::saturate_cast<uchar>(s.colourBgr[0] * (1 + weave)),
                          cv::saturate_cast<uchar>(s.colourBgr[1] * (1 + weave)),
                          cv::saturate_cast<uchar>(s.colourBgr[2] * (1 + weave)));
        }
    }
    // Seams (darker stitched bands) and a few patches.
    const int seams = std::max(1, img.cols / 96);
    for (int i = 1; i <= seams; ++i) {
        const int x = i * img.cols / (seams + 1);
        cv::line(img, {x, 0}, {x, img.rows}, scale(s.colourBgr, 0.72), 3);
    }
    for (int i = 0; i < 3; ++i) {
        const int w = uniformInt(rng, img.cols / 10, img.cols / 5);
        const int h = uniformInt(rng, img.rows / 10, img.rows / 5);
        const int x = uniformInt(rng, 0, img.cols - w - 1);
        const int y = uniformInt(rng, 0, img.rows - h - 1);
        cv::rectangle(img, cv::Rect(x, y, w, h), scale(s.colourBgr, uniform(rng, 0.8, 0.92)),
                      cv::FILLED);
    }
    // Snow dusting along the bottom.
    cv::rectangle(img, cv::Rect(0, img.rows - img.rows / 12, img.cols, img.rows / 12),
                  cv::Scalar(238, 236, 232), cv::FILLED);
    addGrain(img, 8, rng);
    return img;
}

cv::Mat corrugated(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3);
    const double period = std::max(6.0, s.widthPx / 24.0);
    for (int c = 0; c < img.cols; ++c) {
        const double shade = 0.78 + 0.22 * std::sin(2 * std::numbers::pi * c / period);
        for (int r = 0; r < img.rows; ++r) {
            img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uchar>(s.colourBgr[0] * shade),
                                                cv::saturate_cast<uchar>(s.colourBgr[1] * shade),
                                                cv::saturate_cast<uchar>(s.colourBgr[2] * shade));
        }
    }
    // Sheet joints, rivets and rust streaks give keypoints.
    for (int y = img.rows / 3; y < img.rows; y += img.rows / 3) {
        cv::line(img, {0, y}, {img.cols, y}, scale(s.colourBgr, 0.55), 2);
        for (int x = static_cast<int>(period / 2); x < img.cols; x += static_cast<int>(period)) {
            cv::circle(img, {x, y - 4}, 2, scale(s.colourBgr, 0.4), cv::FILLED);
        }
    }
    for (int i = 0; i < 6; ++i) {
        const int x = uniformInt(rng, 0, img.cols - 1);
        const int y = uniformInt(rng, 0, img.rows / 2);
        const int len = uniformInt(rng, img.rows / 8, img.rows / 2);
        cv::line(img, {x, y}, {x + uniformInt(rng, -3, 3), y + len}, cv::Scalar(40, 70, 130),
                 uniformInt(rng, 1, 3), cv::LINE_AA);
    }
    addGrain(img, 6, rng);
    return img;
}

std::vector<std::string> splitLines(const std::string& text) {
    std::vector<std::string> lines;
    std::stringstream ss(text);
    std::string line;
    while (std::getline(ss, line, '|')) {
        lines.push_back(line);
    }
    return lines;
}

cv::Mat sign(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    const int border = std::max(3, std::min(img.cols, img.rows) / 20);
    cv::rectangle(img, cv::Rect(0, 0, img.cols, img.rows), s.colour2Bgr, border);
    const std::vector<std::string> lines = splitLines(s.text.empty() ? "CAMP" : s.text);
    const int n = static_cast<int>(lines.size());
    const int lineH = (img.rows - 4 * border) / std::max(1, n);
    for (int i = 0; i < n; ++i) {
        const int font = i == 0 ? cv::FONT_HERSHEY_DUPLEX : cv::FONT_HERSHEY_SIMPLEX;
        int base = 0;
        const cv::Size unitSize = cv::getTextSize(lines[i], font, 1.0, 2, &base);
        const double fontScale = std::min((img.cols - 4.0 * border) / std::max(1, unitSize.width),
                                          0.7 * lineH / std::max(1, unitSize.height));
        const int thickness = std::max(1, static_cast<int>(fontScale * 2.2));
        const cv::Size size = cv::getTextSize(lines[i], font, fontScale, thickness, &base);
        const cv::Point org((img.cols - size.width) / 2,
                            2 * border + i * lineH + (lineH + size.height) / 2);
        cv::putText(img, lines[i], org, font, fontScale, s.colour2Bgr, thickness, cv::LINE_AA);
    }
    // Bolt heads in the corners.
    for (const cv::Point& p :
         {cv::Point(2 * border, 2 * border), cv::Point(img.cols - 2 * border, 2 * border),
          cv::Point(2 * border, img.rows - 2 * border),
          cv::Point(img.cols - 2 * border, img.rows - 2 * border)}) {
        cv::circle(img, p, std::max(2, border / 2), cv::Scalar(90, 90, 90), cv::FILLED);
    }
    addGrain(img, 5, rng);
    return img;
}

cv::Mat stripes(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3);
    const int band = std::max(1, s.widthPx / 8);
    for (int c = 0; c < img.cols; ++c) {
        const cv::Scalar& col = (c / band) % 2 == 0 ? s.colourBgr : s.colour2Bgr;
        img.col(c).setTo(col);
    }
    addGrain(img, 5, rng);
    return img;
}

cv::Mat wood(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    const int plank = std::max(8, s.heightPx / 6);
    for (int r = 0; r < img.rows; ++r) {
        const double phase = uniform(rng, 0, 1) * 0.0 + (r / plank) * 1.7;
        for (int c = 0; c < img.cols; ++c) {
            const double grain = 0.9 +
                                 0.08 * std::sin(0.35 * r + 3.0 * std::sin(0.02 * c + phase)) +
                                 0.04 * std::sin(0.9 * r + 0.05 * c);
            img.at<cv::Vec3b>(r, c) = cv::Vec3b(cv::saturate_cast<uchar>(s.colourBgr[0] * grain),
                                                cv::saturate_cast<uchar>(s.colourBgr[1] * grain),
                                                cv::saturate_cast<uchar>(s.colourBgr[2] * grain));
        }
        if (r % plank == 0) {
            img.row(r).setTo(scale(s.colourBgr, 0.5));
        }
    }
    for (int i = 0; i < 5; ++i) {
        cv::ellipse(img, {uniformInt(rng, 0, img.cols - 1), uniformInt(rng, 0, img.rows - 1)},
                    {uniformInt(rng, 3, 8), uniformInt(rng, 2, 4)}, 0, 0, 360,
                    scale(s.colourBgr, 0.55), cv::FILLED, cv::LINE_AA);
    }
    addGrain(img, 6, rng);
    return img;
}

cv::Mat concrete(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    for (int i = 0; i < s.widthPx * s.heightPx / 60; ++i) {
        cv::circle(img, {uniformInt(rng, 0, img.cols - 1), uniformInt(rng, 0, img.rows - 1)},
                   uniformInt(rng, 1, 2), scale(s.colourBgr, uniform(rng, 0.7, 1.15)), cv::FILLED);
    }
    // Expansion joints and oil stains.
    cv::line(img, {0, img.rows / 2}, {img.cols, img.rows / 2}, scale(s.colourBgr, 0.6), 2);
    cv::line(img, {img.cols / 2, 0}, {img.cols / 2, img.rows}, scale(s.colourBgr, 0.6), 2);
    for (int i = 0; i < 3; ++i) {
        cv::ellipse(img, {uniformInt(rng, 0, img.cols - 1), uniformInt(rng, 0, img.rows - 1)},
                    {uniformInt(rng, 8, 24), uniformInt(rng, 5, 14)}, uniform(rng, 0, 180), 0, 360,
                    scale(s.colourBgr, 0.65), cv::FILLED, cv::LINE_AA);
    }
    addGrain(img, 8, rng);
    return img;
}

const char* const kLabels[] = {"M8",    "10MM",   "13MM", "DRILL", "SPARE", "FILTER",
                               "HOSE",  "GLYCOL", "JP-8", "CORE",  "BOX 7", "TRACK",
                               "WINCH", "BOLTS",  "SKI",  "AUGER", "CABLE", "LAMP"};

cv::Mat pegboard(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    for (int y = 6; y < img.rows; y += 12) {
        for (int x = 6; x < img.cols; x += 12) {
            cv::circle(img, {x, y}, 1, scale(s.colourBgr, 0.45), cv::FILLED);
        }
    }
    const int tools = std::max(6, s.widthPx * s.heightPx / 5000);
    for (int i = 0; i < tools; ++i) {
        const cv::Point p(uniformInt(rng, 10, img.cols - 40), uniformInt(rng, 10, img.rows - 60));
        const cv::Scalar col(uniformInt(rng, 10, 200), uniformInt(rng, 10, 200),
                             uniformInt(rng, 10, 200));
        switch (uniformInt(rng, 0, 3)) {
            case 0:  // spanner
                cv::line(img, p, p + cv::Point(0, 45), col, 5, cv::LINE_AA);
                cv::circle(img, p, 7, col, 3, cv::LINE_AA);
                break;
            case 1:  // hammer
                cv::line(img, p, p + cv::Point(0, 50), cv::Scalar(40, 90, 150), 6);
                cv::rectangle(img, cv::Rect(p.x - 12, p.y - 4, 24, 10), col, cv::FILLED);
                break;
            case 2:  // saw
                cv::rectangle(img, cv::Rect(p.x, p.y, 34, 14), col, cv::FILLED);
                for (int k = 0; k < 34; k += 4) {
                    cv::line(img, {p.x + k, p.y + 14}, {p.x + k + 2, p.y + 18}, col, 1);
                }
                break;
            default:  // labelled bin
                cv::rectangle(img, cv::Rect(p.x, p.y, 36, 22), col, cv::FILLED);
                cv::putText(img, kLabels[uniformInt(rng, 0, 17)], {p.x + 2, p.y + 15},
                            cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(255, 255, 255), 1);
        }
    }
    addGrain(img, 5, rng);
    return img;
}

cv::Mat shelves(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, cv::Scalar(50, 55, 60));
    const int levels = 4;
    const int levelH = img.rows / levels;
    for (int l = 0; l < levels; ++l) {
        const int floorY = (l + 1) * levelH - 6;
        cv::rectangle(img, cv::Rect(0, floorY, img.cols, 6), s.colourBgr, cv::FILLED);
        int x = uniformInt(rng, 0, 10);
        while (x < img.cols - 20) {
            const int w = uniformInt(rng, 18, 60);
            const int h = uniformInt(rng, levelH / 3, levelH - 10);
            const cv::Scalar col(uniformInt(rng, 30, 230), uniformInt(rng, 30, 230),
                                 uniformInt(rng, 30, 230));
            cv::rectangle(img, cv::Rect(x, floorY - h, w, h), col, cv::FILLED);
            cv::rectangle(img, cv::Rect(x, floorY - h, w, h), scale(col, 0.5), 1);
            if (w > 30) {
                cv::rectangle(img, cv::Rect(x + 4, floorY - h + 4, w - 8, 12),
                              cv::Scalar(240, 240, 240), cv::FILLED);
                cv::putText(img, kLabels[uniformInt(rng, 0, 17)], {x + 5, floorY - h + 14},
                            cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(0, 0, 0), 1);
            }
            x += w + uniformInt(rng, 2, 12);
        }
    }
    cv::rectangle(img, cv::Rect(0, 0, 6, img.rows), s.colourBgr, cv::FILLED);
    cv::rectangle(img, cv::Rect(img.cols - 6, 0, 6, img.rows), s.colourBgr, cv::FILLED);
    addGrain(img, 5, rng);
    return img;
}

cv::Mat panels(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3, s.colourBgr);
    const int n = 4;
    const int w = img.cols / n;
    for (int i = 0; i <= n; ++i) {
        cv::line(img, {i * w, 0}, {i * w + w / 2, img.rows}, s.colour2Bgr, 2, cv::LINE_AA);
        cv::line(img, {i * w, 0}, {i * w - w / 2, img.rows}, s.colour2Bgr, 2, cv::LINE_AA);
    }
    cv::line(img, {0, img.rows / 2}, {img.cols, img.rows / 2}, s.colour2Bgr, 2);
    addGrain(img, 5, rng);
    return img;
}

cv::Mat checker(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat img(s.heightPx, s.widthPx, CV_8UC3);
    const int square = std::max(4, s.widthPx / 8);
    for (int r = 0; r < img.rows; ++r) {
        for (int c = 0; c < img.cols; ++c) {
            const cv::Scalar& col = ((r / square) + (c / square)) % 2 ? s.colourBgr : s.colour2Bgr;
            img.at<cv::Vec3b>(r, c) = cv::Vec3b(
                static_cast<uchar>(col[0]), static_cast<uchar>(col[1]), static_cast<uchar>(col[2]));
        }
    }
    addGrain(img, 3, rng);
    return img;
}

cv::Mat photo(const TextureSpec& s, std::mt19937_64& rng) {
    cv::Mat src = cv::imread(s.photo.string(), cv::IMREAD_COLOR);
    if (src.empty()) {
        throw std::runtime_error("cannot read photograph '" + s.photo.string() + "'");
    }
    cv::Mat img;
    cv::resize(src, img, cv::Size(s.widthPx, s.heightPx), 0, 0, cv::INTER_AREA);
    if (s.framed) {
        const int b = std::max(4, std::min(img.cols, img.rows) / 16);
        cv::rectangle(img, cv::Rect(0, 0, img.cols, img.rows), s.colour2Bgr, b);
        const std::string caption = s.text.empty() ? s.photo.stem().string() : s.text;
        cv::rectangle(img, cv::Rect(b, img.rows - 4 * b, img.cols - 2 * b, 3 * b),
                      cv::Scalar(245, 245, 245), cv::FILLED);
        cv::putText(img, caption, {2 * b, img.rows - 2 * b}, cv::FONT_HERSHEY_SIMPLEX, 0.05 * b,
                    cv::Scalar(0, 0, 0), std::max(1, b / 5), cv::LINE_AA);
    }
    addGrain(img, 3, rng);
    return img;
}

}  // namespace

std::uint64_t stableHash(const std::string& text) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char ch : text) {
        h ^= ch;
        h *= 1099511628211ULL;
    }
    return h;
}

cv::Mat makeTexture(const TextureSpec& spec) {
    if (spec.widthPx < 2 || spec.heightPx < 2 || spec.widthPx > 4096 || spec.heightPx > 4096) {
        throw std::invalid_argument("texture size must be 2..4096 pixels a side");
    }
    std::mt19937_64 rng(spec.seed);
    switch (spec.kind) {
        case TextureKind::kSolid:
            return solid(spec, rng);
        case TextureKind::kSnow:
            return snow(spec, rng);
        case TextureKind::kCanvas:
            return canvas(spec, rng);
        case TextureKind::kCorrugated:
            return corrugated(spec, rng);
        case TextureKind::kSign:
            return sign(spec, rng);
        case TextureKind::kStripes:
            return stripes(spec, rng);
        case TextureKind::kWood:
            return wood(spec, rng);
        case TextureKind::kConcrete:
            return concrete(spec, rng);
        case TextureKind::kPegboard:
            return pegboard(spec, rng);
        case TextureKind::kShelves:
            return shelves(spec, rng);
        case TextureKind::kPanels:
            return panels(spec, rng);
        case TextureKind::kChecker:
            return checker(spec, rng);
        case TextureKind::kPhoto:
            return photo(spec, rng);
    }
    throw std::invalid_argument("unknown texture kind");
}

}  // namespace camploc::sim
