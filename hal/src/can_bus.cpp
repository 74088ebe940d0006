#include <algorithm>
#include <cstring>

#include <fmt/format.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <camploc/hal/can_bus.h>
#include <camploc/hal/memory_bus.h>

namespace camploc::hal {

CanFrame CanFrame::extendedData(std::uint32_t id29, std::span<const std::uint8_t> bytes) {
    CanFrame frame;
    frame.id = id29 & kCanExtendedIdMask;
    frame.extended = true;
    frame.length = static_cast<std::uint8_t>(std::min(bytes.size(), kCanMaxDataBytes));
    std::copy_n(bytes.begin(), frame.length, frame.data.begin());
    return frame;
}

bool sameContent(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.extended == b.extended && a.remote == b.remote && a.error == b.error &&
           a.fd == b.fd && a.bitRateSwitch == b.bitRateSwitch &&
           a.errorStateIndicator == b.errorStateIndicator && a.length == b.length &&
           std::equal(a.data.begin(), a.data.begin() + a.length, b.data.begin());
}

bool isValidFdLength(std::size_t length) {
    static constexpr std::array<std::size_t, 7> kLong = {12, 16, 20, 24, 32, 48, 64};
    return length <= 8 || std::find(kLong.begin(), kLong.end(), length) != kLong.end();
}

Status validateFrame(const CanFrame& frame, bool fdAllowed) {
    if (frame.error) {
        return fail(ErrorCode::kInvalidArgument, "error frames cannot be sent");
    }
    const std::uint32_t mask = frame.extended ? kCanExtendedIdMask : kCanStandardIdMask;
    if ((frame.id & ~mask) != 0) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("identifier 0x{:X} does not fit {} bits", frame.id,
                                frame.extended ? 29 : 11));
    }
    if (frame.fd) {
        if (!fdAllowed) {
            return fail(ErrorCode::kInvalidArgument,
                        "CAN FD frame on a channel without CAN FD enabled");
        }
        if (frame.remote) {
            return fail(ErrorCode::kInvalidArgument, "CAN FD has no remote frames");
        }
        if (!isValidFdLength(frame.length)) {
            return fail(ErrorCode::kInvalidArgument,
                        fmt::format("{} bytes is not a CAN FD data length", frame.length));
        }
    } else if (frame.length > kCanMaxDataBytes) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{} bytes in a classic CAN frame (at most 8)", frame.length));
    } else if (frame.bitRateSwitch || frame.errorStateIndicator) {
        return fail(ErrorCode::kInvalidArgument, "BRS/ESI flags on a classic CAN frame");
    }
    return {};
}

std::string_view toString(CanBusState state) {
    switch (state) {
        case CanBusState::kErrorActive:
            return "error-active";
        case CanBusState::kErrorWarning:
            return "error-warning";
        case CanBusState::kErrorPassive:
            return "error-passive";
        case CanBusState::kBusOff:
            return "bus-off";
    }
    return "unknown";
}

void CanStatusTracker::applyErrorFrame(const CanFrame& frame) {
    ++status_.errorFrames;
    const std::uint32_t cls = frame.id;
    const auto byte = [&frame](std::size_t i) -> std::uint8_t {
        return i < frame.length ? frame.data[i] : 0;
    };
    if ((cls & CAN_ERR_TX_TIMEOUT) != 0) {
        ++status_.txTimeoutCount;
    }
    if ((cls & CAN_ERR_LOSTARB) != 0) {
        ++status_.lostArbitrationCount;
    }
    if ((cls & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) != 0) {
        ++status_.protocolErrorCount;
    }
    if ((cls & CAN_ERR_ACK) != 0) {
        ++status_.ackErrorCount;
    }
    if ((cls & CAN_ERR_CRTL) != 0) {
        const std::uint8_t ctrl = byte(1);
        if ((ctrl & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0) {
            ++status_.controllerOverflowCount;
        }
        if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
            ++status_.errorPassiveCount;
            status_.state = CanBusState::kErrorPassive;
        } else if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
            ++status_.errorWarningCount;
            status_.state = CanBusState::kErrorWarning;
        } else if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0) {
            status_.state = CanBusState::kErrorActive;
        }
    }
    if ((cls & CAN_ERR_BUSOFF) != 0) {
        ++status_.busOffCount;
        status_.state = CanBusState::kBusOff;
    }
    if ((cls & CAN_ERR_RESTARTED) != 0) {
        ++status_.restartedCount;
        status_.state = CanBusState::kErrorActive;
    }
    if ((cls & CAN_ERR_CNT) != 0) {
        status_.errorCountersKnown = true;
        status_.txErrorCounter = byte(6);
        status_.rxErrorCounter = byte(7);
    }
}

void CanStatusTracker::setLinkUp(bool up) {
    if (status_.linkUp && !up) {
        ++status_.linkDownCount;
    }
    status_.linkUp = up;
}

// --- MemoryBus ---

MemoryBus::MemoryBus(std::string name, std::size_t txQueueCapacity, bool fd)
    : name_(std::move(name)), capacity_(txQueueCapacity), fd_(fd) {}

Status MemoryBus::send(const CanFrame& frame) {
    if (Status valid = validateFrame(frame, fd_); !valid) {
        tracker_.onTxFailed();
        return valid;
    }
    if (!linkUp_) {
        tracker_.onTxFailed();
        return fail(ErrorCode::kDeviceLost, name_ + ": link is down");
    }
    if (wire_.size() >= capacity_) {
        tracker_.onTxDropped();
        return fail(ErrorCode::kBusy, name_ + ": transmit queue full, frame dropped");
    }
    CanFrame sent = frame;
    sent.timestampNs = 0;
    wire_.push_back(sent);
    tracker_.onSent();
    return {};
}

Result<std::optional<CanFrame>> MemoryBus::receive() {
    if (inbox_.empty()) {
        return std::optional<CanFrame>{};
    }
    CanFrame frame = inbox_.front();
    inbox_.pop_front();
    if (frame.error) {
        tracker_.applyErrorFrame(frame);
    } else {
        tracker_.onReceived();
    }
    return std::optional<CanFrame>(frame);
}

std::optional<CanFrame> MemoryBus::takeTransmitted() {
    if (wire_.empty()) {
        return std::nullopt;
    }
    CanFrame frame = wire_.front();
    wire_.pop_front();
    return frame;
}

std::vector<CanFrame> MemoryBus::drainTransmitted() {
    std::vector<CanFrame> out(wire_.begin(), wire_.end());
    wire_.clear();
    return out;
}

void MemoryBus::inject(const CanFrame& frame) {
    if (linkUp_) {
        inbox_.push_back(frame);
    }
}

void MemoryBus::setLinkUp(bool up) {
    if (!up) {
        wire_.clear();
        for (std::size_t i = 0; i < inbox_.size(); ++i) {
            tracker_.onRxDiscarded();
        }
        inbox_.clear();
    }
    linkUp_ = up;
    tracker_.setLinkUp(up);
}

}  // namespace camploc::hal
