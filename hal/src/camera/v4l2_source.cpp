// The V4L2 driver: mmap streaming, newest frame first, reopen with backoff.
#include "v4l2_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <stop_token>
#include <thread>

#include <fmt/format.h>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "drivers.h"

namespace camploc::hal {

namespace {

using detail::DequeuedBuffer;
using detail::NegotiatedFormat;
using detail::V4l2Capture;
using detail::V4l2Device;
using detail::V4l2Opened;
using detail::V4l2Opener;
using detail::V4l2Stream;

std::uint32_t fourccOf(V4l2PixelFormat f) {
    switch (f) {
        case V4l2PixelFormat::kYuyv:
            return V4L2_PIX_FMT_YUYV;
        case V4l2PixelFormat::kMjpeg:
            return V4L2_PIX_FMT_MJPEG;
        case V4l2PixelFormat::kGrey:
            return V4L2_PIX_FMT_GREY;
        case V4l2PixelFormat::kRgb24:
            return V4L2_PIX_FMT_RGB24;
        case V4l2PixelFormat::kBgr24:
            return V4L2_PIX_FMT_BGR24;
        case V4l2PixelFormat::kAuto:
            break;
    }
    return 0;
}

V4l2PixelFormat formatOf(std::uint32_t fourcc) {
    switch (fourcc) {
        case V4L2_PIX_FMT_YUYV:
            return V4l2PixelFormat::kYuyv;
        case V4L2_PIX_FMT_MJPEG:
        case V4L2_PIX_FMT_JPEG:
            return V4l2PixelFormat::kMjpeg;
        case V4L2_PIX_FMT_GREY:
            return V4l2PixelFormat::kGrey;
        case V4L2_PIX_FMT_RGB24:
            return V4l2PixelFormat::kRgb24;
        case V4L2_PIX_FMT_BGR24:
            return V4l2PixelFormat::kBgr24;
        default:
            return V4l2PixelFormat::kAuto;
    }
}

/// Applies the configured controls and reads them back; a control the
/// device lacks is a warning (the last one in `warning`), not a failure.
std::vector<std::string> applyControls(V4l2Device& device, const CameraConfig& config,
                                       const std::string& source, const Logger& log,
                                       std::string& warning) {
    std::vector<std::string> report;
    const CameraControls& c = config.controls;
    auto set = [&](std::uint32_t id, double value, std::string_view name, std::string_view unit,
                   double scale) -> bool {
        const std::optional<v4l2_queryctrl> q = device.queryControl(id);
        if (!q) {
            return false;
        }
        const auto raw = static_cast<std::int32_t>(
            std::clamp<double>(std::lround(value / scale), q->minimum, q->maximum));
        Result<std::int32_t> back = device.setControl(id, raw, name);
        if (!back) {
            warning = back.error().message;
            log.warning("{}", back.error().message);
            report.push_back(fmt::format("{} failed", name));
        } else {
            report.push_back(
                fmt::format("{} {} {} (read back {} {})", name, value, unit, *back * scale, unit));
        }
        return true;
    };
    auto missing = [&](std::string_view what) {
        warning = fmt::format("{}: the device has no {} control; left unchanged", source, what);
        log.warning("{}", warning);
    };
    if (c.exposureUs) {
        if (device.queryControl(V4L2_CID_EXPOSURE_AUTO)) {
            (void)device.setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "exposure_auto");
        }
        // V4L2_CID_EXPOSURE_ABSOLUTE counts in units of 100 us.
        if (!set(V4L2_CID_EXPOSURE_ABSOLUTE, *c.exposureUs, "exposure", "us", 100.0)) {
            missing("exposure_absolute");
        }
    }
    if (c.gain) {
        if (!set(V4L2_CID_GAIN, *c.gain, "gain", "", 1.0) &&
            !set(V4L2_CID_ANALOGUE_GAIN, *c.gain, "analogue_gain", "", 1.0)) {
            missing("gain");
        }
    }
    if (c.whiteBalanceK) {
        if (device.queryControl(V4L2_CID_AUTO_WHITE_BALANCE)) {
            (void)device.setControl(V4L2_CID_AUTO_WHITE_BALANCE, 0, "white_balance_auto");
        }
        if (!set(V4L2_CID_WHITE_BALANCE_TEMPERATURE, *c.whiteBalanceK, "white_balance", "K", 1.0)) {
            missing("white_balance_temperature");
        }
    }
    return report;
}

/// The real capture: the device and its mmap ring.
class RealV4l2Capture final : public V4l2Capture {
public:
    RealV4l2Capture(V4l2Device device, V4l2Stream stream)
        : device_(std::move(device)), stream_(std::move(stream)) {}

    Result<bool> waitReadable(int timeoutMs) override { return stream_.waitReadable(timeoutMs); }
    Result<std::optional<DequeuedBuffer>> dequeueNewest() override {
        return stream_.dequeueNewest();
    }
    Status requeue(std::uint32_t index) override { return stream_.requeue(index); }

private:
    // The stream borrows the device's descriptor: declared after it, so it is
    // destroyed first (STREAMOFF and munmap before close).
    V4l2Device device_;
    V4l2Stream stream_;
};

/// Streams from a V4l2Capture. Everything that can block on the device
/// besides the frame wait itself (the teardown of a lost capture, the reopen
/// attempts) runs on the reopener thread; next() only schedules them on the
/// injected clock's backoff and picks up a capture the reopener made, so a
/// slow or half-present device never stalls the caller's loop.
class V4l2Source final : public FrameSource {
public:
    V4l2Source(const CameraConfig& config, Clock& clock, V4l2Opener opener)
        : config_(config), clock_(clock), opener_(std::move(opener)), log_("camera") {}
    ~V4l2Source() override { stop(); }
    V4l2Source(const V4l2Source&) = delete;
    V4l2Source& operator=(const V4l2Source&) = delete;

    std::string_view driver() const override { return "v4l2"; }

    /// A device that is missing or fails to open is reported, and then
    /// retried in the background with backoff, as after a loss (a USB camera
    /// may appear after the daemon starts). A node that is not a usable
    /// camera, or a format it does not offer, is a configuration error:
    /// kFailed.
    Status start() override {
        stop();
        reopener_ = std::jthread([this](std::stop_token stop) { runReopener(stop); });
        Result<V4l2Opened> opened = opener_(config_);
        if (!opened) {
            const Error& e = opened.error();
            const bool permanent =
                e.code == ErrorCode::kUnsupported || e.code == ErrorCode::kInvalidArgument;
            std::lock_guard lock(mutex_);
            status_.lastError = e.message;
            if (permanent) {
                status_.state = SourceState::kFailed;
            } else {
                status_.state = SourceState::kLost;
                attempts_ = 0;
                backoffMs_ = config_.v4l2.reopenInitialMs;
                nextReopenNs_ = clock_.nowNs() + backoffMs_ * kNsPerMillisecond;
            }
            return e;
        }
        adopt(std::move(*opened));
        return {};
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (!capture_) {
            // Only this thread writes the state: read without the lock.
            const SourceState state = status_.state;
            if (state != SourceState::kLost && state != SourceState::kReopening) {
                return fail(ErrorCode::kUnavailable,
                            fmt::format("v4l2:{}: not streaming", config_.v4l2.device));
            }
            if (Status s = reopenStep(); !s) {
                return s.error();
            }
        }
        const int timeoutMs = static_cast<int>(std::clamp<MonotonicNs>(
            (timeoutNs + kNsPerMillisecond - 1) / kNsPerMillisecond, 0, 60'000));
        Result<bool> ready = capture_->waitReadable(timeoutMs);
        if (!ready) {
            return lost(ready.error());
        }
        Result<std::optional<DequeuedBuffer>> buf = capture_->dequeueNewest();
        if (!buf) {
            return buf.error().code == ErrorCode::kDeviceLost ? lost(buf.error()) : buf.error();
        }
        if (!buf->has_value()) {
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: no frame within {} ms", source(), timeoutMs));
        }
        const DequeuedBuffer b = **buf;
        Result<Frame> frame = makeFrame(b);
        if (Status s = capture_->requeue(b.index); !s) {
            return s.error().code == ErrorCode::kDeviceLost ? lost(s.error()) : s.error();
        }
        if (!frame) {
            std::lock_guard lock(mutex_);
            status_.lastError = frame.error().message;
        }
        return frame;
    }

    /// Joins the reopener: at once when it is idle or backing off, after the
    /// running open or teardown returns otherwise (a blocked ioctl cannot be
    /// interrupted). Releases the device.
    void stop() override {
        if (reopener_.joinable()) {
            reopener_.request_stop();  // wakes its wait
            reopener_.join();
        }
        std::vector<std::unique_ptr<V4l2Capture>> closing;
        std::optional<Result<V4l2Opened>> unused;
        {
            std::lock_guard lock(mutex_);
            closing.swap(toClose_);
            unused.swap(result_);
            attemptRequested_ = false;
            status_.state = SourceState::kStopped;
        }
        capture_.reset();
        attemptInFlight_ = false;
    }

    FrameSourceStatus status() const override {
        std::lock_guard lock(mutex_);
        return status_;
    }
    StreamInfo streamInfo() const override {
        std::lock_guard lock(mutex_);
        return info_;
    }

private:
    std::string source() const { return "v4l2:" + config_.v4l2.device; }

    std::string lastError() const {
        std::lock_guard lock(mutex_);
        return status_.lastError;
    }

    /// Takes over a capture the opener made.
    void adopt(V4l2Opened o) {
        capture_ = std::move(o.capture);
        format_ = o.format;
        pixelFormat_ = formatOf(o.format.fourcc);
        gaps_.reset();
        StreamInfo info;
        info.source = source();
        info.widthPx = format_.widthPx;
        info.heightPx = format_.heightPx;
        info.output = config_.output;
        info.frameRateHz = format_.frameRateHz;
        info.deviceFormat = o.deviceFormat;
        info.intrinsics = config_.intrinsics;
        info.controls = o.controls;
        {
            std::lock_guard lock(mutex_);
            info_ = info;
            status_.state = SourceState::kStreaming;
            if (!o.warning.empty()) {
                status_.lastError = o.warning;
            }
        }
        log_.info("{}: streaming {}{}{}", o.path, info.deviceFormat,
                  o.controls.empty() ? "" : "; controls ", fmt::join(o.controls, ", "));
    }

    Result<Frame> makeFrame(const DequeuedBuffer& b) {
        // The driver's 32-bit sequence, extended to 64 bits across wrap-around.
        if (haveSequence_ && b.sequence < lastRawSequence_ &&
            lastRawSequence_ - b.sequence > 0x8000'0000u) {
            sequenceHigh_ += 1ull << 32;
        }
        haveSequence_ = true;
        lastRawSequence_ = b.sequence;
        Frame f;
        f.sequence = sequenceHigh_ + b.sequence;
        f.captureNs = b.timestampNs.value_or(clock_.nowNs());
        f.source = source();
        const std::uint64_t gap = gaps_.observe(f.sequence);
        {
            std::lock_guard lock(mutex_);
            status_.framesDropped += gap;
        }
        if (b.error) {
            return fail(
                ErrorCode::kCorrupt,
                fmt::format("{}: frame {} flagged as damaged by the driver", source(), f.sequence));
        }
        Result<cv::Mat> img = convertFrame(pixelFormat_, b.data, format_.widthPx, format_.heightPx,
                                           format_.bytesPerLine, config_.output);
        if (!img) {
            return fail(img.error().code,
                        fmt::format("{}: frame {}: {}", source(), f.sequence, img.error().message));
        }
        f.image = std::move(*img);
        std::lock_guard lock(mutex_);
        ++status_.framesDelivered;
        status_.lastCaptureNs = f.captureNs;
        return f;
    }

    /// Hands the lost capture to the reopener to close and schedules the
    /// first reopen attempt.
    Error lost(const Error& e) {
        {
            std::lock_guard lock(mutex_);
            toClose_.push_back(std::move(capture_));
            status_.state = SourceState::kLost;
            status_.lastError = e.message;
        }
        cv_.notify_one();
        capture_.reset();
        attempts_ = 0;
        backoffMs_ = config_.v4l2.reopenInitialMs;
        nextReopenNs_ = clock_.nowNs() + backoffMs_ * kNsPerMillisecond;
        log_.warning("{}: camera lost ({}); reopening in {} ms", source(), e.message, backoffMs_);
        return fail(ErrorCode::kDeviceLost,
                    fmt::format("{}: camera lost: {}", source(), e.message));
    }

    /// One step of the reopen state machine, never waiting on the reopener:
    /// takes the result of a finished attempt (success: streaming again;
    /// failure: the backoff doubles), or starts an attempt once the backoff
    /// has passed. Returns kDeviceLost while there is no capture.
    Status reopenStep() {
        if (attemptInFlight_) {
            std::optional<Result<V4l2Opened>> done;
            {
                std::lock_guard lock(mutex_);
                done.swap(result_);
            }
            if (!done) {
                return fail(ErrorCode::kDeviceLost,
                            fmt::format("{}: camera lost ({}); reopen attempt {} in progress",
                                        source(), lastError(), attempts_ + 1));
            }
            attemptInFlight_ = false;
            if (*done) {
                adopt(std::move(**done));
                {
                    std::lock_guard lock(mutex_);
                    ++status_.reopenCount;
                }
                haveSequence_ = false;
                sequenceHigh_ = 0;
                log_.notice("{}: camera back after {} reopen attempt(s)", source(), attempts_ + 1);
                attempts_ = 0;
                return {};
            }
            ++attempts_;
            backoffMs_ = std::min(backoffMs_ * 2, config_.v4l2.reopenMaxMs);
            nextReopenNs_ = clock_.nowNs() + backoffMs_ * kNsPerMillisecond;
            const std::string why = done->error().message;
            {
                std::lock_guard lock(mutex_);
                status_.state = SourceState::kLost;
                status_.lastError = why;
            }
            return fail(ErrorCode::kDeviceLost,
                        fmt::format("{}: camera lost; reopen attempt {} failed ({}); next in {} ms",
                                    source(), attempts_, why, backoffMs_));
        }
        const MonotonicNs now = clock_.nowNs();
        if (now < nextReopenNs_) {
            return fail(ErrorCode::kDeviceLost,
                        fmt::format("{}: camera lost ({}); next reopen in {} ms", source(),
                                    lastError(), (nextReopenNs_ - now) / kNsPerMillisecond));
        }
        {
            std::lock_guard lock(mutex_);
            attemptRequested_ = true;
            status_.state = SourceState::kReopening;
        }
        cv_.notify_one();
        attemptInFlight_ = true;
        return fail(ErrorCode::kDeviceLost,
                    fmt::format("{}: camera lost ({}); reopen attempt {} started", source(),
                                lastError(), attempts_ + 1));
    }

    /// Real time for the reopener's log lines (how long the loop would have
    /// been blocked); the backoff itself is on the injected clock.
    static std::int64_t millisecondsSince(std::chrono::steady_clock::time_point start) {
        return std::chrono::duration_cast<std::chrono::milliseconds>(
                   std::chrono::steady_clock::now() - start)
            .count();
    }

    /// The reopener thread: closes lost captures, then runs the requested
    /// open attempt and leaves its result for next(). The mutex is never held
    /// while it touches the device.
    void runReopener(const std::stop_token& stop) {
        std::unique_lock lock(mutex_);
        for (;;) {
            cv_.wait(lock, stop, [&] { return !toClose_.empty() || attemptRequested_; });
            if (!toClose_.empty()) {
                std::vector<std::unique_ptr<V4l2Capture>> closing;
                closing.swap(toClose_);
                lock.unlock();
                const auto closeStart = std::chrono::steady_clock::now();
                closing.clear();  // STREAMOFF, munmap, close: slow on some drivers
                log_.info("{}: lost device closed in {} ms (reopener thread)", source(),
                          millisecondsSince(closeStart));
                lock.lock();
                continue;
            }
            if (stop.stop_requested()) {
                return;
            }
            attemptRequested_ = false;
            lock.unlock();
            const auto openStart = std::chrono::steady_clock::now();
            std::optional<Result<V4l2Opened>> r(opener_(config_));
            const std::int64_t openMs = millisecondsSince(openStart);
            if (r->ok()) {
                log_.info("{}: reopened in {} ms (reopener thread)", source(), openMs);
            } else {
                log_.debug("{}: reopen attempt failed in {} ms (reopener thread): {}", source(),
                           openMs, r->error().message);
            }
            lock.lock();
            if (stop.stop_requested()) {
                lock.unlock();
                r.reset();  // a capture opened too late is closed here, not under the lock
                return;
            }
            result_ = std::move(r);
        }
    }

    const CameraConfig config_;
    Clock& clock_;
    const V4l2Opener opener_;
    Logger log_;

    // The caller's thread only.
    std::unique_ptr<V4l2Capture> capture_;
    NegotiatedFormat format_;
    V4l2PixelFormat pixelFormat_ = V4l2PixelFormat::kAuto;
    SequenceGapCounter gaps_;
    std::uint64_t sequenceHigh_ = 0;
    std::uint32_t lastRawSequence_ = 0;
    bool haveSequence_ = false;
    std::int64_t backoffMs_ = 0;
    MonotonicNs nextReopenNs_ = 0;
    int attempts_ = 0;              ///< failed attempts since the loss
    bool attemptInFlight_ = false;  ///< an attempt was requested and its result not yet taken

    // Shared with the reopener and status() readers, under mutex_. status_
    // and info_ are written only by the caller's thread.
    mutable std::mutex mutex_;
    std::condition_variable_any cv_;
    FrameSourceStatus status_;
    StreamInfo info_;
    std::vector<std::unique_ptr<V4l2Capture>> toClose_;  ///< lost captures the reopener closes
    bool attemptRequested_ = false;
    std::optional<Result<V4l2Opened>> result_;  ///< a finished attempt, for next()

    // Last: joined (stop()) before anything it uses is destroyed.
    std::jthread reopener_;
};

std::vector<std::string> describeFormats(const V4l2DeviceInfo& d) {
    std::vector<std::string> lines;
    for (const V4l2FormatInfo& f : d.formats) {
        std::vector<std::string> sizes;
        for (const V4l2SizeInfo& s : f.sizes) {
            std::vector<std::string> rates;
            for (double r : s.ratesHz) {
                rates.push_back(fmt::format("{:.4g}", r));
            }
            sizes.push_back(
                fmt::format("{}{}x{}{}", s.stepwise ? "up to " : "", s.widthPx, s.heightPx,
                            rates.empty() ? "" : fmt::format(" @ {} Hz", fmt::join(rates, "/"))));
        }
        lines.push_back(fmt::format(
            "{} ({}): {}", fourccToString(f.fourcc), f.description,
            sizes.empty() ? "no sizes listed" : fmt::format("{}", fmt::join(sizes, ", "))));
    }
    return lines;
}

}  // namespace

namespace detail {

Result<V4l2Opened> openV4l2Capture(const CameraConfig& config) {
    const std::string source = "v4l2:" + config.v4l2.device;
    const Logger log("camera");
    Result<std::filesystem::path> path = resolveV4l2Device(config.v4l2.device);
    if (!path) {
        return path.error();
    }
    Result<V4l2Device> dev = V4l2Device::open(*path);
    if (!dev) {
        return dev.error();
    }
    if (!dev->canCapture()) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{} ({}, driver {}): not a single-planar video capture device "
                                "with streaming I/O",
                                path->string(), dev->card(), dev->driver()));
    }
    std::vector<std::uint32_t> fourccs;
    if (config.v4l2.pixelFormat == V4l2PixelFormat::kAuto) {
        fourccs = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_BGR24, V4L2_PIX_FMT_RGB24,
                   V4L2_PIX_FMT_GREY};
    } else {
        fourccs = {fourccOf(config.v4l2.pixelFormat)};
    }
    Result<NegotiatedFormat> format =
        dev->negotiate(fourccs, config.widthPx, config.heightPx, config.frameRateHz);
    if (!format) {
        return format.error();
    }
    V4l2Opened out;
    out.format = *format;
    out.path = path->string();
    out.controls = applyControls(*dev, config, source, log, out.warning);
    Result<V4l2Stream> stream = V4l2Stream::start(*dev, config.v4l2.bufferCount);
    if (!stream) {
        return stream.error();
    }
    out.deviceFormat =
        fmt::format("{} {}x{} @ {:.3g} Hz, {} buffers ({}, {})", fourccToString(format->fourcc),
                    format->widthPx, format->heightPx, format->frameRateHz, stream->bufferCount(),
                    dev->card(), dev->driver());
    out.capture = std::make_unique<RealV4l2Capture>(std::move(*dev), std::move(*stream));
    return out;
}

std::unique_ptr<FrameSource> makeV4l2Source(const CameraConfig& config, Clock& clock,
                                            V4l2Opener opener) {
    return std::make_unique<V4l2Source>(config, clock, std::move(opener));
}

DriverEntry v4l2DriverEntry() {
    DriverEntry e;
    e.name = "v4l2";
    e.summary = "Video4Linux2 capture device (YUYV, MJPEG, GREY, RGB24/BGR24; mmap streaming)";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        if (config.v4l2.device.empty()) {
            return fail(ErrorCode::kInvalidArgument, "v4l2: no device configured");
        }
        return makeV4l2Source(config, clock, openV4l2Capture);
    };
    e.enumerate = []() -> Result<std::vector<CameraDescription>> {
        std::vector<CameraDescription> out;
        for (const V4l2DeviceInfo& d : listV4l2Devices(true)) {
            CameraDescription c;
            c.driver = "v4l2";
            c.id = d.links.empty() ? d.path.string() : d.links.front().string();
            c.name = d.driver.empty()
                         ? d.card
                         : fmt::format("{} (driver {}, {})", d.card, d.driver, d.busInfo);
            if (!d.links.empty()) {
                c.details.push_back("node " + d.path.string());
            }
            if (!d.canCapture) {
                c.details.push_back("not a streaming video-capture node");
            }
            for (std::string& l : describeFormats(d)) {
                c.details.push_back(std::move(l));
            }
            out.push_back(std::move(c));
        }
        return out;
    };
    return e;
}

}  // namespace detail

}  // namespace camploc::hal
