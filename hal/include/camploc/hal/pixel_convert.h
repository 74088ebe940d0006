// Pixel conversion from what cameras deliver to what frames hold.
//
// Pure functions: bytes in, an owned cv::Mat (CV_8UC3 BGR or CV_8UC1 grey)
// out. The colour maths is OpenCV's (cvtColor, imdecode); YUYV follows
// ITU-R BT.601 with limited range (Y 16..235), as V4L2 cameras send it.
// `bytesPerLine` is the row stride the driver reports; 0 means tightly packed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include <camploc/core/result.h>
#include <camploc/hal/camera.h>

namespace camploc::hal {

/// YUYV 4:2:2 (Y0 U Y1 V per two pixels); width must be even.
Result<cv::Mat> convertYuyv(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                            std::size_t bytesPerLine, OutputFormat output);
/// 8-bit grey.
Result<cv::Mat> convertGrey(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                            std::size_t bytesPerLine, OutputFormat output);
/// Packed 24-bit R G B.
Result<cv::Mat> convertRgb24(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                             std::size_t bytesPerLine, OutputFormat output);
/// Packed 24-bit B G R.
Result<cv::Mat> convertBgr24(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                             std::size_t bytesPerLine, OutputFormat output);
/// A JPEG image (Motion-JPEG frame); a corrupt image is kCorrupt.
Result<cv::Mat> decodeMjpeg(std::span<const std::uint8_t> data, OutputFormat output);

/// Dispatches on the device format (kAuto is an error: the format must be
/// negotiated first).
Result<cv::Mat> convertFrame(V4l2PixelFormat format, std::span<const std::uint8_t> data,
                             int widthPx, int heightPx, std::size_t bytesPerLine,
                             OutputFormat output);

/// Converts an 8-bit BGR, BGRA or grey image to the output format (copying
/// only when the format changes).
Result<cv::Mat> toOutputFormat(const cv::Mat& image, OutputFormat output);

}  // namespace camploc::hal
