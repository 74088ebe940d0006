// Small file helpers shared by every module that writes files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <sys/types.h>

#include <camploc/core/result.h>

namespace camploc {

/// Writes `content` to `path` so that a reader sees either the old file or the
/// complete new one, never a part: write to "<path>.tmp.<pid>", fsync, rename,
/// fsync the folder. The error names the file, the failing call and the errno
/// text (e.g. "No space left on device"). When `path` exists and is not a
/// regular file (a character device such as /dev/null or /dev/full, a FIFO),
/// it is opened and written in place: renaming over a device would replace it.
Status writeFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Writes all of `data` to the open descriptor `fd`, through short writes
/// and EINTR. The error (kIo) names `what` (the file) and the errno.
Status writeAll(int fd, std::string_view data, const std::filesystem::path& what);

/// Reads a whole file. The error names the file.
Result<std::string> readFile(const std::filesystem::path& path);

/// True when `a` and `b` are the same file or folder: the file system decides
/// when both exist, otherwise the paths as it would resolve them (symbolic
/// links, "..", "./", a trailing "/"), so a file not written yet compares too.
bool samePath(const std::filesystem::path& a, const std::filesystem::path& b);
/// True when `p` is `folder` or lies inside it (compared as samePath does).
bool isInside(const std::filesystem::path& p, const std::filesystem::path& folder);

/// An append-only file as LineAppender uses it: the seam that lets a test fail
/// the Nth write, write part of a line or refuse to open. Calls follow POSIX:
/// -1 with errno set on failure.
class AppendFile {
public:
    virtual ~AppendFile() = default;
    /// Opens (creates) the file for appending; the size it has now, or -1.
    virtual off_t open() = 0;
    /// One write(2) of `data`: the bytes written (maybe fewer), or -1.
    virtual ssize_t write(std::string_view data) = 0;
    /// ftruncate(2) to `size` bytes: 0, or -1.
    virtual int truncate(off_t size) = 0;
    /// fdatasync(2) of the file, or with `fileSystem` syncfs(2) of the file
    /// system holding it: 0, or -1. A file that keeps nothing on disk (a test
    /// double) has nothing to sync.
    virtual int sync(bool fileSystem) {
        (void)fileSystem;
        return 0;
    }
    virtual void close() = 0;
};

/// The real file: open(O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644).
std::unique_ptr<AppendFile> makeAppendFile(const std::filesystem::path& path);

/// What a LineAppender has seen since it was made. Counters only grow.
struct AppendStatus {
    bool failing = false;             ///< the last attempt failed; lines are dropped
    std::uint64_t failures = 0;       ///< failed attempts (open, write, repair)
    std::uint64_t linesLost = 0;      ///< lines not written (failed or dropped between retries)
    std::int64_t failingSinceNs = 0;  ///< when the current failure began (valid while failing)
    std::string lastError;            ///< path, call and errno text of the last failure
};

/// Appends whole lines to a log that must never hold a torn line, and keeps
/// going when the disk is full. Each line is written with one write(2). A
/// short write (the disk filled in the middle of the line) is cut off again
/// with ftruncate back to the end of the last whole line, so the partial line
/// is dropped rather than completed later; when even that fails, the cut is
/// retried before the next line is written. After a failure the file is
/// tried again at most once per `retryIntervalNs` (lines in between are
/// dropped and counted, without a system call) and reopened when it could
/// not be opened. The truncation assumes this appender is the file's only
/// writer. Not thread-safe.
class LineAppender {
public:
    LineAppender(std::filesystem::path path, std::unique_ptr<AppendFile> file,
                 std::int64_t retryIntervalNs);
    /// Opens the real file at `path` (makeAppendFile); the error names it.
    static Result<LineAppender> open(const std::filesystem::path& path,
                                     std::int64_t retryIntervalNs);

    /// Appends `line`, which must end in '\n', at time `nowNs` (any clock
    /// that only moves forward). kIo: the line was not written (failed now or
    /// dropped until the next retry); the message names the file and errno.
    Status append(std::string_view line, std::int64_t nowNs);
    /// Makes the lines written durable (AppendFile::sync); nothing to do
    /// before the file is open. kIo names the file, the call and the errno.
    Status sync(bool fileSystem = false);
    const AppendStatus& status() const { return status_; }
    const std::filesystem::path& path() const { return path_; }

private:
    Status failure(const char* call, int err, std::int64_t nowNs);

    std::filesystem::path path_;
    std::unique_ptr<AppendFile> file_;
    std::int64_t retryIntervalNs_;
    bool open_ = false;
    off_t wholeSize_ = 0;       ///< the file's size at the end of the last whole line
    bool needsRepair_ = false;  ///< a torn line is still to be cut off
    std::int64_t lastAttemptNs_ = 0;
    AppendStatus status_;
};

}  // namespace camploc
