#include <algorithm>
#include <bit>

#include <fmt/format.h>
#include <zlib.h>

#include <camploc/core/binary_io.h>

namespace camploc {

std::uint32_t crc32Of(std::string_view bytes) {
    uLong crc = ::crc32(0L, Z_NULL, 0);
    std::size_t pos = 0;
    while (pos < bytes.size()) {
        const std::size_t n = std::min<std::size_t>(bytes.size() - pos, 1u << 30);
        crc =
            ::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + pos), static_cast<uInt>(n));
        pos += n;
    }
    return static_cast<std::uint32_t>(crc);
}

// --- ByteWriter ---

void ByteWriter::u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xffu));
    u8(static_cast<std::uint8_t>(v >> 8));
}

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

void ByteWriter::f32(float v) {
    u32(std::bit_cast<std::uint32_t>(v));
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

template <typename T>
T ByteReader::little(std::string_view what) {
    if (!need(sizeof(T), what)) {
        return 0;
    }
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
        v |= static_cast<T>(static_cast<T>(static_cast<std::uint8_t>(bytes_[pos_++])) << (8 * i));
    }
    return v;
}

std::uint8_t ByteReader::u8() {
    return little<std::uint8_t>("u8");
}

std::uint16_t ByteReader::u16() {
    return little<std::uint16_t>("u16");
}

std::uint32_t ByteReader::u32() {
    return little<std::uint32_t>("u32");
}

std::uint64_t ByteReader::u64() {
    return little<std::uint64_t>("u64");
}

float ByteReader::f32() {
    return std::bit_cast<float>(u32());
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

std::string_view ByteReader::raw(std::size_t n) {
    if (!need(n, "bytes")) {
        return {};
    }
    const std::string_view v = bytes_.substr(pos_, n);
    pos_ += n;
    return v;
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

}  // namespace camploc
