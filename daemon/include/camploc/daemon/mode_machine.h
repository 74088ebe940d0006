// The localization mode, decided each tick from the belief and device health.
//
//   starting ──first belief──▶ localizing ──confident N ticks──▶ tracking
//                                  ▲          (no geometric fix) topological-only
//                                  │                                  │
//                  confident again │◀── lost ◀──unconfident M ticks───┘
//   any ──camera lost──▶ degraded ──camera back──▶ localizing
//   any ──reset command──▶ localizing
#pragma once

#include <cstdint>
#include <string_view>

namespace camploc::daemon {

enum class LocalizerMode : std::uint8_t {
    kStarting = 0,
    kLocalizing = 1,
    kTracking = 2,
    kTopologicalOnly = 3,
    kLost = 4,
    kDegraded = 5,
};

std::string_view toString(LocalizerMode mode);

struct ModeThresholds {
    double confidentAbove = 0.8;    ///< best-place posterior that counts as confident
    double unconfidentBelow = 0.5;  ///< below this (or an explicit "lost") counts against
    int ticksToConfirm = 2;         ///< consecutive confident ticks to leave localizing/lost
    int ticksToLose = 5;            ///< consecutive unconfident ticks to declare lost
};

/// What the machine looks at each tick.
struct ModeInputs {
    bool cameraHealthy = true;  ///< false while the camera is lost or reopening
    bool haveBelief = false;    ///< stage 1 ran on a frame this tick
    double confidence = 0.0;    ///< posterior of the best place
    bool beliefLost = false;    ///< stage 1 said no place explains the image
    bool geometricFix = false;  ///< stage 2 gave a pose this tick
};

class ModeMachine {
public:
    explicit ModeMachine(ModeThresholds thresholds = {}) : t_(thresholds) {}

    LocalizerMode update(const ModeInputs& in);
    /// Global relocalization (reset-belief command, or after a kidnapping).
    void reset();
    /// New thresholds (a reload), from the next update on.
    void setThresholds(ModeThresholds thresholds) { t_ = thresholds; }
    LocalizerMode mode() const { return mode_; }
    std::uint64_t transitions() const { return transitions_; }

private:
    void enter(LocalizerMode m);

    ModeThresholds t_;
    LocalizerMode mode_ = LocalizerMode::kStarting;
    int confidentRun_ = 0;
    int unconfidentRun_ = 0;
    std::uint64_t transitions_ = 0;
};

}  // namespace camploc::daemon
