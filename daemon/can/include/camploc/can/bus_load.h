// How much of a CAN bus the protocol's periodic messages use.
#pragma once

#include <camploc/can/can_protocol.h>

namespace camploc::can {

/// Bits on the wire of one classic data frame with `dataBytes` bytes:
/// without stuff bits, and with the worst case of stuff bits (one after
/// every four bits of the stuffed region, SOF to the end of the CRC).
struct FrameBits {
    int nominal = 0;
    int worstCase = 0;
};
FrameBits classicFrameBits(bool extended, int dataBytes);

/// Share of a bus of `bitRate` bit/s the protocol's periodic messages use at
/// their default rates; commands and acknowledgements (on event) excluded.
struct BusLoad {
    double framesPerSecond = 0.0;
    double nominalBitsPerSecond = 0.0;
    double worstCaseBitsPerSecond = 0.0;
    double nominalShare = 0.0;    ///< of the bit rate, [0, 1]
    double worstCaseShare = 0.0;  ///< of the bit rate, [0, 1]
};
BusLoad defaultBusLoad(double bitRate);

}  // namespace camploc::can
