// Fuzzes the command path of the CAN protocol: the input is a sequence of
// frames (14 bytes each: u32 identifier, flags, length, 8 data bytes) fed to
// one CommandReceiver, so the rolling-counter state carries across frames;
// each frame also goes through decodeCommand and decodeAny. Checked on every
// frame: only commands addressed to camploc get an outcome; every outcome's
// acknowledgement decodes with a valid CRC and echoes the result and the
// running rejection total; acknowledgement counters step by one; a command
// is accepted only with the next counter after the previous valid one; the
// statistics add up.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>

namespace can = camploc::can;
using camploc::hal::CanFrame;

namespace {

// Fails the input with the broken expectation (libFuzzer keeps it as crash-*).
void require(bool condition, const char* expectation) {
    if (!condition) {
        std::fprintf(stderr, "can_command: expected %s\n", expectation);
        std::abort();
    }
}

CanFrame frameFrom(const std::uint8_t* p) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
    const std::uint8_t flags = p[4];
    f.extended = (flags & 1) == 0;  // most frames on this bus are 29-bit
    f.remote = (flags & 2) != 0;
    f.error = (flags & 4) != 0;
    f.fd = (flags & 8) != 0;
    f.id &= f.extended ? camploc::hal::kCanExtendedIdMask : camploc::hal::kCanStandardIdMask;
    f.length = static_cast<std::uint8_t>(p[5] % 10);  // 0..9: includes a too-long length
    if (f.length > 8 && !f.fd) {
        f.length = 8;
    }
    for (int i = 0; i < 8; ++i) {
        f.data[static_cast<std::size_t>(i)] = p[6 + i];
    }
    return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) {
        return 0;
    }
    can::ProtocolConfig config;
    if ((data[0] & 1) != 0) {
        config.controllerAddress = 0xFF;  // accept commands from any source
    }
    can::CommandReceiver receiver(config, camploc::LogLevel::kError);
    std::optional<std::uint8_t> lastValidCounter;
    std::optional<std::uint8_t> lastAckCounter;
    std::uint64_t outcomes = 0;

    for (std::size_t pos = 1; pos + 14 <= size; pos += 14) {
        const CanFrame frame = frameFrom(data + pos);
        (void)can::decodeCommand(frame);
        (void)can::decodeAny(frame);

        const can::J1939Id id = can::parseJ1939Id(frame.id);
        const bool addressed =
            frame.extended && !frame.error && !frame.remote && id.pgn == can::kPgnCommand &&
            id.destination == config.sourceAddress &&
            (config.controllerAddress == 0xFF || id.source == config.controllerAddress);
        std::optional<can::CommandOutcome> outcome = receiver.handle(frame);
        require(outcome.has_value() == addressed, "outcome.has_value() == addressed");
        if (!outcome) {
            continue;
        }
        ++outcomes;

        camploc::Result<can::CommandAck> ack = can::decodeCommandAck(outcome->ackFrame);
        require(ack.ok(), "an acknowledgement frame that decodes (was the ack encoded at all?)");
        require(ack->result == outcome->result, "ack->result == outcome->result");
        require(ack->rejectedTotal.has_value() &&
                    static_cast<std::uint64_t>(*ack->rejectedTotal) ==
                        std::min<std::uint64_t>(receiver.stats().rejected(), 64255),
                "ack->rejectedTotal.has_value() && static_cast<std::uint64_t>(*ack->rejectedTotal) "
                "== std::min<std::uint64_t>(receiver.stats().rejected(), 64255)");
        if (lastAckCounter) {
            require(ack->counter == ((*lastAckCounter + 1) & 0x0F),
                    "ack->counter == ((*lastAckCounter + 1) & 0x0F)");
        }
        lastAckCounter = ack->counter;

        const bool crcOk = frame.length == 8 && !frame.fd &&
                           frame.data[7] == can::messageCrc(can::kPgnCommand, frame.payload());
        if (outcome->result == can::AckResult::kAccepted) {
            require(outcome->command.has_value() && outcome->reason.empty(),
                    "outcome->command.has_value() && outcome->reason.empty()");
            require(crcOk, "crcOk");
            const std::uint8_t counter = outcome->command->counter;
            require(!lastValidCounter || counter == ((*lastValidCounter + 1) & 0x0F),
                    "!lastValidCounter || counter == ((*lastValidCounter + 1) & 0x0F)");
            // Codes 1..7 are CommandCode's (kClearGoal the last); this said
            // 5 until a run reached an accepted kSetGoal (code 6).
            require(outcome->command->code >= 1 &&
                        outcome->command->code <=
                            static_cast<std::uint8_t>(can::CommandCode::kClearGoal),
                    "a known CommandCode (1..kClearGoal) for an accepted command");
            require(ack->commandCode == outcome->command->code,
                    "ack->commandCode == outcome->command->code");
            require(ack->commandCounter == counter, "ack->commandCounter == counter");
        } else {
            require(!outcome->command.has_value() && !outcome->reason.empty(),
                    "!outcome->command.has_value() && !outcome->reason.empty()");
        }
        if (crcOk) {
            lastValidCounter = static_cast<std::uint8_t>(frame.data[0] & 0x0F);
        }
        const can::CommandStats& s = receiver.stats();
        require(s.accepted + s.rejected() == outcomes, "s.accepted + s.rejected() == outcomes");
    }
    return 0;
}
