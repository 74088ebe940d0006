#include <camploc/can/bus_load.h>

namespace camploc::can {

// --- bus load ---

FrameBits classicFrameBits(bool extended, int dataBytes) {
    // The stuffed region, SOF to the end of the CRC sequence. Standard: SOF 1,
    // identifier 11, RTR 1, IDE 1, r0 1, DLC 4, data, CRC 15. Extended: SOF 1,
    // identifier 11, SRR 1, IDE 1, identifier 18, RTR 1, r1 1, r0 1, DLC 4,
    // data, CRC 15.
    const int stuffed = (extended ? 54 : 34) + 8 * dataBytes;
    // Not stuffed: CRC delimiter 1, ACK slot 1, ACK delimiter 1, EOF 7,
    // intermission 3.
    const int tail = 13;
    FrameBits bits;
    bits.nominal = stuffed + tail;
    // Worst case: a stuff bit after the first five equal bits, then after
    // every four more (each stuff bit starts the next run).
    bits.worstCase = bits.nominal + (stuffed - 1) / 4;
    return bits;
}

BusLoad defaultBusLoad(double bitRate) {
    BusLoad load;
    const FrameBits bits = classicFrameBits(true, 8);
    for (const MessageSpec& m : allMessages()) {
        load.framesPerSecond += m.defaultRateHz;
    }
    load.nominalBitsPerSecond = load.framesPerSecond * bits.nominal;
    load.worstCaseBitsPerSecond = load.framesPerSecond * bits.worstCase;
    load.nominalShare = load.nominalBitsPerSecond / bitRate;
    load.worstCaseShare = load.worstCaseBitsPerSecond / bitRate;
    return load;
}

}  // namespace camploc::can
