// The recording format: a folder of frames plus a crash-safe index.
//
//   <folder>/recording.yaml   header, written once (atomically) at creation
//   <folder>/index.tsv        "# camploc-recording-index 1", then one line per frame
//   <folder>/frames/NNNNNNNN.png (or .jpg)
//
// An index line has nine tab-separated fields:
//   sequence  capture_ns  file  x_m  y_m  yaw_deg  place_id  conditions  crc
// x_m .. conditions are the ground truth and are all empty when there is none
// (yaw CCW from east, degrees). crc is the CRC-32 (zlib) of everything before
// it on the line, including the tab, as 8 lower-case hex digits.
//
// Crash safety: a frame's image is complete on disk (temporary file + rename)
// before its index line is written with a single write(2). After a power
// loss the index can end in a partial line; the reader checks every line's
// CRC and stops at the first line that is incomplete or fails it, keeping the
// frames before it and reporting a warning. See docs/formats.md.
//
// The timeline: the reader skips, with a warning naming the index line, every
// frame whose sequence number is not after the last frame kept, whose
// capture time is not after it, or whose capture time is more than
// maxCaptureStepNs(header) after it, so one bad line cannot move the replay's
// clock. The replay driver refuses a frame whose image size is not the
// header's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <camploc/core/camera_intrinsics.h>
#include <camploc/core/files.h>
#include <camploc/core/frame.h>
#include <camploc/core/result.h>

namespace camploc::hal {

/// The intrinsics of the camera that made the recording (core's type).
using camploc::CameraIntrinsics;

struct RecordingHeader {
    int version = 1;
    std::string source;  ///< e.g. "sim:sample-camp", "v4l2:/dev/video0"
    int widthPx = 0;
    int heightPx = 0;
    std::string pixelFormat = "bgr8";  ///< "bgr8" or "gray8"
    double frameRateHz = 0.0;          ///< nominal; 0 when unknown
    std::optional<CameraIntrinsics> intrinsics;
    std::string site;                ///< site name the ground truth refers to, or empty
    std::string imageCodec = "png";  ///< "png" (lossless) or "jpg"
};

struct RecordingEntry {
    std::uint64_t sequence = 0;
    MonotonicNs captureNs = 0;
    std::string file;  ///< relative to the recording folder
    std::optional<GroundTruth> truth;
    std::size_t indexLine = 0;  ///< line of index.tsv it was read from (0: not read)
};

/// The largest forward step of capture_ns between two consecutive frames of a
/// recording: 100 frame periods of the header's rate, at least 10 s (10 s
/// when the rate is unknown). A frame further ahead is skipped on reading.
MonotonicNs maxCaptureStepNs(const RecordingHeader& header);

/// Formats one index line (without the newline), CRC included.
std::string formatIndexLine(const RecordingEntry& entry);
/// Parses one index line (without the newline). Errors say which field is bad.
Result<RecordingEntry> parseIndexLine(const std::string& line);

/// Appends frames to a new recording. Move-only; the destructor closes the index.
class RecordingWriter {
public:
    /// Creates the folder (which must not exist or be empty) and the header.
    static Result<RecordingWriter> create(const std::filesystem::path& folder,
                                          const RecordingHeader& header);
    RecordingWriter(RecordingWriter&& other) noexcept;
    RecordingWriter& operator=(RecordingWriter&& other) noexcept;
    RecordingWriter(const RecordingWriter&) = delete;
    RecordingWriter& operator=(const RecordingWriter&) = delete;
    ~RecordingWriter();

    /// Writes the frame's image, then its index line. `syncEvery` frames the
    /// index is fdatasync'ed (and always on close()). Index lines are whole:
    /// each is one write, and a write cut short (a full disk) is cut back to
    /// the last whole line (LineAppender), so the index never holds a torn
    /// line; the error (kIo) names index.tsv and the errno, and the frame is
    /// not counted.
    Status append(const Frame& frame);
    /// Flushes and closes; further appends fail.
    Status close();
    std::uint64_t framesWritten() const { return frames_; }
    const std::filesystem::path& folder() const { return folder_; }

    int syncEvery = 30;
    /// false: each image is written in place without its own fsync (and the
    /// folder's), and close() syncs the recording's file system once
    /// (syncfs). For offline writers that can redo a half-written recording
    /// from their inputs (camploc import); a camera capture keeps true.
    bool syncEachFrame = true;

private:
    RecordingWriter(std::filesystem::path folder, RecordingHeader header, LineAppender index);

    std::filesystem::path folder_;
    RecordingHeader header_;
    std::optional<LineAppender> index_;  ///< empty once closed
    std::uint64_t frames_ = 0;
};

/// A recording opened for reading: header and the trusted index entries.
class RecordingReader {
public:
    /// Reads the header and the index. A truncated or corrupt index line ends
    /// the trusted entries there, with a warning; a frame whose sequence or
    /// capture time breaks the timeline is skipped, with a warning naming it;
    /// a missing or corrupt header is an error.
    static Result<RecordingReader> open(const std::filesystem::path& folder);

    const RecordingHeader& header() const { return header_; }
    const std::vector<RecordingEntry>& entries() const { return entries_; }
    /// Problems found while reading that did not stop it, e.g.
    /// "index.tsv:120: CRC mismatch; stopping at the last complete frame (119 frames)".
    const std::vector<std::string>& warnings() const { return warnings_; }
    const std::filesystem::path& folder() const { return folder_; }

    /// Loads entry i's image as a Frame (image, time, sequence, truth). A
    /// missing or undecodable image is an error naming the file (kNotFound,
    /// kCorrupt); an image of another size than the header's is a kCorrupt
    /// error naming the file, the index line and both sizes.
    Result<Frame> loadFrame(std::size_t i) const;

private:
    std::filesystem::path folder_;
    RecordingHeader header_;
    std::vector<RecordingEntry> entries_;
    std::vector<std::string> warnings_;
};

std::string formatRecordingHeader(const RecordingHeader& header);
Result<RecordingHeader> parseRecordingHeader(const std::string& yamlText, const std::string& name);

}  // namespace camploc::hal
