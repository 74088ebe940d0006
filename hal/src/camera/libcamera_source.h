// The libcamera driver's seam for tests (internal to hal/; built with
// CAMPLOC_HAVE_LIBCAMERA).
//
// LibcameraSource streams from a LibcameraCapture that a LibcameraCameras
// made: by default the real one on libcamera's CameraManager
// (makeRealLibcameraCameras). Tests pass fakes that deliver frames, go away,
// block in their open or fail on command, so the loss and reopen handling
// runs without a camera.
//
// Threading: the source's next() runs on the caller's thread and never waits
// on libcamera's calls: a lost capture is destroyed and open() is called on
// the source's reopener thread (camera_reopener.h, docs/camera.md). A capture
// calls its sink on the camera's own thread.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <camploc/core/result.h>
#include <camploc/hal/camera.h>

namespace camploc::hal::detail {

/// What a running capture tells its source, on the camera's thread (for
/// libcamera: its request-completion and hot-plug threads), until the
/// capture's destructor has returned.
class LibcameraSink {
public:
    virtual ~LibcameraSink() = default;
    /// A completed request, converted (or kCorrupt when it failed).
    virtual void frame(Result<Frame> frame) = 0;
    /// The controls the pipeline applied, read back once from the first
    /// completed request.
    virtual void controlsApplied(std::vector<std::string> controls) = 0;
    /// The camera went away.
    virtual void disconnected(std::string why) = 0;
};

/// A camera acquired, configured and started, its requests queued. The
/// destructor releases it cleanly (Camera::stop, the requests, munmap of the
/// buffers, FrameBufferAllocator::free, Camera::release), which may take long.
class LibcameraCapture {
public:
    virtual ~LibcameraCapture() = default;
};

struct LibcameraOpened {
    std::unique_ptr<LibcameraCapture> capture;
    std::string cameraId;  ///< libcamera's id of the camera opened
    int widthPx = 0;       ///< the size the pipeline delivers
    int heightPx = 0;
    std::string deviceFormat;  ///< e.g. "RGB888 640x480 (4 buffers)"
};

/// The cameras a source can open: libcamera's CameraManager, or a fake.
class LibcameraCameras {
public:
    virtual ~LibcameraCameras() = default;
    /// Starts the camera manager, from the source's start(). `cameraAdded`
    /// is called with the id of each camera hot-plugged later, on the
    /// manager's thread, until stop(). An error is final (kFailed).
    virtual Status start(std::function<void(const std::string& id)> cameraAdded) = 0;
    /// Looks the configured camera up (by id, or index in the manager's
    /// list), acquires, configures, allocates and maps its buffers, queues its
    /// requests and starts it. The capture calls `sink` until it is
    /// destroyed. kUnsupported and kInvalidArgument are configuration
    /// problems that are not retried. May block; called from the source's
    /// start() and from its reopener thread, never two at once.
    virtual Result<LibcameraOpened> open(const CameraConfig& config, LibcameraSink& sink) = 0;
    /// Stops the manager. Every capture open() made has been destroyed.
    virtual void stop() = 0;
};

/// The real cameras: one libcamera::CameraManager (one per process at a
/// time), started by start(). The clock stamps frames of pipelines without
/// timestamps; it is borrowed.
std::unique_ptr<LibcameraCameras> makeRealLibcameraCameras(Clock& clock);

/// The libcamera frame source on `cameras` (the registry's "libcamera"
/// driver uses makeRealLibcameraCameras). The clock is borrowed and paces the
/// reopen backoff.
std::unique_ptr<FrameSource> makeLibcameraSource(const CameraConfig& config, Clock& clock,
                                                 std::unique_ptr<LibcameraCameras> cameras);

}  // namespace camploc::hal::detail
