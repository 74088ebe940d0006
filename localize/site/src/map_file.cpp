#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/site/map_file.h>

namespace camploc::localize {
namespace {

bool validSectionName(const std::string& name) {
    if (name.empty() || name.size() > 255) {
        return false;
    }
    for (char c : name) {
        if (c < 0x21 || c > 0x7e) {
            return false;
        }
    }
    return true;
}

}  // namespace

// --- MapFileWriter ---

Status MapFileWriter::addSection(const std::string& name, std::string bytes) {
    if (!validSectionName(name)) {
        return fail(
            ErrorCode::kInvalidArgument,
            fmt::format("map section name '{}': expected 1..255 printable ASCII bytes", name));
    }
    sections_[name] = std::move(bytes);
    return {};
}

std::string MapFileWriter::serialise() const {
    ByteWriter w;
    w.raw(kMapFileMagic);
    w.u32(kMapFileVersion);
    w.u32(static_cast<std::uint32_t>(sections_.size()));
    for (const auto& [name, payload] : sections_) {
        w.u16(static_cast<std::uint16_t>(name.size()));  // names are 1..255 bytes
        w.raw(name);
        w.u64(payload.size());
        w.u32(crc32Of(payload));
        w.raw(payload);
    }
    w.u32(crc32Of(w.bytes()));
    return w.take();
}

Status MapFileWriter::write(const std::filesystem::path& path) const {
    return writeFileAtomically(path, serialise());
}

// --- MapFileReader ---

Result<MapFileReader> MapFileReader::open(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("{}: is a directory, not a map file (give the .map file "
                                "'camploc map build --out' wrote)",
                                path.string()));
    }
    Result<std::string> bytes = readFile(path);
    if (!bytes) {
        return bytes.error();
    }
    return parse(*bytes, path.string());
}

Result<MapFileReader> MapFileReader::parse(std::string_view bytes, const std::string& name) {
    const std::size_t headerBytes = kMapFileMagic.size() + 8;
    if (bytes.size() < headerBytes + 4) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: not a camploc map file (only {} bytes; truncated?)", name,
                                bytes.size()));
    }
    if (bytes.substr(0, kMapFileMagic.size()) != kMapFileMagic) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: not a camploc map file (bad magic)", name));
    }
    ByteReader header(bytes.substr(kMapFileMagic.size(), 8), name);
    const std::uint32_t version = header.u32();
    const std::uint32_t count = header.u32();
    if (version > kMapFileVersion) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: map file version {} is newer than this build reads ({}); "
                                "update camploc to a release that reads it",
                                name, version, kMapFileVersion));
    }
    if (version != kMapFileVersion) {
        return fail(ErrorCode::kUnsupported,
                    fmt::format("{}: map file version {}, this build reads version {}; rebuild "
                                "the map with 'camploc map build'",
                                name, version, kMapFileVersion));
    }
    const std::string_view body = bytes.substr(0, bytes.size() - 4);
    ByteReader tail(bytes.substr(bytes.size() - 4), name);
    const std::uint32_t fileCrc = tail.u32();

    MapFileReader reader;
    reader.name_ = name;
    ByteReader r(body.substr(headerBytes), name);
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t nameLen = r.u16();
        if (!r.ok() || nameLen == 0 || nameLen > 255 || r.remaining() < nameLen) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section {} of {}: bad or truncated section header", name,
                                    i + 1, count));
        }
        std::string sectionName(r.raw(nameLen));
        const std::uint64_t size = r.u64();
        const std::uint32_t crc = r.u32();
        if (!r.ok() || size > r.remaining()) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section '{}': truncated (declares {} bytes)", name,
                                    sectionName, size));
        }
        const std::string_view payload = r.raw(size);
        if (crc32Of(payload) != crc) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section '{}': checksum mismatch (corrupt file)", name,
                                    sectionName));
        }
        reader.sections_[sectionName] = std::string(payload);
    }
    if (!r.atEnd()) {
        return fail(
            ErrorCode::kCorrupt,
            fmt::format("{}: {} unexpected bytes after the last section", name, r.remaining()));
    }
    if (crc32Of(body) != fileCrc) {
        return fail(ErrorCode::kCorrupt,
                    fmt::format("{}: file checksum mismatch (corrupt file)", name));
    }
    return reader;
}

Result<std::string_view> MapFileReader::section(const std::string& sectionName) const {
    auto it = sections_.find(sectionName);
    if (it == sections_.end()) {
        return fail(ErrorCode::kNotFound,
                    fmt::format("{}: no section '{}' in the map file", name_, sectionName));
    }
    return std::string_view(it->second);
}

std::vector<std::string> MapFileReader::sectionNames() const {
    std::vector<std::string> names;
    for (const auto& [n, s] : sections_) {
        names.push_back(n);
    }
    return names;
}

}  // namespace camploc::localize
