// Procedural textures of a polar camp (canvas, corrugated metal, stencilled
// signs, plywood, pegboards, shelving...) and photographs used as textures.
// Every generator is deterministic: the same spec gives the same pixels.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace camploc::sim {

enum class TextureKind {
    kSolid,       ///< one colour with faint grain
    kSnow,        ///< wind-packed snow with drift ripples
    kCanvas,      ///< woven tent canvas with seams
    kCorrugated,  ///< corrugated metal sheet (ridges along the texture's rows)
    kSign,        ///< a board with a border and stencilled text lines
    kStripes,     ///< alternating bands of colour and colour2
    kWood,        ///< plywood / planks with grain
    kConcrete,    ///< speckled grey slab
    kPegboard,    ///< tool wall: perforated board with tool silhouettes and labels
    kShelves,     ///< shelving with boxes, drums and labels
    kPanels,      ///< dome cladding: triangular panels with rivet lines
    kChecker,     ///< calibration-style checkerboard
    kPhoto,       ///< a photograph file, optionally framed
};

struct TextureSpec {
    TextureKind kind = TextureKind::kSolid;
    cv::Scalar colourBgr{200, 200, 200};
    cv::Scalar colour2Bgr{40, 40, 40};
    std::string text;  ///< sign text; '|' separates lines
    std::filesystem::path photo;
    int widthPx = 256;
    int heightPx = 256;
    std::uint64_t seed = 1;
    bool framed = false;  ///< photo: draw a frame and a caption strip
};

/// Builds the texture (CV_8UC3 BGR, heightPx x widthPx). Throws
/// std::runtime_error naming the file when a photograph cannot be read.
cv::Mat makeTexture(const TextureSpec& spec);

/// 64-bit FNV-1a of a string: stable seeds from names on every platform.
std::uint64_t stableHash(const std::string& text);

}  // namespace camploc::sim
