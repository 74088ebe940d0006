// camploc record: records from any camera driver into a recording folder;
// camploc cameras: lists the camera drivers and the devices they can see;
// camploc camera play: feeds a recording into a V4L2 output node.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <camploc/core/yaml.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/recording.h>
#include <camploc/hal/v4l2_output.h>

#include "commands.h"
#include "outputs.h"

namespace camploc::tools {

namespace {

struct RecordOptions {
    std::string configFile;
    std::string driver;
    std::string device;
    std::string input;
    std::string mode;
    std::string pixelFormat;
    std::string output;
    std::string pattern;
    std::string camera;
    int widthPx = 0;
    int heightPx = 0;
    double rateHz = 0.0;
    std::string out;
    std::uint64_t frames = 0;
    double durationS = 0.0;
    std::string codec = "png";
    std::string site;
    bool force = false;
};

// libcamera logs INFO lines to stderr by default; a command-line tool only
// wants its errors (a user's own LIBCAMERA_LOG_LEVELS is kept).
void quietLibcamera() {
    ::setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0);
}

/// The camera configuration: from --config (its `camera:` section), then the
/// command-line overrides, validated by the same parser as the daemon's.
hal::CameraConfig cameraConfigFrom(const RecordOptions& o) {
    std::filesystem::path base;
    if (!o.configFile.empty()) {
        YamlMap top = loadYamlFile(o.configFile);
        base = std::filesystem::path(o.configFile).parent_path();
        hal::CameraConfig c = hal::parseCameraConfig(top.required("camera").asMap(), base);
        // Overrides below apply on top of the file.
        if (!o.driver.empty()) {
            c.driver = o.driver;
        }
        if (!o.device.empty()) {
            c.v4l2.device = o.device;
        }
        if (!o.input.empty()) {
            c.recording.path = o.input;
        }
        if (o.widthPx > 0) {
            c.widthPx = o.widthPx;
        }
        if (o.heightPx > 0) {
            c.heightPx = o.heightPx;
        }
        if (o.rateHz > 0.0) {
            c.frameRateHz = o.rateHz;
        }
        if (!o.mode.empty()) {
            c.recording.mode =
                o.mode == "realtime" ? hal::ReplayMode::kRealTime : hal::ReplayMode::kLockStep;
        }
        return c;
    }
    // Without a file the options are turned into the same YAML, so errors and
    // ranges are exactly the configuration file's.
    std::string yaml = fmt::format("driver: {}\n", o.driver.empty() ? "pattern" : o.driver);
    if (o.widthPx > 0) {
        yaml += fmt::format("width_px: {}\n", o.widthPx);
    }
    if (o.heightPx > 0) {
        yaml += fmt::format("height_px: {}\n", o.heightPx);
    }
    if (o.rateHz > 0.0) {
        yaml += fmt::format("frame_rate_hz: {}\n", o.rateHz);
    }
    if (!o.output.empty()) {
        yaml += fmt::format("output: {}\n", o.output);
    }
    if (!o.device.empty() || !o.pixelFormat.empty()) {
        yaml += "v4l2:\n";
        if (!o.device.empty()) {
            yaml += fmt::format("  device: \"{}\"\n", o.device);
        }
        if (!o.pixelFormat.empty()) {
            yaml += fmt::format("  pixel_format: {}\n", o.pixelFormat);
        }
    }
    if (!o.camera.empty()) {
        yaml += fmt::format("libcamera:\n  camera: \"{}\"\n", o.camera);
    }
    if (!o.input.empty()) {
        yaml += fmt::format("recording:\n  path: \"{}\"\n", o.input);
        if (!o.mode.empty()) {
            yaml += fmt::format("  mode: {}\n", o.mode);
        }
    }
    if (!o.pattern.empty()) {
        yaml += fmt::format("pattern:\n  kind: {}\n", o.pattern);
    }
    return hal::parseCameraConfig(loadYamlString(yaml, "command line"), base);
}

/// SIGINT/SIGTERM are blocked and polled, so Ctrl-C ends a recording cleanly
/// (index closed and synced) without a signal handler or global flag.
class StopSignals {
public:
    StopSignals() {
        sigemptyset(&set_);
        sigaddset(&set_, SIGINT);
        sigaddset(&set_, SIGTERM);
        ::sigprocmask(SIG_BLOCK, &set_, &old_);
    }
    ~StopSignals() { ::sigprocmask(SIG_SETMASK, &old_, nullptr); }
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;
    bool pending() {
        timespec zero{};
        return ::sigtimedwait(&set_, nullptr, &zero) > 0;
    }

private:
    sigset_t set_{};
    sigset_t old_{};
};

int runRecord(const RecordOptions& o) {
    if (o.frames == 0 && o.durationS <= 0.0 && o.input.empty()) {
        fmt::print(stderr,
                   "camploc record: give --frames or --duration (or --input to copy a "
                   "whole replay)\n");
        return 2;
    }
    quietLibcamera();
    const hal::CameraConfig config = cameraConfigFrom(o);
    const std::filesystem::path out = o.out;
    std::vector<InputPath> inputs{{"--config", o.configFile}};
    if (config.driver == "recording") {
        inputs.push_back({"--input", config.recording.path});
    }
    try {
        prepareOutputFolder("--out", out, o.force, {"recording.yaml", "index.tsv", "frames"},
                            inputs);
    } catch (const std::exception& e) {
        fmt::print(stderr, "camploc record: {}\n", e.what());
        return 1;
    }
    // A lock-step replay runs on a simulated clock (as fast as it can be
    // written); everything else on the system's monotonic clock.
    std::unique_ptr<hal::Clock> clock;
    const bool lockStep =
        config.driver == "recording" && config.recording.mode == hal::ReplayMode::kLockStep;
    if (lockStep) {
        clock = std::make_unique<hal::SimulatedClock>();
    } else {
        clock = std::make_unique<hal::SystemClock>();
    }
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    Result<std::unique_ptr<hal::FrameSource>> created = registry.create(config, *clock);
    if (!created) {
        fmt::print(stderr, "camploc record: {}\n", created.error().message);
        return 1;
    }
    hal::FrameSource& source = **created;
    if (Status s = source.start(); !s) {
        fmt::print(stderr, "camploc record: {}\n", s.error().message);
        return 1;
    }
    const hal::StreamInfo info = source.streamInfo();
    fmt::print(stderr, "camploc record: {} ({})\n", info.source, info.deviceFormat);
    for (const std::string& c : info.controls) {
        fmt::print(stderr, "  control {}\n", c);
    }

    StopSignals signals;
    std::optional<hal::RecordingWriter> writer;
    cv::Size frameSize;
    const MonotonicNs startNs = clock->nowNs();
    const MonotonicNs endNs = o.durationS > 0.0 ? startNs + secondsToNs(o.durationS) : INT64_MAX;
    MonotonicNs lastProgressNs = 0;
    MonotonicNs lastFrameNs = startNs;
    std::uint64_t errors = 0;
    std::uint64_t sequenceOffset = 0;
    std::optional<std::uint64_t> lastSequence;
    const bool tty = ::isatty(2) != 0;
    bool interrupted = false;
    while (true) {
        if (signals.pending()) {
            interrupted = true;
            break;
        }
        if (o.frames > 0 && writer && writer->framesWritten() >= o.frames) {
            break;
        }
        const MonotonicNs now = clock->nowNs();
        if (now >= endNs) {
            break;
        }
        Result<Frame> f = source.next(std::min<MonotonicNs>(kNsPerSecond / 2, endNs - now));
        if (!f) {
            if (source.status().state == hal::SourceState::kEnded) {
                break;
            }
            if (f.error().code == ErrorCode::kUnavailable) {
                if (clock->nowNs() - lastFrameNs > 10 * kNsPerSecond) {
                    fmt::print(stderr, "\ncamploc record: no frame for 10 s from {}: {}\n",
                               info.source, f.error().message);
                    return 1;
                }
                continue;
            }
            ++errors;
            fmt::print(stderr, "\ncamploc record: {}\n", f.error().message);
            if (f.error().code == ErrorCode::kDeviceLost) {
                clock->sleepUntil(clock->nowNs() + 100 * kNsPerMillisecond);
            }
            continue;
        }
        lastFrameNs = clock->nowNs();
        if (!writer) {
            hal::RecordingHeader h;
            h.source = info.source;
            h.widthPx = f->image.cols;
            h.heightPx = f->image.rows;
            h.pixelFormat = f->image.channels() == 1 ? "gray8" : "bgr8";
            h.frameRateHz = info.frameRateHz;
            h.intrinsics = info.intrinsics;
            h.site = o.site;
            h.imageCodec = o.codec;
            Result<hal::RecordingWriter> w = hal::RecordingWriter::create(out, h);
            if (!w) {
                fmt::print(stderr, "camploc record: {}\n", w.error().message);
                return 1;
            }
            writer = std::move(*w);
            frameSize = f->image.size();
        }
        if (f->image.size() != frameSize) {
            ++errors;
            fmt::print(stderr,
                       "\ncamploc record: frame {} is {}x{}, the recording is {}x{}; "
                       "skipped\n",
                       f->sequence, f->image.cols, f->image.rows, frameSize.width,
                       frameSize.height);
            continue;
        }
        // A reopened camera starts its sequence over; a recording's sequence
        // must keep increasing (a reader skips a frame whose sequence does
        // not), so the new run continues after the last frame written.
        f->sequence += sequenceOffset;
        if (lastSequence && f->sequence <= *lastSequence) {
            sequenceOffset += *lastSequence + 1 - f->sequence;
            f->sequence = *lastSequence + 1;
        }
        lastSequence = f->sequence;
        if (Status s = writer->append(*f); !s) {
            fmt::print(stderr, "\ncamploc record: {}\n", s.error().message);
            return 1;
        }
        const MonotonicNs t = clock->nowNs();
        if (t - lastProgressNs >= kNsPerSecond / 2) {
            lastProgressNs = t;
            const double elapsedS = nsToSeconds(t - startNs);
            const hal::FrameSourceStatus st = source.status();
            fmt::print(stderr, "{}recording: {} frames, {:.1f} s, {:.1f} Hz, {} dropped{}",
                       tty ? "\r" : "", writer->framesWritten(), elapsedS,
                       elapsedS > 0 ? static_cast<double>(writer->framesWritten()) / elapsedS : 0.0,
                       st.framesDropped, tty ? "   " : "\n");
        }
    }
    if (tty) {
        fmt::print(stderr, "\n");
    }
    if (!writer) {
        fmt::print(stderr, "camploc record: no frame was captured from {}\n", info.source);
        return 1;
    }
    if (Status s = writer->close(); !s) {
        fmt::print(stderr, "camploc record: {}\n", s.error().message);
        return 1;
    }
    const hal::FrameSourceStatus st = source.status();
    source.stop();
    fmt::print("recorded {} frames in {:.1f} s{} to {} ({} dropped, {} errors{}) from {}\n",
               writer->framesWritten(), nsToSeconds(clock->nowNs() - startNs),
               lockStep ? " of replay time" : "", out.string(), st.framesDropped, errors,
               interrupted ? ", interrupted" : "", info.source);
    return 0;
}

int runCameras(bool all) {
    quietLibcamera();
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    fmt::print("drivers: {}\n", fmt::join(registry.names(), ", "));
    for (const hal::DriverEntry& d : registry.drivers()) {
        fmt::print("  {:<10} {}\n", d.name, d.summary);
    }
    if (!hal::haveLibcamera()) {
        fmt::print("  (libcamera: not in this build)\n");
    }
    int failures = 0;
    for (const hal::DriverEntry& d : registry.drivers()) {
        if (!d.enumerate) {
            continue;
        }
        Result<std::vector<hal::CameraDescription>> cams = d.enumerate();
        if (!cams) {
            fmt::print("{}: {}\n", d.name, cams.error().message);
            ++failures;
            continue;
        }
        if (cams->empty()) {
            fmt::print("{}: no cameras found\n", d.name);
            continue;
        }
        for (const hal::CameraDescription& c : *cams) {
            fmt::print("{}: {}  {}\n", d.name, c.id, c.name);
            for (const std::string& line : c.details) {
                if (all || line.rfind("node ", 0) == 0 || line.size() < 200) {
                    fmt::print("    {}\n", line);
                }
            }
        }
    }
    return failures == 0 ? 0 : 1;
}

}  // namespace

namespace {
void registerCameraPlay(CLI::App& app);  // camploc camera play, below
}  // namespace

void registerCameraCommands(CLI::App& app) {
    auto o = std::make_shared<RecordOptions>();
    CLI::App* record =
        app.add_subcommand("record", "record frames from a camera driver into a recording folder");
    record
        ->add_option("-o,--out", o->out,
                     "recording folder to create (must not exist or be empty, or see --force; "
                     "never the --input)")
        ->required();
    record->add_option("-c,--config", o->configFile,
                       "YAML file with a 'camera:' section (e.g. the daemon configuration)");
    record->add_option("-d,--driver", o->driver,
                       "camera driver: v4l2, libcamera, recording, pattern (default pattern)");
    record->add_option("--device", o->device, "v4l2 device: /dev/videoN or a /dev/v4l/by-id name");
    record->add_option("--camera", o->camera, "libcamera camera id or index");
    record->add_option("--input", o->input,
                       "recording driver: recording folder, image folder or video file");
    record->add_option("--mode", o->mode, "recording driver: lockstep (default) or realtime")
        ->check(CLI::IsMember({"lockstep", "realtime"}));
    record->add_option("--pixel-format", o->pixelFormat,
                       "v4l2 format: auto, yuyv, mjpeg, grey, rgb24, bgr24");
    record->add_option("--output-format", o->output, "frames as bgr8 (default) or gray8");
    record->add_option("--pattern", o->pattern, "pattern driver: bars, checker, noise");
    record->add_option("--width", o->widthPx, "requested width, pixels");
    record->add_option("--height", o->heightPx, "requested height, pixels");
    record->add_option("--rate", o->rateHz, "requested frame rate, Hz");
    record->add_option("-n,--frames", o->frames, "stop after this many frames");
    record->add_option("-t,--duration", o->durationS, "stop after this many seconds");
    record->add_option("--codec", o->codec, "frame images: png (lossless, default) or jpg")
        ->check(CLI::IsMember({"png", "jpg"}));
    record->add_option("--site", o->site, "site name the recording belongs to");
    record->add_flag("--force", o->force,
                     "replace the recording in the output folder: first remove what a recording "
                     "holds there (recording.yaml, index.tsv, frames/); any other file there is "
                     "refused");
    record->callback([o] { exitCode() = runRecord(*o); });

    auto all = std::make_shared<bool>(false);
    CLI::App* cameras = app.add_subcommand("cameras",
                                           "list camera drivers and the devices they can see, with "
                                           "formats, sizes and frame rates");
    cameras->add_flag("--all", *all, "print every format line in full");
    cameras->callback([all] { exitCode() = runCameras(*all); });
    registerCameraPlay(app);
}

}  // namespace camploc::tools

// ------------------------------------------------------ camploc camera play ---

namespace camploc::tools {

namespace {

struct PlayOptions {
    std::string recording;
    std::string device;
    bool loop = false;
    double durationS = 0.0;
    int buffers = 4;
    double preloadMb = 512.0;
};

/// One recording frame in the device's format, loaded when first needed
/// (or all up front when they fit in --preload-mb).
class PlayFrames {
public:
    PlayFrames(const hal::RecordingReader& reader, const hal::V4l2OutputWriter& writer)
        : reader_(reader), writer_(writer), cache_(reader.entries().size()) {}

    Result<std::span<const std::uint8_t>> get(std::size_t i) {
        if (cache_[i].empty()) {
            Result<Frame> f = reader_.loadFrame(i);
            if (!f) {
                return f.error();
            }
            cv::Mat bgr = f->image;
            if (bgr.channels() == 1) {
                cv::merge(std::vector<cv::Mat>{bgr, bgr, bgr}, bgr);
            }
            Result<std::vector<std::uint8_t>> bytes = writer_.toDeviceFormat(bgr);
            if (!bytes) {
                return fail(bytes.error().code,
                            fmt::format("{}: frame {}: {}", reader_.folder().string(),
                                        reader_.entries()[i].file, bytes.error().message));
            }
            if (!keep_) {
                for (auto& c : cache_) {
                    c.clear();
                }
            }
            cache_[i] = std::move(*bytes);
        }
        return std::span<const std::uint8_t>(cache_[i]);
    }
    void keepAll(bool keep) { keep_ = keep; }

private:
    const hal::RecordingReader& reader_;
    const hal::V4l2OutputWriter& writer_;
    std::vector<std::vector<std::uint8_t>> cache_;
    bool keep_ = false;
};

int runPlay(const PlayOptions& o) {
    Result<hal::RecordingReader> reader = hal::RecordingReader::open(o.recording);
    if (!reader) {
        fmt::print(stderr, "camploc camera play: {}\n", reader.error().message);
        return 1;
    }
    for (const std::string& w : reader->warnings()) {
        fmt::print(stderr, "camploc camera play: warning: {}\n", w);
    }
    const std::vector<hal::RecordingEntry>& entries = reader->entries();
    if (entries.empty()) {
        fmt::print(stderr, "camploc camera play: {}: the recording has no frames\n", o.recording);
        return 1;
    }
    const hal::RecordingHeader& h = reader->header();
    hal::V4l2OutputConfig oc;
    oc.device = o.device;
    oc.widthPx = h.widthPx;
    oc.heightPx = h.heightPx;
    oc.bufferCount = o.buffers;
    Result<hal::V4l2OutputWriter> opened = hal::V4l2OutputWriter::open(oc);
    if (!opened) {
        fmt::print(stderr, "camploc camera play: {}\n", opened.error().message);
        return 1;
    }
    hal::V4l2OutputWriter& writer = *opened;
    if (writer.widthPx() != h.widthPx || writer.heightPx() != h.heightPx) {
        fmt::print(stderr,
                   "camploc camera play: {} is {}x{} but {} only takes {}x{}; record or "
                   "simulate at that size\n",
                   o.recording, h.widthPx, h.heightPx, o.device, writer.widthPx(),
                   writer.heightPx());
        return 1;
    }
    // Pacing: frame i is due (capture_ns[i] - capture_ns[0]) after the start
    // of a pass; the last frame is shown for one nominal frame interval.
    const MonotonicNs firstNs = entries.front().captureNs;
    MonotonicNs intervalNs = h.frameRateHz > 0 ? secondsToNs(1.0 / h.frameRateHz) : 0;
    if (intervalNs <= 0) {
        intervalNs = entries.size() > 1 ? (entries.back().captureNs - firstNs) /
                                              static_cast<MonotonicNs>(entries.size() - 1)
                                        : kNsPerSecond / 10;
    }
    const MonotonicNs passNs = entries.back().captureNs - firstNs + intervalNs;
    PlayFrames frames(*reader, writer);
    const double totalMb =
        static_cast<double>(writer.sizeImage()) * static_cast<double>(entries.size()) / 1e6;
    if (totalMb <= o.preloadMb) {
        frames.keepAll(true);
        fmt::print(stderr, "camploc camera play: loading {} frames ({:.0f} MB)\n", entries.size(),
                   totalMb);
        for (std::size_t i = 0; i < entries.size(); ++i) {
            if (Result<std::span<const std::uint8_t>> f = frames.get(i); !f) {
                fmt::print(stderr, "camploc camera play: {}\n", f.error().message);
                return 1;
            }
        }
    }
    fmt::print(stderr, "camploc camera play: {} ({} frames, {:.1f} s{}) -> {} ({})\n", o.recording,
               entries.size(), nsToSeconds(passNs), o.loop ? ", looped" : "", o.device,
               writer.description());

    hal::SystemClock clock;
    StopSignals signals;
    const MonotonicNs startNs = clock.nowNs();
    // The start of the first pass on CLOCK_MONOTONIC (V4L2 capture timestamps'
    // clock), for `camploc replay report --played-from-ns`.
    fmt::print("playing from monotonic {} ns, a pass every {} ns\n", startNs, passNs);
    std::fflush(stdout);
    const MonotonicNs endNs = o.durationS > 0 ? startNs + secondsToNs(o.durationS) : INT64_MAX;
    MonotonicNs passStartNs = startNs;
    std::size_t shown = entries.size();  // none yet
    std::uint64_t framesShown = 0;
    std::uint64_t framesSkipped = 0;
    std::uint64_t passes = 1;
    MonotonicNs lastProgressNs = startNs;
    MonotonicNs lastQueuedNs = startNs;
    const bool tty = ::isatty(2) != 0;
    while (!signals.pending()) {
        const MonotonicNs now = clock.nowNs();
        if (now >= endNs) {
            break;
        }
        if (now - passStartNs >= passNs) {
            if (!o.loop) {
                break;
            }
            passStartNs += passNs;
            ++passes;
            shown = entries.size();
        }
        // The newest frame that is due: the device's frame clock paces the
        // writes, and every write shows the frame of this moment.
        const MonotonicNs t = firstNs + (now - passStartNs);
        const auto due = std::upper_bound(
            entries.begin(), entries.end(), t,
            [](MonotonicNs v, const hal::RecordingEntry& e) { return v < e.captureNs; });
        const std::size_t k =
            due == entries.begin() ? 0 : static_cast<std::size_t>(due - entries.begin()) - 1;
        if (k != shown) {
            const std::size_t expected = shown == entries.size() ? 0 : shown + 1;
            framesSkipped += k > expected ? k - expected : 0;
            ++framesShown;
            shown = k;
        }
        Result<std::span<const std::uint8_t>> bytes = frames.get(k);
        if (!bytes) {
            fmt::print(stderr, "\ncamploc camera play: {}\n", bytes.error().message);
            return 1;
        }
        if (Status s = writer.writeRaw(*bytes, 200); !s) {
            if (s.error().code != ErrorCode::kUnavailable) {
                fmt::print(stderr, "\ncamploc camera play: {}\n", s.error().message);
                return 1;
            }
            if (clock.nowNs() - lastQueuedNs > 5 * kNsPerSecond) {
                fmt::print(stderr, "\ncamploc camera play: {} took no frame for 5 s: {}\n",
                           o.device, s.error().message);
                return 1;
            }
            continue;
        }
        lastQueuedNs = clock.nowNs();
        if (lastQueuedNs - lastProgressNs >= kNsPerSecond) {
            lastProgressNs = lastQueuedNs;
            fmt::print(stderr, "{}playing: pass {}, frame {}/{}, {} buffers queued, {} late{}",
                       tty ? "\r" : "", passes, k + 1, entries.size(), writer.stats().buffersQueued,
                       framesSkipped, tty ? "   " : "\n");
        }
    }
    if (tty) {
        fmt::print(stderr, "\n");
    }
    const hal::V4l2OutputStats st = writer.stats();
    writer.stop();
    fmt::print(
        "played {} frames ({} passes, {} skipped as late) in {:.1f} s to {}: {} buffers queued, "
        "{} shown by the device\n",
        framesShown, passes, framesSkipped, nsToSeconds(clock.nowNs() - startNs), o.device,
        st.buffersQueued, st.buffersReleased);
    return 0;
}

void registerCameraPlay(CLI::App& app) {
    CLI::App* camera = sharedSubcommand(app, "camera", "camera tools");
    auto o = std::make_shared<PlayOptions>();
    CLI::App* play = camera->add_subcommand(
        "play",
        "feed a recording into a V4L2 video output node (e.g. vivid's), paced by its "
        "timestamps; the device's frame clock repeats each frame until the next is due");
    play->add_option("recording", o->recording, "camploc recording folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    play->add_option("-d,--device", o->device, "V4L2 output node, e.g. /dev/video1")->required();
    play->add_flag("--loop", o->loop, "start over at the end (until --duration or Ctrl-C)");
    play->add_option("-t,--duration", o->durationS, "stop after this many seconds")
        ->check(CLI::PositiveNumber);
    play->add_option("--buffers", o->buffers, "output buffers (2..16)")
        ->check(CLI::Range(2, 16))
        ->capture_default_str();
    play->add_option("--preload-mb", o->preloadMb,
                     "convert every frame up front when they fit in this many MB")
        ->capture_default_str();
    play->callback([o] { exitCode() = runPlay(*o); });
}

}  // namespace

}  // namespace camploc::tools
