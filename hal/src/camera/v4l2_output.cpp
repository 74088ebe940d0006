// The V4L2 output writer (see camploc/hal/v4l2_output.h).
#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <poll.h>
#include <sys/mman.h>

#include <camploc/hal/v4l2.h>
#include <camploc/hal/v4l2_output.h>

#include "v4l2_device.h"

namespace camploc::hal {

namespace {

using detail::cString;
using detail::isDeviceGone;
using detail::xioctl;

ErrorCode codeOf(int err) {
    return isDeviceGone(err) ? ErrorCode::kDeviceLost : ErrorCode::kIo;
}

}  // namespace

Status convertBgrToYuyv(const cv::Mat& bgr, std::span<std::uint8_t> out, std::size_t bytesPerLine) {
    if (bgr.empty() || bgr.type() != CV_8UC3) {
        return fail(ErrorCode::kInvalidArgument, "YUYV: expected a non-empty 8-bit BGR image");
    }
    if (bgr.cols % 2 != 0) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("YUYV: width {} is odd; YUYV pairs pixels", bgr.cols));
    }
    const std::size_t rowBytes = static_cast<std::size_t>(bgr.cols) * 2;
    const std::size_t stride = bytesPerLine == 0 ? rowBytes : bytesPerLine;
    if (stride < rowBytes ||
        out.size() < stride * static_cast<std::size_t>(bgr.rows - 1) + rowBytes) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("YUYV: buffer of {} bytes (stride {}) is too small for {}x{}",
                                out.size(), stride, bgr.cols, bgr.rows));
    }
    // OpenCV 4.6 (Debian 12) converts YUYV to BGR but has no BGR to YUYV, so
    // the colour matrix is applied with cv::transform and only the 4:2:2
    // packing is written here. The matrix is BT.601 limited range, the inverse
    // of cv::COLOR_YUV2BGR_YUYV that convertYuyv() uses; rows are Y, U, V,
    // columns B, G, R and the offset.
    const cv::Matx34f m(0.098f, 0.504f, 0.257f, 16.0f,     //
                        0.439f, -0.291f, -0.148f, 128.0f,  //
                        -0.071f, -0.368f, 0.439f, 128.0f);
    cv::Mat yuv;
    cv::transform(bgr, yuv, m);  // CV_8UC3, saturated
    for (int r = 0; r < yuv.rows; ++r) {
        const auto* p = yuv.ptr<cv::Vec3b>(r);
        std::uint8_t* o = out.data() + stride * static_cast<std::size_t>(r);
        for (int c = 0; c < yuv.cols; c += 2) {
            const cv::Vec3b& a = p[c];
            const cv::Vec3b& b = p[c + 1];
            o[0] = a[0];
            o[1] = static_cast<std::uint8_t>((a[1] + b[1] + 1) / 2);
            o[2] = b[0];
            o[3] = static_cast<std::uint8_t>((a[2] + b[2] + 1) / 2);
            o += 4;
        }
    }
    return {};
}

Result<V4l2OutputWriter> V4l2OutputWriter::open(const V4l2OutputConfig& config) {
    if (config.bufferCount < 2 || config.bufferCount > 16) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: buffer count {} outside 2..16", config.device.string(),
                                config.bufferCount));
    }
    const std::string name = config.device.string();
    const int fd = ::open(config.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        return fail(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                    fmt::format("{}: cannot open: {}", name, std::strerror(err)));
    }
    V4l2OutputWriter w;
    w.path_ = config.device;
    w.fd_ = UniqueFd(fd);
    v4l2_capability cap{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
        return fail(ErrorCode::kUnsupported, fmt::format("{}: not a V4L2 device (QUERYCAP: {})",
                                                         name, std::strerror(errno)));
    }
    w.card_ = cString(cap.card, sizeof cap.card);
    w.driver_ = cString(cap.driver, sizeof cap.driver);
    const std::uint32_t caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    if ((caps & V4L2_CAP_VIDEO_OUTPUT) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{} ({}, driver {}): not a single-planar video output node with "
                                "streaming I/O",
                                name, w.card_, w.driver_));
    }
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(config.widthPx);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(config.heightPx);
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    fmt.fmt.pix.colorspace = V4L2_COLORSPACE_SRGB;
    if (xioctl(fd, VIDIOC_S_FMT, &fmt) < 0) {
        return fail(codeOf(errno),
                    fmt::format("{}: VIDIOC_S_FMT YUYV {}x{} (output): {}", name, config.widthPx,
                                config.heightPx, std::strerror(errno)));
    }
    if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: asked for YUYV, the driver set {}", name,
                                fourccToString(fmt.fmt.pix.pixelformat)));
    }
    w.widthPx_ = static_cast<int>(fmt.fmt.pix.width);
    w.heightPx_ = static_cast<int>(fmt.fmt.pix.height);
    w.bytesPerLine_ =
        std::max<std::size_t>(fmt.fmt.pix.bytesperline, static_cast<std::size_t>(w.widthPx_) * 2);
    w.sizeImage_ = std::max<std::size_t>(fmt.fmt.pix.sizeimage,
                                         w.bytesPerLine_ * static_cast<std::size_t>(w.heightPx_));

    v4l2_requestbuffers req{};
    req.count = static_cast<std::uint32_t>(config.bufferCount);
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd, VIDIOC_REQBUFS, &req) < 0) {
        return fail(
            isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kUnsupported,
            fmt::format("{}: VIDIOC_REQBUFS (output, mmap): {}", name, std::strerror(errno)));
    }
    if (req.count < 2) {
        return fail(
            ErrorCode::kUnsupported,
            fmt::format("{}: the driver granted {} buffers, need at least 2", name, req.count));
    }
    for (std::uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (xioctl(fd, VIDIOC_QUERYBUF, &b) < 0) {
            return fail(codeOf(errno),
                        fmt::format("{}: VIDIOC_QUERYBUF {}: {}", name, i, std::strerror(errno)));
        }
        if (b.length < w.sizeImage_) {
            return fail(ErrorCode::kIo, fmt::format("{}: buffer {} has {} bytes, a frame needs {}",
                                                    name, i, b.length, w.sizeImage_));
        }
        void* addr = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
                            static_cast<off_t>(b.m.offset));
        if (addr == MAP_FAILED) {
            return fail(ErrorCode::kIo, fmt::format("{}: mmap of output buffer {}: {}", name, i,
                                                    std::strerror(errno)));
        }
        w.buffers_.push_back(Mapping{static_cast<std::uint8_t*>(addr), b.length});
    }
    // Hand out the buffers in index order.
    for (std::uint32_t i = req.count; i-- > 0;) {
        w.neverQueued_.push_back(i);
    }
    return w;
}

V4l2OutputWriter::V4l2OutputWriter(V4l2OutputWriter&& o) noexcept
    : path_(std::move(o.path_)),
      fd_(std::move(o.fd_)),
      card_(std::move(o.card_)),
      driver_(std::move(o.driver_)),
      widthPx_(o.widthPx_),
      heightPx_(o.heightPx_),
      bytesPerLine_(o.bytesPerLine_),
      sizeImage_(o.sizeImage_),
      buffers_(std::move(o.buffers_)),
      neverQueued_(std::move(o.neverQueued_)),
      streaming_(std::exchange(o.streaming_, false)),
      stats_(o.stats_) {
    o.buffers_.clear();
}

V4l2OutputWriter& V4l2OutputWriter::operator=(V4l2OutputWriter&& o) noexcept {
    if (this != &o) {
        release();
        path_ = std::move(o.path_);
        fd_ = std::move(o.fd_);
        card_ = std::move(o.card_);
        driver_ = std::move(o.driver_);
        widthPx_ = o.widthPx_;
        heightPx_ = o.heightPx_;
        bytesPerLine_ = o.bytesPerLine_;
        sizeImage_ = o.sizeImage_;
        buffers_ = std::move(o.buffers_);
        o.buffers_.clear();
        neverQueued_ = std::move(o.neverQueued_);
        streaming_ = std::exchange(o.streaming_, false);
        stats_ = o.stats_;
    }
    return *this;
}

V4l2OutputWriter::~V4l2OutputWriter() {
    release();
}

std::string V4l2OutputWriter::description() const {
    return fmt::format("YUYV {}x{}, {} buffers ({}, driver {})", widthPx_, heightPx_,
                       buffers_.size(), card_, driver_);
}

void V4l2OutputWriter::stop() {
    release();
}

void V4l2OutputWriter::release() {
    if (fd_.valid() && streaming_) {
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        (void)xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
    }
    streaming_ = false;
    for (const Mapping& m : buffers_) {
        ::munmap(m.address, m.length);
    }
    if (fd_.valid() && !buffers_.empty()) {
        v4l2_requestbuffers req{};
        req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        req.memory = V4L2_MEMORY_MMAP;
        (void)xioctl(fd_.get(), VIDIOC_REQBUFS, &req);  // count 0 frees the ring
    }
    buffers_.clear();
    neverQueued_.clear();
    fd_.reset();
}

Result<std::uint32_t> V4l2OutputWriter::freeBuffer(int timeoutMs) {
    if (!fd_.valid() || buffers_.empty()) {
        return fail(ErrorCode::kUnavailable, fmt::format("{}: writer stopped", path_.string()));
    }
    if (!neverQueued_.empty()) {
        const std::uint32_t i = neverQueued_.back();
        neverQueued_.pop_back();
        return i;
    }
    pollfd p{};
    p.fd = fd_.get();
    p.events = POLLOUT;
    int r = 0;
    do {
        r = ::poll(&p, 1, timeoutMs);
    } while (r < 0 && errno == EINTR);
    if (r < 0) {
        return fail(ErrorCode::kIo,
                    fmt::format("{}: poll: {}", path_.string(), std::strerror(errno)));
    }
    if (r == 0) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("{}: the device released no buffer within {} ms", path_.string(),
                                timeoutMs));
    }
    if ((p.revents & POLLOUT) == 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
        return fail(
            ErrorCode::kDeviceLost,
            fmt::format("{}: the device reported an error (disconnected?)", path_.string()));
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_.get(), VIDIOC_DQBUF, &b) < 0) {
        if (errno == EAGAIN) {
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: no buffer to dequeue yet", path_.string()));
        }
        return fail(codeOf(errno), fmt::format("{}: VIDIOC_DQBUF (output): {}", path_.string(),
                                               std::strerror(errno)));
    }
    if (b.index >= buffers_.size()) {
        return fail(ErrorCode::kInternal, fmt::format("{}: driver returned buffer {} of {}",
                                                      path_.string(), b.index, buffers_.size()));
    }
    ++stats_.buffersReleased;
    return b.index;
}

Status V4l2OutputWriter::queue(std::uint32_t index, std::span<const std::uint8_t> deviceFrame) {
    std::memcpy(buffers_[index].address, deviceFrame.data(), sizeImage_);
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = index;
    b.bytesused = static_cast<std::uint32_t>(sizeImage_);
    b.field = V4L2_FIELD_NONE;
    if (xioctl(fd_.get(), VIDIOC_QBUF, &b) < 0) {
        const int err = errno;
        neverQueued_.push_back(index);  // still ours
        return fail(codeOf(err), fmt::format("{}: VIDIOC_QBUF (output): {}", path_.string(),
                                             std::strerror(err)));
    }
    ++stats_.buffersQueued;
    if (!streaming_) {
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) < 0) {
            return fail(codeOf(errno), fmt::format("{}: VIDIOC_STREAMON (output): {}",
                                                   path_.string(), std::strerror(errno)));
        }
        streaming_ = true;
    }
    return {};
}

Result<std::vector<std::uint8_t>> V4l2OutputWriter::toDeviceFormat(const cv::Mat& bgr) const {
    if (bgr.cols != widthPx_ || bgr.rows != heightPx_) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: frame is {}x{}, the device expects {}x{}", path_.string(),
                                bgr.cols, bgr.rows, widthPx_, heightPx_));
    }
    std::vector<std::uint8_t> out(sizeImage_, 0);
    if (Status s = convertBgrToYuyv(bgr, out, bytesPerLine_); !s) {
        return s.error();
    }
    return out;
}

Status V4l2OutputWriter::writeRaw(std::span<const std::uint8_t> deviceFrame, int timeoutMs) {
    if (deviceFrame.size() != sizeImage_) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: frame of {} bytes, the device expects {}", path_.string(),
                                deviceFrame.size(), sizeImage_));
    }
    Result<std::uint32_t> index = freeBuffer(timeoutMs);
    if (!index) {
        return index.error();
    }
    return queue(*index, deviceFrame);
}

Status V4l2OutputWriter::write(const cv::Mat& bgr, int timeoutMs) {
    Result<std::vector<std::uint8_t>> bytes = toDeviceFormat(bgr);
    if (!bytes) {
        return bytes.error();
    }
    return writeRaw(*bytes, timeoutMs);
}

}  // namespace camploc::hal
