// The guidance messages (GuidanceStatus 0xFF58, GuidanceWaypoint 0xFF59),
// the set-goal argument and the goal commands through the CommandReceiver.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>
#include <camploc/can/goal_tags.h>

namespace camploc::can {
namespace {

const ProtocolConfig kConfig{};

TEST(GuidanceStatusMessage, RoundTripsEveryField) {
    GuidanceStatus m{7, RouteStatus::kOffRoute, 26, 13, 18, 23, true, true, 217.0};
    const Result<hal::CanFrame> f = encode(m, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->id, 0x0CFF5880u) << "PGN 0xFF58, priority 3, from 0x80";
    const Result<GuidanceStatus> d = decodeGuidanceStatus(*f);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->counter, 7);
    EXPECT_EQ(d->status, RouteStatus::kOffRoute);
    EXPECT_EQ(d->goalPlaceId, 26);
    EXPECT_EQ(d->currentPlaceId, 13);
    EXPECT_EQ(d->nextPlaceId, 18);
    EXPECT_EQ(d->restrictedPlaceId, 23);
    EXPECT_EQ(d->uncertain, true);
    EXPECT_EQ(d->restricted, true);
    ASSERT_TRUE(d->remainingM.has_value());
    EXPECT_NEAR(*d->remainingM, 217.0, 1e-9);
}

TEST(GuidanceStatusMessage, NotAvailableAndSaturation) {
    const Result<GuidanceStatus> na = decodeGuidanceStatus(*encode(GuidanceStatus{}, kConfig));
    ASSERT_TRUE(na.ok());
    EXPECT_FALSE(na->status || na->goalPlaceId || na->currentPlaceId || na->nextPlaceId ||
                 na->restrictedPlaceId || na->uncertain || na->restricted || na->remainingM)
        << "every field of an empty message must decode as not available";
    GuidanceStatus far;
    far.remainingM = 12'000.0;
    const Result<GuidanceStatus> sat = decodeGuidanceStatus(*encode(far, kConfig));
    ASSERT_TRUE(sat.ok() && sat->remainingM.has_value());
    EXPECT_DOUBLE_EQ(*sat->remainingM, 4093.0) << "RemainingLength saturates at 4093 m";
    far.remainingM = -1.0;
    EXPECT_FALSE(encode(far, kConfig).ok()) << "a negative length is an encoding error";
    GuidanceStatus badId;
    badId.goalPlaceId = 251;
    EXPECT_FALSE(encode(badId, kConfig).ok()) << "place id 251 is outside [0, 250]";
}

TEST(GuidanceWaypointMessage, RoundTripsWrapsAndSaturates) {
    GuidanceWaypoint m{3, BearingSource::kPose, 2.3456, -0.25, 57.34};
    const Result<hal::CanFrame> f = encode(m, kConfig);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(f->id, 0x0CFF5980u);
    const Result<GuidanceWaypoint> d = decodeGuidanceWaypoint(*f);
    ASSERT_TRUE(d.ok()) << d.error().message;
    EXPECT_EQ(d->source, BearingSource::kPose);
    EXPECT_NEAR(*d->bearingTrueRad, 2.3456, 0.5e-4);
    EXPECT_NEAR(*d->bearingSiteRad, 2 * std::numbers::pi - 0.25, 0.5e-4)
        << "site bearings are sent wrapped into [0, 2 pi)";
    EXPECT_NEAR(*d->distanceM, 57.3, 1e-9) << "0.1 m steps";

    GuidanceWaypoint far{0, BearingSource::kCentroid, std::nullopt, 1.0, 99'999.0};
    const Result<GuidanceWaypoint> s = decodeGuidanceWaypoint(*encode(far, kConfig));
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s->source, BearingSource::kCentroid);
    EXPECT_FALSE(s->bearingTrueRad.has_value()) << "not available stays not available";
    EXPECT_NEAR(*s->distanceM, 6425.5, 1e-9) << "Distance saturates at 6425.5 m";

    hal::CanFrame corrupt = *f;
    corrupt.data[3] ^= 0x10;
    EXPECT_FALSE(decodeGuidanceWaypoint(corrupt).ok()) << "a flipped bit fails the CRC";
    EXPECT_FALSE(decodeGuidanceStatus(*f).ok()) << "a waypoint frame is not a status frame";
}

TEST(GoalArgument, EncodesPlacesAndTagsAndRejectsTheRest) {
    EXPECT_EQ(encodeGoalArgument({GoalArgument::Kind::kPlace, 26}), 0x001A);
    EXPECT_EQ(encodeGoalArgument({GoalArgument::Kind::kTag, 1}), 0x0101);
    EXPECT_EQ(goalTagCode("fuel"), 1);
    EXPECT_EQ(goalTagCode("unload"), 2);
    EXPECT_EQ(goalTagCode("garage"), 3);
    EXPECT_FALSE(goalTagCode("restricted").has_value()) << "restricted is never a goal";
    for (const GoalTagCode& t : goalTagCodes()) {
        EXPECT_EQ(goalTagName(t.code), t.tag);
        const Result<GoalArgument> a =
            decodeGoalArgument(encodeGoalArgument({GoalArgument::Kind::kTag, t.code}));
        ASSERT_TRUE(a.ok()) << t.tag;
        EXPECT_EQ(a->value, t.code);
    }
    const Result<GoalArgument> place = decodeGoalArgument(250);
    ASSERT_TRUE(place.ok());
    EXPECT_EQ(place->kind, GoalArgument::Kind::kPlace);
    EXPECT_FALSE(decodeGoalArgument(251).ok()) << "place id 251";
    EXPECT_FALSE(decodeGoalArgument(0x01FA).ok()) << "tag code 250 is not in the table";
    const Result<GoalArgument> kind = decodeGoalArgument(0x0201);
    ASSERT_FALSE(kind.ok());
    EXPECT_NE(kind.error().message.find("neither a place"), std::string::npos)
        << kind.error().message;
}

hal::CanFrame command(std::uint8_t counter, CommandCode code,
                      std::optional<std::uint16_t> arg = std::nullopt) {
    return *encode(Command{counter, static_cast<std::uint8_t>(code), arg}, kConfig);
}

TEST(GoalCommands, SyntaxIsCheckedByTheReceiver) {
    CommandReceiver rx(kConfig, LogLevel::kError);
    std::optional<CommandOutcome> o = rx.handle(
        command(0, CommandCode::kSetGoal, encodeGoalArgument({GoalArgument::Kind::kTag, 1})));
    ASSERT_TRUE(o.has_value());
    EXPECT_EQ(o->result, AckResult::kAccepted) << o->reason;
    ASSERT_TRUE(o->command.has_value());
    EXPECT_EQ(o->command->argument, 0x0101);
    o = rx.handle(command(1, CommandCode::kSetGoal, 0x0163));  // tag code 99
    EXPECT_EQ(o->result, AckResult::kInvalidArgument);
    EXPECT_FALSE(o->command.has_value()) << "an unknown tag code is never acted on";
    EXPECT_NE(o->reason.find("unknown tag code 99"), std::string::npos) << o->reason;
    o = rx.handle(command(2, CommandCode::kSetGoal));
    EXPECT_EQ(o->result, AckResult::kInvalidArgument) << "set-goal without an argument";
    o = rx.handle(command(3, CommandCode::kClearGoal));
    EXPECT_EQ(o->result, AckResult::kAccepted);
    const Result<CommandAck> ack = decodeCommandAck(o->ackFrame);
    ASSERT_TRUE(ack.ok());
    EXPECT_EQ(ack->commandCode, static_cast<std::uint8_t>(CommandCode::kClearGoal));
}

TEST(GoalCommands, SiteCheckSetsTheAckResult) {
    CommandReceiver rx(kConfig, LogLevel::kError);
    AckResult next = AckResult::kUnknownGoal;
    rx.setCommandCheck([&next](const Command& c) {
        if (c.code != static_cast<std::uint8_t>(CommandCode::kSetGoal)) {
            return CommandReceiver::CheckResult{};
        }
        return CommandReceiver::CheckResult{next, "site check says so"};
    });
    const std::uint16_t place99 = encodeGoalArgument({GoalArgument::Kind::kPlace, 99});
    std::optional<CommandOutcome> o = rx.handle(command(0, CommandCode::kSetGoal, place99));
    ASSERT_TRUE(o.has_value());
    EXPECT_EQ(o->result, AckResult::kUnknownGoal);
    EXPECT_TRUE(o->command.has_value()) << "the goal is set (guidance then says no safe route)";
    const Result<CommandAck> ack = decodeCommandAck(o->ackFrame);
    ASSERT_TRUE(ack.ok()) << "results 6 and 7 must decode";
    EXPECT_EQ(ack->result, AckResult::kUnknownGoal);
    EXPECT_EQ(ack->argument, place99);

    next = AckResult::kGoalUnreachable;
    o = rx.handle(command(1, CommandCode::kSetGoal, place99));
    EXPECT_EQ(o->result, AckResult::kGoalUnreachable);
    EXPECT_EQ(decodeCommandAck(o->ackFrame)->result, AckResult::kGoalUnreachable);

    next = AckResult::kInvalidArgument;  // a check may also reject
    o = rx.handle(command(2, CommandCode::kSetGoal, place99));
    EXPECT_EQ(o->result, AckResult::kInvalidArgument);
    EXPECT_FALSE(o->command.has_value());

    o = rx.handle(command(3, CommandCode::kPause));
    EXPECT_EQ(o->result, AckResult::kAccepted) << "other commands pass the check";
    EXPECT_EQ(rx.stats().goalWithoutRoute, 2u);
    EXPECT_EQ(rx.stats().accepted, 1u);
    EXPECT_EQ(rx.stats().rejected(), 1u);
    EXPECT_TRUE(actedOn(AckResult::kGoalUnreachable));
    EXPECT_FALSE(actedOn(AckResult::kBadCounter));
}

}  // namespace
}  // namespace camploc::can
