#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <camploc/hal/recording.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

std::filesystem::path tempDir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() /
             ("camploc-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    return d;
}

Frame makeFrame(std::uint64_t seq, bool withTruth) {
    Frame f;
    f.image = cv::Mat(24, 32, CV_8UC3, cv::Scalar(static_cast<double>(seq * 10 % 255), 20, 30));
    f.image.at<cv::Vec3b>(3, 4) = cv::Vec3b(255, 0, 7);
    f.sequence = seq;
    f.captureNs = 1'000'000'000 + static_cast<MonotonicNs>(seq) * 33'333'333;
    if (withTruth) {
        GroundTruth t;
        t.pose = SitePose{1.5 + static_cast<double>(seq), -2.25, degToRad(30.0)};
        t.placeId = 4;
        t.conditions = "overcast;blowing-snow";
        f.truth = t;
    }
    return f;
}

RecordingHeader header() {
    RecordingHeader h;
    h.source = "test";
    h.widthPx = 32;
    h.heightPx = 24;
    h.frameRateHz = 30.0;
    h.intrinsics = CameraIntrinsics{300.0, 300.0, 16.0, 12.0};
    h.site = "test-camp";
    return h;
}

TEST(Recording, IndexLineRoundTripsWithAndWithoutTruth) {
    RecordingEntry e;
    e.sequence = 42;
    e.captureNs = 123456789012;
    e.file = "frames/00000042.png";
    const Result<RecordingEntry> plain = parseIndexLine(formatIndexLine(e));
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    EXPECT_EQ(plain->sequence, 42u);
    EXPECT_EQ(plain->captureNs, 123456789012);
    EXPECT_FALSE(plain->truth.has_value());
    e.truth = GroundTruth{SitePose{3.0, 4.0, degToRad(-90.0)}, 12, "whiteout"};
    const Result<RecordingEntry> t = parseIndexLine(formatIndexLine(e));
    ASSERT_TRUE(t.ok()) << t.error().message;
    ASSERT_TRUE(t->truth.has_value());
    EXPECT_NEAR(t->truth->pose.xEastM, 3.0, 1e-6);
    EXPECT_NEAR(radToDeg(t->truth->pose.yawRad), -90.0, 1e-6);
    EXPECT_EQ(t->truth->placeId, 12);
    EXPECT_EQ(t->truth->conditions, "whiteout");
}

TEST(Recording, CorruptedLineFailsItsCrc) {
    RecordingEntry e;
    e.sequence = 1;
    e.file = "frames/00000001.png";
    std::string line = formatIndexLine(e);
    line[0] = '7';
    const Result<RecordingEntry> r = parseIndexLine(line);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message, "CRC mismatch");
}

TEST(Recording, WritesAndReadsFramesLosslessly) {
    const auto dir = tempDir("rec");
    {
        Result<RecordingWriter> w = RecordingWriter::create(dir, header());
        ASSERT_TRUE(w.ok()) << w.error().message;
        for (std::uint64_t i = 0; i < 5; ++i) {
            ASSERT_TRUE(w->append(makeFrame(i, i != 2)).ok());
        }
        ASSERT_TRUE(w->close().ok());
        EXPECT_EQ(w->framesWritten(), 5u);
    }
    Result<RecordingReader> r = RecordingReader::open(dir);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->warnings().empty());
    ASSERT_EQ(r->entries().size(), 5u);
    EXPECT_EQ(r->header().site, "test-camp");
    ASSERT_TRUE(r->header().intrinsics.has_value());
    EXPECT_DOUBLE_EQ(r->header().intrinsics->fxPx, 300.0);
    for (std::size_t i = 0; i < 5; ++i) {
        Result<Frame> f = r->loadFrame(i);
        ASSERT_TRUE(f.ok()) << f.error().message;
        const Frame expected = makeFrame(i, i != 2);
        EXPECT_EQ(cv::norm(f->image, expected.image, cv::NORM_INF), 0.0)
            << "PNG frames must come back byte for byte";
        EXPECT_EQ(f->captureNs, expected.captureNs);
        EXPECT_EQ(f->truth.has_value(), i != 2);
    }
    EXPECT_FALSE(RecordingWriter::create(dir, header()).ok())
        << "an existing recording must never be overwritten";
    std::filesystem::remove_all(dir);
}

TEST(Recording, WithoutPerFrameSyncsTheSameRecordingIsWritten) {
    const auto dir = tempDir("rec-nosync");
    {
        Result<RecordingWriter> w = RecordingWriter::create(dir, header());
        ASSERT_TRUE(w.ok()) << w.error().message;
        w->syncEachFrame = false;
        RecordingWriter moved = std::move(*w);
        for (std::uint64_t i = 0; i < 4; ++i) {
            ASSERT_TRUE(moved.append(makeFrame(i, true)).ok());
        }
        ASSERT_TRUE(moved.close().ok());
    }
    Result<RecordingReader> r = RecordingReader::open(dir);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->warnings().empty());
    ASSERT_EQ(r->entries().size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        Result<Frame> f = r->loadFrame(i);
        ASSERT_TRUE(f.ok()) << f.error().message;
        EXPECT_EQ(cv::norm(f->image, makeFrame(i, true).image, cv::NORM_INF), 0.0)
            << "frame " << i << " must come back byte for byte";
    }
    for (const auto& e : std::filesystem::directory_iterator(dir / "frames")) {
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos)
            << "expected no temporary files, found " << e.path();
    }
    std::filesystem::remove_all(dir);
}

TEST(Recording, TruncatedIndexStopsAtLastCompleteFrameWithAWarning) {
    const auto dir = tempDir("rec-trunc");
    {
        Result<RecordingWriter> w = RecordingWriter::create(dir, header());
        ASSERT_TRUE(w.ok());
        for (std::uint64_t i = 0; i < 4; ++i) {
            ASSERT_TRUE(w->append(makeFrame(i, true)).ok());
        }
    }
    // Simulate power loss in the middle of writing the last line.
    const auto index = dir / "index.tsv";
    const auto size = std::filesystem::file_size(index);
    std::filesystem::resize_file(index, size - 10);
    Result<RecordingReader> r = RecordingReader::open(dir);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->entries().size(), 3u) << "the half-written fourth line must not be trusted";
    ASSERT_EQ(r->warnings().size(), 1u);
    EXPECT_THAT(r->warnings()[0], HasSubstr("index.tsv:5: incomplete last line"));
    std::filesystem::remove_all(dir);
}

TEST(Recording, CorruptImageAndMissingHeaderAreClearErrors) {
    const auto dir = tempDir("rec-corrupt");
    {
        Result<RecordingWriter> w = RecordingWriter::create(dir, header());
        ASSERT_TRUE(w.ok());
        ASSERT_TRUE(w->append(makeFrame(0, false)).ok());
    }
    {
        std::ofstream f(dir / "frames/00000000.png", std::ios::trunc);
        f << "not a png";
    }
    Result<RecordingReader> r = RecordingReader::open(dir);
    ASSERT_TRUE(r.ok());
    Result<Frame> f = r->loadFrame(0);
    ASSERT_FALSE(f.ok());
    EXPECT_EQ(f.error().code, ErrorCode::kCorrupt);
    EXPECT_THAT(f.error().message, HasSubstr("00000000.png: cannot decode the image"));
    std::filesystem::remove(dir / "recording.yaml");
    Result<RecordingReader> none = RecordingReader::open(dir);
    ASSERT_FALSE(none.ok());
    EXPECT_THAT(none.error().message, HasSubstr("is not a recording"));
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace camploc::hal
