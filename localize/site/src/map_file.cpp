#include <bit>
#include <cstring>

#include <fmt/format.h>
#include <zlib.h>

#include <camploc/core/files.h>
#include <camploc/site/map_file.h>

namespace camploc::localize {
namespace {

std::uint32_t crc32Of(std::string_view bytes) {
    // zlib's crc32 takes a uInt length; feed large payloads in chunks.
    uLong crc = crc32(0L, Z_NULL, 0);
    std::size_t pos = 0;
    while (pos < bytes.size()) {
        const std::size_t n = std::min<std::size_t>(bytes.size() - pos, 1u << 30);
        crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + pos), static_cast<uInt>(n));
        pos += n;
    }
    return static_cast<std::uint32_t>(crc);
}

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

// --- ByteWriter ---

void ByteWriter::u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) {
        out_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
    }
}

void ByteWriter::u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
        out_.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
    }
}

void ByteWriter::f64(double v) {
    u64(std::bit_cast<std::uint64_t>(v));
}

void ByteWriter::str(std::string_view s) {
    u64(s.size());
    out_.append(s);
}

void ByteWriter::f64s(const double* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        f64(data[i]);
    }
}

// --- ByteReader ---

bool ByteReader::need(std::size_t n, std::string_view what) {
    if (!error_.empty()) {
        return false;
    }
    if (bytes_.size() - pos_ < n) {
        setError(fmt::format("truncated: {} needs {} bytes at offset {}, {} left", what, n, pos_,
                             bytes_.size() - pos_));
        return false;
    }
    return true;
}

std::uint8_t ByteReader::u8() {
    if (!need(1, "u8")) {
        return 0;
    }
    return static_cast<std::uint8_t>(bytes_[pos_++]);
}

std::uint32_t ByteReader::u32() {
    if (!need(4, "u32")) {
        return 0;
    }
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
        v |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes_[pos_++])) << (8 * i);
    }
    return v;
}

std::uint64_t ByteReader::u64() {
    if (!need(8, "u64")) {
        return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) {
        v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(bytes_[pos_++])) << (8 * i);
    }
    return v;
}

double ByteReader::f64() {
    return std::bit_cast<double>(u64());
}

std::string ByteReader::str() {
    const std::uint64_t n = u64();
    if (!need(n, "string")) {
        return {};
    }
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
}

void ByteReader::f64s(double* data, std::size_t n) {
    if (!need(n * 8, "array of doubles")) {
        std::fill(data, data + n, 0.0);
        return;
    }
    for (std::size_t i = 0; i < n; ++i) {
        data[i] = f64();
    }
}

std::uint64_t ByteReader::count(std::uint64_t max, std::string_view what) {
    const std::uint64_t n = u64();
    if (ok() && n > max) {
        setError(fmt::format("{} = {} exceeds the limit {}", what, n, max));
        return 0;
    }
    return ok() ? n : 0;
}

void ByteReader::setError(std::string message) {
    if (error_.empty()) {
        error_ = std::move(message);
    }
}

Status ByteReader::status() const {
    if (error_.empty()) {
        return {};
    }
    return fail(ErrorCode::kCorrupt, context_ + ": " + error_);
}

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
    std::string out(kMapFileMagic);
    w.u32(kMapFileVersion);
    w.u32(static_cast<std::uint32_t>(sections_.size()));
    out += w.take();
    for (const auto& [name, payload] : sections_) {
        ByteWriter h;
        h.u8(static_cast<std::uint8_t>(name.size() & 0xffu));
        h.u8(0);  // high byte of the u16 name length (names are <= 255 bytes)
        out += h.take();
        out += name;
        ByteWriter s;
        s.u64(payload.size());
        s.u32(crc32Of(payload));
        out += s.take();
        out += payload;
    }
    ByteWriter tail;
    tail.u32(crc32Of(out));
    out += tail.take();
    return out;
}

Status MapFileWriter::write(const std::filesystem::path& path) const {
    return writeFileAtomically(path, serialise());
}

// --- MapFileReader ---

Result<MapFileReader> MapFileReader::open(const std::filesystem::path& path) {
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
        const std::uint32_t nameLen = r.u8() | (static_cast<std::uint32_t>(r.u8()) << 8);
        if (!r.ok() || nameLen == 0 || nameLen > 255 || r.remaining() < nameLen) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section {} of {}: bad or truncated section header", name,
                                    i + 1, count));
        }
        const std::size_t nameStart = body.size() - r.remaining();
        std::string sectionName(body.substr(nameStart, nameLen));
        // Advance past the name: continue on the rest of the body.
        r = ByteReader(body.substr(nameStart + nameLen), name);
        const std::uint64_t size = r.u64();
        const std::uint32_t crc = r.u32();
        if (!r.ok() || size > r.remaining()) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section '{}': truncated (declares {} bytes)", name,
                                    sectionName, size));
        }
        const std::size_t payloadStart = body.size() - r.remaining();
        const std::string_view payload = body.substr(payloadStart, size);
        if (crc32Of(payload) != crc) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}: section '{}': checksum mismatch (corrupt file)", name,
                                    sectionName));
        }
        reader.sections_[sectionName] = std::string(payload);
        r = ByteReader(body.substr(payloadStart + size), name);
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
