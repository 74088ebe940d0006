// Video4Linux2 device discovery (used by `camploc cameras` and the tests).
// The streaming driver itself is reached through FrameSourceRegistry
// ("v4l2"); its ioctl sequence lives in hal/src/camera/v4l2_device.*.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <camploc/core/result.h>

namespace camploc::hal {

struct V4l2SizeInfo {
    int widthPx = 0;
    int heightPx = 0;
    bool stepwise = false;        ///< a range: widthPx/heightPx are the maximum
    std::vector<double> ratesHz;  ///< discrete frame rates, empty when unknown
};

struct V4l2FormatInfo {
    std::uint32_t fourcc = 0;
    std::string description;
    std::vector<V4l2SizeInfo> sizes;
};

struct V4l2DeviceInfo {
    std::filesystem::path path;
    std::vector<std::filesystem::path> links;  ///< /dev/v4l/by-id names pointing here
    std::string driver;                        ///< kernel driver, e.g. "vivid", "uvcvideo"
    std::string card;                          ///< device name
    std::string busInfo;
    bool canCapture = false;              ///< single-planar video capture with streaming
    std::vector<V4l2FormatInfo> formats;  ///< filled when asked for
};

/// "YUYV", "MJPG", ... from a V4L2 fourcc code.
std::string fourccToString(std::uint32_t fourcc);

/// Resolves a configured device: a path is used as given; a bare name is
/// looked up in /dev/v4l/by-id, then in /dev. A missing device is kNotFound
/// naming it and listing the by-id names that exist.
Result<std::filesystem::path> resolveV4l2Device(std::string_view nameOrPath);

/// Every /dev/video* node that answers VIDIOC_QUERYCAP, sorted by path.
/// With `withFormats`, formats, sizes and rates are enumerated too.
std::vector<V4l2DeviceInfo> listV4l2Devices(bool withFormats);

}  // namespace camploc::hal
