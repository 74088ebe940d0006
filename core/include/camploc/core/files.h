// Small file helpers shared by every module that writes files.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <camploc/core/result.h>

namespace camploc {

/// Writes `content` to `path` so that a reader sees either the old file or the
/// complete new one, never a part: write to "<path>.tmp.<pid>", fsync, rename,
/// fsync the folder. The error names the file and the failing call.
Status writeFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Writes all of `data` to the open descriptor `fd`, through short writes
/// and EINTR. The error (kIo) names `what` (the file) and the errno.
Status writeAll(int fd, std::string_view data, const std::filesystem::path& what);

/// Reads a whole file. The error names the file.
Result<std::string> readFile(const std::filesystem::path& path);

}  // namespace camploc
