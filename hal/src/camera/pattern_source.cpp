// The test-pattern driver: synthetic frames at the configured rate, for
// bring-up of the whole stack without a camera. Frames are paced on the
// injected clock like a real camera's: a frame is "captured" every period,
// next() hands out the newest one and counts the ones skipped as drops.
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <camploc/hal/pixel_convert.h>

#include "drivers.h"

namespace camploc::hal {

namespace {

class PatternSource final : public FrameSource {
public:
    PatternSource(const CameraConfig& config, Clock& clock)
        : config_(config),
          clock_(clock),
          periodNs_(static_cast<MonotonicNs>(1e9 / config.frameRateHz)) {}

    std::string_view driver() const override { return "pattern"; }

    Status start() override {
        startNs_ = clock_.nowNs();
        nextIndex_ = 0;
        gaps_.reset();
        status_.state = SourceState::kStreaming;
        return {};
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (status_.state != SourceState::kStreaming) {
            return fail(ErrorCode::kUnavailable, "pattern: not started");
        }
        const MonotonicNs now = clock_.nowNs();
        // Frame k is captured at startNs_ + k * period; the newest one due is
        // the one handed out.
        std::int64_t due = (now - startNs_) / periodNs_;
        if (due < nextIndex_) {
            const MonotonicNs nextAt = startNs_ + nextIndex_ * periodNs_;
            if (nextAt > now + timeoutNs) {
                clock_.sleepUntil(now + timeoutNs);
                return fail(ErrorCode::kUnavailable, "pattern: no new frame within the timeout");
            }
            clock_.sleepUntil(nextAt);
            due = nextIndex_;
        }
        Frame f;
        f.sequence = static_cast<std::uint64_t>(due);
        f.captureNs = startNs_ + due * periodNs_;
        f.source = fmt::format("pattern:{}", kindName());
        Result<cv::Mat> image = toOutputFormat(draw(due), config_.output);
        if (!image) {
            return image.error();
        }
        f.image = *image;
        nextIndex_ = due + 1;
        status_.framesDropped += gaps_.observe(f.sequence);
        ++status_.framesDelivered;
        status_.lastCaptureNs = f.captureNs;
        return f;
    }

    void stop() override { status_.state = SourceState::kStopped; }
    FrameSourceStatus status() const override { return status_; }

    StreamInfo streamInfo() const override {
        StreamInfo s;
        s.source = fmt::format("pattern:{}", kindName());
        s.widthPx = config_.widthPx;
        s.heightPx = config_.heightPx;
        s.output = config_.output;
        s.frameRateHz = config_.frameRateHz;
        s.deviceFormat = fmt::format("synthetic {}x{}", config_.widthPx, config_.heightPx);
        s.intrinsics = config_.intrinsics;
        return s;
    }

private:
    std::string_view kindName() const {
        switch (config_.pattern.kind) {
            case PatternKind::kBars:
                return "bars";
            case PatternKind::kChecker:
                return "checker";
            case PatternKind::kNoise:
                return "noise";
        }
        return "?";
    }

    cv::Mat draw(std::int64_t index) const {
        const int w = config_.widthPx;
        const int h = config_.heightPx;
        cv::Mat img(h, w, CV_8UC3);
        switch (config_.pattern.kind) {
            case PatternKind::kBars: {
                // SMPTE-like colour bars (white, yellow, cyan, green, magenta,
                // red, blue, black), scrolling one pixel per frame.
                const std::array<cv::Vec3b, 8> kBars = {
                    cv::Vec3b(255, 255, 255), cv::Vec3b(0, 255, 255), cv::Vec3b(255, 255, 0),
                    cv::Vec3b(0, 255, 0),     cv::Vec3b(255, 0, 255), cv::Vec3b(0, 0, 255),
                    cv::Vec3b(255, 0, 0),     cv::Vec3b(0, 0, 0)};
                for (int x = 0; x < w; ++x) {
                    const int shifted = static_cast<int>((x + index) % w);
                    img.col(x).setTo(kBars[static_cast<std::size_t>(shifted * 8 / w)]);
                }
                break;
            }
            case PatternKind::kChecker: {
                const int cell = std::max(4, std::min(w, h) / 8);
                const int shift = static_cast<int>(index % (2 * cell));
                for (int y = 0; y < h; ++y) {
                    for (int x = 0; x < w; ++x) {
                        const bool on = (((x + shift) / cell) + (y / cell)) % 2 == 0;
                        img.at<cv::Vec3b>(y, x) =
                            on ? cv::Vec3b(230, 230, 230) : cv::Vec3b(30, 30, 30);
                    }
                }
                break;
            }
            case PatternKind::kNoise: {
                cv::RNG rng(static_cast<std::uint64_t>(index) * 2654435761u + 1);
                rng.fill(img, cv::RNG::UNIFORM, 0, 256);
                break;
            }
        }
        cv::putText(img, fmt::format("{}", index), cv::Point(4, std::min(h - 4, 20)),
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3);
        cv::putText(img, fmt::format("{}", index), cv::Point(4, std::min(h - 4, 20)),
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1);
        return img;
    }

    CameraConfig config_;
    Clock& clock_;
    MonotonicNs periodNs_;
    MonotonicNs startNs_ = 0;
    std::int64_t nextIndex_ = 0;
    SequenceGapCounter gaps_;
    FrameSourceStatus status_;
};

}  // namespace

namespace detail {

DriverEntry patternDriverEntry() {
    DriverEntry e;
    e.name = "pattern";
    e.summary = "synthetic test pattern (bars, checker, noise) at the configured size and rate";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        if (config.widthPx <= 0 || config.heightPx <= 0 || !(config.frameRateHz > 0.0)) {
            return fail(ErrorCode::kInvalidArgument,
                        "pattern: width_px, height_px and frame_rate_hz must be positive");
        }
        return std::unique_ptr<FrameSource>(std::make_unique<PatternSource>(config, clock));
    };
    return e;
}

}  // namespace detail

}  // namespace camploc::hal
