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

LocalizerConfig readLocalizer(YamlMap m) {
    LocalizerConfig c;
    if (auto v = m.optional("classifier")) {
        c.classifier = v->asEnum<localize::ClassifierKind>(
            {{"hmm", localize::ClassifierKind::kHmm},
             {"ml", localize::ClassifierKind::kMaximumLikelihood},
             {"bayes", localize::ClassifierKind::kNaiveBayes}});
    }
    if (auto v = m.optional("detect_outliers")) {
        c.detectOutliers = v->asBool();
    }
    if (auto v = m.optional("stage2")) {
        c.stage2 = v->asBool();
    }
    if (auto v = m.optional("stage2_budget_ms")) {
        c.stage2BudgetMs = v->asDouble(1.0, 1000.0);
    }
    if (auto v = m.optional("stage2_worker")) {
        c.stage2Worker = v->asBool();
    }
    if (auto v = m.optional("stage2_max_features")) {
        c.stage2MaxFeatures = static_cast<int>(v->asInt(20, 20000));
    }
    if (auto v = m.optional("confident_above")) {
        c.mode.confidentAbove = v->asDouble(0.0, 1.0);
    }
    if (auto v = m.optional("unconfident_below")) {
        c.mode.unconfidentBelow = v->asDouble(0.0, 1.0);
        if (c.mode.unconfidentBelow > c.mode.confidentAbove) {
            v->failMessage("unconfident_below must not be above confident_above");
        }
    }
    if (auto v = m.optional("ticks_to_confirm")) {
        c.mode.ticksToConfirm = static_cast<int>(v->asInt(1, 1000));
    }
    if (auto v = m.optional("ticks_to_lose")) {
        c.mode.ticksToLose = static_cast<int>(v->asInt(1, 1000));
    }
    m.finish();
    return c;
}

RealtimeConfig readRealtime(YamlMap m) {
    RealtimeConfig c;
    if (auto v = m.optional("fifo_priority")) {
        c.fifoPriority = static_cast<int>(v->asInt(0, 99));
    }
    if (auto v = m.optional("cpus")) {
        if (!v->isSequence()) {
            v->fail("a list of CPU numbers, e.g. [1]");
        }
        for (const YamlValue& cpu : v->items()) {
            c.cpus.push_back(static_cast<int>(cpu.asInt(0, 1023)));
        }
    }
    if (auto v = m.optional("lock_memory")) {
        c.lockMemory = v->asBool();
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
    const std::filesystem::path base = std::filesystem::path(name).parent_path();
    c.camera.driver = "v4l2";
    if (auto v = root.optional("camera")) {
        c.camera = hal::parseCameraConfig(v->asMap(), base);
    }
    if (auto v = root.optional("can")) {
        c.can = hal::parseCanConfig(v->asMap());
    }
    if (auto v = root.optional("protocol")) {
        c.protocol = can::parseProtocolConfig(v->asMap());
    }
    if (auto v = root.optional("localizer")) {
        c.localizer = readLocalizer(v->asMap());
    }
    if (auto v = root.optional("realtime")) {
        c.realtime = readRealtime(v->asMap());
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
