#include "v4l2_device.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace camploc::hal {

std::string fourccToString(std::uint32_t f) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char c = static_cast<char>((f >> (8 * i)) & 0xFFu);
        s += (c >= 32 && c < 127) ? c : '?';
    }
    while (!s.empty() && s.back() == ' ') {
        s.pop_back();
    }
    return s;
}

namespace {

const std::filesystem::path kById = "/dev/v4l/by-id";

std::vector<std::filesystem::path> byIdLinks() {
    std::vector<std::filesystem::path> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(kById, ec)) {
        out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

Result<std::filesystem::path> resolveV4l2Device(std::string_view nameOrPath) {
    std::error_code ec;
    const std::string name(nameOrPath);
    if (name.find('/') != std::string::npos) {
        if (std::filesystem::exists(name, ec)) {
            return std::filesystem::path(name);
        }
    } else {
        for (const std::filesystem::path& dir : {kById, std::filesystem::path("/dev")}) {
            if (std::filesystem::exists(dir / name, ec)) {
                return dir / name;
            }
        }
    }
    std::vector<std::string> names;
    for (const auto& l : byIdLinks()) {
        names.push_back(l.filename().string());
    }
    std::vector<std::string> nodes;
    for (const V4l2DeviceInfo& d : listV4l2Devices(false)) {
        nodes.push_back(d.path.string());
    }
    return fail(
        ErrorCode::kNotFound,
        fmt::format("camera device '{}' not found (video nodes: {}; /dev/v4l/by-id: {})", name,
                    nodes.empty() ? "none" : fmt::format("{}", fmt::join(nodes, ", ")),
                    names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
}

std::vector<V4l2DeviceInfo> listV4l2Devices(bool withFormats) {
    std::vector<V4l2DeviceInfo> out;
    std::error_code ec;
    std::vector<std::filesystem::path> nodes;
    for (const auto& e : std::filesystem::directory_iterator("/dev", ec)) {
        if (e.path().filename().string().rfind("video", 0) == 0) {
            nodes.push_back(e.path());
        }
    }
    std::sort(nodes.begin(), nodes.end());
    const std::vector<std::filesystem::path> links = byIdLinks();
    for (const auto& node : nodes) {
        Result<detail::V4l2Device> dev = detail::V4l2Device::open(node);
        if (!dev && dev.error().code == ErrorCode::kNotFound) {
            continue;  // vanished between listing and opening
        }
        V4l2DeviceInfo info;
        info.path = node;
        for (const auto& l : links) {
            if (std::filesystem::equivalent(l, node, ec)) {
                info.links.push_back(l);
            }
        }
        if (dev) {
            info.driver = dev->driver();
            info.card = dev->card();
            info.busInfo = dev->busInfo();
            info.canCapture = dev->canCapture();
            if (withFormats && info.canCapture) {
                info.formats = dev->enumerateFormats(true);
            }
        } else {
            info.card = dev.error().message;
        }
        out.push_back(std::move(info));
    }
    return out;
}

namespace detail {

int xioctl(int fd, unsigned long request, void* arg) {
    int r = 0;
    do {
        r = ::ioctl(fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r;
}

bool isDeviceGone(int err) {
    return err == ENODEV || err == EIO || err == ENXIO;
}

std::string cString(const __u8* s, std::size_t n) {
    const char* p = reinterpret_cast<const char*>(s);
    return std::string(p, strnlen(p, n));
}

Result<V4l2Device> V4l2Device::open(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        return fail(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                    fmt::format("{}: cannot open: {}", path.string(), std::strerror(err)));
    }
    V4l2Device d(path, UniqueFd(fd));
    v4l2_capability cap{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: not a V4L2 device (VIDIOC_QUERYCAP: {})", path.string(),
                                std::strerror(errno)));
    }
    d.driver_ = cString(cap.driver, sizeof cap.driver);
    d.card_ = cString(cap.card, sizeof cap.card);
    d.busInfo_ = cString(cap.bus_info, sizeof cap.bus_info);
    const std::uint32_t caps =
        (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
    d.canCapture_ = (caps & V4L2_CAP_VIDEO_CAPTURE) != 0 && (caps & V4L2_CAP_STREAMING) != 0;
    return d;
}

std::vector<V4l2FormatInfo> V4l2Device::enumerateFormats(bool withSizes) const {
    std::vector<V4l2FormatInfo> out;
    for (std::uint32_t i = 0;; ++i) {
        v4l2_fmtdesc fd{};
        fd.index = i;
        fd.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        if (xioctl(fd_.get(), VIDIOC_ENUM_FMT, &fd) < 0) {
            break;
        }
        V4l2FormatInfo f;
        f.fourcc = fd.pixelformat;
        f.description = cString(fd.description, sizeof fd.description);
        for (std::uint32_t j = 0; withSizes; ++j) {
            v4l2_frmsizeenum fs{};
            fs.index = j;
            fs.pixel_format = fd.pixelformat;
            if (xioctl(fd_.get(), VIDIOC_ENUM_FRAMESIZES, &fs) < 0) {
                break;
            }
            V4l2SizeInfo s;
            if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
                s.widthPx = static_cast<int>(fs.discrete.width);
                s.heightPx = static_cast<int>(fs.discrete.height);
            } else {
                s.widthPx = static_cast<int>(fs.stepwise.max_width);
                s.heightPx = static_cast<int>(fs.stepwise.max_height);
                s.stepwise = true;
            }
            for (std::uint32_t k = 0;; ++k) {
                v4l2_frmivalenum fi{};
                fi.index = k;
                fi.pixel_format = fd.pixelformat;
                fi.width = static_cast<std::uint32_t>(s.widthPx);
                fi.height = static_cast<std::uint32_t>(s.heightPx);
                if (xioctl(fd_.get(), VIDIOC_ENUM_FRAMEINTERVALS, &fi) < 0) {
                    break;
                }
                const v4l2_fract t =
                    fi.type == V4L2_FRMIVAL_TYPE_DISCRETE ? fi.discrete : fi.stepwise.min;
                if (t.numerator > 0) {
                    s.ratesHz.push_back(static_cast<double>(t.denominator) / t.numerator);
                }
                if (fi.type != V4L2_FRMIVAL_TYPE_DISCRETE) {
                    break;
                }
            }
            f.sizes.push_back(std::move(s));
            if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) {
                break;
            }
        }
        out.push_back(std::move(f));
    }
    return out;
}

Result<NegotiatedFormat> V4l2Device::negotiate(const std::vector<std::uint32_t>& fourccs,
                                               int widthPx, int heightPx, double frameRateHz) {
    const std::vector<V4l2FormatInfo> offered = enumerateFormats(false);
    std::uint32_t chosen = 0;
    for (std::uint32_t want : fourccs) {
        if (std::any_of(offered.begin(), offered.end(),
                        [&](const V4l2FormatInfo& f) { return f.fourcc == want; })) {
            chosen = want;
            break;
        }
    }
    if (chosen == 0) {
        std::vector<std::string> have;
        for (const auto& f : offered) {
            have.push_back(fourccToString(f.fourcc));
        }
        std::vector<std::string> wanted;
        for (std::uint32_t w : fourccs) {
            wanted.push_back(fourccToString(w));
        }
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: unsupported pixel format: asked for {}, the device offers {}",
                                path_.string(), fmt::join(wanted, "/"),
                                have.empty() ? "none" : fmt::format("{}", fmt::join(have, ", "))));
    }
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    fmt.fmt.pix.width = static_cast<std::uint32_t>(widthPx);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(heightPx);
    fmt.fmt.pix.pixelformat = chosen;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_.get(), VIDIOC_S_FMT, &fmt) < 0) {
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kIo,
                    fmt::format("{}: VIDIOC_S_FMT {} {}x{}: {}", path_.string(),
                                fourccToString(chosen), widthPx, heightPx, std::strerror(errno)));
    }
    if (fmt.fmt.pix.pixelformat != chosen) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: asked for {}, the driver set {}", path_.string(),
                                fourccToString(chosen), fourccToString(fmt.fmt.pix.pixelformat)));
    }
    NegotiatedFormat n;
    n.fourcc = chosen;
    n.widthPx = static_cast<int>(fmt.fmt.pix.width);
    n.heightPx = static_cast<int>(fmt.fmt.pix.height);
    n.bytesPerLine = fmt.fmt.pix.bytesperline;
    n.sizeImage = fmt.fmt.pix.sizeimage;

    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
        (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0 && frameRateHz > 0.0) {
        // Time per frame as a fraction: 1000 / (rate * 1000) keeps 0.001 Hz.
        parm.parm.capture.timeperframe.numerator = 1000;
        parm.parm.capture.timeperframe.denominator =
            static_cast<std::uint32_t>(std::lround(frameRateHz * 1000.0));
        (void)xioctl(fd_.get(), VIDIOC_S_PARM, &parm);
    }
    if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) == 0 &&
        parm.parm.capture.timeperframe.numerator > 0) {
        n.frameRateHz = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
                        parm.parm.capture.timeperframe.numerator;
    }
    return n;
}

std::optional<v4l2_queryctrl> V4l2Device::queryControl(std::uint32_t id) const {
    v4l2_queryctrl q{};
    q.id = id;
    if (xioctl(fd_.get(), VIDIOC_QUERYCTRL, &q) < 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED) != 0) {
        return std::nullopt;
    }
    return q;
}

Result<std::int32_t> V4l2Device::setControl(std::uint32_t id, std::int32_t value,
                                            std::string_view name) {
    v4l2_control c{};
    c.id = id;
    c.value = value;
    if (xioctl(fd_.get(), VIDIOC_S_CTRL, &c) < 0) {
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kUnsupported,
                    fmt::format("{}: cannot set {} to {}: {}", path_.string(), name, value,
                                std::strerror(errno)));
    }
    v4l2_control back{};
    back.id = id;
    if (xioctl(fd_.get(), VIDIOC_G_CTRL, &back) < 0) {
        return fail(ErrorCode::kIo, fmt::format("{}: cannot read back {}: {}", path_.string(), name,
                                                std::strerror(errno)));
    }
    return back.value;
}

// ------------------------------------------------------------ V4l2Stream ---

Result<V4l2Stream> V4l2Stream::start(const V4l2Device& device, int count) {
    V4l2Stream s(device.fd(), device.path());
    v4l2_requestbuffers req{};
    req.count = static_cast<std::uint32_t>(count);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(s.fd_, VIDIOC_REQBUFS, &req) < 0) {
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kUnsupported,
                    fmt::format("{}: VIDIOC_REQBUFS (mmap streaming): {}", s.path_.string(),
                                std::strerror(errno)));
    }
    if (req.count < 2) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: the driver granted {} buffers, need at least 2",
                                s.path_.string(), req.count));
    }
    for (std::uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (xioctl(s.fd_, VIDIOC_QUERYBUF, &b) < 0) {
            return fail(ErrorCode::kIo, fmt::format("{}: VIDIOC_QUERYBUF {}: {}", s.path_.string(),
                                                    i, std::strerror(errno)));
        }
        void* addr = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, s.fd_,
                            static_cast<off_t>(b.m.offset));
        if (addr == MAP_FAILED) {
            return fail(ErrorCode::kIo, fmt::format("{}: mmap of buffer {}: {}", s.path_.string(),
                                                    i, std::strerror(errno)));
        }
        s.buffers_.push_back(Mapping{addr, b.length});
        if (xioctl(s.fd_, VIDIOC_QBUF, &b) < 0) {
            return fail(ErrorCode::kIo, fmt::format("{}: VIDIOC_QBUF {}: {}", s.path_.string(), i,
                                                    std::strerror(errno)));
        }
    }
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(s.fd_, VIDIOC_STREAMON, &type) < 0) {
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kIo,
                    fmt::format("{}: VIDIOC_STREAMON: {}", s.path_.string(), std::strerror(errno)));
    }
    s.streaming_ = true;
    return s;
}

V4l2Stream::V4l2Stream(V4l2Stream&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      path_(std::move(o.path_)),
      buffers_(std::move(o.buffers_)),
      streaming_(std::exchange(o.streaming_, false)) {
    o.buffers_.clear();
}

V4l2Stream& V4l2Stream::operator=(V4l2Stream&& o) noexcept {
    if (this != &o) {
        release();
        fd_ = std::exchange(o.fd_, -1);
        path_ = std::move(o.path_);
        buffers_ = std::move(o.buffers_);
        o.buffers_.clear();
        streaming_ = std::exchange(o.streaming_, false);
    }
    return *this;
}

V4l2Stream::~V4l2Stream() {
    release();
}

void V4l2Stream::release() {
    if (fd_ >= 0 && streaming_) {
        int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        (void)xioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    streaming_ = false;
    for (const Mapping& m : buffers_) {
        ::munmap(m.address, m.length);
    }
    if (fd_ >= 0 && !buffers_.empty()) {
        v4l2_requestbuffers req{};
        req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        req.memory = V4L2_MEMORY_MMAP;
        (void)xioctl(fd_, VIDIOC_REQBUFS, &req);  // count 0 frees the ring
    }
    buffers_.clear();
}

Result<bool> V4l2Stream::waitReadable(int timeoutMs) const {
    pollfd p{};
    p.fd = fd_;
    p.events = POLLIN;
    while (true) {
        const int r = ::poll(&p, 1, timeoutMs);
        if (r < 0 && (errno == EINTR || errno == EAGAIN)) {
            // A signal: wait again (the caller's deadline bounds the total).
            continue;
        }
        if (r < 0) {
            return fail(ErrorCode::kIo,
                        fmt::format("{}: poll: {}", path_.string(), std::strerror(errno)));
        }
        if (r == 0) {
            return false;
        }
        if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
            return fail(
                ErrorCode::kDeviceLost,
                fmt::format("{}: the device reported an error (disconnected?)", path_.string()));
        }
        return true;
    }
}

Result<std::optional<DequeuedBuffer>> V4l2Stream::dequeueOne() {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
        if (errno == EAGAIN) {
            return std::optional<DequeuedBuffer>{};
        }
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kIo,
                    fmt::format("{}: VIDIOC_DQBUF: {}", path_.string(), std::strerror(errno)));
    }
    if (b.index >= buffers_.size()) {
        return fail(ErrorCode::kInternal, fmt::format("{}: driver returned buffer {} of {}",
                                                      path_.string(), b.index, buffers_.size()));
    }
    DequeuedBuffer d;
    d.index = b.index;
    const Mapping& m = buffers_[b.index];
    d.data = std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(m.address),
                                           std::min<std::size_t>(b.bytesused, m.length));
    d.sequence = b.sequence;
    if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
        d.timestampNs = static_cast<MonotonicNs>(b.timestamp.tv_sec) * kNsPerSecond +
                        static_cast<MonotonicNs>(b.timestamp.tv_usec) * 1000;
    }
    d.error = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
    return std::optional<DequeuedBuffer>(d);
}

Result<std::optional<DequeuedBuffer>> V4l2Stream::dequeueNewest() {
    std::optional<DequeuedBuffer> newest;
    // Bounded by the ring size: the driver cannot hand back more buffers
    // than were queued.
    for (std::size_t i = 0; i <= buffers_.size(); ++i) {
        Result<std::optional<DequeuedBuffer>> b = dequeueOne();
        if (!b) {
            if (newest) {
                (void)requeue(newest->index);
            }
            return b.error();
        }
        if (!b->has_value()) {
            break;
        }
        if (newest) {
            if (Status s = requeue(newest->index); !s) {
                return s.error();
            }
        }
        newest = **b;
    }
    return newest;
}

Status V4l2Stream::requeue(std::uint32_t index) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = index;
    if (xioctl(fd_, VIDIOC_QBUF, &b) < 0) {
        return fail(isDeviceGone(errno) ? ErrorCode::kDeviceLost : ErrorCode::kIo,
                    fmt::format("{}: VIDIOC_QBUF: {}", path_.string(), std::strerror(errno)));
    }
    return {};
}

}  // namespace detail

}  // namespace camploc::hal
