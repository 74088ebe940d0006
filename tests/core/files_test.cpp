#include <cerrno>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include <camploc/core/files.h>

namespace camploc {
namespace {

TEST(Files, AtomicWriteReplacesWholeFileAndLeavesNoTemporary) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("camploc-files-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "a.txt";
    ASSERT_TRUE(writeFileAtomically(path, "first").ok());
    ASSERT_TRUE(writeFileAtomically(path, "second version").ok());
    Result<std::string> text = readFile(path);
    ASSERT_TRUE(text.ok());
    EXPECT_EQ(*text, "second version");
    int files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) {
        ++files;
    }
    EXPECT_EQ(files, 1) << "the temporary file must be renamed away";
    std::filesystem::remove_all(dir);
}

TEST(Files, ErrorsNameTheFile) {
    const Status s = writeFileAtomically("/nonexistent-dir/x.txt", "x");
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/nonexistent-dir/x.txt"), std::string::npos)
        << s.error().message;
    const Result<std::string> r = readFile("/nonexistent-dir/y.txt");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("/nonexistent-dir/y.txt"), std::string::npos);
}

TEST(Files, AtomicWriteToDevFullFailsWithEnospcAndLeavesTheDevice) {
    // /dev/full fails every write with ENOSPC; as root the old code renamed a
    // temporary file over it.
    const Status s = writeFileAtomically("/dev/full", "some bytes");
    ASSERT_FALSE(s.ok()) << "expected a write to /dev/full to fail";
    EXPECT_NE(s.error().message.find("/dev/full: write failed: No space left on device"),
              std::string::npos)
        << "expected the path, the call and strerror(ENOSPC), got: " << s.error().message;
    EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"))
        << "expected /dev/full to stay a character device";
    EXPECT_TRUE(writeFileAtomically("/dev/null", "discarded").ok())
        << "expected a write to /dev/null to succeed in place";
}

// A file in memory whose writes fail on demand: -1 with an errno, or a short
// write of a few bytes (the disk filling up in the middle of a line).
class ScriptedFile final : public AppendFile {
public:
    struct Script {
        std::string content;
        std::vector<ssize_t> writes;  ///< per write call: -1 fail (ENOSPC), -2 all, n bytes
        std::size_t calls = 0;
        bool failOpen = false;
        bool failTruncate = false;
    };
    explicit ScriptedFile(Script& s) : s_(s) {}
    off_t open() override {
        if (s_.failOpen) {
            errno = EACCES;
            return -1;
        }
        return static_cast<off_t>(s_.content.size());
    }
    ssize_t write(std::string_view data) override {
        const ssize_t plan = s_.calls < s_.writes.size() ? s_.writes[s_.calls] : -2;
        ++s_.calls;
        if (plan == -1) {
            errno = ENOSPC;
            return -1;
        }
        const std::size_t n = plan == -2 ? data.size() : static_cast<std::size_t>(plan);
        s_.content.append(data.substr(0, n));
        return static_cast<ssize_t>(n);
    }
    int truncate(off_t size) override {
        if (s_.failTruncate) {
            errno = EIO;
            return -1;
        }
        s_.content.resize(static_cast<std::size_t>(size));
        return 0;
    }
    void close() override {}

private:
    Script& s_;
};

constexpr std::int64_t kSecond = 1'000'000'000;

TEST(LineAppender, APartialWriteIsCutBackToTheLastWholeLine) {
    ScriptedFile::Script script;
    script.writes = {-2, 5};  // the second line: 5 bytes, then the disk is full
    LineAppender log("mem.log", std::make_unique<ScriptedFile>(script), kSecond);
    ASSERT_TRUE(log.append("line one\n", 0).ok());
    const Status s = log.append("line two\n", 1);
    ASSERT_FALSE(s.ok()) << "expected a short write to be reported";
    EXPECT_NE(s.error().message.find("mem.log: write failed: No space left on device"),
              std::string::npos)
        << s.error().message;
    EXPECT_EQ(script.content, "line one\n") << "expected the torn line to be cut off";
    EXPECT_TRUE(log.status().failing);
    EXPECT_EQ(log.status().linesLost, 1u);
}

TEST(LineAppender, RetriesOncePerIntervalAndRecoversWithOnlyWholeLines) {
    ScriptedFile::Script script;
    script.writes = {-2, 3, -1};  // one line, a torn one, a failed retry, then room again
    script.failTruncate = true;   // the first cut fails too: it is retried before writing
    LineAppender log("mem.log", std::make_unique<ScriptedFile>(script), kSecond);
    ASSERT_TRUE(log.append("a\n", 0).ok());
    EXPECT_FALSE(log.append("bbbbbb\n", 10).ok());
    EXPECT_EQ(script.content, "a\nbbb") << "the scripted cut failed";
    script.failTruncate = false;
    // Ten lines a second for 0.9 s: dropped without touching the file.
    for (int i = 1; i < 10; ++i) {
        EXPECT_FALSE(log.append("c\n", 10 + i * kSecond / 10).ok());
    }
    EXPECT_EQ(script.calls, 2u) << "expected no write until a second after the failure";
    // A second later: the torn line is cut, the write fails (ENOSPC) again.
    EXPECT_FALSE(log.append("d\n", 10 + kSecond).ok());
    EXPECT_EQ(script.calls, 3u);
    EXPECT_EQ(script.content, "a\n") << "expected the retry to cut the torn line first";
    // Another second: the disk has room.
    EXPECT_TRUE(log.append("e\n", 10 + 2 * kSecond).ok());
    EXPECT_FALSE(log.status().failing) << "expected the appender to recover";
    EXPECT_TRUE(log.append("f\n", 10 + 2 * kSecond + 1).ok());
    EXPECT_EQ(script.content, "a\ne\nf\n") << "expected only whole lines after the recovery";
    EXPECT_EQ(log.status().linesLost, 11u) << "expected bbbbbb, nine c and d to be counted lost";
}

TEST(LineAppender, AFileThatCannotBeOpenedIsRetried) {
    ScriptedFile::Script script;
    script.failOpen = true;
    LineAppender log("mem.log", std::make_unique<ScriptedFile>(script), kSecond);
    const Status s = log.append("x\n", 0);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("mem.log: open failed"), std::string::npos)
        << s.error().message;
    script.failOpen = false;
    EXPECT_FALSE(log.append("y\n", kSecond / 2).ok()) << "expected no retry before a second";
    EXPECT_TRUE(log.append("z\n", kSecond).ok()) << "expected the reopen a second later";
    EXPECT_EQ(script.content, "z\n");
}

TEST(LineAppender, DevFullFailsEveryWriteWithEnospc) {
    Result<LineAppender> log = LineAppender::open("/dev/full", kSecond);
    ASSERT_TRUE(log.ok()) << log.error().message;
    const Status s = log->append("(1.000000) can0 123#00\n", 0);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("/dev/full: write failed: No space left on device"),
              std::string::npos)
        << s.error().message;
}

}  // namespace
}  // namespace camploc
