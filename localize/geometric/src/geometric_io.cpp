// Serialisation of a place's GeometricModel for the map file's "geometric"
// section: little-endian binary, versioned, with a CRC-32 (zlib) trailer.
//
// Layout (version 1):
//   "CLGEOMDL" magic (8 bytes), u32 version
//   f64 fx fy cx cy
//   u8 selectionRule, f64 locationMatchFraction orientationMatchFraction ratio
//   f64 binZeroYawRad binWidthRad
//   u32 viewCount, then per view:
//     f64 x y yaw, f64 covariance[9] (row-major)
//     i32 cell headingBin, u8 flags (1 location db, 2 orientation db)
//     i32 widthPx heightPx, u32 keypointCount
//     per keypoint: f32 x y size angle response, i32 octave
//     u8 descriptorEncoding (0: bytes, every value an integer in [0, 255];
//        1: f32), then keypointCount x 128 values
//   u32 crc32 of every byte before it
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <fmt/format.h>
#include <zlib.h>

#include <camploc/geometric/geometric.h>

namespace camploc::localize {

static_assert(std::endian::native == std::endian::little,
              "the geometric model format is little-endian; add byte swapping for this target");

namespace {

constexpr char kMagic[8] = {'C', 'L', 'G', 'E', 'O', 'M', 'D', 'L'};
constexpr std::uint32_t kVersion = 1;
// Sanity limits: far above any real place, low enough that a corrupt count
// cannot make us allocate gigabytes before the size check catches it.
constexpr std::uint32_t kMaxViews = 1u << 20;
constexpr std::uint32_t kMaxKeypoints = 1u << 16;

class Writer {
public:
    template <typename T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const char*>(&v);
        out_.append(p, sizeof(T));
    }
    void bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
    std::string& str() { return out_; }

private:
    std::string out_;
};

class Reader {
public:
    Reader(const std::string& s, std::size_t end) : s_(s), end_(end) {}
    template <typename T>
    bool get(T& v) {
        if (end_ - pos_ < sizeof(T)) {
            return false;
        }
        std::memcpy(&v, s_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return true;
    }
    bool bytes(void* p, std::size_t n) {
        if (end_ - pos_ < n) {
            return false;
        }
        std::memcpy(p, s_.data() + pos_, n);
        pos_ += n;
        return true;
    }
    std::size_t remaining() const { return end_ - pos_; }
    std::size_t pos() const { return pos_; }

private:
    const std::string& s_;
    std::size_t end_;
    std::size_t pos_ = 0;
};

std::uint32_t crc32Of(const char* data, std::size_t n) {
    uLong crc = crc32(0L, Z_NULL, 0);
    while (n > 0) {
        const uInt chunk = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
        crc = crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
        data += chunk;
        n -= chunk;
    }
    return static_cast<std::uint32_t>(crc);
}

}  // namespace

std::string serializeGeometricModel(const GeometricModel& model) {
    Writer w;
    w.bytes(kMagic, sizeof kMagic);
    w.put<std::uint32_t>(kVersion);
    const CameraIntrinsics& k = model.intrinsics();
    for (double v : {k.fxPx, k.fyPx, k.cxPx, k.cyPx}) {
        w.put<double>(v);
    }
    const ModelOptions& o = model.options();
    w.put<std::uint8_t>(o.selectionRule ? 1 : 0);
    w.put<double>(o.locationMatchFraction);
    w.put<double>(o.orientationMatchFraction);
    w.put<double>(o.ratio);
    w.put<double>(model.headingBins().binZeroYawRad);
    w.put<double>(model.headingBins().binWidthRad);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(model.views().size()));
    for (const ReferenceView& v : model.views()) {
        w.put<double>(v.pose.xEastM);
        w.put<double>(v.pose.yNorthM);
        w.put<double>(v.pose.yawRad);
        for (int i = 0; i < 9; ++i) {
            w.put<double>(v.pose.covariance(i / 3, i % 3));
        }
        w.put<std::int32_t>(v.cell);
        w.put<std::int32_t>(v.headingBin);
        w.put<std::uint8_t>(
            static_cast<std::uint8_t>((v.inLocationDb ? 1 : 0) | (v.inOrientationDb ? 2 : 0)));
        w.put<std::int32_t>(v.features.widthPx);
        w.put<std::int32_t>(v.features.heightPx);
        w.put<std::uint32_t>(static_cast<std::uint32_t>(v.features.keypoints.size()));
        for (const cv::KeyPoint& kp : v.features.keypoints) {
            for (float f : {kp.pt.x, kp.pt.y, kp.size, kp.angle, kp.response}) {
                w.put<float>(f);
            }
            w.put<std::int32_t>(kp.octave);
        }
        // A model's descriptors are bytes (GeometricModel), so this writes
        // encoding 0; encoding 1 (floats) is still read, from older files.
        const cv::Mat& d = v.features.descriptors;
        w.put<std::uint8_t>(0);
        for (int r = 0; r < d.rows; ++r) {
            const std::uint8_t* p = d.ptr<std::uint8_t>(r);
            for (int c = 0; c < d.cols; ++c) {
                w.put<std::uint8_t>(p[c]);
            }
        }
    }
    const std::uint32_t crc = crc32Of(w.str().data(), w.str().size());
    w.put<std::uint32_t>(crc);
    return std::move(w.str());
}

Result<GeometricModel> deserializeGeometricModel(const std::string& bytes) {
    auto corrupt = [](std::string what) {
        return fail(ErrorCode::kCorrupt, "geometric model: " + std::move(what));
    };
    if (bytes.size() < sizeof kMagic + 8) {
        return corrupt(fmt::format("only {} bytes, too short for a header", bytes.size()));
    }
    if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
        return corrupt("bad magic (not a camploc geometric model)");
    }
    std::uint32_t storedCrc = 0;
    std::memcpy(&storedCrc, bytes.data() + bytes.size() - 4, 4);
    Reader r(bytes, bytes.size() - 4);
    char magic[8];
    (void)r.bytes(magic, sizeof magic);
    std::uint32_t version = 0;
    (void)r.get(version);
    if (version != kVersion) {
        return corrupt(
            fmt::format("unsupported version {} (this build reads {})", version, kVersion));
    }
    const std::uint32_t crc = crc32Of(bytes.data(), bytes.size() - 4);
    if (crc != storedCrc) {
        return corrupt(
            fmt::format("checksum mismatch (stored {:08x}, computed {:08x}): the data "
                        "is damaged or truncated",
                        storedCrc, crc));
    }
    auto truncated = [&](const char* what) {
        return corrupt(fmt::format("truncated at byte {} reading {}", r.pos(), what));
    };
    CameraIntrinsics k;
    if (!r.get(k.fxPx) || !r.get(k.fyPx) || !r.get(k.cxPx) || !r.get(k.cyPx)) {
        return truncated("intrinsics");
    }
    if (!(std::isfinite(k.fxPx) && std::isfinite(k.fyPx) && std::isfinite(k.cxPx) &&
          std::isfinite(k.cyPx) && k.valid())) {
        return corrupt("intrinsics are not finite positive focal lengths");
    }
    ModelOptions o;
    std::uint8_t sel = 0;
    if (!r.get(sel) || !r.get(o.locationMatchFraction) || !r.get(o.orientationMatchFraction) ||
        !r.get(o.ratio)) {
        return truncated("model options");
    }
    o.selectionRule = sel != 0;
    HeadingBins hb;
    if (!r.get(hb.binZeroYawRad) || !r.get(hb.binWidthRad)) {
        return truncated("heading bins");
    }
    std::uint32_t viewCount = 0;
    if (!r.get(viewCount)) {
        return truncated("view count");
    }
    if (viewCount == 0 || viewCount > kMaxViews) {
        return corrupt(fmt::format("view count {} out of range [1, {}]", viewCount, kMaxViews));
    }
    // Each view takes at least its pose, covariance, header and descriptor
    // encoding byte; a count the remaining bytes cannot hold is refused before
    // anything is allocated for it (a corrupt count would otherwise reserve
    // up to kMaxViews views).
    constexpr std::size_t kMinViewBytes = 3 * sizeof(double) + 9 * sizeof(double) +
                                          4 * sizeof(std::int32_t) + sizeof(std::uint8_t) +
                                          sizeof(std::uint32_t) + sizeof(std::uint8_t);
    if (static_cast<std::size_t>(viewCount) * kMinViewBytes > r.remaining()) {
        return corrupt(fmt::format("view count {} cannot fit in the remaining {} bytes", viewCount,
                                   r.remaining()));
    }
    std::vector<ReferenceView> views(viewCount);
    for (std::uint32_t vi = 0; vi < viewCount; ++vi) {
        ReferenceView& v = views[vi];
        if (!r.get(v.pose.xEastM) || !r.get(v.pose.yNorthM) || !r.get(v.pose.yawRad)) {
            return truncated("a view pose");
        }
        for (int i = 0; i < 9; ++i) {
            if (!r.get(v.pose.covariance(i / 3, i % 3))) {
                return truncated("a view covariance");
            }
        }
        if (!std::isfinite(v.pose.xEastM) || !std::isfinite(v.pose.yNorthM) ||
            !std::isfinite(v.pose.yawRad)) {
            return corrupt(fmt::format("view {}: pose is not finite", vi));
        }
        std::int32_t cell = 0, heading = 0, width = 0, height = 0;
        std::uint8_t flags = 0;
        std::uint32_t nkp = 0;
        if (!r.get(cell) || !r.get(heading) || !r.get(flags) || !r.get(width) || !r.get(height) ||
            !r.get(nkp)) {
            return truncated("a view header");
        }
        if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
            return corrupt(
                fmt::format("view {}: image size {}x{} out of range", vi, width, height));
        }
        if (nkp > kMaxKeypoints || static_cast<std::size_t>(nkp) * 24 > r.remaining()) {
            return corrupt(fmt::format("view {}: keypoint count {} exceeds the data", vi, nkp));
        }
        v.cell = cell;
        v.headingBin = heading;
        v.inLocationDb = (flags & 1) != 0;
        v.inOrientationDb = (flags & 2) != 0;
        v.features.widthPx = width;
        v.features.heightPx = height;
        v.features.keypoints.resize(nkp);
        for (cv::KeyPoint& kp : v.features.keypoints) {
            std::int32_t octave = 0;
            if (!r.get(kp.pt.x) || !r.get(kp.pt.y) || !r.get(kp.size) || !r.get(kp.angle) ||
                !r.get(kp.response) || !r.get(octave)) {
                return truncated("a keypoint");
            }
            kp.octave = octave;
            if (!std::isfinite(kp.pt.x) || !std::isfinite(kp.pt.y) || !(kp.size > 0.0f) ||
                !std::isfinite(kp.size) || !std::isfinite(kp.angle)) {
                return corrupt(
                    fmt::format("view {}: keypoint with non-finite or non-positive "
                                "geometry",
                                vi));
            }
        }
        std::uint8_t encoding = 0;
        if (!r.get(encoding)) {
            return truncated("a descriptor encoding");
        }
        if (encoding > 1) {
            return corrupt(fmt::format("view {}: unknown descriptor encoding {}", vi, encoding));
        }
        const std::size_t valueBytes = encoding == 0 ? 1 : 4;
        if (static_cast<std::size_t>(nkp) * 128 * valueBytes > r.remaining()) {
            return truncated("descriptors");
        }
        v.features.descriptors =
            cv::Mat(static_cast<int>(nkp), 128, encoding == 0 ? CV_8U : CV_32F);
        for (std::uint32_t i = 0; i < nkp; ++i) {
            const int row = static_cast<int>(i);
            for (int c = 0; c < 128; ++c) {
                if (encoding == 0) {
                    (void)r.get(v.features.descriptors.ptr<std::uint8_t>(row)[c]);
                } else {
                    float& value = v.features.descriptors.ptr<float>(row)[c];
                    (void)r.get(value);
                    if (!std::isfinite(value)) {
                        return corrupt(fmt::format("view {}: non-finite descriptor value", vi));
                    }
                }
            }
        }
    }
    if (r.remaining() != 0) {
        return corrupt(fmt::format("{} unexpected bytes after the last view", r.remaining()));
    }
    try {
        return GeometricModel(std::move(views), k, o, hb, GeometricModel::DatabaseFlags::kKeep);
    } catch (const std::exception& e) {
        return corrupt(e.what());
    }
}

}  // namespace camploc::localize
