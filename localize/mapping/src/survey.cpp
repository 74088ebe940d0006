#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/core/parse.h>
#include <camploc/mapping/survey.h>

namespace camploc::localize {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> out;
    std::string field;
    std::istringstream s(line);
    while (std::getline(s, field, ',')) {
        out.push_back(field);
    }
    if (!line.empty() && line.back() == ',') {
        out.emplace_back();
    }
    return out;
}

struct LineReader {
    std::string file;
    int line;

    [[noreturn]] void fail(const char* column, const std::string& expected,
                           const std::string& found) const {
        throw std::runtime_error(
            fmt::format("{}:{}: {}: expected {}, found '{}'", file, line, column, expected, found));
    }
    double number(const char* column, const std::string& text, double min, double max) const {
        const std::optional<double> v = parseFiniteDouble(text);
        if (!v || *v < min || *v > max) {
            fail(column, fmt::format("a number in [{}, {}]", min, max), text);
        }
        return *v;
    }
    int integer(const char* column, const std::string& text, int min, int max) const {
        const std::optional<std::int64_t> v = parseInt64(text);
        if (!v || *v < min || *v > max) {
            fail(column, fmt::format("a whole number in [{}, {}]", min, max), text);
        }
        return static_cast<int>(*v);
    }
};

}  // namespace

SurveyManifest loadSurveyManifest(const std::filesystem::path& path) {
    Result<std::string> text = readFile(path);
    if (!text) {
        throw std::runtime_error(text.error().message);
    }
    SurveyManifest manifest;
    manifest.folder = path.parent_path();
    std::istringstream in(*text);
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        if (lineNo == 1) {
            if (line != kSurveyManifestHeader) {
                throw std::runtime_error(fmt::format("{}:1: expected the header '{}', found '{}'",
                                                     path.string(), kSurveyManifestHeader, line));
            }
            continue;
        }
        if (line.empty()) {
            continue;
        }
        const LineReader r{path.string(), lineNo};
        const std::vector<std::string> f = splitCsv(line);
        if (f.size() != 9) {
            throw std::runtime_error(
                fmt::format("{}:{}: expected 9 comma-separated fields, found {}", path.string(),
                            lineNo, f.size()));
        }
        SurveyImage img;
        if (f[0].empty()) {
            r.fail("image", "a file path", f[0]);
        }
        img.image = f[0];
        img.placeId = r.integer("place_id", f[1], 0, 250);
        const bool anyPose = !f[2].empty() || !f[3].empty() || !f[4].empty();
        if (anyPose) {
            SitePose p;
            p.xEastM = r.number("x_m", f[2], -1e6, 1e6);
            p.yNorthM = r.number("y_m", f[3], -1e6, 1e6);
            p.yawRad = wrapAngleRad(degToRad(r.number("yaw_deg", f[4], -720.0, 720.0)));
            img.pose = p;
        }
        const bool anyGrid = !f[5].empty() || !f[6].empty() || !f[7].empty();
        if (anyGrid) {
            SurveyGridLabel g;
            if (f[5].empty()) {
                r.fail("grid", "a grid name (cell and heading_bin are set)", f[5]);
            }
            g.grid = f[5];
            g.cell = r.integer("cell", f[6], 0, 9999);
            g.headingBin = r.integer("heading_bin", f[7], 0, 359);
            img.gridLabel = g;
        }
        img.conditions = f[8];
        manifest.images.push_back(std::move(img));
    }
    if (lineNo == 0) {
        throw std::runtime_error(fmt::format("{}: empty file, expected the header '{}'",
                                             path.string(), kSurveyManifestHeader));
    }
    return manifest;
}

std::string formatSurveyManifest(const std::vector<SurveyImage>& images) {
    std::string out = std::string(kSurveyManifestHeader) + "\n";
    auto plain = [](const std::string& s, const char* what) {
        if (s.find_first_of(",\n\r") != std::string::npos) {
            throw std::invalid_argument(
                fmt::format("survey {} '{}' contains a comma or line break", what, s));
        }
        return s;
    };
    for (const SurveyImage& img : images) {
        out += plain(img.image.string(), "image path");
        out += fmt::format(",{},", img.placeId);
        if (img.pose) {
            out += fmt::format("{:.6f},{:.6f},{:.6f},", img.pose->xEastM, img.pose->yNorthM,
                               radToDeg(img.pose->yawRad));
        } else {
            out += ",,,";
        }
        if (img.gridLabel) {
            out += fmt::format("{},{},{},", plain(img.gridLabel->grid, "grid name"),
                               img.gridLabel->cell, img.gridLabel->headingBin);
        } else {
            out += ",,,";
        }
        out += plain(img.conditions, "conditions");
        out += '\n';
    }
    return out;
}

void saveSurveyManifest(const std::vector<SurveyImage>& images, const std::filesystem::path& path) {
    if (Status s = writeFileAtomically(path, formatSurveyManifest(images)); !s) {
        throw std::runtime_error(s.error().message);
    }
}

}  // namespace camploc::localize
