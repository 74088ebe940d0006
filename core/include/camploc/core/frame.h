// The frame: what every camera driver hands out and every stage consumes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include <camploc/core/pose.h>
#include <camploc/core/result.h>
#include <camploc/core/time.h>

namespace camploc {

/// Ground truth carried by recordings and simulated drives, for evaluation.
/// Never used by the localizer itself.
struct GroundTruth {
    SitePose pose;           ///< true pose (covariance zero)
    int placeId = -1;        ///< site place id, -1 when outside every place
    std::string conditions;  ///< free text, e.g. "overcast,blowing-snow"
};

/// One captured image.
///
/// The image is 8-bit BGR (CV_8UC3) or 8-bit grey (CV_8UC1); drivers convert
/// whatever the device delivers. cv::Mat shares its pixels by reference count,
/// so copying a Frame is cheap and the pixels live as long as any copy.
struct Frame {
    cv::Mat image;
    MonotonicNs captureNs = 0;   ///< capture time, CLOCK_MONOTONIC (or simulated)
    std::uint64_t sequence = 0;  ///< driver sequence number; gaps mean drops
    std::string source;          ///< driver and device, e.g. "v4l2:/dev/video0"
    std::optional<GroundTruth> truth;
};

/// Checks that `image` is what a Frame carries (non-empty, 8-bit, grey or
/// BGR), for the stages that take one. The error (kInvalidArgument) starts
/// with `who`: "<who>: empty image" or "<who>: expected an 8-bit grey or BGR
/// image, got type <OpenCV type>".
inline Status checkFrameImage(const cv::Mat& image, std::string_view who) {
    if (image.empty()) {
        return fail(ErrorCode::kInvalidArgument, fmt::format("{}: empty image", who));
    }
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("{}: expected an 8-bit grey or BGR image, got type {}", who, image.type()));
    }
    return {};
}

}  // namespace camploc
