// SocketCAN transport: a CAN_RAW socket bound to a named interface.
//
// - non-blocking; kernel receive timestamps (SO_TIMESTAMPNS, converted from
//   CLOCK_REALTIME to CLOCK_MONOTONIC when read);
// - error frames subscribed with CAN_RAW_ERR_FILTER (controller state, bus-off,
//   restarted, TX timeout, protocol, ACK, arbitration) and folded into status;
// - ENOBUFS / EAGAIN on send: the frame is dropped and counted (newest wins);
// - ENETDOWN / ENODEV / ENXIO: the link is marked down; while it is down the
//   interface flags are polled, and when it is up again the socket is
//   re-bound (the interface may have been re-created) and frames queued
//   before the outage are discarded, so nothing stale comes out in a burst;
// - SO_RXQ_OVFL reports frames the kernel dropped on receive;
// - CAN FD with CAN_RAW_FD_FRAMES when configured.
//
// The socket calls go through CanSocketOps, the seam that lets the tests
// drive SocketCanBus's logic (ENOBUFS, link down/up, error frames) without a
// kernel that has CAN; KernelCanSocket is the real implementation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <sys/types.h>

#include <camploc/core/result.h>
#include <camploc/hal/can_bus.h>
#include <camploc/hal/candump.h>

namespace camploc::hal {

/// What a receive call learnt besides the bytes.
struct CanRxMeta {
    MonotonicNs timestampNs = 0;  ///< CLOCK_MONOTONIC; 0 when the kernel gave none
    /// Cumulative count of frames the kernel dropped for this socket
    /// (SO_RXQ_OVFL), or -1 when not reported with this frame.
    std::int64_t droppedTotal = -1;
};

/// The raw socket operations SocketCanBus needs.
class CanSocketOps {
public:
    virtual ~CanSocketOps() = default;
    /// Writes one struct can_frame or canfd_frame. Returns 0 or an errno value.
    virtual int write(std::span<const std::byte> frame) = 0;
    /// Reads one frame without blocking: the number of bytes, or -errno
    /// (-EAGAIN when nothing waits).
    virtual ssize_t read(std::span<std::byte> buffer, CanRxMeta* meta) = 0;
    /// Whether the interface exists and is up (IFF_UP and IFF_RUNNING).
    virtual bool interfaceUp() = 0;
    /// Closes and re-opens the socket on the interface name (which may now
    /// have another index). Returns 0 or an errno value.
    virtual int reopen() = 0;
};

/// The real CAN_RAW socket.
class KernelCanSocket final : public CanSocketOps {
public:
    /// Opens, configures and binds. kUnsupported when the kernel has no CAN
    /// (EAFNOSUPPORT), kNotFound when the interface does not exist, kIo else.
    static Result<std::unique_ptr<KernelCanSocket>> open(const std::string& interface, bool fd);

    int write(std::span<const std::byte> frame) override;
    ssize_t read(std::span<std::byte> buffer, CanRxMeta* meta) override;
    bool interfaceUp() override;
    int reopen() override;

private:
    KernelCanSocket(std::string interface, bool fd, UniqueFd socket)
        : interface_(std::move(interface)), fd_(fd), socket_(std::move(socket)) {}

    std::string interface_;
    bool fd_;
    UniqueFd socket_;
};

class SocketCanBus final : public CanBus {
public:
    /// Opens a CAN_RAW socket on `interface` (see KernelCanSocket::open).
    static Result<std::unique_ptr<SocketCanBus>> open(const std::string& interface, bool fd);
    /// Over any socket implementation (tests pass a fake).
    SocketCanBus(std::string interface, bool fd, std::unique_ptr<CanSocketOps> ops);

    const std::string& name() const override { return interface_; }
    bool fdEnabled() const override { return fd_; }
    Status send(const CanFrame& frame) override;
    Result<std::optional<CanFrame>> receive() override;
    CanBusStatus status() const override { return tracker_.status(); }

private:
    /// While the link is down: polls it; when it is back, re-binds and
    /// discards what queued up meanwhile. Returns whether the link is up.
    bool checkLink();
    void markDown();

    std::string interface_;
    bool fd_;
    std::unique_ptr<CanSocketOps> ops_;
    std::int64_t lastDroppedTotal_ = 0;
    CanStatusTracker tracker_;
};

/// Converts between CanFrame and the kernel's struct can_frame / canfd_frame
/// bytes (exposed for the transport tests). Returns the bytes written.
std::size_t encodeKernelFrame(const CanFrame& frame, std::span<std::byte> out);
/// Parses `size` bytes read from a CAN_RAW socket (CAN_MTU or CANFD_MTU).
Result<CanFrame> decodeKernelFrame(std::span<const std::byte> bytes);

}  // namespace camploc::hal
