#include <gtest/gtest.h>

#include <camploc/core/result.h>

namespace camploc {
namespace {

Result<int> half(int v) {
    if (v % 2 != 0) {
        return fail(ErrorCode::kInvalidArgument, "odd value " + std::to_string(v));
    }
    return v / 2;
}

TEST(Result, CarriesValueOrError) {
    const Result<int> ok = half(8);
    ASSERT_TRUE(ok.ok()) << "8 is even, expected a value";
    EXPECT_EQ(*ok, 4);
    const Result<int> bad = half(7);
    ASSERT_FALSE(bad.ok()) << "7 is odd, expected an error";
    EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(bad.error().message, "odd value 7");
    EXPECT_EQ(bad.valueOr(-1), -1);
}

TEST(Result, StatusDefaultsToSuccess) {
    const Status s;
    EXPECT_TRUE(s.ok());
    const Status e = fail(ErrorCode::kIo, "disk gone");
    EXPECT_FALSE(e.ok());
    EXPECT_EQ(toString(e.error().code), "io");
}

TEST(Result, MovesOutNonCopyableValues) {
    Result<std::unique_ptr<int>> r = std::make_unique<int>(5);
    std::unique_ptr<int> p = std::move(r).value();
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(*p, 5);
}

}  // namespace
}  // namespace camploc
