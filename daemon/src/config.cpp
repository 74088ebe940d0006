#include <algorithm>
#include <cctype>
#include <charconv>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <camploc/can/can_protocol_config.h>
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
        // One pass over the map (entries()), so thousands of keys stay cheap.
        for (const auto& [key, value] : cats.entries()) {
            if (std::find(kLogCategories.begin(), kLogCategories.end(), key) ==
                kLogCategories.end()) {
                value.failMessage(fmt::format("unknown log category '{}' (known: {})", key,
                                              fmt::join(kLogCategories, ", ")));
            }
            c.categories.insert_or_assign(key, readLevel(value));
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
    if (auto v = m.optional("stage2_feature_downscale")) {
        c.stage2FeatureDownscale = v->asDouble(0.25, 1.0);
    }
    if (auto v = m.optional("stage2_min_agreeing_views")) {
        c.stage2MinAgreeingViews = static_cast<int>(v->asInt(1, 8));
    }
    if (auto v = m.optional("stage2_resection")) {
        c.stage2Resection = v->asBool();
    }
    if (auto v = m.optional("tracker")) {
        c.tracker = v->asBool();
    }
    if (auto v = m.optional("tracker_max_sigma_m")) {
        c.trackerSettings.maxPositionSigmaM = v->asDouble(0.01, 100.0);
    }
    if (auto v = m.optional("tracker_acceleration_sigma")) {
        c.trackerSettings.accelerationSigma = v->asDouble(0.001, 100.0);
    }
    if (auto v = m.optional("tracker_yaw_acceleration_sigma")) {
        c.trackerSettings.yawAccelerationSigma = v->asDouble(0.001, 100.0);
    }
    if (auto v = m.optional("tracker_odometry_speed_sigma")) {
        c.trackerSettings.odometrySpeedSigma = v->asDouble(0.001, 10.0);
    }
    if (auto v = m.optional("tracker_odometry_yaw_rate_sigma")) {
        c.trackerSettings.odometryYawRateSigma = v->asDouble(0.0001, 1.0);
    }
    if (auto v = m.optional("tracker_lateral_speed_sigma")) {
        c.trackerSettings.lateralSpeedSigma = v->asDouble(0.001, 10.0);
    }
    if (auto v = m.optional("tracker_fix_sigma_scale")) {
        c.trackerSettings.fixSigmaScale = v->asDouble(0.1, 100.0);
    }
    if (auto v = m.optional("tracker_kidnap_distance_m")) {
        c.stage1ElsewhereM = v->asDouble(0.0, 1000.0);
    }
    if (auto v = m.optional("tracker_challenger_fixes")) {
        c.challengerFixesToDrop = static_cast<int>(v->asInt(1, 100));
    }
    if (auto v = m.optional("tracker_challenger_cell_answers")) {
        c.challengerCellAnswersToDrop = static_cast<int>(v->asInt(0, 100));
    }
    if (auto v = m.optional("tracker_challenger_cell_answers_odometry")) {
        c.challengerCellAnswersToDropWithOdometry = static_cast<int>(v->asInt(0, 100));
    }
    if (auto v = m.optional("tracker_search_after_s")) {
        c.searchStage1AfterS = v->asDouble(0.0, 60.0);
    }
    if (auto v = m.optional("place_hysteresis_m")) {
        c.placeHysteresisM = v->asDouble(0.0, 100.0);
    }
    const std::optional<YamlValue> confident = m.optional("confident_above");
    if (confident) {
        c.mode.confidentAbove = confident->asDouble(0.0, 1.0);
    }
    const std::optional<YamlValue> unconfident = m.optional("unconfident_below");
    if (unconfident) {
        c.mode.unconfidentBelow = unconfident->asDouble(0.0, 1.0);
    }
    // Checked once both are known, whichever of them the file sets: a
    // confident_above under the default unconfident_below is as wrong as the
    // other way round.
    if (c.mode.unconfidentBelow > c.mode.confidentAbove) {
        const std::string msg = fmt::format(
            "localizer.unconfident_below ({}{}) must not be above localizer.confident_above "
            "({}{})",
            c.mode.unconfidentBelow, unconfident ? "" : ", the default", c.mode.confidentAbove,
            confident ? "" : ", the default");
        (confident ? *confident : *unconfident).failMessage(msg);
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

GoalSetting readGoal(const YamlValue& v) {
    constexpr std::string_view kExpected = "a tag (e.g. fuel), place:NAME or place:ID";
    if (!v.isScalar()) {
        v.fail(kExpected);
    }
    GoalSetting g;
    g.text = v.asNonEmptyString();
    g.where = fmt::format("{}: {}", v.location(), v.path());
    constexpr std::string_view kPlacePrefix = "place:";
    const std::string_view text = g.text;
    if (text.starts_with(kPlacePrefix)) {
        const std::string_view rest = text.substr(kPlacePrefix.size());
        if (rest.empty()) {
            v.fail(kExpected);
        }
        const bool digits = std::all_of(rest.begin(), rest.end(), [](char c) {
            return std::isdigit(static_cast<unsigned char>(c));
        });
        if (digits) {
            int id = -1;
            const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), id);
            if (ec != std::errc() || end != rest.data() + rest.size() || id > 250) {
                v.fail("a place id 0..250 after place:");
            }
            g.kind = GoalSetting::Kind::kPlaceId;
            g.placeId = id;
        } else {
            g.kind = GoalSetting::Kind::kPlaceName;
            g.placeName = std::string(rest);
        }
    } else {
        if (text == localize::kRestrictedTag) {
            v.failMessage("'restricted' places are never a goal");
        }
        if (text.find(':') != std::string_view::npos) {
            v.fail(kExpected);
        }
        if (std::all_of(text.begin(), text.end(),
                        [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
            v.failMessage(
                fmt::format("'{}' is not a tag; a place id is written place:{}", text, text));
        }
        g.kind = GoalSetting::Kind::kTag;
        g.tag = g.text;
    }
    return g;
}

can::OdometryConfig readOdometry(YamlMap m) {
    can::OdometryConfig c;
    if (auto v = m.optional("protocol")) {
        c.protocol =
            v->asEnum<can::OdometryProtocol>({{"none", can::OdometryProtocol::kNone},
                                              {"j1939", can::OdometryProtocol::kJ1939},
                                              {"nmea2000", can::OdometryProtocol::kNmea2000}});
    }
    if (auto v = m.optional("source_address")) {
        c.sourceAddress = static_cast<std::uint8_t>(v->asInt(0, 253));
    }
    if (auto v = m.optional("invert_yaw_rate")) {
        c.invertYawRate = v->asBool();
    }
    if (auto v = m.optional("stale_after_s")) {
        c.staleAfterS = v->asDouble(0.01, 10.0);
    }
    if (auto v = m.optional("max_speed_mps")) {
        c.maxSpeedMps = v->asDouble(0.1, 70.0);
    }
    if (auto v = m.optional("max_yaw_rate")) {
        c.maxYawRateRadS = v->asDouble(0.01, 3.9);
    }
    if (auto v = m.optional("stuck_after_s")) {
        c.stuckAfterS = v->asDouble(0.05, 60.0);
    }
    m.finish();
    return c;
}

GuidanceConfig readGuidance(YamlMap m) {
    GuidanceConfig c;
    if (auto v = m.optional("goal")) {
        c.goal = readGoal(*v);
    }
    m.finish();
    return c;
}

}  // namespace

std::optional<localize::RouteGoal> resolveGuidanceGoal(const GuidanceConfig& config,
                                                       const localize::SiteDescription& site) {
    if (!config.goal) {
        return std::nullopt;
    }
    const GoalSetting& g = *config.goal;
    const localize::RoutePlanner planner(site);
    std::optional<std::size_t> index;
    switch (g.kind) {
        case GoalSetting::Kind::kPlaceName:
            index = site.indexOfName(g.placeName);
            break;
        case GoalSetting::Kind::kPlaceId:
            index = site.indexOfId(g.placeId);
            break;
        case GoalSetting::Kind::kTag: {
            bool exists = false;
            bool anySafe = false;
            for (std::size_t i = 0; i < site.placeCount(); ++i) {
                if (site.places()[i].hasTag(g.tag)) {
                    exists = true;
                    anySafe = anySafe || !planner.restricted(i);
                }
            }
            if (!exists) {
                throw ConfigError(fmt::format("{}: site {} has no place tagged '{}'", g.where,
                                              site.name(), g.tag));
            }
            if (!anySafe) {
                throw ConfigError(fmt::format(
                    "{}: every place tagged '{}' in site {} is restricted (never on a route)",
                    g.where, g.tag, site.name()));
            }
            return localize::RouteGoal::withTag(g.tag);
        }
    }
    if (!index) {
        throw ConfigError(fmt::format("{}: site {} has no place {}", g.where, site.name(),
                                      g.kind == GoalSetting::Kind::kPlaceId
                                          ? std::to_string(g.placeId)
                                          : "'" + g.placeName + "'"));
    }
    const localize::Place& place = site.places()[*index];
    if (planner.restricted(*index)) {
        throw ConfigError(
            fmt::format("{}: place {} ({}) is restricted in site {} (never on a route)", g.where,
                        place.name, place.id, site.name()));
    }
    return localize::RouteGoal::place(place.id);
}

namespace {

/// The daemon's one output file, can.log.output, must not be one of its
/// inputs: appending CAN frames to the map, the configuration or a replayed
/// recording would corrupt it. Checked when the configuration is read, so
/// --check-config and a reload refuse it as well.
void refuseOutputsThatAreInputs(const DaemonConfig& c) {
    const std::filesystem::path& out = c.can.logOutput;
    if (out.empty()) {
        return;
    }
    struct Input {
        std::string_view key;
        std::filesystem::path path;
        bool folder;
    };
    std::vector<Input> inputs{{"map", c.mapPath, false},
                              {"the configuration file itself", c.sourceFile, false},
                              {"can.log.input", c.can.logInput, false}};
    if (c.camera.driver == "recording") {
        std::error_code ec;
        inputs.push_back({"camera.recording.path", c.camera.recording.path,
                          std::filesystem::is_directory(c.camera.recording.path, ec)});
    }
    for (const Input& in : inputs) {
        if (in.path.empty()) {
            continue;
        }
        if (samePath(out, in.path)) {
            throw ConfigError(fmt::format(
                "{}: can.log.output {} is the same file as {} ({}); the CAN log must not "
                "overwrite an input (choose another path)",
                c.sourceFile.string(), out.string(), in.key, in.path.string()));
        }
        if (in.folder && isInside(out, in.path)) {
            throw ConfigError(fmt::format(
                "{}: can.log.output {} is inside {} ({}); the CAN log must not be written into "
                "an input (choose another path)",
                c.sourceFile.string(), out.string(), in.key, in.path.string()));
        }
    }
}

}  // namespace

DaemonConfig parseDaemonConfig(const std::string& yamlText, const std::string& name) {
    YamlMap root = loadYamlString(yamlText, name);
    DaemonConfig c;
    c.sourceFile = name;
    c.sourceText = yamlText;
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
    if (auto v = root.optional("guidance")) {
        c.guidance = readGuidance(v->asMap());
    }
    if (auto v = root.optional("odometry")) {
        c.odometry = readOdometry(v->asMap());
    }
    root.finish();
    refuseOutputsThatAreInputs(c);
    return c;
}

namespace {

// yaml-cpp's Node::operator== compares identity, not content, hence this.
bool sameYaml(const YAML::Node& a, const YAML::Node& b) {
    if (a.Type() != b.Type()) {
        return false;
    }
    switch (a.Type()) {
        case YAML::NodeType::Scalar:
            return a.Scalar() == b.Scalar();
        case YAML::NodeType::Sequence:
            if (a.size() != b.size()) {
                return false;
            }
            for (std::size_t i = 0; i < a.size(); ++i) {
                if (!sameYaml(a[i], b[i])) {
                    return false;
                }
            }
            return true;
        case YAML::NodeType::Map:
            if (a.size() != b.size()) {
                return false;
            }
            for (const auto& kv : a) {
                const YAML::Node other = b[kv.first.Scalar()];
                if (!other.IsDefined() || !sameYaml(kv.second, other)) {
                    return false;
                }
            }
            return true;
        default:  // null, undefined
            return true;
    }
}

}  // namespace

std::vector<std::string> changedSections(const std::string& previous, const std::string& next) {
    YAML::Node a;
    YAML::Node b;
    try {
        a = YAML::Load(previous);
        b = YAML::Load(next);
    } catch (const YAML::Exception& e) {
        throw ConfigError(std::string("cannot compare configurations: ") + e.what());
    }
    std::vector<std::string> out;
    auto section = [](const YAML::Node& root, const std::string& key) {
        return root.IsMap() ? root[key] : YAML::Node(YAML::NodeType::Undefined);
    };
    for (const YAML::Node* root : {&b, &a}) {
        if (!root->IsMap()) {
            continue;
        }
        for (const auto& kv : *root) {
            const std::string key = kv.first.Scalar();
            if (std::find(out.begin(), out.end(), key) != out.end()) {
                continue;
            }
            const YAML::Node x = section(a, key);
            const YAML::Node y = section(b, key);
            if (x.IsDefined() != y.IsDefined() || (x.IsDefined() && !sameYaml(x, y))) {
                out.push_back(key);
            }
        }
    }
    return out;
}

DaemonConfig loadDaemonConfig(const std::filesystem::path& path) {
    Result<std::string> text = readFile(path);
    if (!text) {
        throw ConfigError(text.error().message);
    }
    return parseDaemonConfig(*text, path.string());
}

localize::Localizer::Options localizerOptions(const LocalizerConfig& config,
                                              std::optional<CameraIntrinsics> queryIntrinsics) {
    localize::Localizer::Options o;
    o.settings = config;
    o.stage2ConfidenceAbove = config.mode.confidentAbove;
    o.queryIntrinsics = std::move(queryIntrinsics);
    return o;
}

localize::TrackedPose::Options trackedPoseOptions(const LocalizerConfig& config) {
    return localize::TrackedPose::optionsFor(config, config.mode.confidentAbove);
}

}  // namespace camploc::daemon
