// Camera configuration, status names and the driver registry.
#include <algorithm>

#include <fmt/format.h>

#include <camploc/hal/camera.h>

#include "drivers.h"

namespace camploc::hal {

std::string_view toString(V4l2PixelFormat format) {
    switch (format) {
        case V4l2PixelFormat::kAuto:
            return "auto";
        case V4l2PixelFormat::kYuyv:
            return "yuyv";
        case V4l2PixelFormat::kMjpeg:
            return "mjpeg";
        case V4l2PixelFormat::kGrey:
            return "grey";
        case V4l2PixelFormat::kRgb24:
            return "rgb24";
        case V4l2PixelFormat::kBgr24:
            return "bgr24";
    }
    return "?";
}

std::string_view toString(OutputFormat format) {
    return format == OutputFormat::kBgr8 ? "bgr8" : "gray8";
}

std::string_view toString(SourceState state) {
    switch (state) {
        case SourceState::kStopped:
            return "stopped";
        case SourceState::kStreaming:
            return "streaming";
        case SourceState::kLost:
            return "lost";
        case SourceState::kReopening:
            return "reopening";
        case SourceState::kEnded:
            return "ended";
        case SourceState::kFailed:
            return "failed";
    }
    return "?";
}

std::uint64_t SequenceGapCounter::observe(std::uint64_t sequence) {
    std::uint64_t missing = 0;
    if (have_ && sequence > last_ + 1) {
        missing = sequence - last_ - 1;
    }
    // A sequence that goes backwards (device restarted, replay looped) starts
    // a new run rather than counting as a drop.
    last_ = sequence;
    have_ = true;
    return missing;
}

namespace {

CameraControls parseControls(YamlMap m) {
    CameraControls c;
    if (auto v = m.optional("exposure_us")) {
        c.exposureUs = v->asDouble(1.0, 10'000'000.0);
    }
    if (auto v = m.optional("gain")) {
        c.gain = v->asDouble(0.0, 100'000.0);
    }
    if (auto v = m.optional("white_balance_k")) {
        c.whiteBalanceK = v->asDouble(1000.0, 20000.0);
    }
    m.finish();
    return c;
}

/// reopen_initial_ms and reopen_max_ms of a driver section (v4l2, libcamera).
void parseReopen(YamlMap& section, const YamlValue& where, std::int64_t& initialMs,
                 std::int64_t& maxMs) {
    if (auto d = section.optional("reopen_initial_ms")) {
        initialMs = d->asInt(10, 60'000);
    }
    if (auto d = section.optional("reopen_max_ms")) {
        maxMs = d->asInt(10, 600'000);
    }
    if (maxMs < initialMs) {
        where.failMessage("reopen_max_ms must not be smaller than reopen_initial_ms");
    }
}

std::filesystem::path resolve(const std::filesystem::path& p, const std::filesystem::path& base) {
    return p.is_relative() && !base.empty() ? base / p : p;
}

}  // namespace

CameraConfig parseCameraConfig(YamlMap m, const std::filesystem::path& baseDir) {
    CameraConfig c;
    c.driver = m.required("driver").asNonEmptyString();
    if (auto v = m.optional("width_px")) {
        c.widthPx = static_cast<int>(v->asInt(16, 8192));
    }
    if (auto v = m.optional("height_px")) {
        c.heightPx = static_cast<int>(v->asInt(16, 8192));
    }
    if (auto v = m.optional("frame_rate_hz")) {
        c.frameRateHz = v->asDouble(0.1, 1000.0);
    }
    if (auto v = m.optional("output")) {
        c.output = v->asEnum<OutputFormat>(
            {{"bgr8", OutputFormat::kBgr8}, {"gray8", OutputFormat::kGray8}});
    }
    if (auto v = m.optional("controls")) {
        c.controls = parseControls(v->asMap());
    }
    if (auto v = m.optional("intrinsics")) {
        YamlMap im = v->asMap();
        c.intrinsics = parseCameraIntrinsics(im);
        im.finish();
    }
    if (auto v = m.optional("v4l2")) {
        YamlMap s = v->asMap();
        if (auto d = s.optional("device")) {
            c.v4l2.device = d->asNonEmptyString();
        }
        if (auto d = s.optional("pixel_format")) {
            c.v4l2.pixelFormat = d->asEnum<V4l2PixelFormat>({{"auto", V4l2PixelFormat::kAuto},
                                                             {"yuyv", V4l2PixelFormat::kYuyv},
                                                             {"mjpeg", V4l2PixelFormat::kMjpeg},
                                                             {"grey", V4l2PixelFormat::kGrey},
                                                             {"rgb24", V4l2PixelFormat::kRgb24},
                                                             {"bgr24", V4l2PixelFormat::kBgr24}});
        }
        if (auto d = s.optional("buffers")) {
            c.v4l2.bufferCount = static_cast<int>(d->asInt(2, 16));
        }
        parseReopen(s, *v, c.v4l2.reopenInitialMs, c.v4l2.reopenMaxMs);
        s.finish();
    }
    if (auto v = m.optional("libcamera")) {
        YamlMap s = v->asMap();
        if (auto d = s.optional("camera")) {
            c.libcamera.camera = d->asNonEmptyString();
        }
        if (auto d = s.optional("role")) {
            c.libcamera.role =
                d->asEnum<LibcameraRole>({{"viewfinder", LibcameraRole::kViewfinder},
                                          {"video", LibcameraRole::kVideoRecording}});
        }
        if (auto d = s.optional("buffers")) {
            c.libcamera.bufferCount = static_cast<int>(d->asInt(2, 16));
        }
        parseReopen(s, *v, c.libcamera.reopenInitialMs, c.libcamera.reopenMaxMs);
        s.finish();
    }
    if (auto v = m.optional("recording")) {
        YamlMap s = v->asMap();
        c.recording.path = resolve(s.required("path").asNonEmptyString(), baseDir);
        if (auto d = s.optional("mode")) {
            c.recording.mode = d->asEnum<ReplayMode>(
                {{"lockstep", ReplayMode::kLockStep}, {"realtime", ReplayMode::kRealTime}});
        }
        if (auto d = s.optional("frame_rate_hz")) {
            c.recording.frameRateHz = d->asDouble(0.1, 1000.0);
        }
        if (auto d = s.optional("loop")) {
            c.recording.loop = d->asBool();
        }
        s.finish();
    } else if (c.driver == "recording") {
        m.value().failMessage("driver 'recording' needs a 'recording:' section with a 'path'");
    }
    if (auto v = m.optional("pattern")) {
        YamlMap s = v->asMap();
        if (auto d = s.optional("kind")) {
            c.pattern.kind = d->asEnum<PatternKind>({{"bars", PatternKind::kBars},
                                                     {"checker", PatternKind::kChecker},
                                                     {"noise", PatternKind::kNoise}});
        }
        s.finish();
    }
    m.finish();
    return c;
}

FrameSourceRegistry FrameSourceRegistry::withBuiltinDrivers() {
    FrameSourceRegistry r;
    (void)r.add(detail::v4l2DriverEntry());
#ifdef CAMPLOC_HAVE_LIBCAMERA
    (void)r.add(detail::libcameraDriverEntry());
#endif
    (void)r.add(detail::recordingDriverEntry());
    (void)r.add(detail::patternDriverEntry());
    return r;
}

bool haveLibcamera() {
#ifdef CAMPLOC_HAVE_LIBCAMERA
    return true;
#else
    return false;
#endif
}

Status FrameSourceRegistry::add(DriverEntry entry) {
    if (entry.name.empty() || !entry.create) {
        return fail(ErrorCode::kInvalidArgument, "a driver needs a name and a create function");
    }
    if (find(entry.name) != nullptr) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("driver '{}' is already registered", entry.name));
    }
    drivers_.push_back(std::move(entry));
    return {};
}

const DriverEntry* FrameSourceRegistry::find(std::string_view name) const {
    const auto it = std::find_if(drivers_.begin(), drivers_.end(),
                                 [&](const DriverEntry& d) { return d.name == name; });
    return it == drivers_.end() ? nullptr : &*it;
}

std::vector<std::string> FrameSourceRegistry::names() const {
    std::vector<std::string> out;
    for (const DriverEntry& d : drivers_) {
        out.push_back(d.name);
    }
    return out;
}

Result<std::unique_ptr<FrameSource>> FrameSourceRegistry::create(const CameraConfig& config,
                                                                 Clock& clock) const {
    const DriverEntry* d = find(config.driver);
    if (d == nullptr) {
        std::string hint;
        if (config.driver == "libcamera" && !haveLibcamera()) {
            hint = " (this build has no libcamera support: libcamera-dev was not found)";
        }
        return fail(ErrorCode::kNotFound,
                    fmt::format("unknown camera driver '{}'{}; known drivers: {}", config.driver,
                                hint, fmt::join(names(), ", ")));
    }
    return d->create(config, clock);
}

}  // namespace camploc::hal
