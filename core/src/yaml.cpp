#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <fmt/format.h>

#include <camploc/core/parse.h>
#include <camploc/core/yaml.h>

namespace camploc {

YamlValue::YamlValue(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string YamlValue::location() const {
    const YAML::Mark mark = node_.Mark();
    if (mark.is_null()) {
        return *file_;
    }
    return fmt::format("{}:{}:{}", *file_, mark.line + 1, mark.column + 1);
}

std::string YamlValue::found() const {
    if (!node_.IsDefined() || node_.IsNull()) {
        return "nothing";
    }
    if (node_.IsScalar()) {
        return "'" + node_.Scalar() + "'";
    }
    return node_.IsMap() ? "a map" : "a list";
}

void YamlValue::fail(std::string_view expected) const {
    throw ConfigError(fmt::format("{}: {}: expected {}, found {}", location(),
                                  path_.empty() ? "(top level)" : path_, expected, found()));
}

void YamlValue::failMessage(std::string_view message) const {
    throw ConfigError(
        fmt::format("{}: {}: {}", location(), path_.empty() ? "(top level)" : path_, message));
}

double YamlValue::asDouble(double min, double max) const {
    const std::string expected = fmt::format("a number in [{}, {}]", min, max);
    if (!node_.IsScalar()) {
        fail(expected);
    }
    // parseFiniteDouble, not yaml-cpp's conversion: it would accept ".nan"
    // and ".inf".
    const std::optional<double> v = parseFiniteDouble(node_.Scalar());
    if (!v || *v < min || *v > max) {
        fail(expected);
    }
    return *v;
}

std::int64_t YamlValue::asInt(std::int64_t min, std::int64_t max) const {
    const std::string expected = fmt::format("a whole number in [{}, {}]", min, max);
    if (!node_.IsScalar()) {
        fail(expected);
    }
    const std::optional<std::int64_t> v = parseInt64(node_.Scalar());
    if (!v || *v < min || *v > max) {
        fail(expected);
    }
    return *v;
}

bool YamlValue::asBool() const {
    if (node_.IsScalar()) {
        const std::string& t = node_.Scalar();
        if (t == "true" || t == "yes" || t == "on") {
            return true;
        }
        if (t == "false" || t == "no" || t == "off") {
            return false;
        }
    }
    fail("true or false");
}

std::string YamlValue::asString() const {
    if (!node_.IsScalar()) {
        fail("a string");
    }
    return node_.Scalar();
}

std::string YamlValue::asNonEmptyString() const {
    if (!node_.IsScalar() || node_.Scalar().empty()) {
        fail("a non-empty string");
    }
    return node_.Scalar();
}

std::vector<YamlValue> YamlValue::items() const {
    if (!node_.IsSequence()) {
        fail("a list");
    }
    std::vector<YamlValue> out;
    out.reserve(node_.size());
    for (std::size_t i = 0; i < node_.size(); ++i) {
        out.emplace_back(node_[i], file_, fmt::format("{}[{}]", path_, i));
    }
    return out;
}

YamlMap YamlValue::asMap() const {
    return YamlMap(*this);
}

YamlMap::YamlMap(const YamlValue& value) : value_(value) {
    if (!value_.isMap()) {
        value_.fail("a map of keys");
    }
}

bool YamlMap::has(std::string_view key) const {
    const YAML::Node n = value_.node()[std::string(key)];
    return n.IsDefined() && !n.IsNull();
}

YamlValue YamlMap::child(std::string_view key) const {
    const std::string path =
        value_.path().empty() ? std::string(key) : value_.path() + "." + std::string(key);
    return YamlValue(value_.node()[std::string(key)], value_.filePtr(), path);
}

YamlValue YamlMap::required(std::string_view key) {
    seen_.insert(std::string(key));
    if (!has(key)) {
        const std::string path =
            value_.path().empty() ? std::string(key) : value_.path() + "." + std::string(key);
        value_.failMessage(fmt::format("required key '{}' is missing", path));
    }
    return child(key);
}

std::optional<YamlValue> YamlMap::optional(std::string_view key) {
    seen_.insert(std::string(key));
    if (!has(key)) {
        return std::nullopt;
    }
    return child(key);
}

namespace {

// A map key as text; a key that is itself a list or map is an error (yaml-cpp
// would throw its own exception from as<std::string>()).
std::string keyText(const YAML::Node& key, const YamlValue& map) {
    if (!key.IsScalar()) {
        YamlValue(key, map.filePtr(), map.path()).fail("a plain key");
    }
    return key.Scalar();
}

}  // namespace

std::vector<std::string> YamlMap::keys() const {
    std::vector<std::string> out;
    for (const auto& kv : value_.node()) {
        out.push_back(keyText(kv.first, value_));
    }
    return out;
}

void YamlMap::finish() const {
    for (const auto& kv : value_.node()) {
        const std::string key = keyText(kv.first, value_);
        if (seen_.count(key) == 0) {
            std::string accepted;
            for (const std::string& s : seen_) {
                accepted += accepted.empty() ? "" : ", ";
                accepted += s;
            }
            const std::string path = value_.path().empty() ? key : value_.path() + "." + key;
            YamlValue(kv.first, value_.filePtr(), path)
                .failMessage(fmt::format("unknown key '{}' (accepted here: {})", key,
                                         accepted.empty() ? "none" : accepted));
        }
    }
}

std::vector<std::pair<std::string, YamlValue>> YamlMap::entries() {
    std::vector<std::pair<std::string, YamlValue>> out;
    out.reserve(value_.node().size());
    for (const auto& kv : value_.node()) {
        std::string key = keyText(kv.first, value_);
        const std::string path = value_.path().empty() ? key : value_.path() + "." + key;
        seen_.insert(key);
        out.emplace_back(std::move(key), YamlValue(kv.second, value_.filePtr(), path));
    }
    return out;
}

namespace {

// yaml-cpp 0.7 keeps every pair of a map with a repeated key, and a lookup
// finds the first, so an override appended at the end of a file would be
// ignored without a word. This walks the whole document once (a hash of the
// keys per map, so linear in its size) and refuses a repeated key, naming
// the lines of both.
void refuseDuplicateKeys(const YAML::Node& node, const std::string& name, const std::string& path) {
    if (node.IsSequence()) {
        for (std::size_t i = 0; i < node.size(); ++i) {
            refuseDuplicateKeys(node[i], name, fmt::format("{}[{}]", path, i));
        }
        return;
    }
    if (!node.IsMap()) {
        return;
    }
    std::unordered_map<std::string, YAML::Mark> firstSeen;
    firstSeen.reserve(node.size());
    for (const auto& kv : node) {
        if (!kv.first.IsScalar()) {
            continue;  // reported as "expected a plain key" where it is read
        }
        const std::string& key = kv.first.Scalar();
        const std::string keyPath = path.empty() ? key : path + "." + key;
        const YAML::Mark mark = kv.first.Mark();
        const auto [it, inserted] = firstSeen.emplace(key, mark);
        if (!inserted) {
            throw ConfigError(fmt::format(
                "{}:{}:{}: {}: duplicate key '{}' (first at line {}); each key may appear once",
                name, mark.line + 1, mark.column + 1, keyPath, key, it->second.line + 1));
        }
        refuseDuplicateKeys(kv.second, name, keyPath);
    }
}

}  // namespace

YamlMap loadYamlString(const std::string& text, const std::string& name) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
        throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", name, e.mark.line + 1,
                                      e.mark.column + 1, e.msg));
    }
    refuseDuplicateKeys(root, name, "");
    YamlValue top(root, std::make_shared<const std::string>(name), "");
    if (!root.IsMap()) {
        throw ConfigError(fmt::format("{}: expected a map of keys at the top level", name));
    }
    return YamlMap(top);
}

YamlMap loadYamlFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw ConfigError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
    }
    std::ostringstream text;
    text << in.rdbuf();
    return loadYamlString(text.str(), path.string());
}

}  // namespace camploc
