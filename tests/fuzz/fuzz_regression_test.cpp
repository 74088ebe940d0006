// Inputs the fuzz targets (tests/fuzz/*_fuzzer.cpp) found crashing or
// misbehaving, each reduced to a unit test that fails without its fix.
#include <string>

#include <gtest/gtest.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>
#include <camploc/hal/candump.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/topo_map.h>

namespace {

using camploc::hal::parseCandumpLine;

// fuzz_candump: a timestamp of more than 9223372035 seconds overflowed the
// nanosecond conversion (signed overflow, undefined behaviour); writing the
// test showed that seconds beyond int64 itself were read as 0 and accepted.
TEST(FuzzRegression, CandumpTimestampTooLargeForNanosecondsIsAnError) {
    const auto huge = parseCandumpLine("(1700000001700000000.123456) can0 123#DEADBEEF");
    ASSERT_FALSE(huge.ok()) << "a timestamp beyond int64 nanoseconds must be rejected";
    EXPECT_NE(huge.error().message.find("does not fit nanoseconds"), std::string::npos)
        << huge.error().message;
    const auto beyond = parseCandumpLine("(17000000017000000000.123456) can0 123#DEADBEEF");
    ASSERT_FALSE(beyond.ok()) << "seconds beyond int64 must be rejected, not read as 0";
    EXPECT_NE(beyond.error().message.find("do not fit a 64-bit integer"), std::string::npos)
        << beyond.error().message;
    const auto largest = parseCandumpLine("(9223372035.999999) can0 123#DEADBEEF");
    ASSERT_TRUE(largest.ok()) << "the largest representable second must still parse";
    EXPECT_EQ(largest->timestampNs, 9223372035999999000) << "nanoseconds of the largest second";
    EXPECT_FALSE(parseCandumpLine("(9223372036.000000) can0 123#DEADBEEF").ok())
        << "one second more no longer fits";
}

// fuzz_can_command: a command with a bad CRC and an argument in the J1939
// reserved range (0xFB00..0xFFFE) was echoed into its acknowledgement, whose
// encoding then failed: the outcome carried an empty frame (identifier 0,
// no data) instead of the acknowledgement.
TEST(FuzzRegression, CommandWithReservedArgumentIsStillAcknowledged) {
    namespace can = camploc::can;
    const can::ProtocolConfig config;
    can::Command command;
    command.code = static_cast<std::uint8_t>(can::CommandCode::kResetBelief);
    camploc::Result<camploc::hal::CanFrame> frame = can::encode(command, config);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    frame->data[2] = 0xFF;  // argument 0xFDFF, little-endian; the CRC is now stale
    frame->data[3] = 0xFD;
    can::CommandReceiver receiver(config, camploc::LogLevel::kError);
    const std::optional<can::CommandOutcome> outcome = receiver.handle(*frame);
    ASSERT_TRUE(outcome.has_value()) << "a command addressed to camploc gets an outcome";
    EXPECT_EQ(outcome->result, can::AckResult::kBadCrc);
    const camploc::Result<can::CommandAck> ack = can::decodeCommandAck(outcome->ackFrame);
    ASSERT_TRUE(ack.ok()) << "the acknowledgement must be a valid CommandAck frame: "
                          << ack.error().message;
    EXPECT_EQ(ack->result, can::AckResult::kBadCrc);
    EXPECT_FALSE(ack->argument.has_value())
        << "a reserved-range argument is echoed as not available";
    EXPECT_EQ(ack->commandCode, std::optional<std::uint8_t>(1)) << "the code is still echoed";
}

// fuzz_map_file: a topo.descriptors section with descriptor parameters out
// of range was rejected, but the rejected values were still multiplied for
// the descriptor size (signed overflow, undefined behaviour; the ASan+UBSan
// build aborts here without the fix).
TEST(FuzzRegression, MapWithOutOfRangeDescriptorIsRejectedWithoutOverflow) {
    namespace loc = camploc::localize;
    camploc::ByteWriter desc;
    desc.u32(1);  // section version
    desc.u64(2);  // places
    desc.u64(1);  // channels
    desc.str("colour-hist-1x1");
    desc.u8(0);  // histogram
    desc.u8(1);
    desc.u8(0);
    for (std::int32_t v : {100000, 100000, 100000, 32, 12, 8}) {  // rows, cols, bins, w, h, patch
        desc.i32(v);
    }
    desc.f64(1.0);
    camploc::ByteWriter other;
    other.u32(1);
    other.u8(0);  // topo.pca: no basis; topo.mixtures / topo.lost: truncated
    loc::MapFileWriter writer;
    ASSERT_TRUE(writer
                    .addSection("site",
                                "site:\n  name: t\n  origin: {latitude_deg: 75, longitude_deg: "
                                "-42, height_m: 0}\nplaces:\n  - {id: 1, name: a}\n  - {id: "
                                "2, name: b}\n")
                    .ok());
    ASSERT_TRUE(writer.addSection("topo.descriptors", desc.take()).ok());
    for (const char* name : {"topo.pca", "topo.mixtures", "topo.lost"}) {
        ASSERT_TRUE(writer.addSection(name, other.bytes()).ok());
    }
    const camploc::Result<loc::MapFileReader> reader =
        loc::MapFileReader::parse(writer.serialise(), "bad-descriptor.map");
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    const camploc::Result<loc::TopoMap> map = loc::readTopoMap(*reader);
    ASSERT_FALSE(map.ok()) << "out-of-range descriptor parameters must be rejected";
    EXPECT_NE(map.error().message.find("bad-descriptor.map: section 'topo.descriptors'"),
              std::string::npos)
        << "the error names the file and section: " << map.error().message;
    EXPECT_NE(map.error().message.find("parameters out of range"), std::string::npos)
        << map.error().message;
}

}  // namespace
