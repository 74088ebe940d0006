#include <filesystem>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <camploc/core/files.h>
#include <camploc/mapping/topo_build.h>
#include <camploc/site/map_file.h>
#include <camploc/topological/topo_model.h>

namespace camploc::localize {
namespace {

using ::testing::HasSubstr;

std::string sampleFile() {
    MapFileWriter w;
    EXPECT_TRUE(w.addSection("site", "site:\n  name: x\n").ok());
    EXPECT_TRUE(w.addSection("topo.blob", std::string(1000, '\x7f')).ok());
    EXPECT_TRUE(w.addSection("geo.future", "").ok());
    return w.serialise();
}

TEST(MapFile, RoundTrip) {
    const std::filesystem::path path =
        std::filesystem::path(testing::TempDir()) / "map_file_round_trip.map";
    MapFileWriter w;
    ASSERT_TRUE(w.addSection("site", "hello").ok());
    ASSERT_TRUE(w.addSection("topo.pca", std::string("\0\1\2", 3)).ok());
    ASSERT_TRUE(w.write(path).ok());
    Result<MapFileReader> r = MapFileReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(*r->section("site"), "hello");
    EXPECT_EQ(*r->section("topo.pca"), std::string("\0\1\2", 3));
    EXPECT_EQ(r->sectionNames().size(), 2u);
    Result<std::string_view> missing = r->section("geo.views");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(missing.error().message, HasSubstr("geo.views"));
    EXPECT_THAT(missing.error().message, HasSubstr("map_file_round_trip.map"));
    std::filesystem::remove(path);
    EXPECT_FALSE(w.addSection("", "x").ok()) << "empty section name";
    EXPECT_FALSE(w.addSection("a b", "x").ok()) << "space in section name";
}

TEST(MapFile, CorruptByteNamesTheSection) {
    std::string bytes = sampleFile();
    const std::size_t at = bytes.find(std::string(1000, '\x7f')) + 500;
    bytes[at] = '\x00';
    Result<MapFileReader> r = MapFileReader::parse(bytes, "camp.map");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
    EXPECT_THAT(r.error().message, HasSubstr("camp.map"));
    EXPECT_THAT(r.error().message, HasSubstr("topo.blob"));
}

TEST(MapFile, EveryTruncationAndEveryFlippedByteIsAnError) {
    const std::string bytes = sampleFile();
    for (std::size_t n = 0; n < bytes.size(); n += 7) {
        EXPECT_FALSE(MapFileReader::parse(bytes.substr(0, n), "t.map").ok())
            << "truncated to " << n << " bytes must be refused";
    }
    for (std::size_t i = 0; i < bytes.size(); i += 13) {
        std::string b = bytes;
        b[i] = static_cast<char>(b[i] ^ 0x5a);
        EXPECT_FALSE(MapFileReader::parse(b, "t.map").ok()) << "flipped byte " << i;
    }
}

TEST(MapFile, WrongVersionAndMagic) {
    std::string bytes = sampleFile();
    std::string v2 = bytes;
    v2[8] = 2;
    Result<MapFileReader> r = MapFileReader::parse(v2, "old.map");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
    EXPECT_THAT(r.error().message, HasSubstr("version 2"));
    std::string bad = bytes;
    bad[0] = 'X';
    r = MapFileReader::parse(bad, "x.map");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.error().message, HasSubstr("not a camploc map file"));
    Result<MapFileReader> none = MapFileReader::open("/nonexistent/dir/none.map");
    EXPECT_FALSE(none.ok());
}

TEST(TopoModel, RoundTripThroughTheMapFileGivesTheSameLikelihoods) {
    // Three places of random images with different brightness.
    std::mt19937 rng(4);
    std::vector<cv::Mat> images;
    std::vector<int> place;
    for (int p = 0; p < 3; ++p) {
        for (int i = 0; i < 30; ++i) {
            cv::Mat m(48, 64, CV_8UC3);
            cv::randn(m, cv::Scalar(60 + 60 * p, 100, 200 - 50 * p), cv::Scalar(20, 20, 20));
            images.push_back(m);
            place.push_back(p);
        }
    }
    TopoTrainOptions o;
    o.descriptors = {"colour-hist-1x1-64", "hu-grey", "grey-hist-1x1-b32-norm"};
    o.weights = {1.0, 0.5, 0.25};
    o.gmm.components = 2;
    std::vector<DescriptorConfig> cfgs;
    for (const std::string& n : o.descriptors) {
        cfgs.push_back(*parseDescriptorName(n));
    }
    const ImageLoader load = [&](std::size_t i) -> Result<cv::Mat> { return images[i]; };
    Result<std::vector<Eigen::MatrixXd>> raw1 = extractDescriptors(cfgs, images.size(), load, 1);
    Result<std::vector<Eigen::MatrixXd>> raw2 = extractDescriptors(cfgs, images.size(), load, 2);
    ASSERT_TRUE(raw1.ok() && raw2.ok());
    EXPECT_EQ(((*raw1)[0] - (*raw2)[0]).cwiseAbs().maxCoeff(), 0.0)
        << "descriptors must not depend on the thread count";
    Result<TopoModel> model = trainTopoModel(*raw1, place, 3, o);
    ASSERT_TRUE(model.ok()) << model.error().message;
    MapFileWriter w;
    ASSERT_TRUE(model->writeSections(w).ok());
    Result<MapFileReader> r = MapFileReader::parse(w.serialise(), "m.map");
    ASSERT_TRUE(r.ok()) << r.error().message;
    Result<TopoModel> loaded = TopoModel::readSections(*r, 3);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    ASSERT_EQ(loaded->channels().size(), 3u);
    EXPECT_TRUE(loaded->channels()[2].descriptor.normalise) << "the -norm flag is stored";
    EXPECT_FALSE(loaded->channels()[0].descriptor.normalise);
    for (int i : {0, 45, 89}) {
        const std::vector<double> a = *model->logLikelihoods(images[static_cast<std::size_t>(i)]);
        const std::vector<double> b = *loaded->logLikelihoods(images[static_cast<std::size_t>(i)]);
        ASSERT_EQ(a.size(), 3u);
        for (std::size_t p = 0; p < 3; ++p) {
            EXPECT_DOUBLE_EQ(a[p], b[p]) << "image " << i << " place " << p;
        }
        EXPECT_EQ(std::max_element(a.begin(), a.end()) - a.begin(), i / 30)
            << "image " << i << " should be most likely at its own place";
    }
    EXPECT_FALSE(TopoModel::readSections(*r, 4).ok()) << "place count must match the site";
    // An all-white frame is explained by no place.
    const cv::Mat white(48, 64, CV_8UC3, cv::Scalar(255, 255, 255));
    EXPECT_TRUE(model->isOutlier(*model->logLikelihoods(white))) << "whiteout must be an outlier";
    EXPECT_FALSE(model->isOutlier(*model->logLikelihoods(images[5])));
}

/// The map's topo sections with their version field (the first u32 of each)
/// set to `version`, as an older map builder wrote them.
std::string withTopoVersion(const MapFileReader& r, std::uint32_t version) {
    MapFileWriter w;
    for (const std::string& name : r.sectionNames()) {
        std::string bytes(*r.section(name));
        if (name.rfind("topo.", 0) == 0) {
            for (int b = 0; b < 4; ++b) {
                bytes[static_cast<std::size_t>(b)] = static_cast<char>((version >> (8 * b)) & 0xff);
            }
        }
        EXPECT_TRUE(w.addSection(name, bytes).ok());
    }
    return w.serialise();
}

TEST(TopoModel, HogChannelRoundTripsAndOlderSectionVersionsStillLoad) {
    std::mt19937 rng(5);
    std::vector<cv::Mat> images;
    std::vector<int> place;
    for (int p = 0; p < 2; ++p) {
        for (int i = 0; i < 20; ++i) {
            cv::Mat m(60, 160, CV_8UC3, cv::Scalar(200, 200, 200));
            // Place 0: vertical bars; place 1: horizontal bars.
            for (int k = 0; k < 5; ++k) {
                const int at = 10 + 30 * k + static_cast<int>(rng() % 5);
                cv::rectangle(m, p == 0 ? cv::Rect(at, 0, 8, 60) : cv::Rect(0, at % 55, 160, 4),
                              cv::Scalar(40, 40, 40), -1);
            }
            images.push_back(m);
            place.push_back(p);
        }
    }
    const ImageLoader load = [&](std::size_t i) -> Result<cv::Mat> { return images[i]; };
    const auto train = [&](const std::vector<std::string>& names) {
        TopoTrainOptions o;
        o.descriptors = names;
        o.gmm.components = 1;
        o.pcaComponents = 5;
        std::vector<DescriptorConfig> cfgs;
        for (const std::string& n : names) {
            cfgs.push_back(*parseDescriptorName(n));
        }
        Result<std::vector<Eigen::MatrixXd>> raw = extractDescriptors(cfgs, images.size(), load, 1);
        EXPECT_TRUE(raw.ok());
        Result<TopoModel> m = trainTopoModel(*raw, place, 2, o);
        EXPECT_TRUE(m.ok()) << m.error().message;
        MapFileWriter w;
        EXPECT_TRUE(m->writeSections(w).ok());
        return std::pair{std::move(m).value(), w.serialise()};
    };
    // The current version with a HOG channel fused with a histogram.
    const auto [hogModel, hogBytes] = train({"grey-hist-1x1-b32", "hog-64x24-c8"});
    Result<MapFileReader> r = MapFileReader::parse(hogBytes, "hog.map");
    ASSERT_TRUE(r.ok()) << r.error().message;
    Result<TopoModel> loaded = TopoModel::readSections(*r, 2);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    ASSERT_EQ(loaded->channels().size(), 2u);
    EXPECT_EQ(loaded->channels()[1].descriptor.name(), "hog-64x24-c8");
    const std::vector<double> a = *hogModel.logLikelihoods(images[25]);
    const std::vector<double> b = *loaded->logLikelihoods(images[25]);
    for (std::size_t p = 0; p < 2; ++p) {
        EXPECT_DOUBLE_EQ(a[p], b[p]) << "place " << p;
    }
    EXPECT_GT(b[1], b[0]) << "horizontal bars are place 1";
    // The same sections marked version 2 (before HOG existed): the HOG kind
    // is refused with a clear error.
    Result<MapFileReader> r2 = MapFileReader::parse(withTopoVersion(*r, 2), "v2.map");
    ASSERT_TRUE(r2.ok());
    Result<TopoModel> refused = TopoModel::readSections(*r2, 2);
    ASSERT_FALSE(refused.ok()) << "a version-2 map cannot hold a HOG channel";
    EXPECT_THAT(refused.error().message, HasSubstr("out of range"));
    // A map without HOG written as versions 1 and 2 still loads (version 1
    // has no -norm flag byte, so only a model without -norm is rewritten).
    const auto [histModel, histBytes] = train({"grey-hist-1x1-b32"});
    Result<MapFileReader> rh = MapFileReader::parse(histBytes, "hist.map");
    ASSERT_TRUE(rh.ok());
    Result<MapFileReader> v2 = MapFileReader::parse(withTopoVersion(*rh, 2), "v2.map");
    ASSERT_TRUE(v2.ok());
    Result<TopoModel> old = TopoModel::readSections(*v2, 2);
    ASSERT_TRUE(old.ok()) << "version 2 must still load: " << old.error().message;
    EXPECT_DOUBLE_EQ(old->logLikelihoods(images[3])->at(0),
                     histModel.logLikelihoods(images[3])->at(0));
    // A -soft channel round-trips (version 4) and gives the same likelihoods.
    const auto [softModel, softBytes] = train({"colour-hist-1x1-b32-hsv-norm-soft"});
    Result<MapFileReader> rs = MapFileReader::parse(softBytes, "soft.map");
    ASSERT_TRUE(rs.ok());
    Result<TopoModel> softLoaded = TopoModel::readSections(*rs, 2);
    ASSERT_TRUE(softLoaded.ok()) << softLoaded.error().message;
    EXPECT_EQ(softLoaded->channels()[0].descriptor.name(), "colour-hist-1x1-b32-hsv-norm-soft");
    EXPECT_DOUBLE_EQ(softLoaded->logLikelihoods(images[3])->at(1),
                     softModel.logLikelihoods(images[3])->at(1));
    Result<MapFileReader> v5 = MapFileReader::parse(withTopoVersion(*rh, 5), "v5.map");
    ASSERT_TRUE(v5.ok());
    Result<TopoModel> future = TopoModel::readSections(*v5, 2);
    ASSERT_FALSE(future.ok()) << "a newer version than this build knows is refused";
    EXPECT_THAT(future.error().message,
                HasSubstr("section 'topo.descriptors': version 5 is newer than this build reads "
                          "(1 to 4); update camploc"));
}

}  // namespace
}  // namespace camploc::localize
