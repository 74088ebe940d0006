#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <camploc/hal/socketcan_bus.h>

namespace camploc::hal {

namespace {

std::int64_t clockNs(clockid_t id) {
    timespec ts{};
    ::clock_gettime(id, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

bool isLinkError(int err) {
    return err == ENETDOWN || err == ENODEV || err == ENXIO;
}

/// Creates, configures and binds a CAN_RAW socket; on failure returns -errno
/// and sets `what` to the call that failed.
int openRawSocket(const std::string& interface, bool fd, const char** what) {
    UniqueFd s(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
    if (!s.valid()) {
        *what = "socket(AF_CAN, SOCK_RAW, CAN_RAW)";
        return -errno;
    }
    const unsigned ifindex = ::if_nametoindex(interface.c_str());
    if (ifindex == 0) {
        *what = "if_nametoindex";
        return -ENODEV;
    }
    const can_err_mask_t errMask = CAN_ERR_MASK;  // every error class
    const int on = 1;
    if (::setsockopt(s.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errMask, sizeof errMask) != 0) {
        *what = "setsockopt(CAN_RAW_ERR_FILTER)";
        return -errno;
    }
    if (fd && ::setsockopt(s.get(), SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) {
        *what = "setsockopt(CAN_RAW_FD_FRAMES)";
        return -errno;
    }
    if (::setsockopt(s.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
        *what = "setsockopt(SO_TIMESTAMPNS)";
        return -errno;
    }
    if (::setsockopt(s.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
        *what = "setsockopt(SO_RXQ_OVFL)";
        return -errno;
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(ifindex);
    if (::bind(s.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        *what = "bind";
        return -errno;
    }
    return s.release();
}

}  // namespace

// --- KernelCanSocket ---

Result<std::unique_ptr<KernelCanSocket>> KernelCanSocket::open(const std::string& interface,
                                                               bool fd) {
    if (interface.empty() || interface.size() >= IFNAMSIZ) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("CAN interface name '{}' must have 1 to {} characters", interface,
                                IFNAMSIZ - 1));
    }
    const char* what = "";
    const int s = openRawSocket(interface, fd, &what);
    if (s < 0) {
        const int err = -s;
        if (err == EAFNOSUPPORT) {
            return fail(ErrorCode::kUnsupported,
                        fmt::format("this kernel has no SocketCAN support ({}: {})", what,
                                    std::strerror(err)));
        }
        if (err == ENODEV) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("CAN interface '{}' does not exist", interface));
        }
        if (fd && std::strcmp(what, "setsockopt(CAN_RAW_FD_FRAMES)") == 0) {
            return fail(ErrorCode::kUnsupported,
                        fmt::format("CAN interface '{}': CAN FD not supported ({})", interface,
                                    std::strerror(err)));
        }
        return fail(ErrorCode::kIo,
                    fmt::format("CAN interface '{}': {}: {}", interface, what, std::strerror(err)));
    }
    return std::unique_ptr<KernelCanSocket>(new KernelCanSocket(interface, fd, UniqueFd(s)));
}

int KernelCanSocket::write(std::span<const std::byte> frame) {
    if (!socket_.valid()) {
        return ENETDOWN;
    }
    const ssize_t n = ::send(socket_.get(), frame.data(), frame.size(), MSG_DONTWAIT);
    if (n < 0) {
        return errno;
    }
    return n == static_cast<ssize_t>(frame.size()) ? 0 : EIO;
}

ssize_t KernelCanSocket::read(std::span<std::byte> buffer, CanRxMeta* meta) {
    if (!socket_.valid()) {
        return -ENETDOWN;
    }
    iovec iov{buffer.data(), buffer.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(__u32))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(socket_.get(), &msg, MSG_DONTWAIT);
    if (n < 0) {
        return -errno;
    }
    *meta = CanRxMeta{};
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) {
            continue;
        }
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
            timespec ts{};
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            // The kernel stamps CLOCK_REALTIME; move it onto the monotonic
            // timeline by the current offset between the two clocks.
            const std::int64_t realNs =
                static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
            meta->timestampNs = clockNs(CLOCK_MONOTONIC) - (clockNs(CLOCK_REALTIME) - realNs);
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
            __u32 dropped = 0;
            std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
            meta->droppedTotal = dropped;
        }
    }
    return n;
}

bool KernelCanSocket::interfaceUp() {
    UniqueFd probe;
    int s = socket_.get();
    if (s < 0) {
        probe.reset(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
        s = probe.get();
    }
    if (s < 0) {
        return false;
    }
    ifreq req{};
    std::strncpy(req.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
    if (::ioctl(s, SIOCGIFFLAGS, &req) != 0) {
        return false;
    }
    return (req.ifr_flags & IFF_UP) != 0 && (req.ifr_flags & IFF_RUNNING) != 0;
}

int KernelCanSocket::reopen() {
    const char* what = "";
    const int s = openRawSocket(interface_, fd_, &what);
    if (s < 0) {
        return -s;
    }
    socket_.reset(s);
    return 0;
}

// --- frame layout ---

std::size_t encodeKernelFrame(const CanFrame& frame, std::span<std::byte> out) {
    canid_t id = frame.id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    if (frame.error) {
        id = CAN_ERR_FLAG | (frame.id & CAN_ERR_MASK);
    } else if (frame.extended) {
        id |= CAN_EFF_FLAG;
    }
    if (frame.remote) {
        id |= CAN_RTR_FLAG;
    }
    if (frame.fd) {
        canfd_frame k{};
        k.can_id = id;
        k.len = frame.length;
        k.flags = static_cast<__u8>((frame.bitRateSwitch ? CANFD_BRS : 0) |
                                    (frame.errorStateIndicator ? CANFD_ESI : 0));
        std::memcpy(k.data, frame.data.data(), frame.length);
        if (out.size() < sizeof k) {
            return 0;
        }
        std::memcpy(out.data(), &k, sizeof k);
        return sizeof k;
    }
    can_frame k{};
    k.can_id = id;
    k.len = frame.length;
    std::memcpy(k.data, frame.data.data(), std::min<std::size_t>(frame.length, CAN_MAX_DLEN));
    if (out.size() < sizeof k) {
        return 0;
    }
    std::memcpy(out.data(), &k, sizeof k);
    return sizeof k;
}

Result<CanFrame> decodeKernelFrame(std::span<const std::byte> bytes) {
    CanFrame frame;
    canid_t id = 0;
    if (bytes.size() == CANFD_MTU) {
        canfd_frame k{};
        std::memcpy(&k, bytes.data(), sizeof k);
        if (!isValidFdLength(k.len)) {
            return fail(ErrorCode::kCorrupt, fmt::format("CAN FD frame with length {}", k.len));
        }
        id = k.can_id;
        frame.fd = true;
        frame.bitRateSwitch = (k.flags & CANFD_BRS) != 0;
        frame.errorStateIndicator = (k.flags & CANFD_ESI) != 0;
        frame.length = k.len;
        std::memcpy(frame.data.data(), k.data, k.len);
    } else if (bytes.size() == CAN_MTU) {
        can_frame k{};
        std::memcpy(&k, bytes.data(), sizeof k);
        if (k.len > CAN_MAX_DLEN) {
            return fail(ErrorCode::kCorrupt, fmt::format("CAN frame with length {}", k.len));
        }
        id = k.can_id;
        frame.length = k.len;
        std::memcpy(frame.data.data(), k.data, k.len);
    } else {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("read {} bytes, expected {} (CAN) or {} (CAN FD)", bytes.size(),
                                CAN_MTU, CANFD_MTU));
    }
    frame.error = (id & CAN_ERR_FLAG) != 0;
    frame.remote = !frame.error && (id & CAN_RTR_FLAG) != 0;
    frame.extended = frame.error || (id & CAN_EFF_FLAG) != 0;
    frame.id =
        frame.error ? (id & CAN_ERR_MASK) : (id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
    return frame;
}

// --- SocketCanBus ---

Result<std::unique_ptr<SocketCanBus>> SocketCanBus::open(const std::string& interface, bool fd) {
    Result<std::unique_ptr<KernelCanSocket>> socket = KernelCanSocket::open(interface, fd);
    if (!socket) {
        return socket.error();
    }
    return std::make_unique<SocketCanBus>(interface, fd, std::move(socket).value());
}

SocketCanBus::SocketCanBus(std::string interface, bool fd, std::unique_ptr<CanSocketOps> ops)
    : interface_(std::move(interface)), fd_(fd), ops_(std::move(ops)) {}

void SocketCanBus::markDown() {
    tracker_.setLinkUp(false);
}

bool SocketCanBus::checkLink() {
    if (tracker_.status().linkUp) {
        return true;
    }
    if (!ops_->interfaceUp() || ops_->reopen() != 0) {
        return false;
    }
    // Whatever was queued before or during the outage is stale now.
    std::array<std::byte, CANFD_MTU> buffer{};
    CanRxMeta meta;
    while (ops_->read(buffer, &meta) > 0) {
        tracker_.onRxDiscarded();
    }
    lastDroppedTotal_ = 0;
    tracker_.setLinkUp(true);
    return true;
}

Status SocketCanBus::send(const CanFrame& frame) {
    if (Status valid = validateFrame(frame, fd_); !valid) {
        tracker_.onTxFailed();
        return valid;
    }
    if (!checkLink()) {
        tracker_.onTxFailed();
        return fail(ErrorCode::kDeviceLost, interface_ + ": link is down");
    }
    std::array<std::byte, CANFD_MTU> buffer{};
    const std::size_t size = encodeKernelFrame(frame, buffer);
    const int err = ops_->write(std::span<const std::byte>(buffer.data(), size));
    if (err == 0) {
        tracker_.onSent();
        return {};
    }
    if (err == ENOBUFS || err == EAGAIN) {
        // The frame is stale by the time the queue drains: drop it; the
        // caller's next frame is newer (newest wins).
        tracker_.onTxDropped();
        return fail(ErrorCode::kBusy, interface_ + ": transmit queue full, frame dropped");
    }
    tracker_.onTxFailed();
    if (isLinkError(err)) {
        markDown();
        return fail(ErrorCode::kDeviceLost,
                    fmt::format("{}: link lost ({})", interface_, std::strerror(err)));
    }
    return fail(ErrorCode::kIo, fmt::format("{}: send: {}", interface_, std::strerror(err)));
}

Result<std::optional<CanFrame>> SocketCanBus::receive() {
    if (!checkLink()) {
        return std::optional<CanFrame>{};
    }
    std::array<std::byte, CANFD_MTU> buffer{};
    CanRxMeta meta;
    const ssize_t n = ops_->read(buffer, &meta);
    if (n == -EAGAIN || n == -EWOULDBLOCK || n == -EINTR) {
        return std::optional<CanFrame>{};
    }
    if (n < 0) {
        const int err = static_cast<int>(-n);
        if (isLinkError(err)) {
            markDown();
            return std::optional<CanFrame>{};
        }
        return fail(ErrorCode::kIo, fmt::format("{}: receive: {}", interface_, std::strerror(err)));
    }
    Result<CanFrame> frame =
        decodeKernelFrame(std::span<const std::byte>(buffer.data(), static_cast<std::size_t>(n)));
    if (!frame) {
        tracker_.onRxMalformed();
        return fail(ErrorCode::kCorrupt, interface_ + ": " + frame.error().message);
    }
    if (meta.droppedTotal >= 0) {
        if (meta.droppedTotal > lastDroppedTotal_) {
            tracker_.onRxOverflow(
                static_cast<std::uint64_t>(meta.droppedTotal - lastDroppedTotal_));
        }
        lastDroppedTotal_ = meta.droppedTotal;
    }
    frame->timestampNs = meta.timestampNs;
    if (frame->error) {
        tracker_.applyErrorFrame(*frame);
    } else {
        tracker_.onReceived();
    }
    return std::optional<CanFrame>(std::move(frame).value());
}

}  // namespace camploc::hal
