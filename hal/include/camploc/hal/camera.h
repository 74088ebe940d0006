// The camera layer: one frame-source interface, drivers registered by name.
//
// Every camera the daemon can use is a FrameSource. The driver is chosen by
// configuration (CameraConfig::driver) through a FrameSourceRegistry, never by
// #ifdef in callers: the libcamera driver is simply absent from the registry
// of a build without libcamera, and asking for it is a clear error.
//
// Drivers (docs/camera.md):
//   v4l2       a Video4Linux2 device (mmap streaming, newest frame, reopen)
//   libcamera  a camera through libcamera's camera manager (when built)
//   recording  replay of a camploc recording, an image folder or a video file
//   pattern    a synthetic test pattern for bring-up
//
// Threading: a FrameSource is used from one thread (the daemon loop). The
// libcamera driver completes requests on libcamera's thread and synchronises
// internally; the v4l2 and libcamera drivers release a lost camera and reopen
// it on a thread of their own.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <camploc/core/frame.h>
#include <camploc/core/result.h>
#include <camploc/core/yaml.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/recording.h>

namespace camploc::hal {

// ---------------------------------------------------------------- config ---

/// Pixel layout a V4L2 device is asked to deliver; kAuto picks the first the
/// device offers in the order YUYV, MJPEG, BGR24, RGB24, GREY.
enum class V4l2PixelFormat { kAuto, kYuyv, kMjpeg, kGrey, kRgb24, kBgr24 };
std::string_view toString(V4l2PixelFormat format);

/// What the frames handed out contain: 8-bit BGR or 8-bit grey.
enum class OutputFormat { kBgr8, kGray8 };
std::string_view toString(OutputFormat format);  ///< "bgr8" / "gray8" as in recordings

/// Optional image controls; an absent value leaves the device's setting alone.
struct CameraControls {
    std::optional<double> exposureUs;     ///< manual exposure, microseconds
    std::optional<double> gain;           ///< analogue gain in device units
    std::optional<double> whiteBalanceK;  ///< manual white balance, kelvin
};

struct V4l2Config {
    /// Device node: "/dev/video0", a /dev/v4l/by-id or by-path link, or a bare
    /// by-id name ("usb-Foo_Camera-video-index0"), looked up in /dev/v4l/by-id.
    std::string device = "/dev/video0";
    V4l2PixelFormat pixelFormat = V4l2PixelFormat::kAuto;
    int bufferCount = 4;                 ///< mmap ring size, 2..16
    std::int64_t reopenInitialMs = 200;  ///< first reopen delay after a loss
    std::int64_t reopenMaxMs = 5000;     ///< backoff doubles up to this
};

enum class LibcameraRole { kViewfinder, kVideoRecording };

struct LibcameraConfig {
    /// Camera id as libcamera names it, or its index in the manager's list
    /// ("0" = the first camera).
    std::string camera = "0";
    LibcameraRole role = LibcameraRole::kViewfinder;
    int bufferCount = 4;
    std::int64_t reopenInitialMs = 200;  ///< first reopen delay after a disconnect
    std::int64_t reopenMaxMs = 5000;     ///< backoff doubles up to this
};

/// Replay pacing (docs/camera.md "Lock-step and real-time replay").
enum class ReplayMode {
    kLockStep,  ///< every frame in order, one per next(); the clock is moved to it
    kRealTime,  ///< paced by recorded timestamps; frames taken too late are dropped
};

struct RecordingSourceConfig {
    /// A camploc recording folder, a folder of images (sorted by name), or a
    /// video file OpenCV can read.
    std::filesystem::path path;
    ReplayMode mode = ReplayMode::kLockStep;
    /// Frame rate for image folders and for video files without a usable rate.
    double frameRateHz = 10.0;
    bool loop = false;  ///< start over at the end instead of ending
};

enum class PatternKind { kBars, kChecker, kNoise };

struct PatternConfig {
    PatternKind kind = PatternKind::kBars;
};

struct CameraConfig {
    std::string driver = "pattern";  ///< registry name: v4l2, libcamera, recording, pattern
    int widthPx = 640;               ///< requested size (the device may adjust it)
    int heightPx = 480;
    double frameRateHz = 15.0;  ///< requested rate
    OutputFormat output = OutputFormat::kBgr8;
    CameraControls controls;
    std::optional<CameraIntrinsics> intrinsics;  ///< written into recordings
    V4l2Config v4l2;
    LibcameraConfig libcamera;
    RecordingSourceConfig recording;
    PatternConfig pattern;
};

/// Reads a `camera:` map (see docs/camera.md for every key). Relative paths
/// are taken relative to `baseDir`. Throws ConfigError naming file, line and
/// key; finishes the map, so unknown keys are errors.
CameraConfig parseCameraConfig(YamlMap map, const std::filesystem::path& baseDir = {});

// ---------------------------------------------------------------- source ---

enum class SourceState {
    kStopped,    ///< not started, or stopped
    kStreaming,  ///< delivering frames
    kLost,       ///< the device went away; a reopen is scheduled
    kReopening,  ///< trying to open the device again
    kEnded,      ///< a replay reached its end (no more frames will come)
    kFailed,     ///< cannot stream and will not retry (bad configuration)
};
std::string_view toString(SourceState state);

struct FrameSourceStatus {
    SourceState state = SourceState::kStopped;
    std::uint64_t framesDelivered = 0;
    /// Frames the source produced but nobody received: sequence gaps, and
    /// frames a real-time replay skipped because the consumer was late.
    std::uint64_t framesDropped = 0;
    std::uint64_t reopenCount = 0;  ///< successful reopens after a loss
    MonotonicNs lastCaptureNs = 0;  ///< capture time of the last frame handed out
    std::string lastError;          ///< the latest problem, empty when none
};

/// What the stream delivers, known after start().
struct StreamInfo {
    std::string source;  ///< e.g. "v4l2:/dev/video0", "pattern:bars"
    int widthPx = 0;
    int heightPx = 0;
    OutputFormat output = OutputFormat::kBgr8;
    double frameRateHz = 0.0;           ///< nominal, 0 when unknown
    std::string deviceFormat;           ///< what the device sends, e.g. "YUYV 640x480"
    std::vector<std::string> controls;  ///< controls applied, with their read-back values
    std::optional<CameraIntrinsics> intrinsics;
};

class FrameSource {
public:
    virtual ~FrameSource() = default;

    /// Registry name of the driver ("v4l2", ...).
    virtual std::string_view driver() const = 0;
    /// Opens the device and starts streaming. A missing device or an
    /// unsupported format is an error naming the device.
    virtual Status start() = 0;
    /// The newest frame not yet handed out, waiting at most `timeoutNs` on the
    /// source's clock for one. Errors: kUnavailable (no new frame in time, or
    /// a replay has ended: status().state == kEnded), kDeviceLost (the camera
    /// went away; later calls try to reopen it with backoff), kCorrupt (a
    /// frame could not be decoded; the stream goes on).
    virtual Result<Frame> next(MonotonicNs timeoutNs) = 0;
    /// Stops streaming and releases the device. Idempotent.
    virtual void stop() = 0;
    virtual FrameSourceStatus status() const = 0;
    virtual StreamInfo streamInfo() const = 0;
};

/// Counts drops from sequence-number gaps between frames handed out.
class SequenceGapCounter {
public:
    /// Returns the number of frames missing before `sequence`.
    std::uint64_t observe(std::uint64_t sequence);
    void reset() { have_ = false; }

private:
    std::uint64_t last_ = 0;
    bool have_ = false;
};

// -------------------------------------------------------------- registry ---

/// A camera found on this machine, for listings (`camploc cameras`).
struct CameraDescription {
    std::string driver;
    std::string id;                    ///< what to put in the configuration
    std::string name;                  ///< human readable (card or model)
    std::vector<std::string> details;  ///< one line per format/size/rate or property
};

struct DriverEntry {
    std::string name;
    std::string summary;
    /// Makes a source; configuration errors are returned, not thrown.
    std::function<Result<std::unique_ptr<FrameSource>>(const CameraConfig&, Clock&)> create;
    /// Lists the cameras this driver can see; empty for drivers without devices.
    std::function<Result<std::vector<CameraDescription>>()> enumerate;
};

/// The drivers this build has, by name. An instance is built from the
/// built-in drivers and may be extended (tests register fakes); there is no
/// global registry.
class FrameSourceRegistry {
public:
    /// v4l2, libcamera (when built with it), recording and pattern.
    static FrameSourceRegistry withBuiltinDrivers();

    /// Adds a driver; a duplicate name is an error.
    Status add(DriverEntry entry);
    const DriverEntry* find(std::string_view name) const;
    std::vector<std::string> names() const;
    const std::vector<DriverEntry>& drivers() const { return drivers_; }

    /// Creates the configured driver's source. The clock is borrowed and must
    /// outlive the source. An unknown driver name is kNotFound listing the
    /// known ones.
    Result<std::unique_ptr<FrameSource>> create(const CameraConfig& config, Clock& clock) const;

private:
    std::vector<DriverEntry> drivers_;
};

/// True when this build includes the libcamera driver.
bool haveLibcamera();

}  // namespace camploc::hal
