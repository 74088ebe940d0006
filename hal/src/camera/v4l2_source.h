// The V4L2 driver's seam for tests (internal to hal/).
//
// V4l2Source streams from a V4l2Capture that a V4l2Opener made: by default
// openV4l2Capture(), the real ioctl sequence of v4l2_device.*. Tests pass an
// opener that makes a fake capture (one that blocks, fails or goes away on
// command), so the loss and reopen handling runs without a device.
//
// Threading: the source's next() runs on the caller's thread and never
// blocks on the device's teardown or on an open; a lost capture is destroyed
// and the opener is called on the source's reopener thread (docs/camera.md).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/hal/camera.h>

#include "v4l2_device.h"

namespace camploc::hal::detail {

/// A streaming capture device. Its destructor stops the stream and closes the
/// device (STREAMOFF, munmap, close), which may take long on a slow driver.
class V4l2Capture {
public:
    virtual ~V4l2Capture() = default;
    /// As V4l2Stream::waitReadable: false on timeout, kDeviceLost when gone.
    virtual Result<bool> waitReadable(int timeoutMs) = 0;
    /// As V4l2Stream::dequeueNewest.
    virtual Result<std::optional<DequeuedBuffer>> dequeueNewest() = 0;
    virtual Status requeue(std::uint32_t index) = 0;
};

/// A device opened, its format negotiated, its controls applied and its
/// stream started.
struct V4l2Opened {
    std::unique_ptr<V4l2Capture> capture;
    NegotiatedFormat format;
    std::string path;                   ///< the node opened, e.g. "/dev/video0"
    std::string deviceFormat;           ///< e.g. "YUYV 640x480 @ 30 Hz, 4 buffers (card, driver)"
    std::vector<std::string> controls;  ///< controls applied, with their read-back values
    std::string warning;                ///< the last control problem, empty when none
};

/// Opens the configured camera. Errors as V4l2Device::open and negotiate:
/// kUnsupported and kInvalidArgument are configuration problems retrying
/// will not fix. May block for as long as the device takes; it is called
/// from start() and from the source's reopener thread.
using V4l2Opener = std::function<Result<V4l2Opened>(const CameraConfig&)>;

/// The real opener: resolve the node, open, negotiate, controls, stream on.
Result<V4l2Opened> openV4l2Capture(const CameraConfig& config);

/// The V4L2 frame source on `opener` (the registry's "v4l2" driver uses
/// openV4l2Capture). The clock is borrowed and paces the reopen backoff.
std::unique_ptr<FrameSource> makeV4l2Source(const CameraConfig& config, Clock& clock,
                                            V4l2Opener opener);

}  // namespace camploc::hal::detail
