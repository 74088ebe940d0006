// The daemon's health on CAN: the 1 Hz frames (VehiclePosition with the last
// geodetic fix, Heartbeat, CanDiagnostics), sent at once when the camera's
// state changes (the controller learns of a lost camera within a tick), with
// the frame rate and deadline misses of the window since the last ones that
// went out. A report the transmit queue had no room for is made again on the
// next tick, so a saturated bus delays the heartbeat by ticks, not seconds.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <camploc/can/can_protocol.h>
#include <camploc/can/can_publisher.h>
#include <camploc/core/time.h>
#include <camploc/hal/can_bus.h>
#include <camploc/site/geodesy.h>

namespace camploc::daemon {

/// What the health frames report, as of one tick.
struct HealthInputs {
    can::DaemonState state = can::DaemonState::kRunning;
    can::CameraState camera = can::CameraState::kStarting;
    std::uint64_t framesTotal = 0;          ///< frames localized since start
    std::uint64_t deadlineMissesTotal = 0;  ///< the loop's count since start
    hal::CanBusStatus bus;
    std::optional<localize::GeodeticFix> lastFix;
    can::DaemonFault fault = can::DaemonFault::kNone;
};

class HealthReporter {
public:
    /// `publisher` is borrowed (it numbers every frame the daemon sends).
    HealthReporter(can::CanPublisher& publisher, MonotonicNs startNs)
        : publisher_(publisher), startNs_(startNs) {}

    /// True when health is due at `nowNs` with the camera in state `camera`:
    /// the first tick, a second since the last report, the camera's state
    /// changed since then, or the last report was dropped.
    bool due(MonotonicNs nowNs, can::CameraState camera) const;
    /// The health frames for `in` at `nowNs`; starts a new rate window.
    std::vector<hal::CanFrame> report(MonotonicNs nowNs, const HealthInputs& in);
    /// The frames of the last report() did not all go out (the transmit
    /// queue was full): its window is reopened and the next tick reports
    /// again.
    void dropped();
    /// The health frames without starting a new rate window (shutdown).
    std::vector<hal::CanFrame> finalReport(MonotonicNs nowNs, const HealthInputs& in);

    /// Frames per second of the last window (0 before the second report).
    double frameRateHz() const { return frameRateHz_; }

private:
    std::vector<hal::CanFrame> frames(MonotonicNs nowNs, const HealthInputs& in);

    can::CanPublisher& publisher_;
    MonotonicNs startNs_;
    MonotonicNs lastNs_ = 0;
    bool sent_ = false;
    bool retry_ = false;
    /// The window start before the last report(), which dropped() restores.
    MonotonicNs previousNs_ = 0;
    bool previousSent_ = false;
    std::uint64_t previousFrames_ = 0;
    std::uint64_t previousMisses_ = 0;
    /// CameraState in the last heartbeat.
    can::CameraState lastCamera_ = can::CameraState::kStarting;
    std::uint64_t framesAtLast_ = 0;
    std::uint64_t missesAtLast_ = 0;
    double frameRateHz_ = 0.0;
};

}  // namespace camploc::daemon
