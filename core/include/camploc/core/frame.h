// The frame: what every camera driver hands out and every stage consumes.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include <camploc/core/pose.h>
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
    MonotonicNs captureNs = 0;  ///< capture time, CLOCK_MONOTONIC (or simulated)
    std::uint64_t sequence = 0; ///< driver sequence number; gaps mean drops
    std::string source;         ///< driver and device, e.g. "v4l2:/dev/video0"
    std::optional<GroundTruth> truth;
};

}  // namespace camploc
