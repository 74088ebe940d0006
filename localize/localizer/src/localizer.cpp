#include <algorithm>

#include <camploc/localizer/localizer.h>

namespace camploc::localize {

StageOptions stageOptions(const LocalizerSettings& s) {
    StageOptions o;
    o.stage1.classifier = s.classifier;
    o.stage1.detectOutliers = s.detectOutliers;
    o.features.maxFeatures = s.stage2MaxFeatures;
    o.features.downscale = s.stage2FeatureDownscale;
    o.stage2.minAgreeingViews = s.stage2MinAgreeingViews;
    o.stage2.positionSolve = s.stage2Resection ? LocalizeOptions::PositionSolve::kResectionOnly
                                               : LocalizeOptions::PositionSolve::kBearings;
    return o;
}

CameraIntrinsics queryIntrinsicsFor(const std::optional<CameraIntrinsics>& configured,
                                    const GeometricModel& model, int widthPx) {
    if (configured && configured->valid()) {
        return *configured;
    }
    // The survey's camera, scaled when the query image is of another width.
    return model.intrinsics().forWidth(widthPx);
}

Stage2Outcome runStage2(const Stage2Request& request, const std::function<MonotonicNs()>& now,
                        const std::function<MonotonicNs()>& steadyNow) {
    Stage2Outcome r;
    r.placeIndex = request.placeIndex;
    r.captureNs = request.frame.captureNs;
    const GeometricModel* model = request.map->geometric[request.placeIndex].get();
    if (model == nullptr) {
        r.fix = fail(ErrorCode::kInvalidArgument, "no geometric model for this place");
        return r;
    }
    LocalizeOptions lo = request.options;
    const MonotonicNs t0 = steadyNow();
    if (now) {
        lo.deadlineNs = now() + static_cast<MonotonicNs>(request.budgetMs * kNsPerMillisecond);
        lo.now = now;
    }
    r.fix = localizeGeometricImage(*model, request.frame.image, request.features,
                                   request.intrinsics, lo);
    r.durationNs = steadyNow() - t0;
    return r;
}

Localizer::Localizer(std::shared_ptr<const SiteMap> map, Options options)
    : map_(std::move(map)),
      options_(std::move(options)),
      stages_(stageOptions(options_.settings)),
      topo_(std::make_unique<TopoLocalizer>(*map_->topo, map_->graph, stages_.stage1)) {}

Localizer::Localizer(const Localizer& other)
    : map_(other.map_),
      options_(other.options_),
      stages_(other.stages_),
      topo_(std::make_unique<TopoLocalizer>(*other.topo_)) {}

void Localizer::reset() {
    topo_->reset();
}

Result<PlaceBelief> Localizer::observe(const cv::Mat& image) {
    return topo_->localize(image);
}

std::optional<std::size_t> Localizer::stage2Place(const std::optional<PlaceBelief>& belief,
                                                  std::optional<std::size_t> trackedPlace) const {
    if (!belief) {
        return std::nullopt;  // no frame this tick (or stage 1 failed on it)
    }
    if (trackedPlace && options_.settings.stage2 && *trackedPlace < map_->geometric.size() &&
        map_->geometric[*trackedPlace] != nullptr) {
        return trackedPlace;
    }
    if (belief && !belief->lost && belief->bestIndex >= 0 &&
        belief->confidence >= options_.stage2ConfidenceAbove && options_.settings.stage2 &&
        map_->geometric[static_cast<std::size_t>(belief->bestIndex)] != nullptr) {
        return static_cast<std::size_t>(belief->bestIndex);
    }
    return std::nullopt;
}

Stage2Request Localizer::stage2Request(std::size_t placeIndex, const Frame& frame) const {
    Stage2Request r;
    r.map = map_;
    r.placeIndex = placeIndex;
    r.frame = frame;
    r.features = stages_.features;
    r.options = stages_.stage2;
    r.budgetMs = options_.settings.stage2BudgetMs;
    if (const GeometricModel* model = map_->geometric[placeIndex].get()) {
        r.intrinsics = queryIntrinsicsFor(options_.queryIntrinsics, *model, frame.image.cols);
    }
    return r;
}

Stage2Verdict Localizer::judge(const std::optional<PlaceBelief>& belief,
                               const Stage2Outcome& outcome, std::optional<PoseEstimate>* pose,
                               bool tracking) const {
    if (pose != nullptr) {
        pose->reset();
    }
    if (!outcome.fix) {
        return Stage2Verdict::kRefused;
    }
    // A fix of a place the belief has since left is not published.
    if (!tracking && belief && belief->bestIndex != static_cast<int>(outcome.placeIndex)) {
        return Stage2Verdict::kStale;
    }
    if (pose != nullptr) {
        const GeometricFix& f = *outcome.fix;
        PoseEstimate e;
        e.pose = f.pose ? *f.pose : f.binPose;
        e.origin = f.pose ? PoseOrigin::kContinuous : PoseOrigin::kCell;
        e.captureNs = outcome.captureNs;
        e.placeIndex = outcome.placeIndex;
        for (const VerifiedView& v : f.verified) {
            e.inliers = std::max(e.inliers, v.inliers);
        }
        if (Result<GeodeticFix> g = map_->geodesy->toGeodetic(e.pose)) {
            e.geodetic = *g;
        }
        *pose = std::move(e);
    }
    return Stage2Verdict::kFix;
}

LocalizerResult Localizer::localize(const Frame& frame, const std::function<MonotonicNs()>& now,
                                    const std::function<MonotonicNs()>& steadyNow) {
    LocalizerResult r;
    const MonotonicNs t0 = steadyNow();
    Result<PlaceBelief> b = observe(frame.image);
    r.stage1Ns = steadyNow() - t0;
    if (b) {
        r.belief = std::move(b).value();
    } else {
        r.stage1Error = b.error();
    }
    if (const std::optional<std::size_t> place = stage2Place(r.belief)) {
        r.stage2 = runStage2(stage2Request(*place, frame), now, steadyNow);
        r.verdict = judge(r.belief, *r.stage2, &r.pose);
    }
    return r;
}

TrackedPose::Options TrackedPose::optionsFor(const LocalizerSettings& settings,
                                             double stage1ConfidentAbove) {
    Options o;
    o.on = settings.tracker;
    o.tracker = settings.trackerSettings;
    o.placeHysteresisM = settings.placeHysteresisM;
    o.stage1DisagreementsToDrop = settings.stage1DisagreementsToDrop;
    o.stage1ElsewhereM = settings.stage1ElsewhereM;
    o.challengerFixesToDrop = settings.challengerFixesToDrop;
    o.challengerCellAnswersToDrop = settings.challengerCellAnswersToDrop;
    o.challengerCellAnswersToDropWithOdometry = settings.challengerCellAnswersToDropWithOdometry;
    o.searchStage1AfterS = settings.searchStage1AfterS;
    o.stage1ConfidentAbove = stage1ConfidentAbove;
    return o;
}

void TrackedPose::end(End why) {
    tracker_.reset();
    place_.reset();
    last_.reset();
    clearChallenge();
    searched_.reset();
    lastEnd_ = why;
}

void TrackedPose::clearChallenge() {
    disagreeRun_ = 0;
    challenger_.reset();
    challengerFixes_ = 0;
    challengerCells_ = 0;
}

void TrackedPose::reset() {
    if (tracking()) {
        end(End::kReset);
    }
}

std::optional<PoseEstimate> TrackedPose::step(const SiteMap& map, MonotonicNs frameNs,
                                              const std::optional<PlaceBelief>& belief,
                                              const std::optional<PoseEstimate>& fix) {
    if (!s_.on) {
        return fix;
    }
    bool fresh = false;
    std::optional<PoseTracker::FixVerdict> verdict;
    const auto addFix = [&] {
        verdict = tracker_.addFix(fix->captureNs, fix->pose);
        fresh = *verdict != PoseTracker::FixVerdict::kRejected &&
                *verdict != PoseTracker::FixVerdict::kOutOfOrder && fix->captureNs == frameNs;
        if (*verdict == PoseTracker::FixVerdict::kRestarted) {
            lastEnd_ = End::kGateRestart;
        }
    };
    const bool continuousFix = fix && fix->origin == PoseOrigin::kContinuous;
    if (continuousFix) {
        addFix();
        switch (*verdict) {
            case PoseTracker::FixVerdict::kStarted:
            case PoseTracker::FixVerdict::kRestarted:
            case PoseTracker::FixVerdict::kApplied:
                // A new track, or stage 2 confirms this one: stage 1's
                // disagreement so far is forgiven.
                clearChallenge();
                break;
            case PoseTracker::FixVerdict::kRejected:
                if (challenger_ && fix->placeIndex == *challenger_) {
                    ++challengerFixes_;
                }
                break;
            case PoseTracker::FixVerdict::kOutOfOrder:
                break;
        }
    } else if (fix && fix->inliers > 0 && challenger_ && fix->placeIndex == *challenger_) {
        // A cell answer there: stage 2 verified a view of the challenger,
        // without a continuous pose.
        ++challengerCells_;
    }
    // Stage 1 as the consistency check: confident of a place neither the
    // tracked one nor next to it, that place becomes the challenger, and
    // stage 2 runs there on every other frame. Stage 1 alone does not end
    // a track: near places' edges it names a wrong place for many frames
    // in a row (a view from one side looks like the neighbour's). The
    // track ends when stage 1 keeps disagreeing and stage 2 finds the
    // rover in the challenger, away from the track, without a fix that
    // confirms the track in between (a kidnapping): challengerFixesToDrop
    // continuous poses there, or that many cell answers there as the
    // options say for a track with or without odometry.
    const bool confirmed = verdict == PoseTracker::FixVerdict::kApplied;
    const bool stage1Confident = belief && !belief->lost && belief->bestIndex >= 0 &&
                                 belief->confidence >= s_.stage1ConfidentAbove;
    // A track without fixes for a while, stage 1 confident of another
    // place: the camera may see that place's views now (the track is
    // slow, or past an edge), so stage 2 looks there too. Its fixes go
    // through the gate like any other.
    searched_.reset();
    if (stage1Confident && place_ && tracker_.tracking() && s_.searchStage1AfterS > 0.0 &&
        static_cast<std::size_t>(belief->bestIndex) != *place_ &&
        frameNs - tracker_.lastFixNs() >
            static_cast<MonotonicNs>(s_.searchStage1AfterS * kNsPerSecond)) {
        searched_ = static_cast<std::size_t>(belief->bestIndex);
    }
    if (!confirmed && place_ && stage1Confident) {
        const auto named = static_cast<std::size_t>(belief->bestIndex);
        const std::vector<std::size_t>& next = map.site->neighbours(*place_);
        bool agrees = named == *place_ || std::find(next.begin(), next.end(), named) != next.end();
        if (!agrees && last_) {
            // Near the tracked position (within the distance and 3 sigma of
            // its edge) stage 1 may just be confused by a similar view.
            const std::optional<double> d = map.site->places()[named].signedEdgeDistanceM(
                Eigen::Vector2d(last_->xEastM, last_->yNorthM));
            agrees = d && -*d <= s_.stage1ElsewhereM + 3.0 * last_->positionSigmaM();
        }
        if (agrees) {
            clearChallenge();
        } else {
            ++disagreeRun_;
            if (challenger_ != named) {
                challenger_ = named;
                challengerFixes_ = 0;
                challengerCells_ = 0;
            }
        }
    }
    const int cellsToDrop = odometryCarries(frameNs) ? s_.challengerCellAnswersToDropWithOdometry
                                                     : s_.challengerCellAnswersToDrop;
    if (disagreeRun_ >= s_.stage1DisagreementsToDrop &&
        (challengerFixes_ >= s_.challengerFixesToDrop ||
         (cellsToDrop > 0 && challengerCells_ >= cellsToDrop))) {
        const bool fromChallenger = continuousFix && fix->placeIndex == challenger_;
        end(End::kStage1Elsewhere);
        ++stage1Drops_;
        // This tick's fix, from the challenger and beyond the dropped
        // track's gate, starts the new one.
        if (fromChallenger) {
            addFix();
        }
    }
    if (challenger_ || searched_) {
        turn_ = !turn_;
    } else {
        turn_ = false;
    }
    const bool wasTracking = tracker_.tracking();
    const MonotonicNs at = std::max(frameNs, tracker_.lastFixNs());
    std::optional<SitePose> tracked = tracker_.poseAt(at);
    if (!tracked) {
        if (wasTracking) {
            lastEnd_ = End::kSigmaBound;
        }
        place_.reset();
        last_.reset();
        return fix;  // a cell answer, or nothing, as without the tracker
    }
    place_ = map.site->placeAt(Eigen::Vector2d(tracked->xEastM, tracked->yNorthM), place_,
                               s_.placeHysteresisM);
    last_ = tracked;
    PoseEstimate e;
    e.pose = *tracked;
    if (challenged()) {
        // Here or at the challenger: one Gaussian over both has about half
        // their distance as its sigma, so 3 sigma reaches past the
        // challenger's centroid. The track keeps its own (last_ too: the
        // check above must not see the widened sigma).
        const Place& there = map.site->places()[*challenger_];
        const Eigen::Vector2d here(tracked->xEastM, tracked->yNorthM);
        double d = 0.0;
        if (there.centroidM) {
            d = (*there.centroidM - here).norm();
        } else if (const std::optional<double> edge = there.signedEdgeDistanceM(here)) {
            d = std::max(0.0, -*edge);
        }
        e.pose.covariance.topLeftCorner<2, 2>() += 0.25 * d * d * Eigen::Matrix2d::Identity();
    }
    e.origin = fresh ? PoseOrigin::kContinuous : PoseOrigin::kTracked;
    e.captureNs = at;
    e.inliers = fix ? fix->inliers : 0;
    if (Result<GeodeticFix> g = map.geodesy->toGeodetic(e.pose)) {
        e.geodetic = *g;
    }
    return e;
}

}  // namespace camploc::localize
