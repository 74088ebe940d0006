#include <fmt/format.h>

#include <camploc/core/files.h>
#include <camploc/core/yaml.h>
#include <camploc/daemon/config.h>

namespace camploc::daemon {

namespace {

LogLevel readLevel(const YamlValue& v) {
    LogLevel level = LogLevel::kInfo;
    if (!parseLogLevel(v.asString(), &level)) {
        v.fail("one of debug, info, notice, warning, error");
    }
    return level;
}

LogConfig readLog(YamlMap m) {
    LogConfig c;
    if (auto v = m.optional("level")) {
        c.defaultLevel = readLevel(*v);
    }
    if (auto v = m.optional("categories")) {
        YamlMap cats = v->asMap();
        for (const std::string& key : cats.keys()) {
            c.categories[key] = readLevel(cats.required(key));
        }
        cats.finish();
    }
    m.finish();
    return c;
}

LoopConfig readLoop(YamlMap m) {
    LoopConfig c;
    if (auto v = m.optional("rate_hz")) {
        c.rateHz = v->asDouble(1.0, 30.0);
    }
    m.finish();
    return c;
}

}  // namespace

DaemonConfig parseDaemonConfig(const std::string& yamlText, const std::string& name) {
    YamlMap root = loadYamlString(yamlText, name);
    DaemonConfig c;
    c.sourceFile = name;
    if (auto v = root.optional("log")) {
        c.log = readLog(v->asMap());
    }
    if (auto v = root.optional("loop")) {
        c.loop = readLoop(v->asMap());
    }
    const YamlValue map = root.required("map");
    c.mapPath = map.asNonEmptyString();
    if (c.mapPath.is_relative()) {
        c.mapPath = std::filesystem::path(name).parent_path() / c.mapPath;
    }
    root.finish();
    return c;
}

DaemonConfig loadDaemonConfig(const std::filesystem::path& path) {
    Result<std::string> text = readFile(path);
    if (!text) {
        throw ConfigError(text.error().message);
    }
    return parseDaemonConfig(*text, path.string());
}

}  // namespace camploc::daemon
