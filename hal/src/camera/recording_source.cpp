// The recorded-video driver: replays a camploc recording, a folder of images
// or a video file (OpenCV VideoCapture) as if it were a camera.
//
// Timeline: recorded time t maps to clock time offset + t, where the offset
// puts the first frame at the clock's time when start() ran.
//   lock-step: next() hands out every frame in order, one per call, and first
//              moves the clock to that frame's time with sleepUntil(): a
//              SimulatedClock jumps there at once (deterministic replay as
//              fast as the consumer); the system clock waits for it.
//   real-time: next() hands out the newest frame whose time has come on the
//              clock; frames the consumer did not take in time are skipped
//              and counted as drops, as a real camera drops them.
// Drops are counted from sequence gaps between the frames handed out, so a
// recording that itself had drops reports them in both modes. The recording
// reader has already skipped the frames whose sequence or time breaks the
// timeline (each named in a warning, logged at start()), so neither mode can
// be moved by one bad line; a frame whose image is not the header's size is
// refused when it is reached (a warning, and an error for that call).
#include <algorithm>
#include <cctype>
#include <limits>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "drivers.h"

namespace camploc::hal {

namespace {

/// One replayable input: frame times known up front (or a constant period),
/// frames loaded in non-decreasing index order.
class ReplayInput {
public:
    virtual ~ReplayInput() = default;
    virtual Status open() = 0;
    /// Number of frames; may be an estimate for video (the end is found when
    /// reading fails).
    virtual std::size_t count() const = 0;
    virtual MonotonicNs timeNs(std::size_t i) const = 0;
    /// Loads frame i (i never decreases between rewinds). `ended` is set when
    /// the input turns out to hold fewer frames than count().
    virtual Result<Frame> load(std::size_t i, bool* ended) = 0;
    virtual Status rewind() = 0;
    virtual StreamInfo info() const = 0;
    virtual std::vector<std::string> warnings() const { return {}; }
};

class RecordingInput final : public ReplayInput {
public:
    explicit RecordingInput(std::filesystem::path folder) : folder_(std::move(folder)) {}

    Status open() override {
        Result<RecordingReader> r = RecordingReader::open(folder_);
        if (!r) {
            return r.error();
        }
        if (r->entries().empty()) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("{}: the recording holds no complete frame{}", folder_.string(),
                                    r->warnings().empty() ? "" : " (" + r->warnings()[0] + ")"));
        }
        reader_ = std::move(*r);
        return {};
    }
    std::size_t count() const override { return reader_->entries().size(); }
    MonotonicNs timeNs(std::size_t i) const override { return reader_->entries()[i].captureNs; }
    Result<Frame> load(std::size_t i, bool* ended) override {
        *ended = false;
        return reader_->loadFrame(i);
    }
    Status rewind() override { return {}; }
    StreamInfo info() const override {
        StreamInfo s;
        s.source = "recording:" + folder_.string();
        if (!reader_) {
            return s;  // not opened yet
        }
        const RecordingHeader& h = reader_->header();
        s.widthPx = h.widthPx;
        s.heightPx = h.heightPx;
        s.frameRateHz = h.frameRateHz;
        s.deviceFormat =
            fmt::format("recording {} {} from {}", h.pixelFormat, h.imageCodec, h.source);
        s.intrinsics = h.intrinsics;
        return s;
    }
    std::vector<std::string> warnings() const override {
        return reader_ ? reader_->warnings() : std::vector<std::string>{};
    }

private:
    std::filesystem::path folder_;
    std::optional<RecordingReader> reader_;
};

bool isImageFile(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
           ext == ".tiff" || ext == ".pgm" || ext == ".ppm" || ext == ".webp";
}

class ImageFolderInput final : public ReplayInput {
public:
    ImageFolderInput(std::filesystem::path folder, double rateHz)
        : folder_(std::move(folder)),
          periodNs_(static_cast<MonotonicNs>(1e9 / rateHz)),
          rateHz_(rateHz) {}

    Status open() override {
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(folder_, ec)) {
            if (e.is_regular_file(ec) && isImageFile(e.path())) {
                files_.push_back(e.path());
            }
        }
        if (ec) {
            return fail(ErrorCode::kIo,
                        fmt::format("{}: cannot list: {}", folder_.string(), ec.message()));
        }
        if (files_.empty()) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("{}: no image files (png, jpg, bmp, tif, pgm, ppm, webp) and "
                                    "no recording.yaml",
                                    folder_.string()));
        }
        std::sort(files_.begin(), files_.end());
        // The first readable image fixes the stream's size.
        for (const auto& f : files_) {
            const cv::Mat img = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
            if (!img.empty()) {
                size_ = img.size();
                break;
            }
        }
        return {};
    }
    std::size_t count() const override { return files_.size(); }
    MonotonicNs timeNs(std::size_t i) const override {
        return static_cast<MonotonicNs>(i) * periodNs_;
    }
    Result<Frame> load(std::size_t i, bool* ended) override {
        *ended = false;
        Frame f;
        f.image = cv::imread(files_[i].string(), cv::IMREAD_COLOR);
        if (f.image.empty()) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: cannot decode the image", files_[i].string()));
        }
        f.sequence = i;
        f.captureNs = timeNs(i);
        f.source = "images:" + folder_.string();
        return f;
    }
    Status rewind() override { return {}; }
    StreamInfo info() const override {
        StreamInfo s;
        s.source = "images:" + folder_.string();
        s.widthPx = size_.width;
        s.heightPx = size_.height;
        s.frameRateHz = rateHz_;
        s.deviceFormat = fmt::format("image folder, {} files", files_.size());
        return s;
    }

private:
    std::filesystem::path folder_;
    MonotonicNs periodNs_;
    double rateHz_;
    std::vector<std::filesystem::path> files_;
    cv::Size size_;
};

class VideoFileInput final : public ReplayInput {
public:
    VideoFileInput(std::filesystem::path file, double fallbackRateHz)
        : file_(std::move(file)), rateHz_(fallbackRateHz) {}

    Status open() override {
        // Files are read with FFmpeg or OpenCV's own MJPEG/AVI reader only:
        // CAP_ANY would also try GStreamer, whose plugin scan on an unreadable
        // file is slow and leaks inside its libraries.
        std::vector<std::string> tried;
        for (const cv::VideoCaptureAPIs api : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG}) {
            if (!cv::videoio_registry::hasBackend(api)) {
                continue;
            }
            tried.push_back(cv::videoio_registry::getBackendName(api));
            if (capture_.open(file_.string(), api) && capture_.isOpened()) {
                break;
            }
        }
        if (!capture_.isOpened()) {
            return fail(
                ErrorCode::kCorrupt,
                fmt::format(
                    "{}: OpenCV cannot open it as a video (tried {})", file_.string(),
                    tried.empty() ? "no file backend" : fmt::format("{}", fmt::join(tried, ", "))));
        }
        const double fps = capture_.get(cv::CAP_PROP_FPS);
        if (fps > 0.1 && fps < 1000.0) {
            rateHz_ = fps;
        }
        periodNs_ = static_cast<MonotonicNs>(1e9 / rateHz_);
        const double frames = capture_.get(cv::CAP_PROP_FRAME_COUNT);
        count_ = frames >= 1.0 ? static_cast<std::size_t>(frames)
                               : std::numeric_limits<std::size_t>::max();
        size_ = cv::Size(static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
                         static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT)));
        position_ = 0;
        return {};
    }
    std::size_t count() const override { return count_; }
    MonotonicNs timeNs(std::size_t i) const override {
        return static_cast<MonotonicNs>(i) * periodNs_;
    }
    Result<Frame> load(std::size_t i, bool* ended) override {
        *ended = false;
        // Skipped frames are grabbed without decoding.
        while (position_ < i) {
            if (!capture_.grab()) {
                *ended = true;
                return fail(ErrorCode::kUnavailable, fmt::format("{}: end of video after {} frames",
                                                                 file_.string(), position_));
            }
            ++position_;
        }
        Frame f;
        if (!capture_.read(f.image) || f.image.empty()) {
            *ended = true;
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: end of video after {} frames", file_.string(), position_));
        }
        ++position_;
        f.sequence = i;
        f.captureNs = timeNs(i);
        f.source = "video:" + file_.string();
        return f;
    }
    Status rewind() override {
        capture_.release();
        return open();
    }
    StreamInfo info() const override {
        StreamInfo s;
        s.source = "video:" + file_.string();
        s.widthPx = size_.width;
        s.heightPx = size_.height;
        s.frameRateHz = rateHz_;
        if (capture_.isOpened()) {
            s.deviceFormat = fmt::format("video file ({})", capture_.getBackendName());
        }
        return s;
    }

private:
    std::filesystem::path file_;
    double rateHz_;
    MonotonicNs periodNs_ = 0;
    cv::VideoCapture capture_;
    std::size_t count_ = 0;
    std::size_t position_ = 0;
    cv::Size size_;
};

class RecordingSource final : public FrameSource {
public:
    RecordingSource(const CameraConfig& config, Clock& clock, std::unique_ptr<ReplayInput> input)
        : config_(config), clock_(clock), input_(std::move(input)), log_("camera") {}

    std::string_view driver() const override { return "recording"; }

    Status start() override {
        if (Status s = input_->open(); !s) {
            status_.state = SourceState::kFailed;
            status_.lastError = s.error().message;
            return s;
        }
        for (const std::string& w : input_->warnings()) {
            log_.warning("{}", w);
            status_.lastError = w;
        }
        nextIndex_ = 0;
        lapOffsetNs_ = 0;
        knownCount_ = std::numeric_limits<std::size_t>::max();
        offsetNs_ = clock_.nowNs() - input_->timeNs(0);
        gaps_.reset();
        status_.state = SourceState::kStreaming;
        return {};
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (status_.state == SourceState::kEnded) {
            return fail(ErrorCode::kUnavailable, fmt::format("{}: end of replay", info().source));
        }
        if (status_.state != SourceState::kStreaming) {
            return fail(ErrorCode::kUnavailable, "recording: not started");
        }
        if (nextIndex_ >= frameCount()) {
            if (Status s = endOrLoop(); !s) {
                return s.error();
            }
        }
        std::size_t index = nextIndex_;
        if (config_.recording.mode == ReplayMode::kLockStep) {
            clock_.sleepUntil(clockTimeNs(index));
        } else {
            const MonotonicNs now = clock_.nowNs();
            if (clockTimeNs(index) > now) {
                if (clockTimeNs(index) > now + timeoutNs) {
                    clock_.sleepUntil(now + timeoutNs);
                    return fail(ErrorCode::kUnavailable,
                                "recording: no new frame within the timeout");
                }
                clock_.sleepUntil(clockTimeNs(index));
            }
            // The newest frame whose time has come; the ones before it are
            // skipped (and show up as a sequence gap, i.e. drops).
            const MonotonicNs t = clock_.nowNs();
            while (index + 1 < frameCount() && clockTimeNs(index + 1) <= t) {
                ++index;
            }
        }
        bool ended = false;
        Result<Frame> f = input_->load(index, &ended);
        nextIndex_ = index + 1;
        if (ended) {
            // The input held fewer frames than it announced (a video file).
            knownCount_ = index;
            nextIndex_ = index;
            if (!config_.recording.loop || index == 0) {
                status_.state = SourceState::kEnded;
            }
            return fail(ErrorCode::kUnavailable, f.error().message);
        }
        if (!f) {
            // A frame that cannot be decoded or has another size than the
            // header's is refused: the tick gets no frame, and each one is
            // named here (the consumer may rate-limit its own report).
            log_.warning("{}", f.error().message);
            status_.lastError = f.error().message;
            return f.error();
        }
        Result<cv::Mat> image = toOutputFormat(f->image, config_.output);
        if (!image) {
            return image.error();
        }
        f->image = *image;
        f->captureNs = clockTimeNs(index);
        status_.framesDropped += gaps_.observe(f->sequence);
        ++status_.framesDelivered;
        status_.lastCaptureNs = f->captureNs;
        return f;
    }

    void stop() override { status_.state = SourceState::kStopped; }
    FrameSourceStatus status() const override { return status_; }
    StreamInfo streamInfo() const override {
        StreamInfo s = info();
        s.output = config_.output;
        if (!s.intrinsics) {
            s.intrinsics = config_.intrinsics;
        }
        return s;
    }

private:
    StreamInfo info() const { return input_->info(); }
    std::size_t frameCount() const { return std::min(input_->count(), knownCount_); }

    MonotonicNs clockTimeNs(std::size_t i) const {
        return offsetNs_ + lapOffsetNs_ + input_->timeNs(i);
    }

    Status endOrLoop() {
        if (!config_.recording.loop) {
            status_.state = SourceState::kEnded;
            return fail(ErrorCode::kUnavailable,
                        fmt::format("{}: end of replay after {} frames", info().source,
                                    status_.framesDelivered));
        }
        // Next lap: continue the timeline one period after the last frame.
        const std::size_t frames = frameCount();
        const MonotonicNs lastNs = input_->timeNs(frames - 1);
        const MonotonicNs periodNs =
            frames > 1 ? (lastNs - input_->timeNs(0)) / static_cast<MonotonicNs>(frames - 1)
                       : kNsPerSecond / 10;
        lapOffsetNs_ += lastNs - input_->timeNs(0) + periodNs;
        nextIndex_ = 0;
        gaps_.reset();
        return input_->rewind();
    }

    CameraConfig config_;
    Clock& clock_;
    std::unique_ptr<ReplayInput> input_;
    Logger log_;
    std::size_t nextIndex_ = 0;
    std::size_t knownCount_ = std::numeric_limits<std::size_t>::max();
    MonotonicNs offsetNs_ = 0;
    MonotonicNs lapOffsetNs_ = 0;
    SequenceGapCounter gaps_;
    FrameSourceStatus status_;
};

}  // namespace

namespace detail {

DriverEntry recordingDriverEntry() {
    DriverEntry e;
    e.name = "recording";
    e.summary =
        "replay of a camploc recording, an image folder or a video file (lock-step or real-time)";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        const std::filesystem::path& p = config.recording.path;
        std::error_code ec;
        if (p.empty()) {
            return fail(ErrorCode::kInvalidArgument, "recording: no path configured");
        }
        if (!std::filesystem::exists(p, ec)) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("{}: no such file or folder", p.string()));
        }
        if (!(config.recording.frameRateHz > 0.0)) {
            return fail(ErrorCode::kInvalidArgument, "recording: frame_rate_hz must be positive");
        }
        std::unique_ptr<ReplayInput> input;
        if (std::filesystem::is_directory(p, ec)) {
            if (std::filesystem::exists(p / "recording.yaml", ec)) {
                input = std::make_unique<RecordingInput>(p);
            } else {
                input = std::make_unique<ImageFolderInput>(p, config.recording.frameRateHz);
            }
        } else {
            input = std::make_unique<VideoFileInput>(p, config.recording.frameRateHz);
        }
        return std::unique_ptr<FrameSource>(
            std::make_unique<RecordingSource>(config, clock, std::move(input)));
    };
    return e;
}

}  // namespace detail

}  // namespace camploc::hal
