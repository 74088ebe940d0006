// Serialisation of a place's GeometricModel for the map file's "geometric"
// section: little-endian binary (ByteWriter, core/binary_io.h), versioned,
// with a CRC-32 (zlib) trailer.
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
#include <algorithm>
#include <cmath>
#include <string_view>

#include <fmt/format.h>

#include <camploc/core/binary_io.h>
#include <camploc/geometric/geometric.h>

namespace camploc::localize {

namespace {

constexpr std::string_view kMagic = "CLGEOMDL";
constexpr std::uint32_t kVersion = 1;
// Sanity limits: far above any real place, low enough that a corrupt count
// cannot make us allocate gigabytes before the size check catches it.
constexpr std::uint32_t kMaxViews = 1u << 20;
constexpr std::uint32_t kMaxKeypoints = 1u << 16;

}  // namespace

std::string serializeGeometricModel(const GeometricModel& model) {
    ByteWriter w;
    w.raw(kMagic);
    w.u32(kVersion);
    const CameraIntrinsics& k = model.intrinsics();
    for (double v : {k.fxPx, k.fyPx, k.cxPx, k.cyPx}) {
        w.f64(v);
    }
    const ModelOptions& o = model.options();
    w.u8(o.selectionRule ? 1 : 0);
    w.f64(o.locationMatchFraction);
    w.f64(o.orientationMatchFraction);
    w.f64(o.ratio);
    w.f64(model.headingBins().binZeroYawRad);
    w.f64(model.headingBins().binWidthRad);
    w.u32(static_cast<std::uint32_t>(model.views().size()));
    for (const ReferenceView& v : model.views()) {
        w.f64(v.pose.xEastM);
        w.f64(v.pose.yNorthM);
        w.f64(v.pose.yawRad);
        for (int i = 0; i < 9; ++i) {
            w.f64(v.pose.covariance(i / 3, i % 3));
        }
        w.i32(v.cell);
        w.i32(v.headingBin);
        w.u8(static_cast<std::uint8_t>((v.inLocationDb ? 1 : 0) | (v.inOrientationDb ? 2 : 0)));
        w.i32(v.features.widthPx);
        w.i32(v.features.heightPx);
        w.u32(static_cast<std::uint32_t>(v.features.keypoints.size()));
        for (const cv::KeyPoint& kp : v.features.keypoints) {
            for (float f : {kp.pt.x, kp.pt.y, kp.size, kp.angle, kp.response}) {
                w.f32(f);
            }
            w.i32(kp.octave);
        }
        // A model's descriptors are bytes (GeometricModel), so this writes
        // encoding 0; encoding 1 (floats) is still read, from older files.
        const cv::Mat& d = v.features.descriptors;
        w.u8(0);
        for (int r = 0; r < d.rows; ++r) {
            w.raw(std::string_view(d.ptr<char>(r), static_cast<std::size_t>(d.cols)));
        }
    }
    w.u32(crc32Of(w.bytes()));
    return w.take();
}

Result<GeometricModel> deserializeGeometricModel(const std::string& bytes) {
    auto corrupt = [](std::string what) {
        return fail(ErrorCode::kCorrupt, "geometric model: " + std::move(what));
    };
    if (bytes.size() < kMagic.size() + 8) {
        return corrupt(fmt::format("only {} bytes, too short for a header", bytes.size()));
    }
    const std::string_view all(bytes);
    if (all.substr(0, kMagic.size()) != kMagic) {
        return corrupt("bad magic (not a camploc geometric model)");
    }
    const std::string_view body = all.substr(0, all.size() - 4);
    const std::uint32_t storedCrc = ByteReader(all.substr(body.size()), "geometric model").u32();
    ByteReader r(body, "geometric model");
    (void)r.raw(kMagic.size());
    const std::uint32_t version = r.u32();
    if (version > kVersion) {
        return corrupt(fmt::format(
            "version {} is newer than this build reads ({}); update camploc to a release that "
            "reads it",
            version, kVersion));
    }
    if (version != kVersion) {
        return corrupt(fmt::format(
            "unsupported version {} (this build reads {}); rebuild the map with 'camploc map "
            "build'",
            version, kVersion));
    }
    const std::uint32_t crc = crc32Of(body);
    if (crc != storedCrc) {
        return corrupt(
            fmt::format("checksum mismatch (stored {:08x}, computed {:08x}): the data "
                        "is damaged or truncated",
                        storedCrc, crc));
    }
    // A failed read leaves the position where it started (ByteReader).
    auto truncated = [&](const char* what) {
        return corrupt(fmt::format("truncated at byte {} reading {}", r.offset(), what));
    };
    CameraIntrinsics k;
    k.fxPx = r.f64();
    k.fyPx = r.f64();
    k.cxPx = r.f64();
    k.cyPx = r.f64();
    if (!r.ok()) {
        return truncated("intrinsics");
    }
    if (!k.valid()) {
        return corrupt("intrinsics out of range (expected " + intrinsicsBoundsText() + ")");
    }
    ModelOptions o;
    o.selectionRule = r.u8() != 0;
    o.locationMatchFraction = r.f64();
    o.orientationMatchFraction = r.f64();
    o.ratio = r.f64();
    if (!r.ok()) {
        return truncated("model options");
    }
    HeadingBins hb;
    hb.binZeroYawRad = r.f64();
    hb.binWidthRad = r.f64();
    if (!r.ok()) {
        return truncated("heading bins");
    }
    const std::uint32_t viewCount = r.u32();
    if (!r.ok()) {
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
        v.pose.xEastM = r.f64();
        v.pose.yNorthM = r.f64();
        v.pose.yawRad = r.f64();
        if (!r.ok()) {
            return truncated("a view pose");
        }
        for (int i = 0; i < 9; ++i) {
            v.pose.covariance(i / 3, i % 3) = r.f64();
        }
        if (!r.ok()) {
            return truncated("a view covariance");
        }
        if (!std::isfinite(v.pose.xEastM) || !std::isfinite(v.pose.yNorthM) ||
            !std::isfinite(v.pose.yawRad)) {
            return corrupt(fmt::format("view {}: pose is not finite", vi));
        }
        const std::int32_t cell = r.i32();
        const std::int32_t heading = r.i32();
        const std::uint8_t flags = r.u8();
        const std::int32_t width = r.i32();
        const std::int32_t height = r.i32();
        const std::uint32_t nkp = r.u32();
        if (!r.ok()) {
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
            kp.pt.x = r.f32();
            kp.pt.y = r.f32();
            kp.size = r.f32();
            kp.angle = r.f32();
            kp.response = r.f32();
            kp.octave = r.i32();
            if (!r.ok()) {
                return truncated("a keypoint");
            }
            if (!std::isfinite(kp.pt.x) || !std::isfinite(kp.pt.y) || !(kp.size > 0.0f) ||
                !std::isfinite(kp.size) || !std::isfinite(kp.angle)) {
                return corrupt(
                    fmt::format("view {}: keypoint with non-finite or non-positive "
                                "geometry",
                                vi));
            }
        }
        const std::uint8_t encoding = r.u8();
        if (!r.ok()) {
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
            if (encoding == 0) {
                const std::string_view values = r.raw(128);
                std::copy(values.begin(), values.end(), v.features.descriptors.ptr<char>(row));
                continue;
            }
            for (int c = 0; c < 128; ++c) {
                float& value = v.features.descriptors.ptr<float>(row)[c];
                value = r.f32();
                if (!std::isfinite(value)) {
                    return corrupt(fmt::format("view {}: non-finite descriptor value", vi));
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
