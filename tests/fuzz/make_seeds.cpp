// Writes the generated seed corpora of the fuzz targets map_file, candump and
// can_command (docs/bench.md, "Fuzzing"):
//
//   build-fuzz/tests/fuzz_make_seeds tests/fuzz/corpus
//
// map_file: tiny but real map files (a four-place site, a topological model
// trained on synthetic descriptors, and one geometric model with a few
// synthetic keypoints), plus a bare geometric model. can_command: sequences
// of command frames as the vehicle controller sends them. candump: a log of
// every protocol message and of the frame kinds the format knows. All of it
// is deterministic (fixed seeds).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <camploc/can/can_protocol.h>
#include <camploc/can/goal_tags.h>
#include <camploc/geometric/geometric.h>
#include <camploc/hal/candump.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/map_file.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_map.h>
#include <camploc/topological/topo_model.h>

namespace fs = std::filesystem;
namespace loc = camploc::localize;
namespace can = camploc::can;

namespace {

constexpr const char* kSite = R"(site:
  name: fuzz-camp
  origin: {latitude_deg: 75.1, longitude_deg: -42.32, height_m: 2900}
places:
  - {id: 1, name: garage, tags: [garage], centroid_m: [0, 0],
     grids: [{name: g1, origin_m: [1, 2], spacing_m: 0.3048, rows: 2, cols: 2, headings: 4}]}
  - {id: 2, name: fuel, tags: [fuel], extent_m: [[0, 0], [4, 0], [4, 3]]}
  - {id: 3, name: tents, tags: [restricted]}
  - {id: 7, name: dome}
edges:
  - [1, 2]
  - [2, 3]
  - [3, 7]
)";

// The value of a result that must succeed; the error's message otherwise.
template <typename T>
T must(camploc::Result<T> r) {
    if (!r) {
        throw std::runtime_error(r.error().message);
    }
    return std::move(r).value();
}

void writeFile(const fs::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
    if (!out) {
        throw std::runtime_error("cannot write " + path.string());
    }
    std::cout << path.string() << ": " << bytes.size() << " bytes\n";
}

loc::TopoModel trainModel(const std::vector<std::string>& descriptors, int pca, std::size_t places,
                          std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<Eigen::MatrixXd> raw;
    std::vector<int> placeOfRow;
    const int perPlace = 4;
    for (std::size_t p = 0; p < places; ++p) {
        for (int i = 0; i < perPlace; ++i) {
            placeOfRow.push_back(static_cast<int>(p));
        }
    }
    for (const std::string& name : descriptors) {
        const int dims = must(loc::parseDescriptorName(name)).size();
        Eigen::MatrixXd m(static_cast<Eigen::Index>(placeOfRow.size()), dims);
        for (Eigen::Index r = 0; r < m.rows(); ++r) {
            for (Eigen::Index c = 0; c < dims; ++c) {
                m(r, c) = 3.0 * placeOfRow[static_cast<std::size_t>(r)] + noise(rng);
            }
        }
        raw.push_back(std::move(m));
    }
    loc::TopoTrainOptions options;
    options.descriptors = descriptors;
    options.pcaComponents = pca;
    options.gmm.components = 1;
    options.threads = 1;
    return must(loc::trainTopoModel(raw, placeOfRow, places, options));
}

loc::GeometricModel geometricModel(std::mt19937& rng, int views, int keypoints) {
    std::uniform_int_distribution<int> byte(0, 255);
    std::uniform_real_distribution<float> px(0.0f, 300.0f);
    std::vector<loc::ReferenceView> refs;
    for (int v = 0; v < views; ++v) {
        loc::ReferenceView view;
        view.pose.xEastM = 1.0 + 0.3 * v;
        view.pose.yNorthM = 2.0;
        view.pose.yawRad = 0.5 * v;
        view.cell = v / 2;
        view.headingBin = v % 2;
        view.features.widthPx = 320;
        view.features.heightPx = 240;
        view.features.descriptors = cv::Mat(keypoints, 128, CV_32F);
        for (int k = 0; k < keypoints; ++k) {
            view.features.keypoints.emplace_back(px(rng), px(rng) * 0.8f, 2.0f + k, 10.0f * k,
                                                 0.01f, k % 3);
            for (int c = 0; c < 128; ++c) {
                view.features.descriptors.at<float>(k, c) = static_cast<float>(byte(rng));
            }
        }
        refs.push_back(std::move(view));
    }
    loc::CameraIntrinsics k{300.0, 300.0, 160.0, 120.0};
    loc::HeadingBins bins{0.0, 3.14159265358979 / 2};
    return loc::GeometricModel(std::move(refs), k, loc::ModelOptions{}, bins);
}

std::string mapFile(const loc::SiteDescription& site, const loc::TopoModel& model,
                    const loc::GeometricModel* geo) {
    loc::MapFileWriter writer;
    if (camploc::Status s = loc::addTopoSections(writer, site, model); !s) {
        throw std::runtime_error(s.error().message);
    }
    if (geo != nullptr) {
        (void)writer.addSection("geo.1", loc::serializeGeometricModel(*geo));
    }
    return writer.serialise();
}

void mapSeeds(const fs::path& dir) {
    std::mt19937 rng(20261215);
    const loc::SiteDescription site = loc::parseSiteDescription(kSite, "fuzz-camp.site.yaml");
    const loc::TopoModel hu = trainModel({"hu-grey"}, 0, site.placeCount(), rng);
    writeFile(dir / "hu-grey.map", mapFile(site, hu, nullptr));
    const loc::TopoModel fused =
        trainModel({"hu-grey", "grey-hist-1x1-b4"}, 2, site.placeCount(), rng);
    const loc::GeometricModel geo = geometricModel(rng, 2, 3);
    writeFile(dir / "fused-pca-geo.map", mapFile(site, fused, &geo));
    writeFile(dir / "bare.geometric", loc::serializeGeometricModel(geometricModel(rng, 3, 2)));
}

void append(std::string& out, const camploc::hal::CanFrame& f) {
    const std::uint8_t flags = static_cast<std::uint8_t>((f.extended ? 0 : 1) | (f.remote ? 2 : 0) |
                                                         (f.error ? 4 : 0) | (f.fd ? 8 : 0));
    for (int i = 0; i < 4; ++i) {
        out.push_back(static_cast<char>((f.id >> (8 * i)) & 0xffu));
    }
    out.push_back(static_cast<char>(flags));
    out.push_back(static_cast<char>(f.length));
    for (int i = 0; i < 8; ++i) {
        out.push_back(static_cast<char>(f.data[static_cast<std::size_t>(i)]));
    }
}

void commandSeeds(const fs::path& dir) {
    const can::ProtocolConfig config;
    auto command = [&](std::uint8_t counter, std::uint8_t code,
                       std::optional<std::uint16_t> argument) {
        can::Command c;
        c.counter = counter;
        c.code = code;
        c.argument = argument;
        return must(can::encode(c, config));
    };
    // Every command in order, counters stepping by one.
    std::string all(1, '\0');
    append(all, command(0, 1, std::nullopt));
    append(all, command(1, 2, 3));
    append(all, command(2, 3, std::nullopt));
    append(all, command(3, 4, std::nullopt));
    append(all, command(4, 5, 0));
    append(all, command(5, 6, can::encodeGoalArgument({can::GoalArgument::Kind::kPlace, 3})));
    append(all, command(6, 6, can::encodeGoalArgument({can::GoalArgument::Kind::kTag, 1})));
    append(all, command(7, 7, std::nullopt));
    writeFile(dir / "every-command", all);
    // A counter wrap, a repeat, a jump, then back in step.
    std::string counters(1, '\0');
    for (std::uint8_t c : {14, 15, 0, 0, 5, 6}) {
        append(counters, command(c, 1, std::nullopt));
    }
    writeFile(dir / "counters", counters);
    // A bad CRC, an unknown code, an argument out of range, a short frame,
    // other traffic, from any controller (first byte odd).
    std::string bad(1, '\1');
    camploc::hal::CanFrame crc = command(0, 1, std::nullopt);
    crc.data[7] ^= 0x5A;
    append(bad, crc);
    append(bad, command(1, 9, std::nullopt));
    append(bad, command(2, 2, 400));
    camploc::hal::CanFrame shortFrame = command(3, 3, std::nullopt);
    shortFrame.length = 5;
    append(bad, shortFrame);
    can::Heartbeat hb;
    append(bad, must(can::encode(hb, config)));
    writeFile(dir / "rejections", bad);
}

void candumpSeeds(const fs::path& dir) {
    const can::ProtocolConfig config;
    std::string log;
    camploc::MonotonicNs t = 1700000000123456000;
    auto line = [&](const camploc::hal::CanFrame& f) {
        log += camploc::hal::formatCandumpLine(f, "can0", t) + "\n";
        t += 100'000'000;
    };
    can::PositionRapid pos{75.1, -42.32};
    line(must(can::encode(pos, config)));
    can::SitePosition site;
    site.xEastM = 12.5;
    site.yNorthM = -3.25;
    line(must(can::encode(site, config)));
    can::Heartbeat hb;
    line(must(can::encode(hb, config)));
    can::Command cmd;
    cmd.code = 1;
    line(must(can::encode(cmd, config)));
    writeFile(dir / "protocol.log", log);
    // The other frame kinds the format knows (candump.h), written by hand.
    writeFile(dir / "frame-kinds.log",
              "(1700000000.123456) can0 123#DEADBEEF\n"
              "(1700000000.223456) can0 123#R\n"
              "(1700000000.323456) vcan1 19FF5080#R8\n"
              "(1700000000.423456) can0 19FF5080##10011223344556677\n"
              "(1700000000.523456) can0 20000004#0004000000000000\n"
              "(1700000000.623456) can0 7FF# T\n"
              "(1700000000.723456) can0 123#11.22.33\r\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 || std::string(argv[1]) == "--help") {
        std::cerr << "usage: fuzz_make_seeds CORPUS_DIR  (writes CORPUS_DIR/{map_file,candump,"
                     "can_command}/...)\n";
        return argc == 2 ? 0 : 2;
    }
    try {
        const fs::path root = argv[1];
        for (const char* target : {"map_file", "candump", "can_command"}) {
            fs::create_directories(root / target);
        }
        mapSeeds(root / "map_file");
        commandSeeds(root / "can_command");
        candumpSeeds(root / "candump");
    } catch (const std::exception& e) {
        std::cerr << "fuzz_make_seeds: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
