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
//
// A disconnect (Camera::disconnected) hands the capture to the reopener
// thread (camera_reopener.h), which releases it and, with backoff, looks the
// camera up again in the same manager and opens it anew; a hot-plugged
// camera (CameraManager::cameraAdded) makes the next attempt start at once.
#include "libcamera_source.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <libcamera/libcamera.h>
#include <sys/mman.h>

#include <camploc/core/log.h>
#include <camploc/hal/pixel_convert.h>

#include "camera_reopener.h"
#include "drivers.h"

namespace camploc::hal {

namespace {

namespace lc = libcamera;

using detail::LibcameraCapture;
using detail::LibcameraOpened;
using detail::LibcameraSink;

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

/// True when the configured camera is an index in the manager's list.
bool isIndexSelector(const std::string& selector) {
    return !selector.empty() && std::all_of(selector.begin(), selector.end(),
                                            [](char ch) { return ch >= '0' && ch <= '9'; });
}

/// Finds a camera by id, or by index when `selector` is a number.
std::shared_ptr<lc::Camera> findCamera(lc::CameraManager& cm, const std::string& selector) {
    if (auto c = cm.get(selector)) {
        return c;
    }
    const auto cameras = cm.cameras();
    if (isIndexSelector(selector)) {
        const std::size_t i = std::stoul(selector);
        if (i < cameras.size()) {
            return cameras[i];
        }
    }
    return nullptr;
}

/// A started camera: acquired, configured, buffers allocated and mapped,
/// requests queued. Built step by step by open(); whatever a failed open got
/// to is released by the destructor.
class RealLibcameraCapture final : public LibcameraCapture {
public:
    RealLibcameraCapture(std::shared_ptr<lc::Camera> camera, const CameraConfig& config,
                         LibcameraSink& sink, Clock& clock)
        : camera_(std::move(camera)), config_(config), sink_(sink), clock_(clock) {}
    RealLibcameraCapture(const RealLibcameraCapture&) = delete;
    RealLibcameraCapture& operator=(const RealLibcameraCapture&) = delete;

    /// Releases the camera: stop, the requests, munmap, free, release.
    /// libcamera may refuse calls on a disconnected camera (-ENODEV); what
    /// is ours is freed anyway.
    ~RealLibcameraCapture() override {
        if (started_) {
            camera_->stop();  // cancels the queued requests; none completes after it
        }
        if (connected_) {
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
        if (acquired_) {
            camera_->release();
        }
    }

    /// Everything from acquire() to start(); `opened` gets the stream's
    /// description.
    Status open(LibcameraOpened& opened) {
        if (camera_->acquire() < 0) {
            return fail(
                ErrorCode::kBusy,
                fmt::format("libcamera: camera {} is in use by another process", camera_->id()));
        }
        acquired_ = true;
        const lc::StreamRole role = config_.libcamera.role == LibcameraRole::kViewfinder
                                        ? lc::StreamRole::Viewfinder
                                        : lc::StreamRole::VideoRecording;
        cameraConfig_ = camera_->generateConfiguration({role});
        if (!cameraConfig_ || cameraConfig_->size() != 1) {
            return fail(
                ErrorCode::kUnsupported,
                fmt::format("libcamera: camera {} cannot make a {} stream", camera_->id(),
                            role == lc::StreamRole::Viewfinder ? "viewfinder" : "video-recording"));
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
            return fail(ErrorCode::kUnsupported,
                        fmt::format("libcamera: camera {} offers {}; camploc converts "
                                    "RGB888, YUYV, MJPEG or R8",
                                    camera_->id(), fmt::join(names, ", ")));
        }
        sc.pixelFormat = *pick;
        sc.size = lc::Size(static_cast<unsigned>(config_.widthPx),
                           static_cast<unsigned>(config_.heightPx));
        sc.bufferCount = static_cast<unsigned>(config_.libcamera.bufferCount);
        if (cameraConfig_->validate() == lc::CameraConfiguration::Invalid) {
            return fail(ErrorCode::kUnsupported,
                        fmt::format("libcamera: camera {} rejects {} {}", camera_->id(),
                                    pick->toString(), sc.size.toString()));
        }
        if (camera_->configure(cameraConfig_.get()) < 0) {
            return fail(ErrorCode::kIo,
                        fmt::format("libcamera: configuring camera {} failed", camera_->id()));
        }
        stream_ = sc.stream();
        pixelFormat_ = sc.pixelFormat;
        widthPx_ = static_cast<int>(sc.size.width);
        heightPx_ = static_cast<int>(sc.size.height);
        stride_ = sc.stride;
        sourceName_ = "libcamera:" + camera_->id();
        allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
        if (allocator_->allocate(stream_) < 0) {
            return fail(ErrorCode::kIo, "libcamera: cannot allocate frame buffers");
        }
        for (const std::unique_ptr<lc::FrameBuffer>& buffer : allocator_->buffers(stream_)) {
            const lc::FrameBuffer::Plane& plane = buffer->planes().front();
            void* addr = ::mmap(nullptr, plane.length, PROT_READ, MAP_SHARED, plane.fd.get(),
                                static_cast<off_t>(plane.offset));
            if (addr == MAP_FAILED) {
                return fail(ErrorCode::kIo, "libcamera: cannot map a frame buffer");
            }
            mapped_[buffer.get()] = Mapped{addr, plane.length};
            std::unique_ptr<lc::Request> request = camera_->createRequest();
            if (!request || request->addBuffer(stream_, buffer.get()) < 0) {
                return fail(ErrorCode::kIo, "libcamera: cannot create a request");
            }
            requests_.push_back(std::move(request));
        }
        // Everything the handlers read is set before they are connected.
        camera_->requestCompleted.connect(this, &RealLibcameraCapture::onRequestCompleted);
        camera_->disconnected.connect(this, &RealLibcameraCapture::onDisconnected);
        connected_ = true;
        lc::ControlList controls = startControls();
        if (camera_->start(&controls) < 0) {
            return fail(ErrorCode::kIo,
                        fmt::format("libcamera: camera {} did not start", camera_->id()));
        }
        started_ = true;
        for (const auto& r : requests_) {
            camera_->queueRequest(r.get());
        }
        opened.cameraId = camera_->id();
        opened.widthPx = widthPx_;
        opened.heightPx = heightPx_;
        opened.deviceFormat = fmt::format("{} {} ({} buffers)", pixelFormat_.toString(),
                                          sc.size.toString(), requests_.size());
        return {};
    }

private:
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
            if (!controlsReadBack_) {
                controlsReadBack_ = true;
                std::vector<std::string> applied = readBackControls(request->metadata());
                if (!applied.empty()) {
                    sink_.controlsApplied(std::move(applied));
                }
            }
            sink_.frame(convert(buffer, buffer->metadata(), request));
        }
        request->reuse(lc::Request::ReuseBuffers);
        camera_->queueRequest(request);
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

    /// What the pipeline applied, from the first completed request's
    /// metadata, next to what the configuration asked for.
    std::vector<std::string> readBackControls(const lc::ControlList& metadata) const {
        std::vector<std::string> out;
        const CameraControls& want = config_.controls;
        if (want.exposureUs) {
            const auto v = metadata.get(lc::controls::ExposureTime);
            out.push_back(fmt::format("exposure {} us (read back {})", *want.exposureUs,
                                      v ? fmt::format("{} us", *v) : "none"));
        }
        if (want.gain) {
            const auto v = metadata.get(lc::controls::AnalogueGain);
            out.push_back(fmt::format("analogue_gain {} (read back {})", *want.gain,
                                      v ? fmt::format("{}", *v) : "none"));
        }
        if (want.whiteBalanceK) {
            const auto v = metadata.get(lc::controls::ColourTemperature);
            out.push_back(fmt::format("colour_temperature {} K (read back {})", *want.whiteBalanceK,
                                      v ? fmt::format("{} K", *v) : "none"));
        }
        return out;
    }

    // libcamera's thread (the manager's hot-plug handling).
    void onDisconnected() { sink_.disconnected("libcamera: the camera was disconnected"); }

    std::shared_ptr<lc::Camera> camera_;
    const CameraConfig& config_;  // the source's, which outlives its captures
    LibcameraSink& sink_;
    Clock& clock_;
    std::unique_ptr<lc::CameraConfiguration> cameraConfig_;
    std::unique_ptr<lc::FrameBufferAllocator> allocator_;
    std::vector<std::unique_ptr<lc::Request>> requests_;
    std::map<const lc::FrameBuffer*, Mapped> mapped_;
    lc::Stream* stream_ = nullptr;
    lc::PixelFormat pixelFormat_;
    int widthPx_ = 0;
    int heightPx_ = 0;
    std::size_t stride_ = 0;
    std::string sourceName_;
    bool acquired_ = false;
    bool connected_ = false;
    bool started_ = false;
    bool controlsReadBack_ = false;  // libcamera's thread only, after start
};

/// libcamera's CameraManager. Lookups (cameras(), get()) are thread-safe in
/// libcamera, so open() may run on the source's reopener thread.
class RealLibcameraCameras final : public detail::LibcameraCameras {
public:
    explicit RealLibcameraCameras(Clock& clock) : clock_(clock) {}
    ~RealLibcameraCameras() override { stop(); }
    RealLibcameraCameras(const RealLibcameraCameras&) = delete;
    RealLibcameraCameras& operator=(const RealLibcameraCameras&) = delete;

    Status start(std::function<void(const std::string& id)> cameraAdded) override {
        stop();
        cameraAdded_ = std::move(cameraAdded);
        manager_ = std::make_unique<lc::CameraManager>();
        // Connected before the manager's thread runs; the manager's
        // destructor (stop()) joins that thread before the slot goes away.
        manager_->cameraAdded.connect(this, &RealLibcameraCameras::onCameraAdded);
        if (const int r = manager_->start(); r < 0) {
            manager_.reset();
            return fail(ErrorCode::kIo, fmt::format("libcamera: the camera manager did not "
                                                    "start ({})",
                                                    std::strerror(-r)));
        }
        return {};
    }

    Result<LibcameraOpened> open(const CameraConfig& config, LibcameraSink& sink) override {
        if (!manager_) {
            return fail(ErrorCode::kInternal, "libcamera: the camera manager is not started");
        }
        std::shared_ptr<lc::Camera> camera = findCamera(*manager_, config.libcamera.camera);
        if (!camera) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("libcamera: camera '{}' not found; {}", config.libcamera.camera,
                                    describeCameras(*manager_)));
        }
        auto capture =
            std::make_unique<RealLibcameraCapture>(std::move(camera), config, sink, clock_);
        LibcameraOpened opened;
        if (Status s = capture->open(opened); !s) {
            return s.error();  // the capture's destructor releases what open() got to
        }
        opened.capture = std::move(capture);
        return opened;
    }

    void stop() override { manager_.reset(); }  // its destructor stops it

private:
    // The manager's thread.
    void onCameraAdded(std::shared_ptr<lc::Camera> camera) {
        if (cameraAdded_) {
            cameraAdded_(camera->id());
        }
    }

    Clock& clock_;
    std::function<void(const std::string&)> cameraAdded_;
    std::unique_ptr<lc::CameraManager> manager_;
};

/// Streams from a LibcameraCapture. The capture delivers frames to the sink
/// on libcamera's thread; next() waits for the newest. A disconnect is seen
/// by next(), which hands the capture to the reopener (camera_reopener.h):
/// its release and the open attempts run on the reopener thread, so a slow
/// libcamera call never stalls the caller's loop.
class LibcameraSource final : public detail::ReopeningSource<LibcameraOpened, LibcameraCapture>,
                              private LibcameraSink {
public:
    LibcameraSource(const CameraConfig& config, Clock& clock,
                    std::unique_ptr<detail::LibcameraCameras> cameras)
        : ReopeningSource("libcamera:" + config.libcamera.camera, config.libcamera.reopenInitialMs,
                          config.libcamera.reopenMaxMs, clock, detail::isConfigurationError),
          config_(config),
          cameras_(std::move(cameras)) {}
    ~LibcameraSource() override { stop(); }

    std::string_view driver() const override { return "libcamera"; }

    /// A camera that is not there or fails to open is reported and then
    /// retried with backoff, as after a loss. A stream or format it does not
    /// offer, or a manager that does not start, is kFailed.
    Status start() override {
        stop();
        if (Status s = cameras_->start([this](const std::string& id) { onCameraAdded(id); }); !s) {
            log_.error("{}", s.error().message);
            std::lock_guard lock(mutex_);
            status_.state = SourceState::kFailed;
            status_.lastError = s.error().message;
            return s;
        }
        managerStarted_ = true;
        Status s = openFirst();
        if (!s) {
            if (detail::isConfigurationError(s.error())) {
                log_.error("{}", s.error().message);
            } else {
                log_.warning("{}", s.error().message);
            }
        }
        return s;
    }

    Result<Frame> next(MonotonicNs timeoutNs) override {
        if (!capture_) {
            if (!reopening()) {
                return fail(ErrorCode::kUnavailable,
                            fmt::format("libcamera: not streaming ({})", status().lastError));
            }
            if (Status s = reopenStep(); !s) {
                return s.error();
            }
        }
        std::unique_lock lock(mutex_);
        // Completion happens on libcamera's thread, so this waits on real time.
        cv_.wait_for(lock, std::chrono::nanoseconds(timeoutNs),
                     [&] { return latest_.has_value() || disconnected_.has_value(); });
        if (disconnected_) {
            const std::string why = *disconnected_;
            latest_.reset();
            disconnected_.reset();
            lock.unlock();
            return captureLost(why);
        }
        if (!latest_) {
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

    /// Joins the reopener (at once, or after a running libcamera call
    /// returns), releases the camera and stops the manager.
    void stop() override {
        stopCapture();
        if (managerStarted_) {
            cameras_->stop();
            managerStarted_ = false;
        }
        std::lock_guard lock(mutex_);
        latest_.reset();
        disconnected_.reset();
        status_.state = SourceState::kStopped;
    }

    StreamInfo streamInfo() const override {
        std::lock_guard lock(mutex_);
        StreamInfo info = info_;
        info.controls = controls_;
        return info;
    }

private:
    /// One open, from start() or on the reopener thread. Every older capture
    /// is destroyed by now (the reopener releases lost captures before it
    /// opens; stop() releases the current one before start() opens), so a
    /// frame or disconnect one left behind is stale, and whatever reaches the
    /// sink from here on is the new camera's.
    Result<LibcameraOpened> open() override {
        {
            std::lock_guard lock(mutex_);
            latest_.reset();
            disconnected_.reset();
            controls_.clear();
        }
        return cameras_->open(config_, *this);
    }

    /// Takes over a capture open() made.
    void adopt(LibcameraOpened o) override {
        capture_ = std::move(o.capture);
        StreamInfo info;
        info.source = "libcamera:" + o.cameraId;
        info.widthPx = o.widthPx;
        info.heightPx = o.heightPx;
        info.output = config_.output;
        info.frameRateHz = config_.frameRateHz;
        info.deviceFormat = o.deviceFormat;
        info.intrinsics = config_.intrinsics;
        {
            std::lock_guard lock(mutex_);
            info_ = info;
            gaps_.reset();  // a reopened camera starts its sequence over
            status_.state = SourceState::kStreaming;
        }
        log_.info("{}: streaming {}", info.source, info.deviceFormat);
    }

    /// The manager's thread: a hot-plugged camera that may be ours wakes the
    /// backoff (an index selector matches any camera).
    void onCameraAdded(const std::string& id) {
        const std::string& selector = config_.libcamera.camera;
        if (isIndexSelector(selector) || id == selector) {
            wakeReopener();
        }
    }

    // LibcameraSink, on the camera's thread.
    void frame(Result<Frame> f) override {
        {
            std::lock_guard lock(mutex_);
            latest_ = std::move(f);
        }
        cv_.notify_one();
    }
    void controlsApplied(std::vector<std::string> controls) override {
        const std::string text = fmt::format("{}", fmt::join(controls, ", "));
        {
            std::lock_guard lock(mutex_);
            controls_ = std::move(controls);
        }
        log_.info("{}: controls {}", source(), text);
    }
    void disconnected(std::string why) override {
        {
            std::lock_guard lock(mutex_);
            disconnected_ = std::move(why);
        }
        cv_.notify_one();
    }

    const CameraConfig config_;
    const std::unique_ptr<detail::LibcameraCameras> cameras_;

    // The caller's thread only.
    bool managerStarted_ = false;

    // Shared with the camera's thread, status() readers and the reopener
    // thread's open(), under mutex_.
    std::condition_variable cv_;
    std::optional<Result<Frame>> latest_;
    std::optional<std::string> disconnected_;  ///< why, once the camera went away
    std::vector<std::string> controls_;        ///< read back from the first request
    StreamInfo info_;
    SequenceGapCounter gaps_;
};

}  // namespace

namespace detail {

std::unique_ptr<LibcameraCameras> makeRealLibcameraCameras(Clock& clock) {
    return std::make_unique<RealLibcameraCameras>(clock);
}

std::unique_ptr<FrameSource> makeLibcameraSource(const CameraConfig& config, Clock& clock,
                                                 std::unique_ptr<LibcameraCameras> cameras) {
    return std::make_unique<LibcameraSource>(config, clock, std::move(cameras));
}

DriverEntry libcameraDriverEntry() {
    DriverEntry e;
    e.name = "libcamera";
    e.summary = "camera through libcamera's camera manager (viewfinder or video stream)";
    e.create = [](const CameraConfig& config,
                  Clock& clock) -> Result<std::unique_ptr<FrameSource>> {
        return makeLibcameraSource(config, clock, makeRealLibcameraCameras(clock));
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
