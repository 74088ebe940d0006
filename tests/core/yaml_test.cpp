#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/core/yaml.h>

namespace camploc {
namespace {

using ::testing::HasSubstr;

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Yaml, ReadsTypedValuesWithinRange) {
    YamlMap m = loadYamlString("a: 2.5\nb: 7\nc: yes\nd: text\n", "t.yaml");
    EXPECT_DOUBLE_EQ(m.required("a").asDouble(0, 10), 2.5);
    EXPECT_EQ(m.required("b").asInt(0, 10), 7);
    EXPECT_TRUE(m.required("c").asBool());
    EXPECT_EQ(m.required("d").asString(), "text");
    EXPECT_NO_THROW(m.finish());
}

TEST(Yaml, OutOfRangeNamesFileLineKeyExpectedAndFound) {
    YamlMap m = loadYamlString("loop:\n  rate_hz: 45\n", "camplocd.yaml");
    YamlMap loop = m.required("loop").asMap();
    EXPECT_EQ(errorOf([&] { loop.required("rate_hz").asDouble(1, 30); }),
              "camplocd.yaml:2:12: loop.rate_hz: expected a number in [1, 30], found '45'");
}

TEST(Yaml, RejectsNanAndInfinity) {
    YamlMap m = loadYamlString("a: .nan\nb: .inf\nc: nan\n", "t.yaml");
    EXPECT_THAT(errorOf([&] { m.required("a").asDouble(-1e9, 1e9); }), HasSubstr("found '.nan'"));
    EXPECT_THAT(errorOf([&] { m.required("b").asDouble(-1e9, 1e9); }), HasSubstr("found '.inf'"));
    EXPECT_THAT(errorOf([&] { m.required("c").asDouble(-1e9, 1e9); }), HasSubstr("found 'nan'"));
}

TEST(Yaml, UnknownKeyIsAnErrorListingAcceptedKeys) {
    YamlMap m = loadYamlString("rate_hz: 10\nrate: 5\n", "t.yaml");
    (void)m.required("rate_hz").asDouble(1, 30);
    EXPECT_EQ(errorOf([&] { m.finish(); }),
              "t.yaml:2:1: rate: unknown key 'rate' (accepted here: rate_hz)");
}

TEST(Yaml, NonScalarKeyIsAConfigError) {
    // Found by the fuzzer: yaml-cpp's own exception escaped from a list used as a key.
    YamlMap m = loadYamlString("? [1, 2]\n: 3\n", "t.yaml");
    EXPECT_THAT(errorOf([&] { m.finish(); }), HasSubstr("expected a plain key, found a list"));
    EXPECT_THAT(errorOf([&] { m.keys(); }), HasSubstr("expected a plain key"));
}

TEST(Yaml, AssigningAValueRebindsItAndLeavesTheDocumentAlone) {
    YamlMap m = loadYamlString("a: 1\nb: 2\n", "t.yaml");
    YamlValue v = m.required("a");
    v = m.required("b");
    EXPECT_EQ(v.asInt(0, 9), 2);
    EXPECT_EQ(m.required("a").asInt(0, 9), 1) << "assignment must not overwrite key a";
}

TEST(Yaml, MissingRequiredKeyIsNamed) {
    YamlMap m = loadYamlString("a: 1\n", "t.yaml");
    EXPECT_THAT(errorOf([&] { m.required("map"); }), HasSubstr("required key 'map' is missing"));
}

TEST(Yaml, SyntaxErrorNamesTheLine) {
    EXPECT_THAT(errorOf([] { loadYamlString("a: [1, 2\nb: 3\n", "broken.yaml"); }),
                HasSubstr("broken.yaml:"));
    EXPECT_THAT(errorOf([] { loadYamlString("a: [1, 2\nb: 3\n", "broken.yaml"); }),
                HasSubstr("YAML syntax error"));
}

TEST(Yaml, MissingFileIsAClearError) {
    EXPECT_THAT(errorOf([] { loadYamlFile("/nonexistent/camplocd.yaml"); }),
                HasSubstr("/nonexistent/camplocd.yaml: cannot open"));
}

TEST(Yaml, EnumListsTheChoices) {
    YamlMap m = loadYamlString("driver: v4l3\n", "t.yaml");
    enum class D { kV4l2, kRecording };
    EXPECT_THAT(
        errorOf([&] {
            m.required("driver").asEnum<D>({{"v4l2", D::kV4l2}, {"recording", D::kRecording}});
        }),
        HasSubstr("expected one of v4l2, recording, found 'v4l3'"));
}

TEST(Yaml, SequenceItemsCarryTheirIndexInThePath) {
    YamlMap m = loadYamlString("xs: [1, 2, abc]\n", "t.yaml");
    const auto items = m.required("xs").items();
    ASSERT_EQ(items.size(), 3u);
    EXPECT_THAT(errorOf([&] { items[2].asInt(0, 9); }),
                HasSubstr("xs[2]: expected a whole number"));
}

TEST(Yaml, DuplicateKeyIsRefusedNamingBothLines) {
    EXPECT_EQ(errorOf([] { loadYamlString("a: 1\nb: 2\na: 3\n", "t.yaml"); }),
              "t.yaml:3:1: a: duplicate key 'a' (first at line 1); each key may appear once");
    // In a nested map and in a map inside a list, with the key's path.
    EXPECT_EQ(errorOf([] { loadYamlString("top:\n  x: 1\n  y: 2\n  x: 1\n", "t.yaml"); }),
              "t.yaml:4:3: top.x: duplicate key 'x' (first at line 2); each key may appear once");
    EXPECT_THAT(errorOf([] { loadYamlString("l:\n  - {n: a, n: b}\n", "t.yaml"); }),
                HasSubstr("t.yaml:2:12: l[0].n: duplicate key 'n' (first at line 2)"));
    // The same key in two different maps is fine.
    EXPECT_EQ(errorOf([] { loadYamlString("a: {x: 1}\nb: {x: 2}\n", "t.yaml"); }), "(no error)");
}

TEST(Yaml, EntriesAreInDocumentOrderAndCountAsRead) {
    YamlMap m = loadYamlString("z: 1\na: 2\nm: {k: 3}\n", "t.yaml");
    const auto entries = m.entries();
    ASSERT_EQ(entries.size(), 3u);
    EXPECT_EQ(entries[0].first, "z");
    EXPECT_EQ(entries[1].first, "a");
    EXPECT_EQ(entries[2].first, "m");
    EXPECT_EQ(entries[1].second.asInt(0, 9), 2);
    EXPECT_EQ(entries[2].second.path(), "m");
    EXPECT_TRUE(entries[2].second.isMap());
    EXPECT_NO_THROW(m.finish()) << "entries() marks every key as read";
}

}  // namespace
}  // namespace camploc
