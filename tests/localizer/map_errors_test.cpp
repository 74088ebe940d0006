// Map read errors name what is bad: each section of a real (synthetic) map
// is damaged in turn, by byte flips with every checksum recomputed and by
// truncation, and every refusal must name the file and that section. A
// directory given as the map and a map of another format version say so.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>
#include <unistd.h>

#include <camploc/core/binary_io.h>
#include <camploc/core/files.h>
#include <camploc/geometric/geo_map.h>
#include <camploc/localizer/site_map.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/topo_map.h>

#include "synthetic_map.h"

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr const char* kName = "damaged.map";

/// The synthetic map's sections, as the map builder writes them.
std::vector<std::pair<std::string, std::string>> syntheticSections() {
    cv::setNumThreads(1);
    const testing::SyntheticCamp camp;
    const std::shared_ptr<const SiteMap> map = testing::buildSyntheticMap(camp);
    MapFileWriter w;
    EXPECT_TRUE(addTopoSections(w, *map->site, *map->topo).ok());
    std::vector<const GeometricModel*> geo;
    for (const auto& g : map->geometric) {
        geo.push_back(g.get());
    }
    EXPECT_TRUE(addGeometricSections(w, *map->site, geo).ok());
    Result<MapFileReader> r = MapFileReader::parse(w.serialise(), kName);
    EXPECT_TRUE(r.ok()) << r.error().message;
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string& n : r->sectionNames()) {
        out.emplace_back(n, std::string(*r->section(n)));
    }
    return out;
}

const std::vector<std::pair<std::string, std::string>>& sections() {
    static const std::vector<std::pair<std::string, std::string>> s = syntheticSections();
    return s;
}

/// The map file with section `name`'s payload replaced (checksums right).
std::string fileWith(const std::string& name, const std::string& payload) {
    MapFileWriter w;
    for (const auto& [n, bytes] : sections()) {
        EXPECT_TRUE(w.addSection(n, n == name ? payload : bytes).ok());
    }
    return w.serialise();
}

/// Loads the bytes as camplocd does: the container, then every section.
Status load(const std::string& bytes) {
    Result<MapFileReader> r = MapFileReader::parse(bytes, kName);
    if (!r) {
        return r.error();
    }
    Result<std::shared_ptr<const SiteMap>> m = readSiteMap(*r);
    if (!m) {
        return m.error();
    }
    return {};
}

TEST(MapErrors, TheUndamagedMapLoadsAndHasEverySection) {
    std::vector<std::string> names;
    for (const auto& [n, bytes] : sections()) {
        names.push_back(n);
    }
    EXPECT_EQ(names, (std::vector<std::string>{"geo.1", "site", "topo.descriptors", "topo.lost",
                                               "topo.mixtures", "topo.pca"}));
    const Status s = load(fileWith("", ""));
    EXPECT_TRUE(s.ok()) << s.error().message;
}

TEST(MapErrors, AByteFlipInASectionIsReportedAsThatSection) {
    for (const auto& [name, bytes] : sections()) {
        const std::string expected = fmt::format("{}: section '{}'", kName, name);
        // The first 16 bytes (the versions and counts), then about 50 more
        // spread over the section.
        const std::size_t stride = std::max<std::size_t>(1, bytes.size() / 50);
        int refused = 0;
        std::vector<std::string> misnamed;
        for (std::size_t at = 0; at < bytes.size(); at += at < 16 ? 1 : stride) {
            std::string damaged = bytes;
            damaged[at] = static_cast<char>(damaged[at] ^ 0x5a);
            const Status s = load(fileWith(name, damaged));
            if (s.ok()) {
                continue;  // e.g. a changed weight that is still a valid one
            }
            ++refused;
            if (s.error().message.find(expected) == std::string::npos && misnamed.size() < 3) {
                misnamed.push_back(fmt::format("byte {}: {}", at, s.error().message));
            }
        }
        EXPECT_GT(refused, 0) << name << ": no byte flip was refused";
        EXPECT_TRUE(misnamed.empty()) << name << ": refusals must name '" << expected << "'; got:\n"
                                      << fmt::format("{}", fmt::join(misnamed, "\n"));
    }
}

TEST(MapErrors, ATruncatedSectionIsReportedAsThatSection) {
    for (const auto& [name, bytes] : sections()) {
        const std::string expected = fmt::format("{}: section '{}'", kName, name);
        // The payload cut short inside a valid container: to half, and (for
        // the binary sections; the site's YAML text can lose its last
        // newline) by one byte.
        std::vector<std::size_t> cuts{bytes.size() / 2};
        if (name != "site") {
            cuts.push_back(bytes.size() - 1);
        }
        for (const std::size_t keep : cuts) {
            const Status s = load(fileWith(name, bytes.substr(0, keep)));
            ASSERT_FALSE(s.ok()) << name << " cut to " << keep << " bytes was accepted";
            EXPECT_THAT(s.error().message, HasSubstr(expected))
                << name << " cut to " << keep << " of " << bytes.size() << " bytes";
        }
        // The file cut off in the middle of the section.
        const std::string file = fileWith("", "");
        const std::size_t at = file.find(bytes);
        ASSERT_NE(at, std::string::npos);
        const Status s = load(file.substr(0, at + bytes.size() / 2));
        ASSERT_FALSE(s.ok());
        EXPECT_THAT(s.error().message, HasSubstr(expected)) << "file cut inside " << name;
    }
}

std::filesystem::path tempPath(const std::string& name) {
    return std::filesystem::temp_directory_path() /
           ("camploc-map-errors-" + name + "-" + std::to_string(::getpid()));
}

TEST(MapErrors, ADirectoryGivenAsTheMapSaysSo) {
    const std::filesystem::path dir = tempPath("dir");
    std::filesystem::create_directories(dir);
    Result<std::shared_ptr<const SiteMap>> m = loadSiteMap(dir);
    ASSERT_FALSE(m.ok());
    EXPECT_THAT(m.error().message, HasSubstr(dir.string() + ": is a directory, not a map file"));
    std::filesystem::remove_all(dir);
}

/// The file with its format version changed and the file checksum redone.
std::string withVersion(std::string file, std::uint32_t version) {
    for (int i = 0; i < 4; ++i) {
        file[kMapFileMagic.size() + i] = static_cast<char>((version >> (8 * i)) & 0xffu);
    }
    const std::uint32_t crc = crc32Of(std::string_view(file).substr(0, file.size() - 4));
    for (int i = 0; i < 4; ++i) {
        file[file.size() - 4 + i] = static_cast<char>((crc >> (8 * i)) & 0xffu);
    }
    return file;
}

TEST(MapErrors, ANewerFormatSaysUpdateCamplocAnOlderOneSaysRebuild) {
    const std::string file = fileWith("", "");
    const Status newer = load(withVersion(file, kMapFileVersion + 1));
    ASSERT_FALSE(newer.ok());
    EXPECT_EQ(newer.error().code, ErrorCode::kUnsupported);
    EXPECT_THAT(
        newer.error().message,
        HasSubstr(fmt::format("{}: map file version {} is newer than this build reads ({}); "
                              "update camploc",
                              kName, kMapFileVersion + 1, kMapFileVersion)));
    EXPECT_THAT(newer.error().message, Not(HasSubstr("rebuild")));
    const Status older = load(withVersion(file, kMapFileVersion - 1));
    ASSERT_FALSE(older.ok());
    EXPECT_THAT(older.error().message, HasSubstr("rebuild the map with 'camploc map build'"));
}

}  // namespace
}  // namespace camploc::localize
