// The V4L2 ioctl sequence, behind two move-only RAII types (internal to hal/).
//
//   V4l2Device  owns the file descriptor: QUERYCAP, ENUM_*, S_FMT, S_PARM,
//               controls.
//   V4l2Stream  owns the mmap ring of a streaming device: REQBUFS, QUERYBUF,
//               mmap, QBUF, STREAMON; dequeue newest; STREAMOFF, munmap and
//               REQBUFS(0) in its destructor.
// Every ioctl is retried on EINTR. Errors name the device and the ioctl.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <linux/videodev2.h>

#include <camploc/core/result.h>
#include <camploc/core/time.h>
#include <camploc/hal/unique_fd.h>
#include <camploc/hal/v4l2.h>

namespace camploc::hal::detail {

using hal::UniqueFd;

/// ioctl retried on EINTR; returns 0 or -1 with errno set.
int xioctl(int fd, unsigned long request, void* arg);

/// The format the device agreed to.
struct NegotiatedFormat {
    std::uint32_t fourcc = 0;
    int widthPx = 0;
    int heightPx = 0;
    std::size_t bytesPerLine = 0;
    std::size_t sizeImage = 0;
    double frameRateHz = 0.0;  ///< 0 when the device cannot set or report it
};

class V4l2Device {
public:
    /// Opens (O_RDWR | O_NONBLOCK) and queries capabilities. Errors:
    /// kNotFound (no such node), kIo (cannot open), kUnsupported (not a
    /// single-planar streaming capture device).
    static Result<V4l2Device> open(const std::filesystem::path& path);

    const std::filesystem::path& path() const { return path_; }
    int fd() const { return fd_.get(); }
    const std::string& driver() const { return driver_; }
    const std::string& card() const { return card_; }
    const std::string& busInfo() const { return busInfo_; }
    bool canCapture() const { return canCapture_; }

    std::vector<V4l2FormatInfo> enumerateFormats(bool withSizes) const;
    /// S_FMT with the preferred fourccs tried in order (the first the device
    /// offers wins), then S_PARM for the rate. kUnsupported lists what the
    /// device offers when none of `fourccs` is among them.
    Result<NegotiatedFormat> negotiate(const std::vector<std::uint32_t>& fourccs, int widthPx,
                                       int heightPx, double frameRateHz);
    /// Sets a control (VIDIOC_S_CTRL) and reads it back (VIDIOC_G_CTRL).
    Result<std::int32_t> setControl(std::uint32_t id, std::int32_t value, std::string_view name);
    /// Whether the device has the control, and its range.
    std::optional<v4l2_queryctrl> queryControl(std::uint32_t id) const;

private:
    V4l2Device(std::filesystem::path path, UniqueFd fd)
        : path_(std::move(path)), fd_(std::move(fd)) {}

    std::filesystem::path path_;
    UniqueFd fd_;
    std::string driver_;
    std::string card_;
    std::string busInfo_;
    bool canCapture_ = false;
};

/// A dequeued buffer: a view of the mapped memory, valid until requeued.
struct DequeuedBuffer {
    std::uint32_t index = 0;
    std::span<const std::uint8_t> data;
    std::uint32_t sequence = 0;
    std::optional<MonotonicNs> timestampNs;  ///< set when the driver stamps CLOCK_MONOTONIC
    bool error = false;                      ///< V4L2_BUF_FLAG_ERROR: the data may be damaged
};

class V4l2Stream {
public:
    /// Allocates and maps `count` buffers on the (borrowed) device, queues them
    /// and starts streaming.
    static Result<V4l2Stream> start(const V4l2Device& device, int count);
    V4l2Stream(V4l2Stream&& o) noexcept;
    V4l2Stream& operator=(V4l2Stream&& o) noexcept;
    V4l2Stream(const V4l2Stream&) = delete;
    V4l2Stream& operator=(const V4l2Stream&) = delete;
    ~V4l2Stream();

    /// Waits up to `timeoutMs` (poll, EINTR resumed) until a buffer is ready.
    /// Returns false on timeout; errors are kDeviceLost (ENODEV, EIO, POLLERR)
    /// or kIo.
    Result<bool> waitReadable(int timeoutMs) const;
    /// Dequeues every ready buffer, requeues all but the newest and returns
    /// it (nullopt when none was ready). The returned buffer must be given back
    /// with requeue().
    Result<std::optional<DequeuedBuffer>> dequeueNewest();
    Status requeue(std::uint32_t index);
    std::size_t bufferCount() const { return buffers_.size(); }

private:
    struct Mapping {
        void* address = nullptr;
        std::size_t length = 0;
    };
    V4l2Stream(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
    void release();
    Result<std::optional<DequeuedBuffer>> dequeueOne();

    int fd_ = -1;  ///< borrowed from the V4l2Device
    std::filesystem::path path_;
    std::vector<Mapping> buffers_;
    bool streaming_ = false;
};

/// errno values that mean the device has gone away.
bool isDeviceGone(int err);

/// A fixed-size, NUL-padded string field of a V4L2 structure (driver, card,
/// description) as text.
std::string cString(const __u8* s, std::size_t n);

}  // namespace camploc::hal::detail
