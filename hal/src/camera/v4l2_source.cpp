// The V4L2 driver: mmap streaming, newest frame first, reopen with backoff.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "drivers.h"
#include "v4l2_device.h"

namespace camploc::hal {

namespace {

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

class V4l2Source final : public FrameSource {
public:
    V4l2Source(const CameraConfig& config, Clock& clock)
        : config_(config), clock_(clock), log_("camera") {}

    std::string_view driver() const override { return "v4l2"; }

    /// A device that is missing or fails to open is reported, and then
    /// retried by next() with backoff, as after a loss (a USB camera may
    /// appear after the daemon starts). A node that is not a usable camera,
    /// or a format it does not offer, is a configuration error: kFailed.
    Status start() override {
        Status s = openAndStream();
        if (!s) {
            const bool permanent = s.error().code == ErrorCode::kUnsupported ||
                                   s.error().code == ErrorCode::kInvalidArgument;
            status_.lastError = s.error().message;
            if (permanent) {
                status_.state = SourceState::kFailed;
            } else {
                status_.state = SourceState::kLost;
                backoffMs_ = config_.v4l2.reopenInitialMs;
                nextReopenNs_ = clock_.nowNs() + backoffMs_ * kNsPerMillisecond;
            }
        }
        return s;
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (status_.state == SourceState::kLost || status_.state == SourceState::kReopening) {
            if (Status s = tryReopen(); !s) {
                return s.error();
            }
        }
        if (!stream_) {
            return fail(ErrorCode::kUnavailable,
                        fmt::format("v4l2:{}: not streaming", config_.v4l2.device));
        }
        const int timeoutMs = static_cast<int>(std::clamp<MonotonicNs>(
            (timeoutNs + kNsPerMillisecond - 1) / kNsPerMillisecond, 0, 60'000));
        Result<bool> ready = stream_->waitReadable(timeoutMs);
        if (!ready) {
            return lost(ready.error());
        }
        Result<std::optional<detail::DequeuedBuffer>> buf = stream_->dequeueNewest();
        if (!buf) {
            return buf.error().code == ErrorCode::kDeviceLost ? lost(buf.error()) : buf.error();
        }
        if (!buf->has_value()) {
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: no frame within {} ms", source(), timeoutMs));
        }
        const detail::DequeuedBuffer b = **buf;
        Result<Frame> frame = makeFrame(b);
        if (Status s = stream_->requeue(b.index); !s) {
            return s.error().code == ErrorCode::kDeviceLost ? lost(s.error()) : s.error();
        }
        if (!frame) {
            status_.lastError = frame.error().message;
        }
        return frame;
    }

    void stop() override {
        stream_.reset();
        device_.reset();
        status_.state = SourceState::kStopped;
    }

    FrameSourceStatus status() const override { return status_; }
    StreamInfo streamInfo() const override { return info_; }

private:
    std::string source() const { return "v4l2:" + config_.v4l2.device; }

    Status openAndStream() {
        stream_.reset();
        device_.reset();
        Result<std::filesystem::path> path = resolveV4l2Device(config_.v4l2.device);
        if (!path) {
            return path.error();
        }
        Result<detail::V4l2Device> dev = detail::V4l2Device::open(*path);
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
        if (config_.v4l2.pixelFormat == V4l2PixelFormat::kAuto) {
            fourccs = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_BGR24,
                       V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_GREY};
        } else {
            fourccs = {fourccOf(config_.v4l2.pixelFormat)};
        }
        Result<detail::NegotiatedFormat> fmt =
            dev->negotiate(fourccs, config_.widthPx, config_.heightPx, config_.frameRateHz);
        if (!fmt) {
            return fmt.error();
        }
        format_ = *fmt;
        pixelFormat_ = formatOf(fmt->fourcc);
        device_ = std::move(*dev);
        std::vector<std::string> controls = applyControls();
        Result<detail::V4l2Stream> stream =
            detail::V4l2Stream::start(*device_, config_.v4l2.bufferCount);
        if (!stream) {
            device_.reset();
            return stream.error();
        }
        stream_ = std::move(*stream);
        gaps_.reset();
        info_.source = source();
        info_.widthPx = format_.widthPx;
        info_.heightPx = format_.heightPx;
        info_.output = config_.output;
        info_.frameRateHz = format_.frameRateHz;
        info_.deviceFormat =
            fmt::format("{} {}x{} @ {:.3g} Hz, {} buffers ({}, {})", fourccToString(format_.fourcc),
                        format_.widthPx, format_.heightPx, format_.frameRateHz,
                        stream_->bufferCount(), device_->card(), device_->driver());
        info_.intrinsics = config_.intrinsics;
        info_.controls = controls;
        status_.state = SourceState::kStreaming;
        log_.info("{}: streaming {}{}{}", path->string(), info_.deviceFormat,
                  controls.empty() ? "" : "; controls ", fmt::join(controls, ", "));
        return {};
    }

    /// Applies the configured controls and reads them back; a control the
    /// device lacks is a warning, not a failure.
    std::vector<std::string> applyControls() {
        std::vector<std::string> report;
        const CameraControls& c = config_.controls;
        auto set = [&](std::uint32_t id, double value, std::string_view name, std::string_view unit,
                       double scale) -> bool {
            const std::optional<v4l2_queryctrl> q = device_->queryControl(id);
            if (!q) {
                return false;
            }
            const auto raw = static_cast<std::int32_t>(
                std::clamp<double>(std::lround(value / scale), q->minimum, q->maximum));
            Result<std::int32_t> back = device_->setControl(id, raw, name);
            if (!back) {
                status_.lastError = back.error().message;
                log_.warning("{}", back.error().message);
                report.push_back(fmt::format("{} failed", name));
            } else {
                report.push_back(fmt::format("{} {} {} (read back {} {})", name, value, unit,
                                             *back * scale, unit));
            }
            return true;
        };
        auto missing = [&](std::string_view what) {
            const std::string m =
                fmt::format("{}: the device has no {} control; left unchanged", source(), what);
            status_.lastError = m;
            log_.warning("{}", m);
        };
        if (c.exposureUs) {
            if (device_->queryControl(V4L2_CID_EXPOSURE_AUTO)) {
                (void)device_->setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL,
                                          "exposure_auto");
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
            if (device_->queryControl(V4L2_CID_AUTO_WHITE_BALANCE)) {
                (void)device_->setControl(V4L2_CID_AUTO_WHITE_BALANCE, 0, "white_balance_auto");
            }
            if (!set(V4L2_CID_WHITE_BALANCE_TEMPERATURE, *c.whiteBalanceK, "white_balance", "K",
                     1.0)) {
                missing("white_balance_temperature");
            }
        }
        return report;
    }

    Result<Frame> makeFrame(const detail::DequeuedBuffer& b) {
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
        status_.framesDropped += gaps_.observe(f.sequence);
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
        ++status_.framesDelivered;
        status_.lastCaptureNs = f.captureNs;
        return f;
    }

    Error lost(const Error& e) {
        stream_.reset();
        device_.reset();
        status_.state = SourceState::kLost;
        status_.lastError = e.message;
        attempts_ = 0;
        backoffMs_ = config_.v4l2.reopenInitialMs;
        nextReopenNs_ = clock_.nowNs() + backoffMs_ * kNsPerMillisecond;
        log_.warning("{}: camera lost ({}); reopening in {} ms", source(), e.message, backoffMs_);
        return fail(ErrorCode::kDeviceLost,
                    fmt::format("{}: camera lost: {}", source(), e.message));
    }

    Status tryReopen() {
        const MonotonicNs now = clock_.nowNs();
        if (now < nextReopenNs_) {
            return fail(ErrorCode::kDeviceLost,
                        fmt::format("{}: camera lost ({}); next reopen in {} ms", source(),
                                    status_.lastError, (nextReopenNs_ - now) / kNsPerMillisecond));
        }
        status_.state = SourceState::kReopening;
        Status s = openAndStream();
        if (s) {
            ++status_.reopenCount;
            haveSequence_ = false;
            sequenceHigh_ = 0;
            log_.notice("{}: camera back after {} reopen attempt(s)", source(), attempts_ + 1);
            attempts_ = 0;
            return {};
        }
        ++attempts_;
        backoffMs_ = std::min(backoffMs_ * 2, config_.v4l2.reopenMaxMs);
        nextReopenNs_ = now + backoffMs_ * kNsPerMillisecond;
        status_.state = SourceState::kLost;
        status_.lastError = s.error().message;
        return fail(ErrorCode::kDeviceLost,
                    fmt::format("{}: camera lost; reopen attempt {} failed ({}); next in {} ms",
                                source(), attempts_, s.error().message, backoffMs_));
    }

    CameraConfig config_;
    Clock& clock_;
    Logger log_;
    // The stream borrows the device's descriptor: declared after it, so it is
    // destroyed first.
    std::optional<detail::V4l2Device> device_;
    std::optional<detail::V4l2Stream> stream_;
    detail::NegotiatedFormat format_;
    V4l2PixelFormat pixelFormat_ = V4l2PixelFormat::kAuto;
    StreamInfo info_;
    FrameSourceStatus status_;
    SequenceGapCounter gaps_;
    std::uint64_t sequenceHigh_ = 0;
    std::uint32_t lastRawSequence_ = 0;
    bool haveSequence_ = false;
    std::int64_t backoffMs_ = 0;
    MonotonicNs nextReopenNs_ = 0;
    int attempts_ = 0;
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

DriverEntry v4l2DriverEntry() {
    DriverEntry e;
    e.name = "v4l2";
    e.summary = "Video4Linux2 capture device (YUYV, MJPEG, GREY, RGB24/BGR24; mmap streaming)";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        if (config.v4l2.device.empty()) {
            return fail(ErrorCode::kInvalidArgument, "v4l2: no device configured");
        }
        return std::unique_ptr<FrameSource>(std::make_unique<V4l2Source>(config, clock));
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
