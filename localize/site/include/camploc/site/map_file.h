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
// can add a section without breaking the others.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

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

/// Little-endian binary encoding used inside sections.
class ByteWriter {
public:
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u32(std::uint32_t v);
    void u64(std::uint64_t v);
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f64(double v);
    void str(std::string_view s);
    void f64s(const double* data, std::size_t n);
    const std::string& bytes() const { return out_; }
    std::string take() { return std::move(out_); }

private:
    std::string out_;
};

/// Reads what ByteWriter wrote; every read is bounds-checked and a short or
/// malformed payload sets an error naming the context instead of crashing.
class ByteReader {
public:
    ByteReader(std::string_view bytes, std::string context)
        : bytes_(bytes), context_(std::move(context)) {}
    std::uint8_t u8();
    std::uint32_t u32();
    std::uint64_t u64();
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    double f64();
    std::string str();
    /// Reads n doubles into data; n must already be validated by the caller.
    void f64s(double* data, std::size_t n);
    /// A count that must not exceed `max`; sets an error otherwise.
    std::uint64_t count(std::uint64_t max, std::string_view what);
    bool ok() const { return error_.empty(); }
    bool atEnd() const { return pos_ == bytes_.size(); }
    /// Records a validation error (the first one wins).
    void setError(std::string message);
    /// Status: ok, or kCorrupt "<context>: <first error>".
    Status status() const;
    std::size_t remaining() const { return bytes_.size() - pos_; }

private:
    bool need(std::size_t n, std::string_view what);
    std::string_view bytes_;
    std::string context_;
    std::size_t pos_ = 0;
    std::string error_;
};

}  // namespace camploc::localize
