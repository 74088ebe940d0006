// The libcamera driver (built when libcamera-dev is present).
//
// One libcamera::CameraManager per source (libcamera allows one manager per
// process at a time, so a process runs one libcamera source, or a listing,
// at a time). The camera is chosen by id or by index in the manager's list;
// a viewfinder or video-recording stream is configured at the requested size
// in a format we can convert (RGB888, i.e. B,G,R bytes in memory; YUYV;
// MJPEG; R8). Requests complete on libcamera's thread: the handler converts
// the buffer into an owned cv::Mat, keeps only the newest, and requeues the
// request at once, so latency never builds up; next() waits for it.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>

#include <fmt/format.h>
#include <libcamera/libcamera.h>
#include <sys/mman.h>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "drivers.h"

namespace camploc::hal {

namespace {

namespace lc = libcamera;

struct Mapped {
    void* address = nullptr;
    std::size_t length = 0;
};

/// Names of the cameras a manager sees, for messages.
std::string describeCameras(const lc::CameraManager& cm) {
    const auto cameras = cm.cameras();
    std::vector<std::string> ids;
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        ids.push_back(fmt::format("[{}] {}", i, cameras[i]->id()));
    }
    return fmt::format("libcamera found {} camera{}{}", cameras.size(),
                       cameras.size() == 1 ? "" : "s",
                       ids.empty() ? "" : fmt::format(": {}", fmt::join(ids, ", ")));
}

/// Finds a camera by id, or by index when `selector` is a number.
std::shared_ptr<lc::Camera> findCamera(lc::CameraManager& cm, const std::string& selector) {
    if (auto c = cm.get(selector)) {
        return c;
    }
    const auto cameras = cm.cameras();
    if (!selector.empty() && std::all_of(selector.begin(), selector.end(),
                                         [](char ch) { return ch >= '0' && ch <= '9'; })) {
        const std::size_t i = std::stoul(selector);
        if (i < cameras.size()) {
            return cameras[i];
        }
    }
    return nullptr;
}

class LibcameraSource final : public FrameSource {
public:
    LibcameraSource(const CameraConfig& config, Clock& clock)
        : config_(config), clock_(clock), log_("camera") {}
    ~LibcameraSource() override { stop(); }
    LibcameraSource(const LibcameraSource&) = delete;
    LibcameraSource& operator=(const LibcameraSource&) = delete;

    std::string_view driver() const override { return "libcamera"; }

    Status start() override {
        stop();
        manager_ = std::make_unique<lc::CameraManager>();
        if (const int r = manager_->start(); r < 0) {
            manager_.reset();
            return setFailed(fail(ErrorCode::kIo, fmt::format("libcamera: the camera manager "
                                                              "did not start ({})",
                                                              std::strerror(-r))));
        }
        camera_ = findCamera(*manager_, config_.libcamera.camera);
        if (!camera_) {
            Error e = fail(ErrorCode::kNotFound,
                           fmt::format("libcamera: camera '{}' not found; {}",
                                       config_.libcamera.camera, describeCameras(*manager_)));
            camera_.reset();
            manager_.reset();
            return setFailed(std::move(e));
        }
        if (camera_->acquire() < 0) {
            return abort(fail(ErrorCode::kBusy, fmt::format("libcamera: camera {} is in use by "
                                                            "another process",
                                                            camera_->id())));
        }
        acquired_ = true;
        const lc::StreamRole role = config_.libcamera.role == LibcameraRole::kViewfinder
                                        ? lc::StreamRole::Viewfinder
                                        : lc::StreamRole::VideoRecording;
        cameraConfig_ = camera_->generateConfiguration({role});
        if (!cameraConfig_ || cameraConfig_->size() != 1) {
            return abort(
                fail(ErrorCode::kUnsupported,
                     fmt::format(
                         "libcamera: camera {} cannot make a {} stream", camera_->id(),
                         role == lc::StreamRole::Viewfinder ? "viewfinder" : "video-recording")));
        }
        lc::StreamConfiguration& sc = cameraConfig_->at(0);
        const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
        const std::vector<lc::PixelFormat> wanted = {lc::formats::RGB888, lc::formats::YUYV,
                                                     lc::formats::MJPEG, lc::formats::R8};
        auto pick =
            std::find_first_of(wanted.begin(), wanted.end(), offered.begin(), offered.end());
        if (pick == wanted.end()) {
            std::vector<std::string> names;
            for (const auto& f : offered) {
                names.push_back(f.toString());
            }
            return abort(fail(ErrorCode::kUnsupported,
                              fmt::format("libcamera: camera {} offers {}; camploc converts "
                                          "RGB888, YUYV, MJPEG or R8",
                                          camera_->id(), fmt::join(names, ", "))));
        }
        sc.pixelFormat = *pick;
        sc.size = lc::Size(static_cast<unsigned>(config_.widthPx),
                           static_cast<unsigned>(config_.heightPx));
        sc.bufferCount = static_cast<unsigned>(config_.libcamera.bufferCount);
        if (cameraConfig_->validate() == lc::CameraConfiguration::Invalid) {
            return abort(fail(ErrorCode::kUnsupported,
                              fmt::format("libcamera: camera {} rejects {} {}", camera_->id(),
                                          pick->toString(), sc.size.toString())));
        }
        if (camera_->configure(cameraConfig_.get()) < 0) {
            return abort(fail(ErrorCode::kIo, fmt::format("libcamera: configuring camera {} "
                                                          "failed",
                                                          camera_->id())));
        }
        stream_ = sc.stream();
        pixelFormat_ = sc.pixelFormat;
        widthPx_ = static_cast<int>(sc.size.width);
        heightPx_ = static_cast<int>(sc.size.height);
        stride_ = sc.stride;
        allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
        if (allocator_->allocate(stream_) < 0) {
            return abort(fail(ErrorCode::kIo, "libcamera: cannot allocate frame buffers"));
        }
        for (const std::unique_ptr<lc::FrameBuffer>& buffer : allocator_->buffers(stream_)) {
            const lc::FrameBuffer::Plane& plane = buffer->planes().front();
            void* addr = ::mmap(nullptr, plane.length, PROT_READ, MAP_SHARED, plane.fd.get(),
                                static_cast<off_t>(plane.offset));
            if (addr == MAP_FAILED) {
                return abort(fail(ErrorCode::kIo, "libcamera: cannot map a frame buffer"));
            }
            mapped_[buffer.get()] = Mapped{addr, plane.length};
            std::unique_ptr<lc::Request> request = camera_->createRequest();
            if (!request || request->addBuffer(stream_, buffer.get()) < 0) {
                return abort(fail(ErrorCode::kIo, "libcamera: cannot create a request"));
            }
            requests_.push_back(std::move(request));
        }
        {
            // Everything the completion handler reads is set before the first
            // request can complete.
            std::lock_guard lock(mutex_);
            controlsReadBack_ = false;
            latest_.reset();
            info_ = StreamInfo{};
            info_.source = "libcamera:" + camera_->id();
            info_.widthPx = widthPx_;
            info_.heightPx = heightPx_;
            info_.output = config_.output;
            info_.frameRateHz = config_.frameRateHz;
            info_.deviceFormat = fmt::format("{} {} ({} buffers)", pixelFormat_.toString(),
                                             sc.size.toString(), requests_.size());
            info_.intrinsics = config_.intrinsics;
            sourceName_ = info_.source;
        }
        camera_->requestCompleted.connect(this, &LibcameraSource::onRequestCompleted);
        camera_->disconnected.connect(this, &LibcameraSource::onDisconnected);
        lc::ControlList controls = startControls();
        if (camera_->start(&controls) < 0) {
            return abort(fail(ErrorCode::kIo,
                              fmt::format("libcamera: camera {} did not start", camera_->id())));
        }
        started_ = true;
        {
            std::lock_guard lock(mutex_);
            status_.state = SourceState::kStreaming;
        }
        for (const auto& r : requests_) {
            camera_->queueRequest(r.get());
        }
        return {};
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        std::unique_lock lock(mutex_);
        if (status_.state != SourceState::kStreaming) {
            return fail(status_.state == SourceState::kLost ? ErrorCode::kDeviceLost
                                                            : ErrorCode::kUnavailable,
                        fmt::format("libcamera: not streaming ({})", status_.lastError));
        }
        // Completion happens on libcamera's thread, so this waits on real time.
        const bool ready = cv_.wait_for(lock, std::chrono::nanoseconds(timeoutNs), [&] {
            return latest_.has_value() || status_.state != SourceState::kStreaming;
        });
        if (status_.state == SourceState::kLost) {
            return fail(ErrorCode::kDeviceLost,
                        fmt::format("libcamera: camera lost: {}", status_.lastError));
        }
        if (!ready || !latest_) {
            return fail(ErrorCode::kUnavailable, "libcamera: no frame within the timeout");
        }
        Result<Frame> f = std::move(*latest_);
        latest_.reset();
        if (f) {
            status_.framesDropped += gaps_.observe(f->sequence);
            ++status_.framesDelivered;
            status_.lastCaptureNs = f->captureNs;
        } else {
            status_.lastError = f.error().message;
        }
        return f;
    }

    void stop() override {
        if (camera_) {
            if (started_) {
                camera_->stop();
                started_ = false;
            }
            camera_->requestCompleted.disconnect(this);
            camera_->disconnected.disconnect(this);
        }
        requests_.clear();
        for (const auto& [buffer, m] : mapped_) {
            ::munmap(m.address, m.length);
        }
        mapped_.clear();
        if (allocator_ && stream_) {
            allocator_->free(stream_);
        }
        allocator_.reset();
        cameraConfig_.reset();
        if (camera_ && acquired_) {
            camera_->release();
        }
        acquired_ = false;
        camera_.reset();
        manager_.reset();  // its destructor stops it
        std::lock_guard lock(mutex_);
        latest_.reset();
        if (status_.state == SourceState::kStreaming) {
            status_.state = SourceState::kStopped;
        }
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
    Status setFailed(Error e) {
        std::lock_guard lock(mutex_);
        status_.state =
            e.code == ErrorCode::kNotFound ? SourceState::kStopped : SourceState::kFailed;
        status_.lastError = e.message;
        log_.error("{}", e.message);
        return e;
    }

    Status abort(Error e) {
        stop();
        return setFailed(std::move(e));
    }

    lc::ControlList startControls() {
        lc::ControlList c(camera_->controls());
        const auto& known = camera_->controls();
        const CameraControls& want = config_.controls;
        if (config_.frameRateHz > 0.0 && known.count(&lc::controls::FrameDurationLimits) > 0) {
            const auto us = static_cast<std::int64_t>(1e6 / config_.frameRateHz);
            c.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>({us, us}));
        }
        if (want.exposureUs && known.count(&lc::controls::ExposureTime) > 0) {
            c.set(lc::controls::AeEnable, false);
            c.set(lc::controls::ExposureTime, static_cast<std::int32_t>(*want.exposureUs));
        }
        if (want.gain && known.count(&lc::controls::AnalogueGain) > 0) {
            c.set(lc::controls::AeEnable, false);
            c.set(lc::controls::AnalogueGain, static_cast<float>(*want.gain));
        }
        if (want.whiteBalanceK && known.count(&lc::controls::ColourTemperature) > 0) {
            c.set(lc::controls::AwbEnable, false);
            c.set(lc::controls::ColourTemperature, static_cast<std::int32_t>(*want.whiteBalanceK));
        }
        return c;
    }

    // libcamera's thread.
    void onRequestCompleted(lc::Request* request) {
        if (request->status() == lc::Request::RequestCancelled) {
            return;
        }
        const auto& buffers = request->buffers();
        const auto it = buffers.find(stream_);
        if (it != buffers.end()) {
            lc::FrameBuffer* buffer = it->second;
            const lc::FrameMetadata& meta = buffer->metadata();
            Result<Frame> frame = convert(buffer, meta, request);
            std::lock_guard lock(mutex_);
            if (!controlsReadBack_) {
                readBackControls(request->metadata());
            }
            latest_ = std::move(frame);
        }
        request->reuse(lc::Request::ReuseBuffers);
        camera_->queueRequest(request);
        cv_.notify_one();
    }

    Result<Frame> convert(lc::FrameBuffer* buffer, const lc::FrameMetadata& meta,
                          lc::Request* request) {
        const auto m = mapped_.find(buffer);
        if (m == mapped_.end() || meta.status != lc::FrameMetadata::FrameSuccess) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("libcamera: frame {} failed", meta.sequence));
        }
        const std::size_t used =
            meta.planes().empty()
                ? m->second.length
                : std::min<std::size_t>(meta.planes()[0].bytesused, m->second.length);
        const std::span<const std::uint8_t> data(
            static_cast<const std::uint8_t*>(m->second.address), used);
        Result<cv::Mat> img = fail(ErrorCode::kUnsupported, "libcamera: unknown pixel format");
        if (pixelFormat_ == lc::formats::RGB888) {
            // libcamera's RGB888 is B, G, R in memory (DRM fourcc naming).
            img = convertBgr24(data, widthPx_, heightPx_, stride_, config_.output);
        } else if (pixelFormat_ == lc::formats::YUYV) {
            img = convertYuyv(data, widthPx_, heightPx_, stride_, config_.output);
        } else if (pixelFormat_ == lc::formats::MJPEG) {
            img = decodeMjpeg(data, config_.output);
        } else if (pixelFormat_ == lc::formats::R8) {
            img = convertGrey(data, widthPx_, heightPx_, stride_, config_.output);
        }
        if (!img) {
            return img.error();
        }
        Frame f;
        f.image = std::move(*img);
        f.sequence = meta.sequence;
        const std::optional<std::int64_t> sensorNs =
            request->metadata().get(lc::controls::SensorTimestamp);
        if (sensorNs) {
            f.captureNs = *sensorNs;
        } else if (meta.timestamp != 0) {
            f.captureNs = static_cast<MonotonicNs>(meta.timestamp);
        } else {
            f.captureNs = clock_.nowNs();  // a pipeline without timestamps
        }
        f.source = sourceName_;
        return f;
    }

    /// Records what the pipeline applied, from the first completed request's
    /// metadata, next to what the configuration asked for. Caller holds mutex_.
    void readBackControls(const lc::ControlList& metadata) {
        controlsReadBack_ = true;
        const CameraControls& want = config_.controls;
        if (want.exposureUs) {
            const auto v = metadata.get(lc::controls::ExposureTime);
            info_.controls.push_back(fmt::format("exposure {} us (read back {})", *want.exposureUs,
                                                 v ? fmt::format("{} us", *v) : "none"));
        }
        if (want.gain) {
            const auto v = metadata.get(lc::controls::AnalogueGain);
            info_.controls.push_back(fmt::format("analogue_gain {} (read back {})", *want.gain,
                                                 v ? fmt::format("{}", *v) : "none"));
        }
        if (want.whiteBalanceK) {
            const auto v = metadata.get(lc::controls::ColourTemperature);
            info_.controls.push_back(fmt::format("colour_temperature {} K (read back {})",
                                                 *want.whiteBalanceK,
                                                 v ? fmt::format("{} K", *v) : "none"));
        }
        if (!info_.controls.empty()) {
            log_.info("{}: controls {}", info_.source, fmt::join(info_.controls, ", "));
        }
    }

    // libcamera's thread.
    void onDisconnected() {
        std::lock_guard lock(mutex_);
        status_.state = SourceState::kLost;
        status_.lastError = "libcamera: the camera was disconnected";
        cv_.notify_one();
    }

    CameraConfig config_;
    Clock& clock_;
    Logger log_;
    std::unique_ptr<lc::CameraManager> manager_;
    std::shared_ptr<lc::Camera> camera_;
    std::unique_ptr<lc::CameraConfiguration> cameraConfig_;
    std::unique_ptr<lc::FrameBufferAllocator> allocator_;
    std::vector<std::unique_ptr<lc::Request>> requests_;
    std::map<const lc::FrameBuffer*, Mapped> mapped_;
    lc::Stream* stream_ = nullptr;
    lc::PixelFormat pixelFormat_;
    int widthPx_ = 0;
    int heightPx_ = 0;
    std::size_t stride_ = 0;
    bool acquired_ = false;
    bool started_ = false;
    bool controlsReadBack_ = false;  // guarded by mutex_
    std::string sourceName_;         // set before streaming, then read only

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::optional<Result<Frame>> latest_;
    FrameSourceStatus status_;
    StreamInfo info_;
    SequenceGapCounter gaps_;
};

}  // namespace

namespace detail {

DriverEntry libcameraDriverEntry() {
    DriverEntry e;
    e.name = "libcamera";
    e.summary = "camera through libcamera's camera manager (viewfinder or video stream)";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        return std::unique_ptr<FrameSource>(std::make_unique<LibcameraSource>(config, clock));
    };
    e.enumerate = []() -> Result<std::vector<CameraDescription>> {
        lc::CameraManager cm;
        if (const int r = cm.start(); r < 0) {
            return fail(ErrorCode::kIo, fmt::format("libcamera: the camera manager did not "
                                                    "start ({})",
                                                    std::strerror(-r)));
        }
        std::vector<CameraDescription> out;
        const auto cameras = cm.cameras();
        for (std::size_t i = 0; i < cameras.size(); ++i) {
            const std::shared_ptr<lc::Camera>& cam = cameras[i];
            CameraDescription d;
            d.driver = "libcamera";
            d.id = cam->id();
            const auto model = cam->properties().get(lc::properties::Model);
            d.name = fmt::format("[{}] {}", i, model ? *model : std::string("unknown model"));
            std::unique_ptr<lc::CameraConfiguration> cfg =
                cam->generateConfiguration({lc::StreamRole::Viewfinder});
            if (cfg && cfg->size() == 1) {
                const lc::StreamFormats& formats = cfg->at(0).formats();
                for (const lc::PixelFormat& pf : formats.pixelformats()) {
                    std::vector<std::string> sizes;
                    for (const lc::Size& s : formats.sizes(pf)) {
                        sizes.push_back(s.toString());
                    }
                    d.details.push_back(
                        fmt::format("{}: {}", pf.toString(),
                                    sizes.empty() ? formats.range(pf).toString()
                                                  : fmt::format("{}", fmt::join(sizes, ", "))));
                }
            }
            out.push_back(std::move(d));
        }
        return out;
    };
    return e;
}

}  // namespace detail

}  // namespace camploc::hal
