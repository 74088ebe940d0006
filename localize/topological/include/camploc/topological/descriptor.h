// Global appearance descriptors of chapter 4 (Tables 4.2 and 4.3) and one
// beyond it.
//
// Names (parseDescriptorName):
//   grey-hist-RxC[-bB][-norm][-soft]  grey histogram on an R x C grid, B bins
//   colour-hist-RxC[-bB][-hsv][-norm][-soft]
//                                     the three band histograms appended per
//                                     cell (R, G, B order; H, S, V with -hsv)
// -norm (not in the dissertation): the image is first area-averaged to at most
// 160 pixels wide, so sensor noise averages out instead of smearing every
// histogram peak, and exposure-normalised, so its 95th grey percentile (the
// snow, in a polar camp) maps to 230; a global gain (exposure, light level)
// then no longer moves the large snow and sky peaks between bins. Both
// otherwise dominate the histogram's variance and so its PCA.
// -soft (not in the dissertation): the descriptor tolerates the colour error
// of a camera path (YUYV 4:2:2 with 8-bit chroma moves a pixel's B by up to
// 1 level and R by 0.8). Every band histogram is smoothed with a Gaussian of
// 4 grey levels (mass-preserving; wrapped around for hue), and with -hsv a
// pixel's hue counts only as far as its chroma (max - min of B, G, R) makes
// it measurable: not at all below 8 levels, fully from 32, linearly between,
// the rest of its mass spread evenly over the hue bins. Without it the hue
// of overcast snow and sky (tints of 2-4 levels) jumps by 20 degrees through
// YUYV, and a map from rendered images names the right place on no YUYV
// frame (docs/topological.md, "Through the camera path").
//   hu-grey                      7 Hu moments of the grey image
//   hu-rgb                       7 Hu moments of each of the R, G, B bands (21)
//   eigenimages                  the grey image downscaled to 32 x 12, which the
//                                map builder projects onto 20 eigenimages
//   thumbnail                    (not in the dissertation) the grey image
//                                downscaled to 32 x 16 with each 8 x 8 patch
//                                normalised to zero mean and unit variance, as
//                                in SeqSLAM; robust to illumination and season
//   hog[-WxH][-cN]               (not in the dissertation) histograms of
//                                oriented gradients (cv::HOGDescriptor, 9
//                                bins, blocks of 2 x 2 cells of N px, stride
//                                one cell, L2-Hys) of the grey image
//                                area-averaged to W x H (default 128 x 48,
//                                cells of 16 px: 14 blocks, 504 values). It
//                                keeps where the edges of the structures are
//                                and how they run, which a global histogram
//                                of snow and sky loses, and is insensitive
//                                to exposure (block normalisation)
// Default bins: 256 on 1x1 and 2x2 grids, 128 on 3x3 and finer (Table 4.2).
// Aliases: "colour-hist-1x1-64" = colour-hist-1x1-b64 (the polar test).
//
// Histograms are normalised so every cell's band sums to 1: the descriptor
// does not depend on the image size. Hu moments are log-scaled,
// -sign(h) * log10(|h|), because the raw values span ten orders of magnitude
// and a Gaussian cannot model them.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/core/result.h>

namespace camploc::localize {

enum class DescriptorKind { kHistogram, kHuMoments, kEigenimage, kThumbnail, kHog };

struct DescriptorConfig {
    DescriptorKind kind = DescriptorKind::kHistogram;
    bool colour = true;      ///< histograms and Hu moments: three bands instead of grey
    bool hsv = false;        ///< histograms: HSV bands instead of RGB
    bool normalise = false;  ///< histograms: exposure-normalise the image first
    bool soft = false;       ///< histograms: smoothed bins, hue weighted by chroma (-soft)
    int gridRows = 1;        ///< histograms
    int gridCols = 1;        ///< histograms
    int bins = 256;          ///< histograms, per band, in [2, 256]
    int widthPx = 32;        ///< eigenimage / thumbnail / HOG image size
    int heightPx = 12;
    int patchPx = 8;  ///< thumbnail normalisation patch; HOG cell size

    /// Length of the raw descriptor (before PCA).
    int size() const;
    /// Canonical name, parseable by parseDescriptorName.
    std::string name() const;
    /// The PCA size the map builder uses by default: 25 for histograms and 20
    /// for eigenimages (Table 4.3); 0 (no PCA) for Hu moments, which the
    /// dissertation did not reduce, and for the thumbnail; 25 for HOG.
    int defaultComponents() const {
        switch (kind) {
            case DescriptorKind::kHistogram:
            case DescriptorKind::kHog:
                return 25;
            case DescriptorKind::kEigenimage:
                return 20;
            default:
                return 0;
        }
    }
};

/// Parses a descriptor name (see above); the error names the bad part.
Result<DescriptorConfig> parseDescriptorName(const std::string& name);
/// The descriptors of Table 4.3 in the dissertation's order, plus
/// colour-hist-1x1-64, thumbnail and hog.
std::vector<std::string> standardDescriptorNames();

/// Computes the raw descriptor of an 8-bit grey (CV_8UC1) or BGR (CV_8UC3)
/// image. Colour descriptors of a grey image use the grey band three times.
/// Errors: empty image, wrong depth, or a grid finer than the image.
Result<std::vector<double>> computeDescriptor(const DescriptorConfig& config, const cv::Mat& image);

}  // namespace camploc::localize
