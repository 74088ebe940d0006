#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <camploc/core/files.h>

namespace camploc {

namespace {

Error ioError(const std::filesystem::path& path, std::string_view what) {
    return fail(ErrorCode::kIo,
                fmt::format("{}: {} failed: {}", path.string(), what, std::strerror(errno)));
}

}  // namespace

Status writeAll(int fd, std::string_view data, const std::filesystem::path& what) {
    std::size_t done = 0;
    while (done < data.size()) {
        const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) {
            return ioError(what, "write");
        }
        done += static_cast<std::size_t>(n);
    }
    return {};
}

namespace {

// A device or FIFO is written where it is (see the header).
Status writeInPlace(const std::filesystem::path& path, std::string_view content) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) {
        return ioError(path, "open");
    }
    Status s = writeAll(fd, content, path);
    if (::close(fd) != 0 && s) {
        return ioError(path, "close");
    }
    return s;
}

}  // namespace

Status writeFileAtomically(const std::filesystem::path& path, std::string_view content) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
        return writeInPlace(path, content);
    }
    const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        return ioError(tmp, "open");
    }
    if (Status s = writeAll(fd, content, tmp); !s) {
        ::close(fd);
        ::unlink(tmp.c_str());
        return s;
    }
    if (::fsync(fd) != 0) {
        Error e = ioError(tmp, "fsync");
        ::close(fd);
        ::unlink(tmp.c_str());
        return e;
    }
    ::close(fd);
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        Error e = ioError(path, "rename");
        ::unlink(tmp.c_str());
        return e;
    }
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
    return {};
}

namespace {

class PosixAppendFile final : public AppendFile {
public:
    explicit PosixAppendFile(std::filesystem::path path) : path_(std::move(path)) {}
    ~PosixAppendFile() override { close(); }
    off_t open() override {
        close();
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
        if (fd_ < 0) {
            return -1;
        }
        struct stat st {};
        if (::fstat(fd_, &st) != 0) {
            const int err = errno;
            close();
            errno = err;
            return -1;
        }
        return S_ISREG(st.st_mode) ? st.st_size : 0;
    }
    ssize_t write(std::string_view data) override {
        ssize_t n = -1;
        do {
            n = ::write(fd_, data.data(), data.size());
        } while (n < 0 && errno == EINTR);
        return n;
    }
    int truncate(off_t size) override { return ::ftruncate(fd_, size); }
    int sync(bool fileSystem) override { return fileSystem ? ::syncfs(fd_) : ::fdatasync(fd_); }
    void close() override {
        if (fd_ >= 0) {
            ::close(fd_);
            fd_ = -1;
        }
    }

private:
    std::filesystem::path path_;
    int fd_ = -1;
};

}  // namespace

std::unique_ptr<AppendFile> makeAppendFile(const std::filesystem::path& path) {
    return std::make_unique<PosixAppendFile>(path);
}

LineAppender::LineAppender(std::filesystem::path path, std::unique_ptr<AppendFile> file,
                           std::int64_t retryIntervalNs)
    : path_(std::move(path)), file_(std::move(file)), retryIntervalNs_(retryIntervalNs) {}

Result<LineAppender> LineAppender::open(const std::filesystem::path& path,
                                        std::int64_t retryIntervalNs) {
    LineAppender a(path, makeAppendFile(path), retryIntervalNs);
    const off_t size = a.file_->open();
    if (size < 0) {
        return ioError(path, "open");
    }
    a.open_ = true;
    a.wholeSize_ = size;
    return a;
}

Status LineAppender::failure(const char* call, int err, std::int64_t nowNs) {
    if (!status_.failing) {
        status_.failing = true;
        status_.failingSinceNs = nowNs;
    }
    ++status_.failures;
    ++status_.linesLost;
    status_.lastError = fmt::format("{}: {} failed: {}", path_.string(), call, std::strerror(err));
    return fail(ErrorCode::kIo, status_.lastError);
}

Status LineAppender::append(std::string_view line, std::int64_t nowNs) {
    if (status_.failing && nowNs - lastAttemptNs_ < retryIntervalNs_) {
        ++status_.linesLost;
        return fail(ErrorCode::kIo, status_.lastError + " (line dropped; retrying)");
    }
    lastAttemptNs_ = nowNs;
    if (!open_) {
        const off_t size = file_->open();
        if (size < 0) {
            return failure("open", errno, nowNs);
        }
        open_ = true;
        wholeSize_ = size;
    }
    if (needsRepair_) {
        if (file_->truncate(wholeSize_) != 0) {
            return failure("ftruncate", errno, nowNs);
        }
        needsRepair_ = false;
    }
    const ssize_t n = file_->write(line);
    if (n == static_cast<ssize_t>(line.size())) {
        wholeSize_ += n;
        status_.failing = false;
        return {};
    }
    const int err = n < 0 ? errno : ENOSPC;  // a short write: the disk filled up mid-line
    if (n > 0) {
        // Cut the partial line off again, now or before the next line.
        needsRepair_ = file_->truncate(wholeSize_) != 0;
    }
    return failure("write", err, nowNs);
}

Status LineAppender::sync(bool fileSystem) {
    if (!open_) {
        return {};
    }
    if (file_->sync(fileSystem) != 0) {
        return ioError(path_, fileSystem ? "syncfs" : "fdatasync");
    }
    return {};
}

Result<std::string> readFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return ioError(path, "open");
    }
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) {
        return ioError(path, "read");
    }
    return s.str();
}

namespace {

std::filesystem::path resolvedPath(const std::filesystem::path& p) {
    std::error_code ec;
    std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
    if (ec) {
        c = std::filesystem::absolute(p, ec).lexically_normal();
    }
    // "dir/" and "dir" are the same folder.
    if (!c.has_filename() && c.has_parent_path() && c != c.root_path()) {
        c = c.parent_path();
    }
    return c;
}

}  // namespace

bool samePath(const std::filesystem::path& a, const std::filesystem::path& b) {
    std::error_code ec;
    if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) {
        const bool same = std::filesystem::equivalent(a, b, ec);
        if (!ec) {
            return same;
        }
    }
    return resolvedPath(a) == resolvedPath(b);
}

bool isInside(const std::filesystem::path& p, const std::filesystem::path& folder) {
    const std::filesystem::path child = resolvedPath(p);
    const std::filesystem::path parent = resolvedPath(folder);
    auto c = child.begin();
    for (auto f = parent.begin(); f != parent.end(); ++f, ++c) {
        if (c == child.end() || *c != *f) {
            return false;
        }
    }
    return true;
}

}  // namespace camploc
