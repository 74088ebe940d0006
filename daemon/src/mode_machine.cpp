#include <camploc/daemon/mode_machine.h>

namespace camploc::daemon {

std::string_view toString(LocalizerMode mode) {
    switch (mode) {
        case LocalizerMode::kStarting:
            return "starting";
        case LocalizerMode::kLocalizing:
            return "localizing";
        case LocalizerMode::kTracking:
            return "tracking";
        case LocalizerMode::kTopologicalOnly:
            return "topological-only";
        case LocalizerMode::kLost:
            return "lost";
        case LocalizerMode::kDegraded:
            return "degraded";
    }
    return "unknown";
}

void ModeMachine::enter(LocalizerMode m) {
    if (m != mode_) {
        mode_ = m;
        ++transitions_;
    }
}

void ModeMachine::reset() {
    confidentRun_ = 0;
    unconfidentRun_ = 0;
    enter(LocalizerMode::kLocalizing);
}

LocalizerMode ModeMachine::update(const ModeInputs& in) {
    if (!in.cameraHealthy) {
        confidentRun_ = 0;
        unconfidentRun_ = 0;
        enter(LocalizerMode::kDegraded);
        return mode_;
    }
    if (mode_ == LocalizerMode::kDegraded) {
        enter(LocalizerMode::kLocalizing);
    }
    if (!in.haveBelief) {
        return mode_;  // no new evidence this tick: keep the mode
    }
    if (mode_ == LocalizerMode::kStarting) {
        enter(LocalizerMode::kLocalizing);
    }
    const bool confident = !in.beliefLost && in.confidence >= t_.confidentAbove;
    const bool unconfident = in.beliefLost || in.confidence < t_.unconfidentBelow;
    confidentRun_ = confident ? confidentRun_ + 1 : 0;
    unconfidentRun_ = unconfident ? unconfidentRun_ + 1 : 0;
    const LocalizerMode settled =
        in.geometricFix ? LocalizerMode::kTracking : LocalizerMode::kTopologicalOnly;
    switch (mode_) {
        case LocalizerMode::kLocalizing:
        case LocalizerMode::kLost:
            if (confidentRun_ >= t_.ticksToConfirm) {
                enter(settled);
            }
            break;
        case LocalizerMode::kTracking:
        case LocalizerMode::kTopologicalOnly:
            if (unconfidentRun_ >= t_.ticksToLose) {
                enter(LocalizerMode::kLost);
            } else if (!unconfident) {
                enter(settled);
            }
            break;
        case LocalizerMode::kStarting:
        case LocalizerMode::kDegraded:
            break;
    }
    return mode_;
}

}  // namespace camploc::daemon
