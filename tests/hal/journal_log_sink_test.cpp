#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <camploc/hal/journal_log_sink.h>

namespace camploc::hal {
namespace {

TEST(JournalLogSink, DetectsTheJournalFromJournalStream) {
    ::unsetenv("JOURNAL_STREAM");
    EXPECT_FALSE(stderrIsJournal()) << "without JOURNAL_STREAM we are not under systemd";
    struct stat st {};
    ASSERT_EQ(::fstat(STDERR_FILENO, &st), 0);
    const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    ::setenv("JOURNAL_STREAM", mine.c_str(), 1);
    EXPECT_TRUE(stderrIsJournal()) << "JOURNAL_STREAM names stderr's device and inode";
    ::setenv("JOURNAL_STREAM", "1:2", 1);
    EXPECT_FALSE(stderrIsJournal()) << "a JOURNAL_STREAM for another file is not ours";
    ::unsetenv("JOURNAL_STREAM");
    EXPECT_NE(dynamic_cast<StderrLogSink*>(makeDefaultLogSink().get()), nullptr);
}

}  // namespace
}  // namespace camploc::hal
