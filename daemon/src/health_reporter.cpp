#include <algorithm>

#include <camploc/daemon/health_reporter.h>

namespace camploc::daemon {

bool HealthReporter::due(MonotonicNs nowNs, can::CameraState camera) const {
    const bool cameraChanged = sent_ && camera != lastCamera_;
    return !sent_ || retry_ || cameraChanged || nowNs - lastNs_ >= kNsPerSecond;
}

std::vector<hal::CanFrame> HealthReporter::report(MonotonicNs nowNs, const HealthInputs& in) {
    previousNs_ = lastNs_;
    previousSent_ = sent_;
    previousFrames_ = framesAtLast_;
    previousMisses_ = missesAtLast_;
    retry_ = false;
    const double windowS = sent_ ? nsToSeconds(nowNs - lastNs_) : 0.0;
    frameRateHz_ = windowS > 0.0 ? (in.framesTotal - framesAtLast_) / windowS : 0.0;
    std::vector<hal::CanFrame> out = frames(nowNs, in);
    lastNs_ = nowNs;
    sent_ = true;
    framesAtLast_ = in.framesTotal;
    return out;
}

void HealthReporter::dropped() {
    lastNs_ = previousNs_;
    sent_ = previousSent_;
    framesAtLast_ = previousFrames_;
    missesAtLast_ = previousMisses_;
    retry_ = true;
}

std::vector<hal::CanFrame> HealthReporter::finalReport(MonotonicNs nowNs, const HealthInputs& in) {
    return frames(nowNs, in);
}

std::vector<hal::CanFrame> HealthReporter::frames(MonotonicNs nowNs, const HealthInputs& in) {
    can::HealthReport h;
    h.state = in.state;
    h.startNs = startNs_;
    h.camera = in.camera;
    lastCamera_ = in.camera;
    h.frameRateHz = std::min(frameRateHz_, 50.0);
    h.deadlineMisses =
        static_cast<int>(std::min<std::uint64_t>(in.deadlineMissesTotal - missesAtLast_, 250));
    missesAtLast_ = in.deadlineMissesTotal;
    h.bus = in.bus;
    h.lastFix = in.lastFix;
    h.fault = in.fault;
    return publisher_.healthFrames(h, nowNs);
}

}  // namespace camploc::daemon
