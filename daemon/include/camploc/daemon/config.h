// The daemon's configuration, read from one YAML file.
//
// Every key is validated; an error names the file, line, key, what was
// expected and what was found, and an unknown key is an error. The example
// in config/camplocd.yaml documents every key; config/camplocd-replay.yaml
// replays a recording with the CAN output written to a candump log.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <camploc/can/can_protocol.h>
#include <camploc/core/log.h>
#include <camploc/daemon/mode_machine.h>
#include <camploc/daemon/realtime.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/can_config.h>
#include <camploc/site/route.h>
#include <camploc/site/site.h>
#include <camploc/topological/topo_model.h>

namespace camploc::daemon {

struct LoopConfig {
    double rateHz = 10.0;  ///< fixed loop rate, [1, 30] Hz
};

/// How the two stages run (the `localizer:` section).
struct LocalizerConfig {
    localize::ClassifierKind classifier = localize::ClassifierKind::kHmm;
    bool detectOutliers = true;    ///< stage 1's learned "lost" thresholds
    bool stage2 = true;            ///< run the geometric stage where a place has a model
    double stage2BudgetMs = 60.0;  ///< time budget of one stage-2 run, (0, 1000] ms
    /// Run stage 2 on a worker thread so the loop never waits for it (real
    /// time only; a lock-step replay waits for each result, to stay deterministic).
    bool stage2Worker = true;
    int stage2MaxFeatures = 500;  ///< SIFT keypoints of a query image
    /// SIFT runs on the query frame resized by this, [0.25, 1]. cv::SIFT
    /// doubles its input first, so 0.5 detects on a base of the frame's own
    /// size: about a third of the full-size cost (docs/geometric.md, Speed).
    double stage2FeatureDownscale = 0.5;
    /// With stage2Resection off: verified reference views that must agree on the heading before
    /// stage 2 gives a continuous pose, [1, 8] (localize::LocalizeOptions::minAgreeingViews);
    /// otherwise the fix's cell answer is published, heading unknown. On the
    /// demo drive one view alone was 12.1 deg median / 104 deg p90 off in
    /// heading, two agreeing views 3.0 / 16.2 deg (docs/geometric.md).
    int stage2MinAgreeingViews = 2;
    /// The continuous pose from resection on scene points triangulated
    /// between the survey's posed views (localize::LocalizeOptions::
    /// PositionSolve::kResectionOnly): the rover's camera is level at one height, as
    /// the survey's was. Off: from the bearings of stage2MinAgreeingViews
    /// agreeing views. On the demo drive, stage 2 alone: 132 poses 0.23 / 1.09
    /// m off (median / p90), against 53 poses 4.95 / 11.8 m (docs/geometric.md).
    bool stage2Resection = true;
    ModeThresholds mode;  ///< confidence thresholds of the mode machine
};

/// A return-to-camp goal as written in the configuration (`guidance.goal`):
/// a tag (`fuel`), `place:NAME` or `place:ID`. Checked against the site when
/// the map is loaded (resolveGuidanceGoal).
struct GoalSetting {
    enum class Kind { kTag, kPlaceName, kPlaceId };
    Kind kind = Kind::kTag;
    std::string tag;        ///< kTag
    std::string placeName;  ///< kPlaceName
    int placeId = -1;       ///< kPlaceId
    std::string text;       ///< as written, for messages
    /// "FILE:LINE:COLUMN: guidance.goal", the start of every message about it.
    std::string where;
};

/// Return-to-camp guidance (the `guidance:` section).
struct GuidanceConfig {
    /// Applied when the pipeline starts; a set-goal / clear-goal command
    /// overrides it; it survives a map swap (SIGHUP) like a commanded goal.
    std::optional<GoalSetting> goal;
};

struct DaemonConfig {
    std::filesystem::path sourceFile;  ///< the file this was read from
    std::string sourceText;            ///< its text as read (a reload compares sections)
    LogConfig log;
    LoopConfig loop;
    /// The site map to load; relative paths are relative to the config file.
    std::filesystem::path mapPath;
    /// The camera; without a `camera:` section, V4L2 on /dev/video0.
    hal::CameraConfig camera;
    /// The CAN transport; without a `can:` section, SocketCAN on can0.
    hal::CanConfig can;
    can::ProtocolConfig protocol;
    LocalizerConfig localizer;
    RealtimeConfig realtime;
    GuidanceConfig guidance;
};

/// Reads and validates a configuration file. Throws camploc::ConfigError.
DaemonConfig loadDaemonConfig(const std::filesystem::path& path);
/// Parses configuration text; `name` stands for the file in messages (and
/// its folder is the base of relative paths).
DaemonConfig parseDaemonConfig(const std::string& yamlText, const std::string& name);

/// The top-level sections (`camera`, `localizer`, ...) whose content differs
/// between two configuration texts: comments, layout and flow or block style
/// do not count; a section present in one text only does. Throws
/// camploc::ConfigError when a text is not YAML.
std::vector<std::string> changedSections(const std::string& previous, const std::string& next);

/// The configured goal on a site (nullopt without one): a place name becomes
/// its id. Throws camploc::ConfigError, naming the file, line and key, for a
/// place or tag the site lacks, and for a goal whose places are all
/// restricted (it could never have a route).
std::optional<localize::RouteGoal> resolveGuidanceGoal(const GuidanceConfig& config,
                                                       const localize::SiteDescription& site);

}  // namespace camploc::daemon
