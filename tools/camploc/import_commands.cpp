// camploc import: posed image sequences from other tools into a survey folder
// (manifest, site description, camera) and/or a recording (header, index,
// frames), so integrators' own drives reach `camploc map build` and
// camplocd. Formats: the KITTI odometry layout, a TUM trajectory beside an
// image folder or list, a CSV of GNSS positions (easting/northing or
// lat/lon) and headings, and a plain image folder (no poses). docs/real-video.md.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/core/files.h>
#include <camploc/core/frame.h>
#include <camploc/core/parse.h>
#include <camploc/core/time.h>
#include <camploc/eval/geometric_eval.h>
#include <camploc/hal/recording.h>
#include <camploc/mapping/geo_build.h>
#include <camploc/mapping/survey.h>
#include <camploc/site/geodesy.h>
#include <camploc/site/site.h>

#include "commands.h"
#include "progress.h"

namespace camploc::tools {
namespace {

namespace fs = std::filesystem;

struct ImportArgs {
    std::string format;
    std::string input;
    std::string images;
    std::string imageList;
    std::string camera;
    std::string survey;
    std::string recording;
    std::string surveyFrames = "all";
    std::string driveFrames = "all";
    double placeEveryM = 0;
    int placeEveryFrames = 0;
    std::string placePrefix = "place";
    std::string siteName;
    std::vector<double> origin;  ///< latitude, longitude[, height]
    std::string utmZone;
    double rateHz = 0;
    double maxTimeDiffS = 0.01;
};

/// One frame of the imported sequence.
struct SeqFrame {
    fs::path image;                ///< absolute
    std::optional<double> timeS;   ///< seconds, any epoch
    std::optional<SitePose> pose;  ///< site frame
    std::string where;             ///< "file:line" the frame came from, for messages
};

struct Sequence {
    std::string name;
    std::vector<SeqFrame> frames;
    std::optional<CameraIntrinsics> intrinsics;
    localize::GeodeticOrigin origin;
};

[[noreturn]] void importError(const std::string& message) {
    throw std::runtime_error(message);
}

void requireFile(const fs::path& p, const std::string& what) {
    if (!fs::is_regular_file(p)) {
        importError(fmt::format("{}: {} not found", p.string(), what));
    }
}

bool isImageFile(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
    return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".pgm" || e == ".ppm" ||
           e == ".bmp" || e == ".tif" || e == ".tiff";
}

/// The image files of a folder, sorted by name (zero-padded frame numbers
/// sort in frame order).
std::vector<fs::path> listImages(const fs::path& folder) {
    if (!fs::is_directory(folder)) {
        importError(fmt::format("{}: image folder not found", folder.string()));
    }
    std::vector<fs::path> out;
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
        if (e.is_regular_file() && isImageFile(e.path())) {
            out.push_back(fs::absolute(e.path()));
        }
    }
    std::sort(out.begin(), out.end());
    if (out.empty()) {
        importError(fmt::format("{}: no image files (.png, .jpg, .pgm, ...) in the folder",
                                folder.string()));
    }
    return out;
}

/// Whitespace-separated fields of a line; '#' starts a comment.
std::vector<std::string> splitFields(const std::string& line) {
    std::istringstream in(line.substr(0, line.find('#')));
    std::vector<std::string> out;
    std::string f;
    while (in >> f) {
        out.push_back(f);
    }
    return out;
}

double number(const std::string& text, const std::string& where, const std::string& field) {
    const std::optional<double> v = parseFiniteDouble(text);
    if (!v) {
        importError(fmt::format("{}: {}: expected a number, found '{}'", where, field, text));
    }
    return *v;
}

/// Timestamps must increase strictly: a recording's clock never goes back,
/// and an unsorted file usually means two files were concatenated.
void checkSorted(const std::vector<SeqFrame>& frames) {
    for (std::size_t i = 1; i < frames.size(); ++i) {
        if (frames[i].timeS && frames[i - 1].timeS && *frames[i].timeS <= *frames[i - 1].timeS) {
            importError(fmt::format(
                "{}: timestamp {:.6f} s is not after the previous frame's {:.6f} s "
                "({}); timestamps must increase",
                frames[i].where, *frames[i].timeS, *frames[i - 1].timeS, frames[i - 1].where));
        }
    }
}

void checkImagesExist(const std::vector<SeqFrame>& frames) {
    for (const SeqFrame& f : frames) {
        if (!fs::is_regular_file(f.image)) {
            importError(fmt::format("{}: image {} not found", f.where, f.image.string()));
        }
    }
}

CameraIntrinsics readCameraYaml(const fs::path& path) {
    requireFile(path, "camera file");
    return localize::loadSurveyCamera(path).intrinsics;
}

// --- KITTI odometry: image_l/NNNNNN.png, poses.txt, calib.txt[, times.txt] ---

Sequence loadKitti(const fs::path& folder) {
    if (!fs::is_directory(folder)) {
        importError(fmt::format("{}: KITTI sequence folder not found", folder.string()));
    }
    requireFile(folder / "poses.txt", "KITTI poses file");
    requireFile(folder / "calib.txt", "KITTI calibration file");
    Result<localize::PosedDataset> d = localize::loadKittiSequence(folder);
    if (!d) {
        importError(d.error().message);
    }
    // image_l/ in the datasets' copy, image_0/ in KITTI's own layout.
    const fs::path imageFolder =
        fs::is_directory(folder / "image_l") || !fs::is_directory(folder / "image_0")
            ? folder / "image_l"
            : folder / "image_0";
    const std::vector<fs::path> files = listImages(imageFolder);
    if (files.size() != d->images.size()) {
        importError(fmt::format("{}: {} poses, but {} has {} images; expected one pose per image",
                                (folder / "poses.txt").string(), d->images.size(),
                                imageFolder.string(), files.size()));
    }
    Sequence s;
    s.name = d->name;
    s.intrinsics = d->intrinsics;
    std::vector<double> times;
    const fs::path timesPath = folder / "times.txt";
    if (fs::is_regular_file(timesPath)) {
        std::ifstream in(timesPath);
        std::string line;
        int n = 0;
        while (std::getline(in, line)) {
            ++n;
            const std::vector<std::string> f = splitFields(line);
            if (!f.empty()) {
                times.push_back(number(f[0], fmt::format("{}:{}", timesPath.string(), n), "time"));
            }
        }
        if (times.size() != files.size()) {
            importError(fmt::format("{}: {} timestamps for {} images; expected one per image",
                                    timesPath.string(), times.size(), files.size()));
        }
    }
    for (std::size_t i = 0; i < d->images.size(); ++i) {
        SeqFrame f;
        f.image = files[i];
        f.pose = d->images[i].pose;
        f.where = fmt::format("{}:{}", (folder / "poses.txt").string(), i + 1);
        if (!times.empty()) {
            f.timeS = times[i];
            f.where = fmt::format("{}:{}", timesPath.string(), i + 1);
        }
        s.frames.push_back(std::move(f));
    }
    checkImagesExist(s.frames);
    checkSorted(s.frames);
    return s;
}

// --- TUM: "timestamp tx ty tz qx qy qz qw" per line, camera-to-world ---

Sequence loadTum(const ImportArgs& a) {
    const fs::path trajectory = a.input;
    requireFile(trajectory, "TUM trajectory");
    if (a.camera.empty()) {
        importError(
            "import --format tum: give the camera intrinsics with --camera FILE (YAML, "
            "docs/formats.md \"Survey camera\")");
    }
    if (a.images.empty() == a.imageList.empty()) {
        importError("import --format tum: give exactly one of --images DIR and --image-list FILE");
    }
    Sequence s;
    s.name = trajectory.stem().string();
    s.intrinsics = readCameraYaml(a.camera);
    std::ifstream in(trajectory);
    std::string line;
    int n = 0;
    std::vector<cv::Matx33d> rs;
    std::vector<cv::Vec3d> cs;
    while (std::getline(in, line)) {
        ++n;
        const std::vector<std::string> f = splitFields(line);
        if (f.empty()) {
            continue;
        }
        const std::string where = fmt::format("{}:{}", trajectory.string(), n);
        if (f.size() != 8) {
            importError(
                fmt::format("{}: expected 8 fields (timestamp tx ty tz qx qy qz qw), found {}",
                            where, f.size()));
        }
        double v[8];
        static const char* names[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
        for (int k = 0; k < 8; ++k) {
            v[k] = number(f[k], where, names[k]);
        }
        Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        if (q.norm() < 1e-6) {
            importError(fmt::format("{}: the quaternion (qx qy qz qw) is zero", where));
        }
        const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
        rs.emplace_back(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1),
                        r(2, 2));
        cs.emplace_back(v[1], v[2], v[3]);
        SeqFrame fr;
        fr.timeS = v[0];
        fr.where = where;
        s.frames.push_back(std::move(fr));
    }
    if (s.frames.empty()) {
        importError(fmt::format("{}: no poses in the trajectory", trajectory.string()));
    }
    checkSorted(s.frames);
    // The camera convention is KITTI's (x right, y down, z forward), the
    // world's vertical whichever the cameras agree on: levelPoses finds it.
    const std::vector<SitePose> poses = localize::levelPoses(rs, cs);
    for (std::size_t i = 0; i < poses.size(); ++i) {
        s.frames[i].pose = poses[i];
    }
    std::vector<fs::path> images;
    std::vector<std::optional<double>> listTimes;
    std::vector<std::string> listWhere;
    if (!a.images.empty()) {
        images = listImages(a.images);
    } else {
        const fs::path list = a.imageList;
        requireFile(list, "image list");
        std::ifstream li(list);
        int m = 0;
        while (std::getline(li, line)) {
            ++m;
            const std::vector<std::string> f = splitFields(line);
            if (f.empty()) {
                continue;
            }
            const std::string where = fmt::format("{}:{}", list.string(), m);
            if (f.size() > 2) {
                importError(fmt::format("{}: expected 'path' or 'timestamp path', found {} fields",
                                        where, f.size()));
            }
            const fs::path p = f.back();
            images.push_back(fs::absolute(p.is_absolute() ? p : list.parent_path() / p));
            listTimes.push_back(f.size() == 2
                                    ? std::optional<double>(number(f[0], where, "timestamp"))
                                    : std::nullopt);
            listWhere.push_back(where);
        }
    }
    if (images.size() != s.frames.size()) {
        importError(fmt::format("{}: {} poses, but {} holds {} images; expected one pose per image",
                                trajectory.string(), s.frames.size(),
                                a.images.empty() ? a.imageList : a.images, images.size()));
    }
    for (std::size_t i = 0; i < images.size(); ++i) {
        s.frames[i].image = images[i];
        if (i < listTimes.size() && listTimes[i] &&
            std::abs(*listTimes[i] - *s.frames[i].timeS) > a.maxTimeDiffS) {
            importError(
                fmt::format("{}: image timestamp {:.6f} s differs from the pose's {:.6f} s ({}) "
                            "by more than --max-time-diff-s {}",
                            listWhere[i], *listTimes[i], *s.frames[i].timeS, s.frames[i].where,
                            a.maxTimeDiffS));
        }
        if (i < listWhere.size()) {
            s.frames[i].where = listWhere[i];
        }
    }
    checkImagesExist(s.frames);
    return s;
}

// --- CSV: image, timestamp_s, easting_m/northing_m or latitude_deg/longitude_deg, heading_deg ---

Sequence loadCsv(const ImportArgs& a) {
    const fs::path path = a.input;
    requireFile(path, "CSV file");
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line)) {
        importError(fmt::format("{}:1: empty file; expected a header line", path.string()));
    }
    std::vector<std::string> header;
    {
        std::istringstream h(line);
        std::string f;
        while (std::getline(h, f, ',')) {
            f.erase(
                std::remove_if(f.begin(), f.end(), [](char c) { return c == '\r' || c == ' '; }),
                f.end());
            header.push_back(f);
        }
    }
    auto column = [&](const std::string& name) -> int {
        const auto it = std::find(header.begin(), header.end(), name);
        return it == header.end() ? -1 : static_cast<int>(it - header.begin());
    };
    const int cImage = column("image"), cTime = column("timestamp_s"),
              cHeading = column("heading_deg"), cEast = column("easting_m"),
              cNorth = column("northing_m"), cLat = column("latitude_deg"),
              cLon = column("longitude_deg"), cHeight = column("height_m");
    const bool utm = cEast >= 0 && cNorth >= 0;
    const bool geo = cLat >= 0 && cLon >= 0;
    if (cImage < 0 || cTime < 0 || cHeading < 0 || utm == geo) {
        importError(
            fmt::format("{}:1: expected a header with image, timestamp_s, heading_deg and "
                        "either easting_m,northing_m or latitude_deg,longitude_deg "
                        "(optional height_m); found '{}'",
                        path.string(), line));
    }
    int zone = 0;
    bool northp = true;
    if (utm) {
        if (a.utmZone.empty()) {
            importError(
                fmt::format("{}: easting/northing need their zone: give --utm-zone (e.g. 33n, "
                            "or n / s for UPS)",
                            path.string()));
        }
        try {
            GeographicLib::UTMUPS::DecodeZone(a.utmZone, zone, northp);
        } catch (const std::exception& e) {
            importError(fmt::format("--utm-zone '{}': {}", a.utmZone, e.what()));
        }
    }
    struct Row {
        double lat, lon, height, heading;
    };
    std::vector<Row> rows;
    Sequence s;
    s.name = path.stem().string();
    int n = 1;
    while (std::getline(in, line)) {
        ++n;
        if (!line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        if (line.empty() || line[0] == '#') {
            continue;
        }
        const std::string where = fmt::format("{}:{}", path.string(), n);
        std::vector<std::string> f;
        std::istringstream ls(line);
        std::string field;
        while (std::getline(ls, field, ',')) {
            f.push_back(field);
        }
        if (line.back() == ',') {
            f.emplace_back();
        }
        if (f.size() != header.size()) {
            importError(
                fmt::format("{}: {} fields, the header has {}", where, f.size(), header.size()));
        }
        SeqFrame fr;
        const fs::path p = f[cImage];
        fr.image = fs::absolute(p.is_absolute() ? p : path.parent_path() / p);
        fr.timeS = number(f[cTime], where, "timestamp_s");
        fr.where = where;
        Row r{};
        r.heading = number(f[cHeading], where, "heading_deg");
        r.height = cHeight >= 0 ? number(f[cHeight], where, "height_m") : 0.0;
        if (utm) {
            const double e = number(f[cEast], where, "easting_m");
            const double no = number(f[cNorth], where, "northing_m");
            try {
                GeographicLib::UTMUPS::Reverse(zone, northp, e, no, r.lat, r.lon);
            } catch (const std::exception& ex) {
                importError(fmt::format("{}: easting {} northing {} in zone {}: {}", where, e, no,
                                        a.utmZone, ex.what()));
            }
        } else {
            r.lat = number(f[cLat], where, "latitude_deg");
            r.lon = number(f[cLon], where, "longitude_deg");
        }
        rows.push_back(r);
        s.frames.push_back(std::move(fr));
    }
    if (s.frames.empty()) {
        importError(fmt::format("{}: no frames after the header", path.string()));
    }
    checkSorted(s.frames);
    if (a.origin.empty()) {
        s.origin = {rows[0].lat, rows[0].lon, rows[0].height, 0.0};
    }
    const localize::SiteGeodesy geodesy(
        a.origin.empty() ? s.origin
                         : localize::GeodeticOrigin{a.origin[0], a.origin[1],
                                                    a.origin.size() > 2 ? a.origin[2] : 0.0, 0.0});
    const GeographicLib::Geodesic& wgs84 = GeographicLib::Geodesic::WGS84();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        Result<Eigen::Vector2d> p = geodesy.toSite(r.lat, r.lon, r.height);
        // The heading is a true bearing at the frame's own position: a point
        // 1 m along it (geodesic direct problem), taken into the site frame
        // too, gives the yaw there, meridian convergence included.
        double lat2 = 0, lon2 = 0;
        wgs84.Direct(r.lat, r.lon, r.heading, 1.0, lat2, lon2);
        Result<Eigen::Vector2d> q = geodesy.toSite(lat2, lon2, r.height);
        if (!p || !q) {
            importError(
                fmt::format("{}: {}", s.frames[i].where, (!p ? p.error() : q.error()).message));
        }
        SitePose pose;
        pose.xEastM = p->x();
        pose.yNorthM = p->y();
        pose.yawRad = std::atan2(q->y() - p->y(), q->x() - p->x());
        s.frames[i].pose = pose;
    }
    if (!a.camera.empty()) {
        s.intrinsics = readCameraYaml(a.camera);
    }
    checkImagesExist(s.frames);
    return s;
}

// --- a plain image folder or list: no poses ---

Sequence loadImages(const ImportArgs& a) {
    Sequence s;
    std::vector<fs::path> files;
    if (!a.images.empty()) {
        files = listImages(a.images);
        s.name = fs::path(a.images).lexically_normal().filename().string();
        if (s.name.empty()) {
            s.name = fs::path(a.images).lexically_normal().parent_path().filename().string();
        }
    } else if (!a.imageList.empty()) {
        requireFile(a.imageList, "image list");
        std::ifstream in(a.imageList);
        std::string line;
        while (std::getline(in, line)) {
            const std::vector<std::string> f = splitFields(line);
            if (!f.empty()) {
                const fs::path p = f.back();
                files.push_back(
                    fs::absolute(p.is_absolute() ? p : fs::path(a.imageList).parent_path() / p));
            }
        }
        s.name = fs::path(a.imageList).stem().string();
    } else {
        importError("import --format images: give --images DIR or --image-list FILE");
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        SeqFrame f;
        f.image = files[i];
        f.where = files[i].string();
        s.frames.push_back(std::move(f));
    }
    if (!a.camera.empty()) {
        s.intrinsics = readCameraYaml(a.camera);
    }
    checkImagesExist(s.frames);
    return s;
}

// --- frame selection and places ---

/// Indices of the frames a selection names: all, even, odd, or A:B (frames
/// A to B-1; either end may be left out).
std::vector<std::size_t> selectFrames(const std::string& spec, std::size_t count,
                                      const std::string& option) {
    std::vector<std::size_t> out;
    if (spec == "all" || spec == "even" || spec == "odd") {
        for (std::size_t i = 0; i < count; ++i) {
            if (spec == "all" || (i % 2 == 0) == (spec == "even")) {
                out.push_back(i);
            }
        }
        return out;
    }
    const std::size_t colon = spec.find(':');
    if (colon == std::string::npos) {
        importError(
            fmt::format("{} '{}': expected all, even, odd or FIRST:END (frame numbers from 0, "
                        "END excluded)",
                        option, spec));
    }
    const std::string a = spec.substr(0, colon), b = spec.substr(colon + 1);
    const std::optional<std::int64_t> first = a.empty() ? std::int64_t{0} : parseInt64(a);
    const std::optional<std::int64_t> end =
        b.empty() ? static_cast<std::int64_t>(count) : parseInt64(b);
    if (!first || !end || *first < 0 || *end <= *first || *end > static_cast<std::int64_t>(count)) {
        importError(
            fmt::format("{} '{}': expected FIRST:END with 0 <= FIRST < END <= {} (the "
                        "sequence's frame count)",
                        option, spec, count));
    }
    for (auto i = *first; i < *end; ++i) {
        out.push_back(static_cast<std::size_t>(i));
    }
    return out;
}

/// Each frame's place: every N metres along the whole sequence's route (the
/// distance driven from the first frame), or every K frames, or one place.
/// Computed on the whole sequence before the split, so the survey and the
/// drive agree, and two traversals imported apart agree frame by frame.
std::vector<int> placeOfFrames(const Sequence& s, const ImportArgs& a) {
    std::vector<int> place(s.frames.size(), 0);
    if (a.placeEveryM > 0) {
        double along = 0.0;
        for (std::size_t i = 0; i < s.frames.size(); ++i) {
            if (!s.frames[i].pose) {
                importError(
                    fmt::format("--place-every-m: frame {} ({}) has no pose; use "
                                "--place-every-frames for sequences without poses",
                                i, s.frames[i].where));
            }
            if (i > 0) {
                along += std::hypot(s.frames[i].pose->xEastM - s.frames[i - 1].pose->xEastM,
                                    s.frames[i].pose->yNorthM - s.frames[i - 1].pose->yNorthM);
            }
            place[i] = static_cast<int>(std::floor(along / a.placeEveryM));
        }
    } else if (a.placeEveryFrames > 0) {
        for (std::size_t i = 0; i < s.frames.size(); ++i) {
            place[i] = static_cast<int>(i) / a.placeEveryFrames;
        }
    }
    return place;
}

localize::GeodeticOrigin originOf(const Sequence& s, const ImportArgs& a) {
    if (!a.origin.empty()) {
        if (a.origin.size() < 2 || a.origin.size() > 3) {
            importError("--origin: expected LATITUDE,LONGITUDE[,HEIGHT] (degrees, metres)");
        }
        return {a.origin[0], a.origin[1], a.origin.size() > 2 ? a.origin[2] : 0.0, 0.0};
    }
    return s.origin;
}

localize::SiteDescription makeSite(const Sequence& s, const ImportArgs& a,
                                   const std::vector<int>& place,
                                   const std::vector<std::size_t>& surveyFrames) {
    std::vector<int> ids;
    for (std::size_t i : surveyFrames) {
        ids.push_back(place[i]);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<localize::Place> places;
    for (int id : ids) {
        localize::Place p;
        p.id = id;
        p.name = fmt::format("{}-{:03d}", a.placePrefix, id);
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        int posed = 0;
        for (std::size_t i : surveyFrames) {
            if (place[i] == id && s.frames[i].pose) {
                sum += Eigen::Vector2d(s.frames[i].pose->xEastM, s.frames[i].pose->yNorthM);
                ++posed;
            }
        }
        if (posed > 0) {
            p.centroidM = sum / posed;
        }
        places.push_back(std::move(p));
    }
    // The route visits the places in id order: an edge between each pair of
    // consecutive ones.
    std::vector<std::pair<int, int>> edges;
    for (std::size_t k = 1; k < ids.size(); ++k) {
        edges.emplace_back(ids[k - 1], ids[k]);
    }
    return localize::SiteDescription(a.siteName.empty() ? s.name : a.siteName, originOf(s, a),
                                     std::move(places), std::move(edges));
}

cv::Mat readImage(const SeqFrame& f) {
    cv::Mat img = cv::imread(f.image.string(), cv::IMREAD_UNCHANGED);
    if (img.empty()) {
        importError(fmt::format("{}: cannot decode image {}", f.where, f.image.string()));
    }
    if (img.depth() == CV_16U) {
        img.convertTo(img, CV_8U, 1.0 / 256.0);
    }
    if (img.depth() != CV_8U) {
        importError(
            fmt::format("{}: image {} is not 8 or 16 bits per channel", f.where, f.image.string()));
    }
    if (img.channels() == 4) {
        cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
    }
    return img;
}

void writeSurvey(const Sequence& s, const ImportArgs& a, const std::vector<int>& place,
                 const std::vector<std::size_t>& frames) {
    const fs::path out = a.survey;
    if (fs::exists(out) && !fs::is_empty(out)) {
        importError(fmt::format("{}: survey folder exists and is not empty", out.string()));
    }
    fs::create_directories(out);
    const localize::SiteDescription site = makeSite(s, a, place, frames);
    std::vector<localize::SurveyImage> images;
    for (std::size_t i : frames) {
        localize::SurveyImage im;
        // The images stay where they are (absolute paths): a survey of
        // thousands of frames is imported without copying them.
        im.image = s.frames[i].image;
        im.placeId = place[i];
        im.pose = s.frames[i].pose;
        im.conditions = "imported";
        images.push_back(std::move(im));
    }
    localize::saveSurveyManifest(images, out / "manifest.csv");
    localize::saveSiteDescription(site, out / "site.yaml");
    std::string camera = "no camera.yaml (no intrinsics given)";
    if (s.intrinsics) {
        const cv::Mat first = readImage(s.frames[frames.front()]);
        const CameraIntrinsics& k = *s.intrinsics;
        const std::string text = fmt::format(
            "# Imported by camploc import from {}\n"
            "camera:\n  model: pinhole\n  width_px: {}\n  height_px: {}\n  fx_px: {}\n"
            "  fy_px: {}\n  cx_px: {}\n  cy_px: {}\n",
            s.name, first.cols, first.rows, k.fxPx, k.fyPx, k.cxPx, k.cyPx);
        if (Status st = writeFileAtomically(out / "camera.yaml", text); !st) {
            importError(st.error().message);
        }
        camera = "camera.yaml";
    }
    fmt::print("{}: survey of {} images, {} places, {} edges, {}\n", out.string(), images.size(),
               site.placeCount(), site.edges().size(), camera);
}

void writeRecording(const Sequence& s, const ImportArgs& a, const std::vector<int>& place,
                    const std::vector<std::size_t>& frames, const std::vector<int>& surveyPlaces) {
    const bool timed = a.rateHz > 0;
    if (!timed && !s.frames[frames.front()].timeS) {
        importError(
            fmt::format("{}: the sequence has no timestamps; give the frame rate with --rate-hz",
                        a.input.empty() ? a.images : a.input));
    }
    const cv::Mat first = readImage(s.frames[frames.front()]);
    hal::RecordingHeader h;
    h.source = fmt::format("import:{}:{}", a.format, s.name);
    h.widthPx = first.cols;
    h.heightPx = first.rows;
    h.pixelFormat = first.channels() == 1 ? "gray8" : "bgr8";
    h.intrinsics = s.intrinsics;
    h.site = a.siteName.empty() ? s.name : a.siteName;
    if (timed) {
        h.frameRateHz = a.rateHz;
    } else if (frames.size() > 1) {
        h.frameRateHz = static_cast<double>(frames.size() - 1) /
                        (*s.frames[frames.back()].timeS - *s.frames[frames.front()].timeS);
    }
    Result<hal::RecordingWriter> w = hal::RecordingWriter::create(a.recording, h);
    if (!w) {
        importError(w.error().message);
    }
    // The inputs stay where they are, so a recording cut short by a crash is
    // imported again: one sync at the end instead of one per frame.
    w->syncEachFrame = false;
    // Capture times start at 1 s on the recording's clock.
    const MonotonicNs startNs = kNsPerSecond;
    ProgressBar bar;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const SeqFrame& f = s.frames[frames[k]];
        Frame fr;
        fr.image = k == 0 ? first : readImage(f);
        if (fr.image.cols != h.widthPx || fr.image.rows != h.heightPx ||
            fr.image.channels() != first.channels()) {
            importError(
                fmt::format("{}: image {} is {}x{} with {} channel(s), the first frame {}x{} "
                            "with {}; a recording has one size",
                            f.where, f.image.string(), fr.image.cols, fr.image.rows,
                            fr.image.channels(), h.widthPx, h.heightPx, first.channels()));
        }
        fr.sequence = k;
        fr.captureNs = startNs + (timed ? static_cast<MonotonicNs>(std::llround(1e9 * k / a.rateHz))
                                        : secondsToNs(*f.timeS - *s.frames[frames.front()].timeS));
        fr.source = h.source;
        if (f.pose) {
            GroundTruth t;
            t.pose = *f.pose;
            const int id = place[frames[k]];
            t.placeId = std::binary_search(surveyPlaces.begin(), surveyPlaces.end(), id) ? id : -1;
            t.conditions = "imported";
            fr.truth = t;
        } else if (a.placeEveryFrames > 0) {
            GroundTruth t;  // place only: the pose is unknown (all zero)
            t.placeId = place[frames[k]];
            t.conditions = "imported;no-pose";
            fr.truth = t;
        }
        if (Status st = w->append(fr); !st) {
            importError(st.error().message);
        }
        bar("recording", k + 1, frames.size());
    }
    bar.finish();
    if (Status st = w->close(); !st) {
        importError(st.error().message);
    }
    fmt::print("{}: recording of {} frames, {}x{} {}, {:.3f} Hz\n", a.recording, frames.size(),
               h.widthPx, h.heightPx, h.pixelFormat, h.frameRateHz);
}

void runImport(const ImportArgs& a) {
    if (a.survey.empty() && a.recording.empty()) {
        importError("import: give --survey DIR, --recording DIR or both");
    }
    if (a.placeEveryM > 0 && a.placeEveryFrames > 0) {
        importError("import: give at most one of --place-every-m and --place-every-frames");
    }
    Sequence s;
    if (a.format == "kitti") {
        if (a.input.empty()) {
            importError("import --format kitti: give the sequence folder with --input DIR");
        }
        s = loadKitti(a.input);
    } else if (a.format == "tum") {
        if (a.input.empty()) {
            importError("import --format tum: give the trajectory with --input FILE");
        }
        s = loadTum(a);
    } else if (a.format == "csv") {
        if (a.input.empty()) {
            importError("import --format csv: give the CSV file with --input FILE");
        }
        s = loadCsv(a);
    } else {
        s = loadImages(a);
    }
    if (!a.origin.empty() && (a.origin.size() < 2 || a.origin.size() > 3)) {
        importError("--origin: expected LATITUDE,LONGITUDE[,HEIGHT] (degrees, metres)");
    }
    if (!a.camera.empty() && a.format == "kitti") {
        s.intrinsics = readCameraYaml(a.camera);
    }
    fmt::print(stderr, "import: {} frames of {} ({})\n", s.frames.size(), s.name, a.format);
    const std::vector<int> place = placeOfFrames(s, a);
    const std::vector<std::size_t> surveyFrames =
        selectFrames(a.surveyFrames, s.frames.size(), "--survey-frames");
    const std::vector<std::size_t> driveFrames =
        selectFrames(a.driveFrames, s.frames.size(), "--drive-frames");
    int last = 0;
    for (std::size_t i : surveyFrames) {
        last = a.survey.empty() ? last : std::max(last, place[i]);
    }
    for (std::size_t i : driveFrames) {
        last = a.recording.empty() ? last : std::max(last, place[i]);
    }
    if (last > 250) {
        importError(
            fmt::format("place {} along the route: a site holds ids 0..250 (published "
                        "on CAN); cut longer places or import fewer frames",
                        last));
    }
    std::vector<int> surveyPlaces;
    if (!a.survey.empty()) {
        for (std::size_t i : surveyFrames) {
            surveyPlaces.push_back(place[i]);
        }
        writeSurvey(s, a, place, surveyFrames);
    } else {
        surveyPlaces = place;  // no survey: every place along the route counts
    }
    std::sort(surveyPlaces.begin(), surveyPlaces.end());
    surveyPlaces.erase(std::unique(surveyPlaces.begin(), surveyPlaces.end()), surveyPlaces.end());
    if (!a.recording.empty()) {
        writeRecording(s, a, place, driveFrames, surveyPlaces);
    }
}

}  // namespace

void registerImportCommands(CLI::App& app) {
    auto a = std::make_shared<ImportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "import",
        "import a posed image sequence (KITTI odometry, TUM trajectory, GNSS CSV, or a plain "
        "image folder) into a survey folder (manifest.csv, site.yaml, camera.yaml) and/or a "
        "recording; docs/real-video.md");
    cmd->add_option("--format", a->format, "kitti | tum | csv | images")
        ->required()
        ->check(CLI::IsMember({"kitti", "tum", "csv", "images"}));
    cmd->add_option("--input", a->input,
                    "kitti: the sequence folder (image_l/, poses.txt, calib.txt, optional "
                    "times.txt); tum: the trajectory (timestamp tx ty tz qx qy qz qw); csv: the "
                    "CSV file (image,timestamp_s,easting_m,northing_m|latitude_deg,longitude_deg,"
                    "heading_deg[,height_m])");
    cmd->add_option("--images", a->images,
                    "tum, images: folder of images, taken in name order, one per pose");
    cmd->add_option("--image-list", a->imageList,
                    "tum, images: text file, one 'path' or 'timestamp path' per line (paths "
                    "relative to the list), one per pose");
    cmd->add_option("--camera", a->camera,
                    "camera intrinsics (YAML, docs/formats.md \"Survey camera\"); required for "
                    "tum, replaces calib.txt for kitti");
    cmd->add_option("--survey", a->survey,
                    "write a survey folder here (must not exist or be empty); images are "
                    "referenced in place");
    cmd->add_option("--recording", a->recording,
                    "write a recording here (must not exist or be empty); frames are copied");
    cmd->add_option("--survey-frames", a->surveyFrames,
                    "frames for the survey: all, even, odd or FIRST:END (from 0, END excluded)")
        ->capture_default_str();
    cmd->add_option("--drive-frames", a->driveFrames,
                    "frames for the recording: all, even, odd or FIRST:END")
        ->capture_default_str();
    cmd->add_option("--place-every-m", a->placeEveryM,
                    "cut a new place every this many metres along the route (needs poses)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--place-every-frames", a->placeEveryFrames,
                    "cut a new place every this many frames (default: one place)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--place-prefix", a->placePrefix,
                    "place names: PREFIX-000, PREFIX-001, ... (ids 0, 1, ...)")
        ->capture_default_str();
    cmd->add_option("--site-name", a->siteName, "site name (default: the sequence's name)");
    cmd->add_option("--origin", a->origin,
                    "site origin LATITUDE,LONGITUDE[,HEIGHT] (degrees, metres; default: csv the "
                    "first frame, others 0,0,0)")
        ->delimiter(',')
        ->expected(2, 3);
    cmd->add_option("--utm-zone", a->utmZone,
                    "csv with easting_m/northing_m: their UTM zone (e.g. 33n) or UPS (n, s)");
    cmd->add_option("--rate-hz", a->rateHz,
                    "recording frame rate: capture times k / RATE (replaces the timestamps; "
                    "needed when there are none)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--max-time-diff-s", a->maxTimeDiffS,
                    "tum with a timestamped image list: largest image-to-pose time difference")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    cmd->callback([a] { runImport(*a); });
}

}  // namespace camploc::tools
