// An in-memory CAN bus for tests: frames sent are kept on a bounded "wire"
// queue the test reads; frames (and error frames) the test injects are what
// receive() returns. It models the two kernel behaviours the transports must
// cope with: a full transmit queue (ENOBUFS: the frame is dropped, newest
// wins) and a link going down (the queue is flushed, as the kernel resets
// the qdisc, and sends fail until the link is up again).
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <camploc/hal/can_bus.h>

namespace camploc::hal {

class MemoryBus final : public CanBus {
public:
    /// `txQueueCapacity` frames may wait on the wire before sends are dropped.
    explicit MemoryBus(std::string name = "mem0", std::size_t txQueueCapacity = 64,
                       bool fd = false);

    const std::string& name() const override { return name_; }
    bool fdEnabled() const override { return fd_; }
    Status send(const CanFrame& frame) override;
    Result<std::optional<CanFrame>> receive() override;
    CanBusStatus status() const override { return tracker_.status(); }

    // --- the test's side of the bus ---
    /// Removes and returns the oldest frame on the wire (as if transmitted).
    std::optional<CanFrame> takeTransmitted();
    /// Removes and returns every frame on the wire, oldest first.
    std::vector<CanFrame> drainTransmitted();
    std::size_t pendingTransmit() const { return wire_.size(); }
    /// A frame arriving from the bus; error frames (error = true) included.
    void inject(const CanFrame& frame);
    /// Link down flushes the transmit queue and pending receive frames.
    void setLinkUp(bool up);

private:
    std::string name_;
    std::size_t capacity_;
    bool fd_;
    bool linkUp_ = true;
    std::deque<CanFrame> wire_;
    std::deque<CanFrame> inbox_;
    CanStatusTracker tracker_;
};

}  // namespace camploc::hal
