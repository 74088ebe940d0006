#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/hal/pixel_convert.h>

namespace camploc::hal {

namespace {

// Checks the buffer holds `heightPx` rows of `stride` bytes (the last row only
// needs its pixels) and wraps it without copying.
Result<cv::Mat> wrapRows(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                         std::size_t bytesPerLine, int bytesPerPixel, int cvType,
                         std::string_view what) {
    if (widthPx <= 0 || heightPx <= 0) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: bad frame size {}x{}", what, widthPx, heightPx));
    }
    const std::size_t rowBytes = static_cast<std::size_t>(widthPx) * bytesPerPixel;
    const std::size_t stride = bytesPerLine == 0 ? rowBytes : bytesPerLine;
    if (stride < rowBytes) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: row stride {} bytes is shorter than a row of {} pixels "
                                "({} bytes)",
                                what, stride, widthPx, rowBytes));
    }
    const std::size_t need = stride * static_cast<std::size_t>(heightPx - 1) + rowBytes;
    if (data.size() < need) {
        return fail(ErrorCode::kCorrupt, fmt::format("{}: frame has {} bytes, {}x{} needs {}", what,
                                                     data.size(), widthPx, heightPx, need));
    }
    // cv::Mat never writes through this header; the const_cast only satisfies
    // its constructor, which has no const-data overload.
    return cv::Mat(heightPx, widthPx, cvType,
                   const_cast<std::uint8_t*>(data.data()),  // NOLINT
                   stride);
}

}  // namespace

Result<cv::Mat> toOutputFormat(const cv::Mat& image, OutputFormat output) {
    if (image.empty() || image.depth() != CV_8U) {
        return fail(ErrorCode::kInvalidArgument, "expected a non-empty 8-bit image");
    }
    cv::Mat out;
    switch (image.channels()) {
        case 1:
            if (output == OutputFormat::kGray8) {
                return image;
            }
            cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
            return out;
        case 3:
            if (output == OutputFormat::kBgr8) {
                return image;
            }
            cv::cvtColor(image, out, cv::COLOR_BGR2GRAY);
            return out;
        case 4:
            cv::cvtColor(image, out,
                         output == OutputFormat::kBgr8 ? cv::COLOR_BGRA2BGR : cv::COLOR_BGRA2GRAY);
            return out;
        default:
            return fail(ErrorCode::kUnsupported,
                        fmt::format("cannot convert an image with {} channels", image.channels()));
    }
}

Result<cv::Mat> convertYuyv(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                            std::size_t bytesPerLine, OutputFormat output) {
    if (widthPx % 2 != 0) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("YUYV: width {} is odd; YUYV pairs pixels", widthPx));
    }
    Result<cv::Mat> in = wrapRows(data, widthPx, heightPx, bytesPerLine, 2, CV_8UC2, "YUYV");
    if (!in) {
        return in.error();
    }
    cv::Mat out;
    cv::cvtColor(*in, out,
                 output == OutputFormat::kBgr8 ? cv::COLOR_YUV2BGR_YUYV : cv::COLOR_YUV2GRAY_YUYV);
    return out;
}

Result<cv::Mat> convertGrey(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                            std::size_t bytesPerLine, OutputFormat output) {
    Result<cv::Mat> in = wrapRows(data, widthPx, heightPx, bytesPerLine, 1, CV_8UC1, "GREY");
    if (!in) {
        return in.error();
    }
    cv::Mat out;
    if (output == OutputFormat::kGray8) {
        in->copyTo(out);
    } else {
        cv::cvtColor(*in, out, cv::COLOR_GRAY2BGR);
    }
    return out;
}

Result<cv::Mat> convertRgb24(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                             std::size_t bytesPerLine, OutputFormat output) {
    Result<cv::Mat> in = wrapRows(data, widthPx, heightPx, bytesPerLine, 3, CV_8UC3, "RGB24");
    if (!in) {
        return in.error();
    }
    cv::Mat out;
    cv::cvtColor(*in, out, output == OutputFormat::kBgr8 ? cv::COLOR_RGB2BGR : cv::COLOR_RGB2GRAY);
    return out;
}

Result<cv::Mat> convertBgr24(std::span<const std::uint8_t> data, int widthPx, int heightPx,
                             std::size_t bytesPerLine, OutputFormat output) {
    Result<cv::Mat> in = wrapRows(data, widthPx, heightPx, bytesPerLine, 3, CV_8UC3, "BGR24");
    if (!in) {
        return in.error();
    }
    cv::Mat out;
    if (output == OutputFormat::kBgr8) {
        in->copyTo(out);
    } else {
        cv::cvtColor(*in, out, cv::COLOR_BGR2GRAY);
    }
    return out;
}

Result<cv::Mat> decodeMjpeg(std::span<const std::uint8_t> data, OutputFormat output) {
    if (data.size() < 4 || data[0] != 0xFF || data[1] != 0xD8) {
        return fail(
            ErrorCode::kCorrupt,
            fmt::format("MJPEG: frame of {} bytes does not start with a JPEG marker", data.size()));
    }
    const cv::Mat encoded(1, static_cast<int>(data.size()), CV_8UC1,
                          const_cast<std::uint8_t*>(data.data()));  // NOLINT: read only
    cv::Mat out = cv::imdecode(
        encoded, output == OutputFormat::kBgr8 ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
    if (out.empty()) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("MJPEG: cannot decode a frame of {} bytes", data.size()));
    }
    return out;
}

Result<cv::Mat> convertFrame(V4l2PixelFormat format, std::span<const std::uint8_t> data,
                             int widthPx, int heightPx, std::size_t bytesPerLine,
                             OutputFormat output) {
    switch (format) {
        case V4l2PixelFormat::kYuyv:
            return convertYuyv(data, widthPx, heightPx, bytesPerLine, output);
        case V4l2PixelFormat::kMjpeg:
            return decodeMjpeg(data, output);
        case V4l2PixelFormat::kGrey:
            return convertGrey(data, widthPx, heightPx, bytesPerLine, output);
        case V4l2PixelFormat::kRgb24:
            return convertRgb24(data, widthPx, heightPx, bytesPerLine, output);
        case V4l2PixelFormat::kBgr24:
            return convertBgr24(data, widthPx, heightPx, bytesPerLine, output);
        case V4l2PixelFormat::kAuto:
            break;
    }
    return fail(ErrorCode::kInvalidArgument, "pixel format not negotiated (auto)");
}

}  // namespace camploc::hal
