// A V4L2 video *output* writer: feeds frames to an output node (for example
// vivid's, whose output-to-capture loop hands them back on its capture node),
// so recorded frames can reach the V4L2 capture driver through a real kernel
// device. Used by `camploc camera play` and the bench (docs/bench.md).
//
// Sequence: QUERYCAP (video output + streaming), S_FMT on
// V4L2_BUF_TYPE_VIDEO_OUTPUT (YUYV, progressive, sRGB), REQBUFS/QUERYBUF/mmap,
// then per frame: take a free buffer (one never queued, or one DQBUF'ed after
// the device has shown it), convert the BGR image into it, QBUF; STREAMON
// after the first QBUF. The device's own frame clock paces write(): once all
// buffers are queued, write() waits until the device releases one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <camploc/core/result.h>
#include <camploc/hal/unique_fd.h>

namespace camploc::hal {

/// BGR (CV_8UC3) to YUYV 4:2:2, ITU-R BT.601 limited range (Y 16..235,
/// chroma 16..240), the inverse of what convertYuyv() decodes. Each pixel
/// pair shares the mean of its two chroma values. `out` holds `heightPx`
/// rows of `bytesPerLine` bytes (0: tightly packed, 2 * width). Errors:
/// kInvalidArgument for an odd width, a non-BGR image or a short buffer.
Status convertBgrToYuyv(const cv::Mat& bgr, std::span<std::uint8_t> out,
                        std::size_t bytesPerLine = 0);

struct V4l2OutputConfig {
    std::filesystem::path device;  ///< the output node, e.g. /dev/video1
    int widthPx = 640;             ///< requested size; the device may adjust it
    int heightPx = 480;
    int bufferCount = 4;  ///< mmap ring, 2..16
};

struct V4l2OutputStats {
    std::uint64_t buffersQueued = 0;    ///< frames handed to the device
    std::uint64_t buffersReleased = 0;  ///< buffers the device gave back (shown)
};

class V4l2OutputWriter {
public:
    /// Opens the node, sets the format and maps the buffers (not streaming
    /// yet). Errors: kNotFound (no such node), kUnsupported (not a streaming
    /// video output node, or no YUYV), kIo, kDeviceLost.
    static Result<V4l2OutputWriter> open(const V4l2OutputConfig& config);
    V4l2OutputWriter(V4l2OutputWriter&& o) noexcept;
    V4l2OutputWriter& operator=(V4l2OutputWriter&& o) noexcept;
    V4l2OutputWriter(const V4l2OutputWriter&) = delete;
    V4l2OutputWriter& operator=(const V4l2OutputWriter&) = delete;
    ~V4l2OutputWriter();

    /// The size the device agreed to; write() needs images of this size.
    int widthPx() const { return widthPx_; }
    int heightPx() const { return heightPx_; }
    /// e.g. "YUYV 640x480, 4 buffers (vivid, vivid-000-vid-out)".
    std::string description() const;

    /// The image (BGR, of the negotiated size) converted to the device's
    /// YUYV layout (its row stride), for writeRaw(). Converting once and
    /// writing the bytes again and again keeps a still frame on the output.
    Result<std::vector<std::uint8_t>> toDeviceFormat(const cv::Mat& bgr) const;
    /// Queues one frame of device bytes (sizeImage() of them) into a free
    /// buffer. Waits up to `timeoutMs` for the device to release a buffer;
    /// kUnavailable when none was released in time (nothing queued).
    Status writeRaw(std::span<const std::uint8_t> deviceFrame, int timeoutMs);
    /// toDeviceFormat() then writeRaw().
    Status write(const cv::Mat& bgr, int timeoutMs);
    std::size_t sizeImage() const { return sizeImage_; }
    /// STREAMOFF and release of the buffers; idempotent.
    void stop();
    V4l2OutputStats stats() const { return stats_; }

private:
    struct Mapping {
        std::uint8_t* address = nullptr;
        std::size_t length = 0;
    };
    V4l2OutputWriter() = default;
    Result<std::uint32_t> freeBuffer(int timeoutMs);
    Status queue(std::uint32_t index, std::span<const std::uint8_t> deviceFrame);
    void release();

    std::filesystem::path path_;
    UniqueFd fd_;
    std::string card_;
    std::string driver_;
    int widthPx_ = 0;
    int heightPx_ = 0;
    std::size_t bytesPerLine_ = 0;
    std::size_t sizeImage_ = 0;
    std::vector<Mapping> buffers_;
    std::vector<std::uint32_t> neverQueued_;  ///< buffers still owned by us
    bool streaming_ = false;
    V4l2OutputStats stats_;
};

}  // namespace camploc::hal
