#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <fmt/format.h>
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

Status writeFileAtomically(const std::filesystem::path& path, std::string_view content) {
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

}  // namespace camploc
