// Helpers shared by the simulator tests.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include <camploc/sim/scene.h>

namespace camploc::sim::testing {

inline std::filesystem::path sourceDir() {
    return CAMPLOC_SOURCE_DIR;
}

inline const Scene& sampleCamp() {
    static const std::unique_ptr<Scene> scene =
        loadScene(sourceDir() / "config/sites/sample-camp.scene.yaml");
    return *scene;
}

/// A fresh, empty temporary folder, removed by the destructor.
class TempDir {
public:
    explicit TempDir(const std::string& name)
        : path_(std::filesystem::temp_directory_path() /
                ("camploc-sim-" + name + "-" + std::to_string(::getpid()))) {
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

}  // namespace camploc::sim::testing
