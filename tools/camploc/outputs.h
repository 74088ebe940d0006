// The tools' output rules: an output folder must be absent or empty (or the
// command given --force, which clears only what that command writes there),
// and no output may be one of the command's inputs. Paths are compared as
// the file system sees them (std::filesystem::equivalent for paths that
// exist, weakly_canonical otherwise), so "./a", "a/../a" and a symbolic link
// to a all name a.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace camploc::tools {

/// An input of a command and how the user named it, e.g. {"--site", path}.
struct InputPath {
    std::string option;
    std::filesystem::path path;
};

/// Throws std::invalid_argument naming both when `output` (given as
/// `option`) is one of `inputs` or lies inside an input that is a folder.
/// Empty input paths are ignored.
void refuseOutputThatIsAnInput(const std::string& option, const std::filesystem::path& output,
                               const std::vector<InputPath>& inputs);

/// Makes `folder` ready for a command that writes `ownEntries` (names
/// relative to it) there: an absent or empty folder is fine; a non-empty one
/// throws std::invalid_argument unless `force`, and with `force` each own
/// entry is removed (everything else in the folder is left). Throws, before
/// removing anything, when the folder is an input or an entry to be removed
/// holds one, and when `folder` exists but is not a folder.
void prepareOutputFolder(const std::string& option, const std::filesystem::path& folder, bool force,
                         const std::vector<std::string>& ownEntries,
                         const std::vector<InputPath>& inputs);

}  // namespace camploc::tools
