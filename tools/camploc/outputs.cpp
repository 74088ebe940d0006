#include "outputs.h"

#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include <camploc/core/files.h>

namespace camploc::tools {

void refuseOutputThatIsAnInput(const std::string& option, const std::filesystem::path& output,
                               const std::vector<InputPath>& inputs) {
    for (const InputPath& in : inputs) {
        if (in.path.empty()) {
            continue;
        }
        if (samePath(output, in.path)) {
            throw std::invalid_argument(fmt::format(
                "{} {}: is the input {} {}; refusing to overwrite an input (choose another path)",
                option, output.string(), in.option, in.path.string()));
        }
        std::error_code ec;
        if (std::filesystem::is_directory(in.path, ec) && isInside(output, in.path)) {
            throw std::invalid_argument(fmt::format(
                "{} {}: is inside the input {} {}; refusing to write into an input (choose "
                "another path)",
                option, output.string(), in.option, in.path.string()));
        }
    }
}

void prepareOutputFolder(const std::string& option, const std::filesystem::path& folder, bool force,
                         const std::vector<std::string>& ownEntries,
                         const std::vector<InputPath>& inputs) {
    refuseOutputThatIsAnInput(option, folder, inputs);
    std::error_code ec;
    if (!std::filesystem::exists(folder, ec)) {
        return;
    }
    if (!std::filesystem::is_directory(folder, ec)) {
        throw std::invalid_argument(
            fmt::format("{} {}: exists and is not a folder", option, folder.string()));
    }
    if (std::filesystem::is_empty(folder, ec)) {
        return;
    }
    if (!force) {
        throw std::invalid_argument(fmt::format(
            "{} {}: the folder exists and is not empty; refusing to mix new output with old "
            "files (choose an empty folder, or give --force to replace what this command "
            "writes there: {})",
            option, folder.string(), fmt::join(ownEntries, ", ")));
    }
    for (const std::string& entry : ownEntries) {
        const std::filesystem::path target = folder / entry;
        for (const InputPath& in : inputs) {
            if (!in.path.empty() && std::filesystem::exists(target, ec) &&
                isInside(in.path, target)) {
                throw std::invalid_argument(fmt::format(
                    "{} {}: --force would remove {}, which holds the input {} {}; refusing", option,
                    folder.string(), target.string(), in.option, in.path.string()));
            }
        }
    }
    for (const std::string& entry : ownEntries) {
        const std::filesystem::path target = folder / entry;
        std::filesystem::remove_all(target, ec);
        if (ec) {
            throw std::runtime_error(
                fmt::format("{}: cannot remove: {}", target.string(), ec.message()));
        }
    }
}

}  // namespace camploc::tools
