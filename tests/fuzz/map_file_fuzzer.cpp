// Fuzzes the map file loader: MapFileReader::parse on the bytes, then, on
// whatever it accepts, readTopoMap (the "site" and "topo.*" sections) and
// deserializeGeometricModel on every section holding a geometric model.
//
// Random mutations almost never keep the CRC-32s right, so the loader would
// only ever see its checksum rejections. Each input is therefore tried twice:
// as it is, and with every checksum recomputed (the file's, each section's,
// and a geometric model's trailer) so the mutated payloads reach the section
// parsers. An input that starts with a geometric model's magic goes straight
// to deserializeGeometricModel (trailer fixed). Every outcome must be a value or an error, never a
// crash, a sanitizer report or an exception.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include <zlib.h>

#include <camploc/geometric/geometric.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/topo_map.h>

namespace {

constexpr std::string_view kGeometricMagic = "CLGEOMDL";

std::uint32_t crcOf(const char* p, std::size_t n) {
    return static_cast<std::uint32_t>(
        crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(p), static_cast<uInt>(n)));
}

void putU32(char* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) {
        p[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
    }
}

std::uint64_t getLe(const char* p, int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
        v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
    }
    return v;
}

// Walks the container layout of map_file.h and rewrites the checksums in
// place; stops where the layout stops making sense (the parser then rejects).
void fixChecksums(std::string& b) {
    const std::size_t header = 16;  // magic, version, count
    if (b.size() < header + 4) {
        return;
    }
    const std::size_t bodyEnd = b.size() - 4;
    const std::uint64_t count = getLe(b.data() + 12, 4);
    std::size_t pos = header;
    for (std::uint64_t i = 0; i < count; ++i) {
        if (bodyEnd - pos < 2) {
            break;
        }
        const std::size_t nameLen = getLe(b.data() + pos, 2);
        pos += 2;
        if (bodyEnd - pos < nameLen + 12) {
            break;
        }
        pos += nameLen;
        const std::uint64_t size = getLe(b.data() + pos, 8);
        const std::size_t crcPos = pos + 8;
        pos += 12;
        if (size > bodyEnd - pos) {
            break;
        }
        char* payload = b.data() + pos;
        if (size >= kGeometricMagic.size() + 8 &&
            std::memcmp(payload, kGeometricMagic.data(), kGeometricMagic.size()) == 0) {
            putU32(payload + size - 4, crcOf(payload, size - 4));
        }
        putU32(b.data() + crcPos, crcOf(payload, size));
        pos += size;
    }
    putU32(b.data() + bodyEnd, crcOf(b.data(), bodyEnd));
}

void load(const std::string& bytes) {
    camploc::Result<camploc::localize::MapFileReader> reader =
        camploc::localize::MapFileReader::parse(bytes, "fuzz.map");
    if (!reader) {
        return;
    }
    (void)camploc::localize::readTopoMap(*reader);
    for (const std::string& name : reader->sectionNames()) {
        camploc::Result<std::string_view> payload = reader->section(name);
        if (payload && payload->substr(0, kGeometricMagic.size()) == kGeometricMagic) {
            (void)camploc::localize::deserializeGeometricModel(std::string(*payload));
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
    if (bytes.size() >= kGeometricMagic.size() + 8 &&
        bytes.compare(0, kGeometricMagic.size(), kGeometricMagic) == 0) {
        // A bare geometric model (seeds of that kind): straight to its parser.
        putU32(bytes.data() + bytes.size() - 4, crcOf(bytes.data(), bytes.size() - 4));
        (void)camploc::localize::deserializeGeometricModel(bytes);
        return 0;
    }
    load(bytes);
    fixChecksums(bytes);
    load(bytes);
    return 0;
}
