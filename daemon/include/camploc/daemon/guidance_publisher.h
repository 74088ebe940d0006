// Return-to-camp guidance on CAN: each tick, the route state from
// localize::Guidance (shortest safe route from the belief's best place,
// next waypoint, remaining length, status) turned into the GuidanceStatus
// (0xFF58) and GuidanceWaypoint (0xFF59) frames, with
// - the true bearing to the next waypoint from the site's geodesy
//   (localize::SiteGeodesy: the site-frame bearing carried to the local
//   east-north frame at the rover, i.e. corrected for the meridian
//   convergence; not available inside the pole cap);
// - the restricted alert, computed from the same tick's input: up when the
//   belief's place is restricted, when the pose is within
//   GuidanceSettings::warnDistanceM of a restricted extent, or when the
//   rover heads for a restricted neighbour (see headingAlert);
// - the set-goal / clear-goal commands (a place id or a tag code) checked
//   against the site and applied.
//
// Daemon integration (one publisher per loaded site):
//   receiver.setCommandCheck([&](const can::Command& c) { return guidance.check(c); });
//   if (outcome->command) guidance.apply(*outcome->command);   // after receiver.handle()
//   for (const hal::CanFrame& f : guidance.tick(input, nowNs)) bus.send(f);   // every tick
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>
#include <camploc/core/time.h>
#include <camploc/hal/can_bus.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/route.h>
#include <camploc/site/site.h>

namespace camploc::daemon {

struct GuidancePublisherSettings {
    localize::GuidanceSettings guidance;
    /// "About to enter" by heading: the rover's yaw points (within
    /// headingConeRad) at the centroid of a restricted neighbour of its
    /// current place, and the rover is within headingLookAheadM of that
    /// place's extent (of its centroid when it has no extent).
    double headingLookAheadM = 15.0;
    double headingConeRad = 0.5235987755982988;  ///< 30 degrees
};

/// Why the restricted flag is up.
enum class RestrictedReason : std::uint8_t {
    kNone = 0,
    kInside = 1,   ///< the belief's place is restricted, or the pose is in its extent
    kNear = 2,     ///< within warnDistanceM of a restricted extent
    kHeading = 3,  ///< heading for a restricted neighbour within headingLookAheadM
};
std::string_view toString(RestrictedReason r);

/// What one tick published, for logs and tests.
struct GuidanceReport {
    MonotonicNs tickNs = 0;
    localize::GuidanceOutput output;
    RestrictedReason restrictedReason = RestrictedReason::kNone;
    std::optional<double> bearingTrueRad;
    can::GuidanceStatus status;
    can::GuidanceWaypoint waypoint;
};

class GuidancePublisher {
public:
    /// Throws std::invalid_argument for a site whose origin SiteGeodesy refuses
    /// (start-up only). `site` must outlive the publisher.
    GuidancePublisher(const localize::SiteDescription& site, can::ProtocolConfig config,
                      GuidancePublisherSettings settings = {});
    GuidancePublisher(const GuidancePublisher&) = delete;
    GuidancePublisher& operator=(const GuidancePublisher&) = delete;

    /// The goal from the configuration (or nullopt: none).
    void setGoal(std::optional<localize::RouteGoal> goal);
    const std::optional<localize::RouteGoal>& goal() const { return guidance_->goal(); }

    /// Site-level check of a command that passed the protocol checks (for
    /// CommandReceiver::setCommandCheck): set-goal for a place or tag the
    /// site lacks -> kUnknownGoal; for a restricted goal, or one that cannot
    /// be reached from the last known place -> kGoalUnreachable; everything
    /// else kAccepted.
    can::CommandReceiver::CheckResult check(const can::Command& command) const;
    /// Acts on set-goal (the goal is set even without a route, so guidance
    /// says "no safe route") and clear-goal; other commands are not guidance's
    /// and are ignored. Returns check(command).
    can::CommandReceiver::CheckResult apply(const can::Command& command);

    /// One tick: GuidanceStatus then GuidanceWaypoint, every tick (the
    /// restricted flag is published with or without a goal).
    std::vector<hal::CanFrame> tick(const localize::GuidanceInput& input, MonotonicNs nowNs);
    const GuidanceReport& last() const { return last_; }

    /// The restricted alert of `input` with the heading look-ahead added.
    localize::RestrictedAlert restrictedAlert(const localize::GuidanceInput& input,
                                              RestrictedReason* reason = nullptr) const;
    /// The heading part alone: the restricted neighbour the pose heads for.
    std::optional<localize::RestrictedAlert> headingAlert(std::size_t placeIndex,
                                                          const SitePose& pose) const;

    const localize::RoutePlanner& planner() const { return *planner_; }

private:
    std::optional<localize::RouteGoal> goalOf(const can::Command& command) const;

    const localize::SiteDescription& site_;
    can::ProtocolConfig config_;
    GuidancePublisherSettings settings_;
    localize::SiteGeodesy geodesy_;
    std::unique_ptr<localize::RoutePlanner> planner_;
    std::unique_ptr<localize::Guidance> guidance_;
    std::optional<std::size_t> lastPlace_;
    std::optional<int> routedGoalId_;  ///< goal place of the last route to the current goal
    can::RollingCounter statusCounter_;
    can::RollingCounter waypointCounter_;
    GuidanceReport last_;
};

}  // namespace camploc::daemon
