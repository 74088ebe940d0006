// The CAN bus interface every transport implements (SocketCAN, candump log,
// in-memory), the frame it carries and the status it reports.
//
// Sending never blocks: a frame the transmit queue cannot take now is stale
// by the time it could go out (a newer pose follows within 100 ms), so it is
// dropped and counted, and the caller's next, newer frame is the one that is
// tried ("newest wins"). Nothing is queued in user space, so when a link comes
// back after going down there is no burst of old frames.
//
// Error frames (CAN_RAW_ERR_FILTER on SocketCAN, injected on the memory bus)
// are folded into CanBusStatus by CanStatusTracker and also returned by
// receive() with CanFrame::error set, so tools can show them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <camploc/core/result.h>
#include <camploc/core/time.h>

namespace camploc::hal {

inline constexpr std::size_t kCanMaxDataBytes = 8;
inline constexpr std::size_t kCanFdMaxDataBytes = 64;
inline constexpr std::uint32_t kCanStandardIdMask = 0x7FF;
inline constexpr std::uint32_t kCanExtendedIdMask = 0x1FFFFFFF;

/// One classic or FD frame, or an error frame reported by the controller.
struct CanFrame {
    /// 11-bit or 29-bit identifier; for an error frame the error class bits
    /// (linux/can/error.h CAN_ERR_*).
    std::uint32_t id = 0;
    bool extended = false;             ///< 29-bit identifier
    bool remote = false;               ///< remote transmission request (classic only)
    bool error = false;                ///< error frame (never sent, only received)
    bool fd = false;                   ///< CAN FD frame
    bool bitRateSwitch = false;        ///< FD: BRS flag
    bool errorStateIndicator = false;  ///< FD: ESI flag
    std::uint8_t length = 0;           ///< data bytes: 0..8 classic, FD 0..8,12,16,20,24,32,48,64
    std::array<std::uint8_t, kCanFdMaxDataBytes> data{};
    /// Reception time on CLOCK_MONOTONIC (kernel timestamp on SocketCAN, the
    /// log's timestamp for a candump log); 0 when unknown or not received.
    MonotonicNs timestampNs = 0;

    std::span<const std::uint8_t> payload() const { return {data.data(), length}; }

    /// A classic data frame with a 29-bit id. `bytes` must hold at most 8.
    static CanFrame extendedData(std::uint32_t id29, std::span<const std::uint8_t> bytes);
};

/// True when id, flags, length and data agree (the timestamp is ignored).
bool sameContent(const CanFrame& a, const CanFrame& b);
/// Checks identifier range, length (valid FD lengths) and flag combinations;
/// the message names what is wrong.
Status validateFrame(const CanFrame& frame, bool fdAllowed);
/// A valid CAN FD data length (0..8, 12, 16, 20, 24, 32, 48, 64).
bool isValidFdLength(std::size_t length);

/// The controller's fault-confinement state (ISO 11898-1).
enum class CanBusState { kErrorActive, kErrorWarning, kErrorPassive, kBusOff };
std::string_view toString(CanBusState state);

/// What a transport has seen since it was opened. Counters only grow.
struct CanBusStatus {
    CanBusState state = CanBusState::kErrorActive;
    bool linkUp = true;
    /// Transmit / receive error counters from the last error frame that
    /// carried them (CAN_ERR_CNT); valid only when errorCountersKnown.
    bool errorCountersKnown = false;
    std::uint8_t txErrorCounter = 0;
    std::uint8_t rxErrorCounter = 0;

    std::uint64_t framesSent = 0;
    std::uint64_t framesReceived = 0;  ///< data frames, error frames excluded
    std::uint64_t txDropped = 0;    ///< transmit queue full (ENOBUFS/EAGAIN): dropped, newest wins
    std::uint64_t txFailed = 0;     ///< other send failures (link down, device gone)
    std::uint64_t rxOverflows = 0;  ///< frames the kernel dropped on receive (SO_RXQ_OVFL)
    std::uint64_t rxDiscarded = 0;  ///< stale frames discarded after a link came back
    std::uint64_t rxMalformed = 0;  ///< unreadable input (short read, bad log line)
    std::uint64_t linkDownCount = 0;  ///< times the link was seen going down
    std::uint64_t errorFrames = 0;
    std::uint64_t errorWarningCount = 0;
    std::uint64_t errorPassiveCount = 0;
    std::uint64_t busOffCount = 0;
    std::uint64_t restartedCount = 0;
    std::uint64_t txTimeoutCount = 0;
    std::uint64_t protocolErrorCount = 0;  ///< CAN_ERR_PROT and CAN_ERR_BUSERROR
    std::uint64_t ackErrorCount = 0;       ///< CAN_ERR_ACK: nobody acknowledged
    std::uint64_t lostArbitrationCount = 0;
    std::uint64_t controllerOverflowCount = 0;  ///< CAN_ERR_CRTL RX/TX overflow

    /// The candump log of sent frames (a candump transport's output, or the
    /// copy beside another transport): failing now, lines not written, and
    /// the last error (file, call, errno text). Empty / zero without a log.
    bool logFailing = false;
    std::uint64_t logLinesLost = 0;
    std::string logError;
};

/// Keeps a CanBusStatus up to date from error frames and send outcomes;
/// shared by every transport so they all report the same way.
class CanStatusTracker {
public:
    /// Folds one error frame (linux/can/error.h layout) into the status.
    void applyErrorFrame(const CanFrame& frame);
    void onSent() { ++status_.framesSent; }
    void onReceived() { ++status_.framesReceived; }
    void onTxDropped() { ++status_.txDropped; }
    void onTxFailed() { ++status_.txFailed; }
    void onRxOverflow(std::uint64_t frames) { status_.rxOverflows += frames; }
    void onRxDiscarded() { ++status_.rxDiscarded; }
    void onRxMalformed() { ++status_.rxMalformed; }
    /// Records a link state change (counts each down transition).
    void setLinkUp(bool up);
    const CanBusStatus& status() const { return status_; }

private:
    CanBusStatus status_;
};

/// One CAN channel. Implementations are not thread-safe: one owner uses it.
class CanBus {
public:
    virtual ~CanBus() = default;
    /// Interface or channel name, e.g. "can0".
    virtual const std::string& name() const = 0;
    /// Whether CAN FD frames may be sent and are received.
    virtual bool fdEnabled() const = 0;
    /// Hands one frame to the transmit queue without blocking.
    /// kBusy: the queue was full, the frame was dropped and counted (send the
    /// next, newer frame); kDeviceLost: the link is down, nothing is kept;
    /// kInvalidArgument: the frame is malformed or FD is not enabled.
    virtual Status send(const CanFrame& frame) = 0;
    /// The next received frame without blocking, nullopt when none waits.
    /// Error frames are applied to status() and returned with error set.
    virtual Result<std::optional<CanFrame>> receive() = 0;
    virtual CanBusStatus status() const = 0;
};

}  // namespace camploc::hal
