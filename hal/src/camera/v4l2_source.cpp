// The V4L2 driver: mmap streaming, newest frame first, reopen with backoff.
#include "v4l2_source.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "camera_reopener.h"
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
/// attempts) runs on the reopener thread (camera_reopener.h); next() only
/// steps its backoff on the injected clock and picks up a capture it made, so
/// a slow or half-present device never stalls the caller's loop.
class V4l2Source final : public detail::ReopeningSource<V4l2Opened, V4l2Capture> {
public:
    V4l2Source(const CameraConfig& config, Clock& clock, V4l2Opener opener)
        // Every failed reopen is retried: a node that comes back half
        // enumerated answers ENUM_FMT or S_FMT with odd errors for a while.
        : ReopeningSource("v4l2:" + config.v4l2.device, config.v4l2.reopenInitialMs,
                          config.v4l2.reopenMaxMs, clock),
          config_(config),
          clock_(clock),
          opener_(std::move(opener)) {}
    ~V4l2Source() override { stop(); }

    std::string_view driver() const override { return "v4l2"; }

    /// A device that is missing or fails to open is retried with backoff
    /// (openFirst); a node that is not a usable camera, or a format it does
    /// not offer, is kFailed.
    Status start() override {
        stop();
        return openFirst();
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (!capture_) {
            if (!reopening()) {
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
            return captureLost(ready.error().message);
        }
        Result<std::optional<DequeuedBuffer>> buf = capture_->dequeueNewest();
        if (!buf) {
            return buf.error().code == ErrorCode::kDeviceLost ? captureLost(buf.error().message)
                                                              : buf.error();
        }
        if (!buf->has_value()) {
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: no frame within {} ms", source(), timeoutMs));
        }
        const DequeuedBuffer b = **buf;
        Result<Frame> frame = makeFrame(b);
        if (Status s = capture_->requeue(b.index); !s) {
            return s.error().code == ErrorCode::kDeviceLost ? captureLost(s.error().message)
                                                            : s.error();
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
        stopCapture();
        std::lock_guard lock(mutex_);
        status_.state = SourceState::kStopped;
    }

    StreamInfo streamInfo() const override {
        std::lock_guard lock(mutex_);
        return info_;
    }

private:
    Result<V4l2Opened> open() override { return opener_(config_); }

    /// Takes over a capture the opener made.
    void adopt(V4l2Opened o) override {
        capture_ = std::move(o.capture);
        format_ = o.format;
        pixelFormat_ = formatOf(o.format.fourcc);
        gaps_.reset();
        haveSequence_ = false;
        sequenceHigh_ = 0;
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

    const CameraConfig config_;
    Clock& clock_;
    const V4l2Opener opener_;

    // The caller's thread only.
    NegotiatedFormat format_;
    V4l2PixelFormat pixelFormat_ = V4l2PixelFormat::kAuto;
    SequenceGapCounter gaps_;
    std::uint64_t sequenceHigh_ = 0;
    std::uint32_t lastRawSequence_ = 0;
    bool haveSequence_ = false;

    // Read by streamInfo() from any thread, under mutex_; written only by
    // the caller's thread.
    StreamInfo info_;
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
