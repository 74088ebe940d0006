#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include <camploc/can/command_receiver.h>
#include <camploc/can/goal_tags.h>
#include <camploc/daemon/guidance_publisher.h>

namespace camploc::daemon {

namespace {

// can::RouteStatus mirrors localize::GuidanceStatus value for value on
// purpose (the wire values are fixed by the DBC: GuidanceStatus.Status),
// so toCan is a cast; this table stops the build if either enum drifts.
constexpr bool sameValue(localize::GuidanceStatus a, can::RouteStatus b) {
    return static_cast<std::uint8_t>(a) == static_cast<std::uint8_t>(b);
}
static_assert(sameValue(localize::GuidanceStatus::kNoGoal, can::RouteStatus::kNoGoal) &&
                  sameValue(localize::GuidanceStatus::kOnRoute, can::RouteStatus::kOnRoute) &&
                  sameValue(localize::GuidanceStatus::kOffRoute, can::RouteStatus::kOffRoute) &&
                  sameValue(localize::GuidanceStatus::kGoalReached,
                            can::RouteStatus::kGoalReached) &&
                  sameValue(localize::GuidanceStatus::kNoSafeRoute,
                            can::RouteStatus::kNoSafeRoute) &&
                  sameValue(localize::GuidanceStatus::kLost, can::RouteStatus::kLost),
              "can::RouteStatus must mirror localize::GuidanceStatus (wire values from the DBC)");

can::RouteStatus toCan(localize::GuidanceStatus s) {
    return static_cast<can::RouteStatus>(static_cast<std::uint8_t>(s));
}

}  // namespace

std::string_view toString(RestrictedReason r) {
    switch (r) {
        case RestrictedReason::kNone:
            return "none";
        case RestrictedReason::kInside:
            return "inside";
        case RestrictedReason::kNear:
            return "near";
        case RestrictedReason::kHeading:
            return "heading";
    }
    return "unknown";
}

GuidancePublisher::GuidancePublisher(const localize::SiteDescription& site,
                                     can::ProtocolConfig config, GuidancePublisherSettings settings)
    : site_(site),
      config_(config),
      settings_(settings),
      geodesy_(site.origin()),
      planner_(std::make_unique<localize::RoutePlanner>(site)),
      guidance_(std::make_unique<localize::Guidance>(*planner_, settings.guidance)) {}

void GuidancePublisher::setGoal(std::optional<localize::RouteGoal> goal) {
    guidance_->setGoal(std::move(goal));
    routedGoalId_.reset();
}

std::optional<localize::RouteGoal> GuidancePublisher::goalOf(const can::Command& command) const {
    if (command.code != static_cast<std::uint8_t>(can::CommandCode::kSetGoal) ||
        !command.argument) {
        return std::nullopt;
    }
    const Result<can::GoalArgument> arg = can::decodeGoalArgument(*command.argument);
    if (!arg) {
        return std::nullopt;
    }
    if (arg->kind == can::GoalArgument::Kind::kPlace) {
        return localize::RouteGoal::place(arg->value);
    }
    return localize::RouteGoal::withTag(std::string(*can::goalTagName(arg->value)));
}

can::CommandReceiver::CheckResult GuidancePublisher::check(const can::Command& command) const {
    if (command.code != static_cast<std::uint8_t>(can::CommandCode::kSetGoal)) {
        return {};
    }
    const std::optional<localize::RouteGoal> goal = goalOf(command);
    if (!goal) {  // the receiver rejects these before; kept for direct callers
        return {can::AckResult::kInvalidArgument, "set-goal: bad argument"};
    }
    bool exists = false;
    bool anySafe = false;
    for (std::size_t i = 0; i < site_.placeCount(); ++i) {
        const localize::Place& p = site_.places()[i];
        if (goal->placeId ? p.id == *goal->placeId : p.hasTag(goal->tag)) {
            exists = true;
            anySafe = anySafe || !planner_->restricted(i);
        }
    }
    if (!exists) {
        return {can::AckResult::kUnknownGoal,
                fmt::format("site {} has no {}", site_.name(), goal->describe())};
    }
    if (!anySafe) {
        return {can::AckResult::kGoalUnreachable,
                fmt::format("{} is restricted in site {}", goal->describe(), site_.name())};
    }
    if (lastPlace_) {
        localize::RouteError e = localize::RouteError::kNoSafeRoute;
        if (!planner_->plan(*lastPlace_, *goal, &e)) {
            return {can::AckResult::kGoalUnreachable,
                    fmt::format("{}: {} from place {}", goal->describe(), localize::toString(e),
                                site_.places()[*lastPlace_].id)};
        }
    }
    return {};
}

can::CommandReceiver::CheckResult GuidancePublisher::apply(const can::Command& command) {
    const can::CommandReceiver::CheckResult result = check(command);
    if (command.code == static_cast<std::uint8_t>(can::CommandCode::kClearGoal)) {
        setGoal(std::nullopt);
    } else if (const std::optional<localize::RouteGoal> goal = goalOf(command)) {
        setGoal(goal);
    }
    return result;
}

std::optional<localize::RestrictedAlert> GuidancePublisher::headingAlert(
    std::size_t placeIndex, const SitePose& pose) const {
    return localize::headingAlert(site_, *planner_, placeIndex, pose, settings_.headingLookAheadM,
                                  settings_.headingConeRad);
}

localize::RestrictedAlert GuidancePublisher::restrictedAlert(const localize::GuidanceInput& in,
                                                             RestrictedReason* reason) const {
    RestrictedReason why = RestrictedReason::kNone;
    localize::RestrictedAlert alert;
    if (!in.lost) {
        alert = guidance_->restrictedAlert(in.placeIndex, in.pose);
        if (alert.active) {
            why = alert.inside ? RestrictedReason::kInside : RestrictedReason::kNear;
        } else if (in.pose) {
            if (const auto heading = headingAlert(in.placeIndex, *in.pose)) {
                alert = *heading;
                why = RestrictedReason::kHeading;
            }
        }
    }
    if (reason != nullptr) {
        *reason = why;
    }
    return alert;
}

std::vector<hal::CanFrame> GuidancePublisher::tick(const localize::GuidanceInput& in,
                                                   MonotonicNs nowNs) {
    GuidanceReport r;
    r.tickNs = nowNs;
    r.output = guidance_->update(in);
    const bool localized = !in.lost && in.placeIndex < site_.placeCount();
    if (localized) {
        lastPlace_ = in.placeIndex;
        // The library's alert (inside, near) plus the heading look-ahead, from
        // this same input.
        r.output.restricted = restrictedAlert(in, &r.restrictedReason);
    }
    const localize::GuidanceOutput& o = r.output;

    can::GuidanceStatus& s = r.status;
    s.counter = statusCounter_.next();
    s.status = toCan(o.status);
    if (o.goalPlaceId >= 0) {
        routedGoalId_ = o.goalPlaceId;
    }
    if (o.status == localize::GuidanceStatus::kNoGoal ||
        o.status == localize::GuidanceStatus::kNoSafeRoute) {
        routedGoalId_.reset();
    }
    if (routedGoalId_) {
        s.goalPlaceId = *routedGoalId_;  // also while lost: the goal is a setting
    } else if (const auto& goal = guidance_->goal();
               goal && goal->placeId && site_.indexOfId(*goal->placeId)) {
        s.goalPlaceId = *goal->placeId;  // a place goal without a route
    }
    can::GuidanceWaypoint& w = r.waypoint;
    w.counter = waypointCounter_.next();
    if (localized) {
        const int currentId = site_.places()[in.placeIndex].id;
        s.currentPlaceId = currentId;
        s.uncertain = in.confidence < settings_.guidance.certainAbove;
        s.restricted = o.restricted.active;
        if (o.restricted.active) {
            s.restrictedPlaceId = o.restricted.placeId;
        }
        const bool routed = o.status == localize::GuidanceStatus::kOnRoute ||
                            o.status == localize::GuidanceStatus::kOffRoute ||
                            o.status == localize::GuidanceStatus::kGoalReached;
        if (routed) {
            s.remainingM = o.remainingM;
            const auto it = std::find(o.routePlaceIds.begin(), o.routePlaceIds.end(), currentId);
            if (it != o.routePlaceIds.end() && it + 1 != o.routePlaceIds.end()) {
                s.nextPlaceId = *(it + 1);
            }
        }
        if (routed && o.nextWaypointM) {
            Eigen::Vector2d from;
            if (in.pose) {
                from = Eigen::Vector2d(in.pose->xEastM, in.pose->yNorthM);
                w.source = can::BearingSource::kPose;
            } else {
                from = *site_.places()[in.placeIndex].centroidM;  // Guidance used it
                w.source = can::BearingSource::kCentroid;
            }
            w.bearingSiteRad = o.bearingSiteRad;
            w.distanceM = o.distanceM;
            const Result<localize::GeodeticFix> fix =
                geodesy_.toGeodetic(from.x(), from.y(), o.bearingSiteRad);
            if (fix && fix->headingReference == localize::HeadingReference::kTrueNorth) {
                r.bearingTrueRad = degToRad(fix->headingDeg);
                w.bearingTrueRad = r.bearingTrueRad;
            }
        }
    }
    std::vector<hal::CanFrame> frames;
    if (Result<hal::CanFrame> f = can::encode(s, config_)) {
        frames.push_back(*f);
    }
    if (Result<hal::CanFrame> f = can::encode(w, config_)) {
        frames.push_back(*f);
    }
    last_ = std::move(r);
    return frames;
}

}  // namespace camploc::daemon
