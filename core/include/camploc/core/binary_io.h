// Binary files: little-endian encoding with bounds-checked reading, and the
// CRC-32 every checksummed format of camploc carries (the map file and its
// sections, the geometric model, the recording index lines).
//
// ByteWriter and ByteReader write and read integers and IEEE-754 doubles and
// floats little-endian whatever the host's byte order, so a file reads the
// same on every target.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <camploc/core/result.h>

namespace camploc {

/// zlib's CRC-32 (the one of gzip and PNG) of `bytes`. zlib takes a 32-bit
/// length, so a larger payload is fed in chunks.
std::uint32_t crc32Of(std::string_view bytes);

/// Little-endian binary encoding.
class ByteWriter {
public:
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u16(std::uint16_t v);
    void u32(std::uint32_t v);
    void u64(std::uint64_t v);
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f32(float v);
    void f64(double v);
    /// A u64 length, then the bytes.
    void str(std::string_view s);
    void f64s(const double* data, std::size_t n);
    /// The bytes as they are (a magic, a block of u8 values).
    void raw(std::string_view bytes) { out_.append(bytes); }
    const std::string& bytes() const { return out_; }
    std::string take() { return std::move(out_); }

private:
    std::string out_;
};

/// Reads what ByteWriter wrote; every read is bounds-checked and a short or
/// malformed payload sets an error naming the context instead of crashing.
/// After the first error every read returns zero (or empty) and the position
/// stays where that read started.
class ByteReader {
public:
    ByteReader(std::string_view bytes, std::string context)
        : bytes_(bytes), context_(std::move(context)) {}
    std::uint8_t u8();
    std::uint16_t u16();
    std::uint32_t u32();
    std::uint64_t u64();
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    float f32();
    double f64();
    std::string str();
    /// Reads n doubles into data; n must already be validated by the caller.
    void f64s(double* data, std::size_t n);
    /// The next n bytes as they are (a view into the input; empty on error).
    std::string_view raw(std::size_t n);
    /// A count that must not exceed `max`; sets an error otherwise.
    std::uint64_t count(std::uint64_t max, std::string_view what);
    bool ok() const { return error_.empty(); }
    bool atEnd() const { return pos_ == bytes_.size(); }
    /// Records a validation error (the first one wins).
    void setError(std::string message);
    /// Status: ok, or kCorrupt "<context>: <first error>".
    Status status() const;
    std::size_t remaining() const { return bytes_.size() - pos_; }
    /// Bytes read so far.
    std::size_t offset() const { return pos_; }

private:
    bool need(std::size_t n, std::string_view what);
    template <typename T>
    T little(std::string_view what);

    std::string_view bytes_;
    std::string context_;
    std::size_t pos_ = 0;
    std::string error_;
};

}  // namespace camploc
