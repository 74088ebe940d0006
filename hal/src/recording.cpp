#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include <fcntl.h>
#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <camploc/core/binary_io.h>
#include <camploc/core/files.h>
#include <camploc/core/parse.h>
#include <camploc/core/yaml.h>
#include <camploc/hal/recording.h>

namespace camploc::hal {

namespace {

constexpr const char* kIndexMagic = "# camploc-recording-index 1";
constexpr const char* kHeaderFile = "recording.yaml";
constexpr const char* kIndexFile = "index.tsv";

std::vector<std::string> splitTabs(const std::string& line) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t tab = line.find('\t', start);
        out.push_back(line.substr(start, tab - start));
        if (tab == std::string::npos) {
            break;
        }
        start = tab + 1;
    }
    return out;
}

/// a + b for b >= 0, saturating at the largest time (for messages).
MonotonicNs addSaturating(MonotonicNs a, MonotonicNs b) {
    return a > std::numeric_limits<MonotonicNs>::max() - b ? std::numeric_limits<MonotonicNs>::max()
                                                           : a + b;
}

/// Why `e` cannot follow `prev` on a recording's timeline, or empty.
std::string timelineProblem(const RecordingEntry& prev, const RecordingEntry& e,
                            MonotonicNs maxStepNs) {
    const MonotonicNs latestNs = addSaturating(prev.captureNs, maxStepNs);
    if (e.sequence <= prev.sequence) {
        return fmt::format("sequence {} is not after the previous frame's {} (expected {} or more)",
                           e.sequence, prev.sequence, prev.sequence + 1);
    }
    if (e.captureNs <= prev.captureNs) {
        return fmt::format("capture_ns {} is not after the previous frame's {} (expected {} .. {})",
                           e.captureNs, prev.captureNs, addSaturating(prev.captureNs, 1), latestNs);
    }
    // Unsigned: the difference of two int64 times can exceed int64.
    const std::uint64_t stepNs =
        static_cast<std::uint64_t>(e.captureNs) - static_cast<std::uint64_t>(prev.captureNs);
    if (stepNs > static_cast<std::uint64_t>(maxStepNs)) {
        return fmt::format(
            "capture_ns {} is {:.3f} s after the previous frame's {} (expected {} .. {}, at most "
            "{:.3f} s later)",
            e.captureNs, static_cast<double>(stepNs) / 1e9, prev.captureNs, prev.captureNs + 1,
            latestNs, static_cast<double>(maxStepNs) / 1e9);
    }
    return {};
}

}  // namespace

MonotonicNs maxCaptureStepNs(const RecordingHeader& header) {
    constexpr MonotonicNs kFloorNs = 10 * kNsPerSecond;
    constexpr double kPeriods = 100.0;
    if (!(header.frameRateHz > 0.0)) {
        return kFloorNs;
    }
    return std::max(kFloorNs, static_cast<MonotonicNs>(kPeriods * 1e9 / header.frameRateHz));
}

std::string formatIndexLine(const RecordingEntry& e) {
    std::string line = fmt::format("{}\t{}\t{}\t", e.sequence, e.captureNs, e.file);
    if (e.truth) {
        line += fmt::format("{:.6f}\t{:.6f}\t{:.6f}\t{}\t{}\t", e.truth->pose.xEastM,
                            e.truth->pose.yNorthM, radToDeg(e.truth->pose.yawRad), e.truth->placeId,
                            e.truth->conditions);
    } else {
        line += "\t\t\t\t\t";
    }
    line += fmt::format("{:08x}", crc32Of(line));
    return line;
}

Result<RecordingEntry> parseIndexLine(const std::string& line) {
    const std::vector<std::string> f = splitTabs(line);
    if (f.size() != 9) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("expected 9 tab-separated fields, found {}", f.size()));
    }
    const std::size_t crcStart = line.size() - f[8].size();
    if (f[8].size() != 8 || fmt::format("{:08x}", crc32Of(line.substr(0, crcStart))) != f[8]) {
        return fail(ErrorCode::kCorrupt, "CRC mismatch");
    }
    RecordingEntry e;
    const std::optional<std::int64_t> seq = parseInt64(f[0]);
    const std::optional<std::int64_t> ns = parseInt64(f[1]);
    if (!seq || *seq < 0) {
        return fail(ErrorCode::kCorrupt, fmt::format("sequence: bad number '{}'", f[0]));
    }
    if (!ns) {
        return fail(ErrorCode::kCorrupt, fmt::format("capture_ns: bad number '{}'", f[1]));
    }
    if (f[2].empty() || f[2].find("..") != std::string::npos || f[2].front() == '/') {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("file: '{}' is not a path inside the recording", f[2]));
    }
    e.sequence = static_cast<std::uint64_t>(*seq);
    e.captureNs = *ns;
    e.file = f[2];
    const bool anyTruth = !(f[3].empty() && f[4].empty() && f[5].empty() && f[6].empty());
    if (anyTruth) {
        const std::optional<double> x = parseFiniteDouble(f[3]);
        const std::optional<double> y = parseFiniteDouble(f[4]);
        const std::optional<double> yawDeg = parseFiniteDouble(f[5]);
        if (!x || !y || !yawDeg) {
            return fail(ErrorCode::kCorrupt, "x_m, y_m, yaw_deg: expected three numbers");
        }
        const std::optional<std::int64_t> place = parseInt64(f[6]);
        if (!place || *place < -1 || *place > 250) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("place_id: expected -1..250, found '{}'", f[6]));
        }
        GroundTruth t;
        t.pose.xEastM = *x;
        t.pose.yNorthM = *y;
        t.pose.yawRad = wrapAngleRad(degToRad(*yawDeg));
        t.placeId = static_cast<int>(*place);
        t.conditions = f[7];
        e.truth = t;
    }
    return e;
}

std::string formatRecordingHeader(const RecordingHeader& h) {
    YAML::Emitter out;
    out.SetDoublePrecision(12);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "camploc-recording";
    out << YAML::Key << "version" << YAML::Value << h.version;
    out << YAML::Key << "source" << YAML::Value << h.source;
    out << YAML::Key << "width_px" << YAML::Value << h.widthPx;
    out << YAML::Key << "height_px" << YAML::Value << h.heightPx;
    out << YAML::Key << "pixel_format" << YAML::Value << h.pixelFormat;
    out << YAML::Key << "frame_rate_hz" << YAML::Value << h.frameRateHz;
    out << YAML::Key << "image_codec" << YAML::Value << h.imageCodec;
    if (!h.site.empty()) {
        out << YAML::Key << "site" << YAML::Value << h.site;
    }
    if (h.intrinsics) {
        out << YAML::Key << "intrinsics" << YAML::Value << YAML::Flow << YAML::BeginMap;
        out << YAML::Key << "fx_px" << YAML::Value << h.intrinsics->fxPx;
        out << YAML::Key << "fy_px" << YAML::Value << h.intrinsics->fyPx;
        out << YAML::Key << "cx_px" << YAML::Value << h.intrinsics->cxPx;
        out << YAML::Key << "cy_px" << YAML::Value << h.intrinsics->cyPx;
        out << YAML::EndMap;
    }
    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

Result<RecordingHeader> parseRecordingHeader(const std::string& text, const std::string& name) {
    try {
        YamlMap m = loadYamlString(text, name);
        RecordingHeader h;
        if (m.required("format").asString() != "camploc-recording") {
            m.required("format").fail("'camploc-recording'");
        }
        h.version = static_cast<int>(m.required("version").asInt(1, 1));
        h.source = m.required("source").asString();
        h.widthPx = static_cast<int>(m.required("width_px").asInt(1, 16384));
        h.heightPx = static_cast<int>(m.required("height_px").asInt(1, 16384));
        h.pixelFormat =
            m.required("pixel_format").asEnum<std::string>({{"bgr8", "bgr8"}, {"gray8", "gray8"}});
        h.frameRateHz = m.required("frame_rate_hz").asDouble(0.0, 1000.0);
        h.imageCodec =
            m.required("image_codec").asEnum<std::string>({{"png", "png"}, {"jpg", "jpg"}});
        if (auto s = m.optional("site")) {
            h.site = s->asString();
        }
        if (auto i = m.optional("intrinsics")) {
            YamlMap im = i->asMap();
            h.intrinsics = parseCameraIntrinsics(im);
            im.finish();
        }
        m.finish();
        return h;
    } catch (const ConfigError& e) {
        return fail(ErrorCode::kCorrupt, e.what());
    }
}

RecordingWriter::RecordingWriter(std::filesystem::path folder, RecordingHeader header,
                                 LineAppender index)
    : folder_(std::move(folder)), header_(std::move(header)), index_(std::move(index)) {}

RecordingWriter::RecordingWriter(RecordingWriter&& o) noexcept
    : syncEvery(o.syncEvery),
      syncEachFrame(o.syncEachFrame),
      folder_(std::move(o.folder_)),
      header_(std::move(o.header_)),
      index_(std::exchange(o.index_, std::nullopt)),
      frames_(o.frames_) {}

RecordingWriter& RecordingWriter::operator=(RecordingWriter&& o) noexcept {
    if (this != &o) {
        (void)close();
        syncEvery = o.syncEvery;
        syncEachFrame = o.syncEachFrame;
        folder_ = std::move(o.folder_);
        header_ = std::move(o.header_);
        index_ = std::exchange(o.index_, std::nullopt);
        frames_ = o.frames_;
    }
    return *this;
}

RecordingWriter::~RecordingWriter() {
    (void)close();
}

Result<RecordingWriter> RecordingWriter::create(const std::filesystem::path& folder,
                                                const RecordingHeader& header) {
    std::error_code ec;
    if (std::filesystem::exists(folder, ec) && !std::filesystem::is_empty(folder, ec)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: exists and is not empty; refusing to overwrite a recording",
                                folder.string()));
    }
    std::filesystem::create_directories(folder / "frames", ec);
    if (ec) {
        return fail(ErrorCode::kIo,
                    fmt::format("{}: cannot create: {}", folder.string(), ec.message()));
    }
    if (Status s = writeFileAtomically(folder / kHeaderFile, formatRecordingHeader(header)); !s) {
        return s.error();
    }
    // Created here with O_EXCL, so that a writer never appends to an index
    // another writer made meanwhile; the appender then opens it for appending.
    const std::filesystem::path index = folder / kIndexFile;
    const int fd = ::open(index.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        return fail(ErrorCode::kIo,
                    fmt::format("{}: cannot create: {}", index.string(), std::strerror(errno)));
    }
    ::close(fd);
    // No retry interval: a recording stops at its first failed line.
    Result<LineAppender> appender = LineAppender::open(index, 0);
    if (!appender) {
        return appender.error();
    }
    if (Status s = appender->append(std::string(kIndexMagic) + "\n", 0); !s) {
        return s.error();
    }
    return RecordingWriter(folder, header, std::move(appender).value());
}

Status RecordingWriter::append(const Frame& frame) {
    if (!index_) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: recording is closed", folder_.string()));
    }
    if (frame.image.empty()) {
        return fail(ErrorCode::kInvalidArgument, "cannot record an empty image");
    }
    RecordingEntry e;
    e.sequence = frame.sequence;
    e.captureNs = frame.captureNs;
    e.file = fmt::format("frames/{:08d}.{}", frames_, header_.imageCodec);
    e.truth = frame.truth;
    if (e.truth && e.truth->conditions.find_first_of("\t\n\r") != std::string::npos) {
        return fail(ErrorCode::kInvalidArgument, "conditions must not contain tabs or newlines");
    }
    std::vector<uchar> encoded;
    if (!cv::imencode("." + header_.imageCodec, frame.image, encoded)) {
        return fail(ErrorCode::kIo, fmt::format("cannot encode frame {} as {}", frame.sequence,
                                                header_.imageCodec));
    }
    const std::string_view bytes(reinterpret_cast<const char*>(encoded.data()), encoded.size());
    if (syncEachFrame) {
        if (Status s = writeFileAtomically(folder_ / e.file, bytes); !s) {
            return s;
        }
    } else {
        const std::filesystem::path path = folder_ / e.file;
        const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (fd < 0) {
            return fail(ErrorCode::kIo,
                        fmt::format("{}: open: {}", path.string(), std::strerror(errno)));
        }
        Status s = writeAll(fd, bytes, path);
        if (::close(fd) != 0 && s) {
            s = fail(ErrorCode::kIo,
                     fmt::format("{}: close: {}", path.string(), std::strerror(errno)));
        }
        if (!s) {
            return s;
        }
    }
    if (Status s = index_->append(formatIndexLine(e) + "\n", 0); !s) {
        return s;
    }
    ++frames_;
    if (syncEvery > 0 && frames_ % static_cast<std::uint64_t>(syncEvery) == 0) {
        (void)index_->sync();
    }
    return {};
}

Status RecordingWriter::close() {
    if (!index_) {
        return {};
    }
    // Without per-frame syncs the images are made durable here, together.
    const Status s = index_->sync(!syncEachFrame);
    index_.reset();
    if (!s) {
        return fail(ErrorCode::kIo, fmt::format("closing the index failed: {}", s.error().message));
    }
    return {};
}

Result<RecordingReader> RecordingReader::open(const std::filesystem::path& folder) {
    RecordingReader r;
    r.folder_ = folder;
    Result<std::string> headerText = readFile(folder / kHeaderFile);
    if (!headerText) {
        return fail(ErrorCode::kNotFound, fmt::format("{} is not a recording: {}", folder.string(),
                                                      headerText.error().message));
    }
    Result<RecordingHeader> header =
        parseRecordingHeader(*headerText, (folder / kHeaderFile).string());
    if (!header) {
        return header.error();
    }
    r.header_ = *header;
    const std::filesystem::path indexPath = folder / kIndexFile;
    Result<std::string> index = readFile(indexPath);
    if (!index) {
        return index.error();
    }
    const std::string& text = *index;
    std::vector<RecordingEntry> parsed;
    std::size_t pos = 0;
    int lineNo = 0;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        ++lineNo;
        if (nl == std::string::npos) {
            r.warnings_.push_back(fmt::format(
                "{}:{}: incomplete last line (the recording was cut off); stopping at the last "
                "complete frame ({} frames)",
                indexPath.string(), lineNo, parsed.size()));
            break;
        }
        const std::string line = text.substr(pos, nl - pos);
        pos = nl + 1;
        if (lineNo == 1) {
            if (line != kIndexMagic) {
                return fail(ErrorCode::kCorrupt,
                            fmt::format("{}:1: expected '{}', found '{}'", indexPath.string(),
                                        kIndexMagic, line.substr(0, 80)));
            }
            continue;
        }
        Result<RecordingEntry> e = parseIndexLine(line);
        if (!e) {
            r.warnings_.push_back(
                fmt::format("{}:{}: {}; stopping at the last complete frame ({} frames)",
                            indexPath.string(), lineNo, e.error().message, parsed.size()));
            break;
        }
        e->indexLine = static_cast<std::size_t>(lineNo);
        parsed.push_back(std::move(*e));
    }
    if (lineNo == 0) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: empty index, expected '{}'", indexPath.string(), kIndexMagic));
    }
    // The timeline: each frame must follow the last one kept, so a single bad
    // line is skipped instead of moving every later frame's time. The first
    // frame is judged by the two after it: when it does not fit the second
    // but the second fits the third, the first is the odd one out. A frame
    // too far ahead that the next two frames follow within the bound is a
    // gap in the recording (the camera was lost for a while), kept with a
    // warning: one frame alone cannot move the clock, three in a row can.
    const MonotonicNs maxStepNs = maxCaptureStepNs(r.header_);
    std::size_t skipped = 0;
    const auto skip = [&](const RecordingEntry& e, const std::string& why) {
        r.warnings_.push_back(fmt::format("{}:{}: {} (sequence {}): {}; frame skipped",
                                          indexPath.string(), e.indexLine, e.file, e.sequence,
                                          why));
        ++skipped;
    };
    std::size_t first = 0;
    if (parsed.size() >= 3) {
        const std::string why = timelineProblem(parsed[0], parsed[1], maxStepNs);
        if (!why.empty() && timelineProblem(parsed[1], parsed[2], maxStepNs).empty()) {
            skip(parsed[0], "does not fit the frames after it: the next " + why);
            first = 1;
        }
    }
    const auto followedOn = [&](std::size_t i) {
        return i + 2 < parsed.size() &&
               timelineProblem(parsed[i], parsed[i + 1], maxStepNs).empty() &&
               timelineProblem(parsed[i + 1], parsed[i + 2], maxStepNs).empty();
    };
    for (std::size_t i = first; i < parsed.size(); ++i) {
        if (!r.entries_.empty()) {
            const RecordingEntry& prev = r.entries_.back();
            if (const std::string why = timelineProblem(prev, parsed[i], maxStepNs); !why.empty()) {
                const bool onlyAhead =
                    parsed[i].sequence > prev.sequence && parsed[i].captureNs > prev.captureNs;
                if (!onlyAhead || !followedOn(i)) {
                    skip(parsed[i], why);
                    continue;
                }
                r.warnings_.push_back(fmt::format(
                    "{}:{}: {} (sequence {}): {}; the frames after it follow on, so it is kept as "
                    "a gap in the recording",
                    indexPath.string(), parsed[i].indexLine, parsed[i].file, parsed[i].sequence,
                    why));
            }
        }
        r.entries_.push_back(std::move(parsed[i]));
    }
    if (skipped > 0) {
        r.warnings_.push_back(fmt::format(
            "{}: {} of {} frames skipped for their sequence or capture time (each named above)",
            indexPath.string(), skipped, parsed.size()));
    }
    return r;
}

Result<Frame> RecordingReader::loadFrame(std::size_t i) const {
    if (i >= entries_.size()) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: frame {} requested, recording has {}", folder_.string(), i,
                                entries_.size()));
    }
    const RecordingEntry& e = entries_[i];
    const std::filesystem::path path = folder_ / e.file;
    const int flags = header_.pixelFormat == "gray8" ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
    Frame f;
    f.image = cv::imread(path.string(), flags);
    if (f.image.empty()) {
        std::error_code ec;
        return fail(std::filesystem::exists(path, ec) ? ErrorCode::kCorrupt : ErrorCode::kNotFound,
                    fmt::format("{}: {}", path.string(),
                                std::filesystem::exists(path, ec) ? "cannot decode the image"
                                                                  : "image file is missing"));
    }
    if (f.image.cols != header_.widthPx || f.image.rows != header_.heightPx) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{} (index.tsv:{}, sequence {}): image is {}x{}, the header says "
                                "{}x{}; frame refused",
                                path.string(), e.indexLine, e.sequence, f.image.cols, f.image.rows,
                                header_.widthPx, header_.heightPx));
    }
    f.captureNs = e.captureNs;
    f.sequence = e.sequence;
    f.source = "recording:" + folder_.string();
    f.truth = e.truth;
    return f;
}

}  // namespace camploc::hal
