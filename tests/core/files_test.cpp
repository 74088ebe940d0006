#include <filesystem>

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

}  // namespace
}  // namespace camploc
