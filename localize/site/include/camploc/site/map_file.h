// The map file: a versioned, checksummed container of named sections.
//
// Layout (all integers little-endian, see docs/formats.md "Map file"):
//   magic      8 bytes  "CAMPLMAP"
//   version    u32      kMapFileVersion
//   count      u32      number of sections
//   per section:
//     name_len u16, name (ASCII, 1..255 bytes)
//     size     u64      payload bytes
//     crc      u32      zlib CRC-32 of the payload
//     payload  size bytes
//   file_crc   u32      zlib CRC-32 of every byte before it
//
// Each stage owns its sections ("site", "topo.*", "geo.*", ...); a reader
// looks sections up by name and ignores the ones it does not know, so a stage
// can add a section without breaking the others. Sections encode their
// payloads with ByteWriter and read them with ByteReader (core/binary_io.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <camploc/core/binary_io.h>
#include <camploc/core/result.h>

namespace camploc::localize {

inline constexpr std::uint32_t kMapFileVersion = 1;
inline constexpr std::string_view kMapFileMagic = "CAMPLMAP";

/// Collects sections and writes them as one map file.
class MapFileWriter {
public:
    /// Adds (or replaces) a section. Names are 1..255 printable ASCII bytes.
    Status addSection(const std::string& name, std::string bytes);
    /// The whole file as bytes.
    std::string serialise() const;
    /// Writes atomically (temporary file, then rename).
    Status write(const std::filesystem::path& path) const;

private:
    std::map<std::string, std::string> sections_;
};

/// A loaded, fully validated map file.
class MapFileReader {
public:
    /// Reads and validates magic, version, every section's CRC and the file
    /// CRC. Errors (kNotFound, kIo, kCorrupt, kUnsupported) name the file and,
    /// where one is at fault, the section.
    static Result<MapFileReader> open(const std::filesystem::path& path);
    /// Same on bytes already in memory; `name` stands for the file in messages.
    static Result<MapFileReader> parse(std::string_view bytes, const std::string& name);

    /// The payload of a section, or kNotFound naming the file and section.
    Result<std::string_view> section(const std::string& name) const;
    bool hasSection(const std::string& name) const { return sections_.count(name) != 0; }
    std::vector<std::string> sectionNames() const;
    const std::string& name() const { return name_; }

private:
    std::string name_;
    std::map<std::string, std::string> sections_;
};

}  // namespace camploc::localize
