// The recording writer on a file system that refuses to grow: the index
// keeps whole lines only and the error names index.tsv. The limit is
// RLIMIT_FSIZE, which makes the kernel cut a write short at a given file
// size (and fail the next one with EFBIG), as a full disk does, without a
// full file system or root.
#include <csignal>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <camploc/hal/recording.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

Frame frameNumber(std::uint64_t seq) {
    Frame f;
    f.image = cv::Mat(24, 32, CV_8UC3, cv::Scalar(static_cast<double>(seq * 10 % 255), 20, 30));
    f.sequence = seq;
    f.captureNs = 1'000'000'000 + static_cast<MonotonicNs>(seq) * 33'333'333;
    GroundTruth t;
    t.pose = SitePose{1.5 + static_cast<double>(seq), -2.25, 0.5};
    t.placeId = 4;
    t.conditions = "overcast;blowing-snow";
    f.truth = t;
    return f;
}

RecordingHeader smallHeader() {
    RecordingHeader h;
    h.source = "test";
    h.widthPx = 32;
    h.heightPx = 24;
    h.frameRateHz = 30.0;
    h.site = "test-camp";
    return h;
}

std::string contentOf(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Lowers the file size limit for its lifetime; SIGXFSZ is ignored so that
/// a write over the limit returns short or fails with EFBIG instead.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        ::getrlimit(RLIMIT_FSIZE, &saved_);
        previous_ = std::signal(SIGXFSZ, SIG_IGN);
        rlimit lowered = saved_;
        lowered.rlim_cur = bytes;
        ok_ = ::setrlimit(RLIMIT_FSIZE, &lowered) == 0;
    }
    ~FileSizeLimit() {
        ::setrlimit(RLIMIT_FSIZE, &saved_);
        std::signal(SIGXFSZ, previous_);
    }
    bool ok() const { return ok_; }

private:
    rlimit saved_{};
    void (*previous_)(int) = nullptr;
    bool ok_ = false;
};

TEST(RecordingWriter, AnIndexLineCutShortIsCutBackAndTheErrorNamesTheIndex) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("camploc-rec-fsize-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    const std::filesystem::path index = dir / "index.tsv";
    Result<RecordingWriter> w = RecordingWriter::create(dir, smallHeader());
    ASSERT_TRUE(w.ok()) << w.error().message;
    // Enough lines first that the index is longer than any one image.
    for (std::uint64_t i = 0; i < 20; ++i) {
        ASSERT_TRUE(w->append(frameNumber(i)).ok());
    }
    const std::string whole = contentOf(index);
    ASSERT_EQ(whole.back(), '\n');
    for (const auto& e : std::filesystem::directory_iterator(dir / "frames")) {
        ASSERT_LT(e.file_size(), whole.size() / 2)
            << e.path() << ": expected every image smaller than half the index";
    }
    Status s;
    {
        // Room for half of the next index line only.
        FileSizeLimit limit(whole.size() + 40);
        ASSERT_TRUE(limit.ok()) << "setrlimit(RLIMIT_FSIZE) failed";
        s = w->append(frameNumber(20));
    }
    ASSERT_FALSE(s.ok()) << "expected the append to fail when the index cannot grow";
    EXPECT_THAT(s.error().message, HasSubstr(index.string()))
        << "expected the error to name the index file";
    EXPECT_EQ(contentOf(index), whole)
        << "expected the partial index line cut back to the last whole line";
    EXPECT_EQ(w->framesWritten(), 20u) << "expected the failed frame not counted";
    // The writer goes on once there is room again, and the index stays valid.
    ASSERT_TRUE(w->append(frameNumber(21)).ok());
    ASSERT_TRUE(w->close().ok());
    Result<RecordingReader> r = RecordingReader::open(dir);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->warnings().empty()) << "expected no torn line: " << r->warnings().front();
    EXPECT_EQ(r->entries().size(), 21u);
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace camploc::hal
