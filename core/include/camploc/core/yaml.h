// Validating access to YAML documents (configuration, site descriptions,
// scenes).
//
// Every value remembers the file and the dotted key path it came from, so a
// bad value is reported as
//   "camplocd.yaml:12:11: loop.rate_hz: expected a number in [1, 30], found '45'".
// A YamlMap records which keys were read; finish() rejects the rest, so an
// unknown (e.g. misspelt) key is an error, never silently ignored.
// These throw ConfigError: they are for start-up, not the real-time path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace camploc {

class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class YamlMap;

class YamlValue {
public:
    YamlValue(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
    YamlValue(const YamlValue&) = default;
    /// Rebinds to the other value. (YAML::Node's own operator= would instead
    /// overwrite the node it refers to, i.e. edit the document.)
    YamlValue& operator=(const YamlValue& other) {
        node_.reset(other.node_);
        file_ = other.file_;
        path_ = other.path_;
        return *this;
    }

    const std::string& path() const { return path_; }
    const std::string& file() const { return *file_; }
    const std::shared_ptr<const std::string>& filePtr() const { return file_; }
    const YAML::Node& node() const { return node_; }
    bool isMap() const { return node_.IsMap(); }
    bool isSequence() const { return node_.IsSequence(); }
    bool isScalar() const { return node_.IsScalar(); }

    /// A finite number in [min, max]; NaN and infinities are rejected.
    double asDouble(double min, double max) const;
    std::int64_t asInt(std::int64_t min, std::int64_t max) const;
    bool asBool() const;
    std::string asString() const;
    /// A non-empty string.
    std::string asNonEmptyString() const;
    /// One of the named choices; the error lists them.
    template <typename E>
    E asEnum(std::initializer_list<std::pair<std::string_view, E>> choices) const {
        const std::string text = asString();
        std::string names;
        for (const auto& [name, value] : choices) {
            if (text == name) {
                return value;
            }
            names += names.empty() ? "" : ", ";
            names += name;
        }
        fail("one of " + names);
    }
    std::vector<YamlValue> items() const;  ///< elements of a sequence
    YamlMap asMap() const;

    /// Throws ConfigError "file:line:col: path: expected <expected>, found '<value>'".
    [[noreturn]] void fail(std::string_view expected) const;
    /// Throws ConfigError "file:line:col: path: <message>".
    [[noreturn]] void failMessage(std::string_view message) const;
    /// "file:line:col" of this value (the start of every message about it),
    /// for checks made after parsing.
    std::string location() const;

private:
    std::string found() const;

    YAML::Node node_;
    std::shared_ptr<const std::string> file_;
    std::string path_;
};

class YamlMap {
public:
    explicit YamlMap(const YamlValue& value);

    const YamlValue& value() const { return value_; }
    const std::string& path() const { return value_.path(); }
    bool has(std::string_view key) const;
    /// The value of a key that must be present.
    YamlValue required(std::string_view key);
    /// The value of a key that may be absent (an explicit null counts as absent).
    std::optional<YamlValue> optional(std::string_view key);
    /// Keys in document order.
    std::vector<std::string> keys() const;
    /// Every key with its value, in document order, all marked as read. One
    /// pass over the map: looking each key up instead (required(key) for
    /// each of keys()) is quadratic, since yaml-cpp searches a map linearly.
    std::vector<std::pair<std::string, YamlValue>> entries();
    /// Marks a key as read without reading it.
    void ignore(std::string_view key) { seen_.insert(std::string(key)); }
    /// Throws if the map holds a key that was never read, naming it and the
    /// accepted keys.
    void finish() const;

private:
    YamlValue child(std::string_view key) const;

    YamlValue value_;
    std::set<std::string, std::less<>> seen_;
};

/// Parses a YAML file whose top level must be a map. Syntax errors, a key
/// repeated in one map (naming both lines) and a missing file become
/// ConfigError naming the file (and line).
YamlMap loadYamlFile(const std::filesystem::path& path);
/// Parses YAML text; `name` stands for the file in messages.
YamlMap loadYamlString(const std::string& text, const std::string& name);

}  // namespace camploc
