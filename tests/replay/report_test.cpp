// The replay report's matching and statistics on synthetic inputs with known
// answers.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <camploc/replay/report.h>

namespace camploc::replay {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr MonotonicNs kFrameNs = 200 * kNsPerMillisecond;  // 5 Hz
constexpr MonotonicNs kStartNs = 1'000'000'000;

/// A drive along +x at 0.3 m per frame in place 1 for 10 frames, then a
/// teleport to (100, 50) in place 2 for 10 frames.
std::vector<TruthFrame> drive() {
    std::vector<TruthFrame> t;
    for (int i = 0; i < 20; ++i) {
        TruthFrame f;
        f.sequence = static_cast<std::uint64_t>(i);
        f.captureNs = kStartNs + i * kFrameNs;
        if (i < 10) {
            f.pose.xEastM = 0.3 * i;
            f.placeId = 1;
        } else {
            f.pose.xEastM = 100.0 + 0.3 * (i - 10);
            f.pose.yNorthM = 50.0;
            f.placeId = 2;
        }
        f.pose.yawRad = 0.0;
        t.push_back(f);
    }
    return t;
}

/// The estimate of frame i: sent `ageMs` after its capture.
Estimate estimateOf(const TruthFrame& f, double ageMs, int placeId, double dxM, double dyawDeg) {
    Estimate e;
    e.sendNs = f.captureNs + static_cast<MonotonicNs>(ageMs * 1e6);
    e.ageS = ageMs / 1000.0;
    e.placeId = placeId;
    e.mode = 2;
    e.xEastM = f.pose.xEastM + dxM;
    e.yNorthM = f.pose.yNorthM;
    e.yawRad = f.pose.yawRad + dyawDeg * std::numbers::pi / 180.0;
    return e;
}

TEST(ReplayStats, PercentileInterpolatesLikeNumpy) {
    EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 50), 2.5);
    EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 90), 3.7);
    EXPECT_DOUBLE_EQ(percentile({7}, 90), 7.0);
    EXPECT_DOUBLE_EQ(percentile({}, 50), 0.0);
    EXPECT_DOUBLE_EQ(percentile({0, 10}, 0), 0.0);
    EXPECT_DOUBLE_EQ(percentile({0, 10}, 100), 10.0);
}

TEST(ReplayStats, FindsTheTeleport) {
    EXPECT_EQ(findKidnappings(drive(), 5.0), (std::vector<std::size_t>{10}));
    EXPECT_TRUE(findKidnappings(drive(), 500.0).empty());
}

TEST(ReplayMatch, MatchesByCaptureTimeNotSendTime) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    // Frame 3's estimate sent late (350 ms: after frame 4 was captured) must
    // still go to frame 3; frame 4 gets its own.
    e.push_back(estimateOf(t[3], 350, 1, 0, 0));
    e.push_back(estimateOf(t[4], 20, 1, 0, 0));
    // A status tick without a new frame: same capture as frame 4, sent later.
    Estimate stale = estimateOf(t[4], 120, 7, 0, 0);
    e.push_back(stale);
    // An estimate whose capture is between frames, beyond the tolerance.
    Estimate off = estimateOf(t[6], 30, 1, 0, 0);
    off.ageS = 0.030 - 0.090;  // capture 90 ms after frame 6: 110 ms before frame 7
    e.push_back(off);
    // Without an age it cannot be matched.
    Estimate noAge = estimateOf(t[8], 30, 1, 0, 0);
    noAge.ageS.reset();
    e.push_back(noAge);

    std::size_t unmatched = 0;
    const auto m = matchEstimates(t, e, 50 * kNsPerMillisecond, &unmatched);
    ASSERT_EQ(m.size(), t.size());
    ASSERT_TRUE(m[3].has_value());
    EXPECT_EQ(m[3]->sendNs, t[3].captureNs + 350 * kNsPerMillisecond);
    ASSERT_TRUE(m[4].has_value());
    EXPECT_EQ(m[4]->placeId, 1) << "expected the first estimate sent for frame 4";
    EXPECT_FALSE(m[6].has_value()) << "90 ms off with a 50 ms tolerance: expected no match";
    EXPECT_FALSE(m[7].has_value());
    EXPECT_FALSE(m[8].has_value()) << "no EstimateAge: expected no match";
    EXPECT_EQ(unmatched, 2u) << "the off-time and the age-less estimates";
}

TEST(ReplayMatch, ALateStagePosePublishedWithItsFramesCaptureCompletesThatFrame) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    // Frame 3's own tick: place, no position.
    Estimate own = estimateOf(t[3], 20, 1, 0, 0);
    own.xEastM.reset();
    own.yNorthM.reset();
    own.yawRad.reset();
    e.push_back(own);
    // Its stage-2 pose, 1.3 s later in another tick (whose belief names place
    // 2), with frame 3's capture time 0.4 ms off (EstimateAge's milliseconds).
    Estimate late = estimateOf(t[3], 1300.4, 2, 0.25, 1.0);
    late.ageS = 1.300;  // as decoded: send - age is 0.4 ms after the capture
    late.positionSigmaM = 0.5;
    e.push_back(late);
    // A later third estimate for frame 3 with another position changes nothing.
    e.push_back(estimateOf(t[3], 2000, 2, 9.0, 9.0));
    const auto m = matchEstimates(t, e, 50 * kNsPerMillisecond, nullptr);
    ASSERT_TRUE(m[3].has_value());
    EXPECT_EQ(m[3]->placeId, 1) << "expected the place of the frame's own, first estimate";
    EXPECT_EQ(m[3]->sendNs, t[3].captureNs + 20 * kNsPerMillisecond);
    ASSERT_TRUE(m[3]->hasPosition()) << "expected the late pose's position";
    EXPECT_NEAR(*m[3]->xEastM, t[3].pose.xEastM + 0.25, 1e-9);
    EXPECT_EQ(m[3]->positionSigmaM, std::optional<double>(0.5));
}

TEST(ReplayMatch, APoseCarriedForwardIsScoredOnTheFrameOfItsTick) {
    // A tracker's publications in lock-step: frame 2 has a fix (age 0); the
    // ticks of frames 3-6 publish the pose carried forward, stamped with the
    // fix's capture time (EstimateAge 0.2 .. 0.8 s, the age of the evidence),
    // each 0.1 m further off with a growing sigma; frame 7 has a new fix.
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 2; i <= 7; ++i) {
        const int fix = i == 7 ? 7 : 2;
        Estimate x = estimateOf(t[i], 0.0, t[i].placeId, 0.1 * (i - fix), 0.0);
        x.sendNs = t[i].captureNs;  // sent in frame i's tick
        x.ageS = nsToSeconds(t[i].captureNs - t[fix].captureNs);
        x.positionSigmaM = 0.1 + 0.1 * (i - fix);
        x.poseSource = 0;
        e.push_back(x);
    }
    std::size_t unmatched = 99;
    const auto m = matchEstimates(t, e, kFrameNs / 2, &unmatched);
    EXPECT_EQ(unmatched, 0u);
    for (int i = 2; i <= 7; ++i) {
        ASSERT_TRUE(m[i].has_value()) << "frame " << i << ": expected the pose of its tick";
        EXPECT_EQ(m[i]->sendNs, t[i].captureNs) << "frame " << i;
    }
    EXPECT_FALSE(m[8].has_value());
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.poses.count, 6u) << "the fixes and the four carried poses";
    EXPECT_EQ(r.framesWithPoseFromFirstPose, 6u);
    ASSERT_TRUE(r.perFrame[5].positionErrorM.has_value());
    EXPECT_NEAR(*r.perFrame[5].positionErrorM, 0.3, 1e-9)
        << "frame 5's carried pose against frame 5's truth";
    EXPECT_NEAR(*r.perFrame[5].positionNees, 0.3 * 0.3 / (0.4 * 0.4), 1e-9);
    ASSERT_EQ(r.byEvidenceAge.size(), 4u);
    EXPECT_EQ(r.byEvidenceAge[0].positionErrorM.count, 2u) << "the fixes of frames 2 and 7";
    EXPECT_EQ(r.byEvidenceAge[1].positionErrorM.count, 4u) << "carried 0.2, 0.4, 0.6, 0.8 s";
    EXPECT_NEAR(r.byEvidenceAge[1].positionErrorM.median, 0.25, 1e-9);
}

// After a kidnapping: when the tracker said its track was in doubt, when
// the place and then the pose were right again, and how many frames
// meanwhile claimed a small sigma for a pose far off (the old track's).
TEST(ReplayReport, AKidnappingIsNoticedRelocalizedAndItsConfidentWrongPosesCounted) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 0; i < 20; ++i) {
        Estimate x = estimateOf(t[i], 10.0, t[i].placeId, 0.0, 0.0);
        x.positionSigmaM = 0.2;
        x.poseSource = 0;
        x.trackState = Estimate::kTrackStateTracking;
        if (i >= 10 && i < 13) {
            // The old track goes on in place 1, about 100 m from the truth.
            x.placeId = 1;
            x.xEastM = 3.0 + 0.3 * (i - 10);
            x.yNorthM = 0.0;
        }
        if (i == 11 || i == 12) {
            x.trackState = Estimate::kTrackStateRelocalizing;
            x.positionSigmaM = i == 11 ? 0.5 : 50.0;  // 11 still confident, 12 widened
        }
        if (i == 13) {
            *x.xEastM += 2.0;  // the right place, 2 m off
        }
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    ASSERT_EQ(r.kidnappings.size(), 1u);
    const Kidnapping& k = r.kidnappings[0];
    EXPECT_EQ(k.framesToNotice, std::optional<int>(2)) << "frame 11 says relocalizing";
    EXPECT_EQ(k.framesToRelocalize, std::optional<int>(4)) << "frame 13 names place 2";
    EXPECT_EQ(k.framesToPose, std::optional<int>(5)) << "frame 13 is 2 m off, 14 on the truth";
    EXPECT_EQ(k.confidentlyWrong, 2) << "frames 10 (0.2 m) and 11 (0.5 m); 12 claims 50 m";
    EXPECT_THAT(formatReportText(r),
                HasSubstr("frame 10 to place 2: 4 frames to the right place (noticed after 2 "
                          "frames, within 1 m after 5 frames; 2 frames meanwhile over 3 m off "
                          "claiming a sigma below 1 m)"));
}

TEST(ReplayReport, KnownAnswers) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 0; i < 20; ++i) {
        if (i == 15) {
            continue;  // a frame without an estimate: counts as wrong place
        }
        // Position error i/10 m (0.0 .. 1.9), heading error i degrees; the
        // first 3 frames after the teleport still name place 1.
        const int place = (i >= 10 && i < 13) ? 1 : t[i].placeId;
        e.push_back(estimateOf(t[i], 10.0 + i, place, i / 10.0, static_cast<double>(i)));
    }
    std::vector<HeartbeatSample> hb{{kStartNs, 4.8, 0},
                                    {kStartNs + kNsPerSecond, 5.0, 2},
                                    {kStartNs + 2 * kNsPerSecond, 5.2, 1}};
    const ReplayReport r = computeReport(t, e, hb, ReportOptions{});
    EXPECT_EQ(r.frames, 20u);
    EXPECT_EQ(r.matched, 19u);
    EXPECT_EQ(r.inPlace, 20u);
    EXPECT_EQ(r.placeCorrect, 16u) << "20 frames - 3 wrong after the teleport - 1 missing";
    EXPECT_DOUBLE_EQ(r.placeCorrectFraction(), 0.8);
    std::vector<double> errs;
    std::vector<double> heads;
    for (int i = 0; i < 20; ++i) {
        if (i != 15) {
            errs.push_back(i / 10.0);
            heads.push_back(i);
        }
    }
    EXPECT_NEAR(r.poses.positionErrorM.median, percentile(errs, 50), 1e-9);
    EXPECT_NEAR(r.poses.positionErrorM.median, 0.9, 1e-9);
    EXPECT_NEAR(r.poses.positionErrorM.p90, 1.72,
                1e-9);  // 19 values: position 16.2 -> 1.7 + 0.2*0.1
    EXPECT_NEAR(r.poses.headingErrorDeg.median, 9.0, 1e-6);
    EXPECT_NEAR(r.poses.headingErrorDeg.p90, 17.2, 1e-6);
    ASSERT_EQ(r.kidnappings.size(), 1u);
    EXPECT_EQ(r.kidnappings[0].frame, 10u);
    EXPECT_EQ(r.kidnappings[0].toPlaceId, 2);
    EXPECT_EQ(r.kidnappings[0].framesToRelocalize, std::optional<int>(4))
        << "frames 10, 11, 12 wrong, 13 right: expected 4";
    ASSERT_TRUE(r.frameRateHz.has_value());
    EXPECT_DOUBLE_EQ(*r.frameRateHz, 5.0);
    EXPECT_EQ(r.deadlineMissesMax, std::optional<int>(2));
    EXPECT_NEAR(r.latencyMs.median, 19.0, 1e-6) << "ages 10..29 ms without 25";
    EXPECT_EQ(r.unmatchedEstimates, 0u);

    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("correct place              80.0 %"));
    EXPECT_THAT(text, HasSubstr("frame 10 to place 2: 4 frames to the right place"));
    EXPECT_THAT(formatReportMarkdown(r), HasSubstr("| correct place | 80.0 % (16 of 20) |"));
    const std::string csv = formatReportCsv(r);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 21) << "header + one row per frame";
    EXPECT_THAT(csv, HasSubstr("\n15,4000000000,101.500,50.000,0.00,2,,,,,,,,,,,,,,,,,\n"))
        << "the frame without an estimate has empty estimate fields (and no border distance)";
    EXPECT_TRUE(r.byBorderDistance.empty()) << "no frame has a border distance";
    EXPECT_THAT(text, Not(HasSubstr("place's edge")));
}

TEST(ReplayReport, CorrectPlaceByDistanceToThePlacesEdge) {
    std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    // Frame i stands i m from its place's edge (frame 19: none known);
    // frames 1, 4 and 8 name the wrong place.
    for (int i = 0; i < 20; ++i) {
        if (i < 19) {
            t[static_cast<std::size_t>(i)].borderDistanceM = static_cast<double>(i);
        }
        const bool wrong = i == 1 || i == 4 || i == 8;
        e.push_back(estimateOf(t[static_cast<std::size_t>(i)], 10.0,
                               wrong ? 7 : t[static_cast<std::size_t>(i)].placeId, 0, 0));
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    ASSERT_EQ(r.byBorderDistance.size(), 4u) << "bands 0-3, 3-6, 6-10 m and beyond";
    const std::size_t frames[4] = {3, 3, 4, 9};  // 0..2, 3..5, 6..9, 10..18
    const std::size_t right[4] = {2, 2, 3, 9};
    for (std::size_t b = 0; b < 4; ++b) {
        EXPECT_EQ(r.byBorderDistance[b].frames, frames[b]) << "band " << b << ": frames";
        EXPECT_EQ(r.byBorderDistance[b].placeCorrect, right[b]) << "band " << b << ": correct";
    }
    EXPECT_TRUE(std::isinf(r.byBorderDistance[3].toM)) << "the last band has no upper end";
    EXPECT_THAT(formatReportText(r),
                HasSubstr("edge 0-3 m: 66.7 % of 3, 3-6 m: 66.7 % of 3, 6-10 m: 75.0 % of 4, "
                          ">= 10 m: 100.0 % of 9"));
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",unknown,18.00,,,,\n"))
        << "frame 18's border distance before the (empty, no sigma) NEES columns";
}

TEST(ReplayReport, CoverageCountsErrorsWithinOneAndThreeOfTheirSigmas) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 0; i < 20; ++i) {
        if (i == 15) {
            continue;
        }
        // Position error i/10 m against a sigma of 0.55 m, heading error i
        // degrees against 2.5 degrees; frame 19 publishes no sigma.
        Estimate x = estimateOf(t[i], 10.0, t[i].placeId, i / 10.0, static_cast<double>(i));
        if (i != 19) {
            x.positionSigmaM = 0.55;
            x.headingSigmaRad = 2.5 * std::numbers::pi / 180.0;
        }
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.poses.positionCoverage.count, 18u) << "19 poses, one without a sigma";
    EXPECT_EQ(r.poses.positionCoverage.within1, 6u) << "errors 0.0 .. 0.5 m are within 0.55 m";
    EXPECT_EQ(r.poses.positionCoverage.within3, 16u)
        << "errors up to 1.6 m (no frame 15) within 1.65 m";
    EXPECT_EQ(r.poses.headingCoverage.count, 18u);
    EXPECT_EQ(r.poses.headingCoverage.within1, 3u) << "0, 1, 2 deg within 2.5 deg";
    EXPECT_EQ(r.poses.headingCoverage.within3, 8u) << "0 .. 7 deg within 7.5 deg";
    EXPECT_NEAR(r.poses.positionCoverage.sigma.median, 0.55, 1e-9);
    EXPECT_NEAR(r.poses.headingCoverage.sigma.median, 2.5, 1e-9) << "heading sigmas in degrees";
    ASSERT_TRUE(r.perFrame[4].positionErrorSigmas.has_value());
    EXPECT_NEAR(*r.perFrame[4].positionErrorSigmas, 0.4 / 0.55, 1e-9);
    EXPECT_FALSE(r.perFrame[19].positionErrorSigmas.has_value()) << "no sigma, no ratio";
    EXPECT_THAT(formatReportText(r),
                HasSubstr("position error vs sigma    33.3 % within 1 sigma, 88.9 % within 3 "
                          "sigma (18 poses"));
    EXPECT_THAT(formatReportMarkdown(r), HasSubstr("| heading error against its published sigma | "
                                                   "16.7 % within 1 sigma, 44.4 % within 3 sigma"));
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",0.550,2.50,unknown,,")) << "the sigma columns";

    std::vector<Estimate> unsigned_;
    for (const TruthFrame& f : t) {
        unsigned_.push_back(estimateOf(f, 10.0, f.placeId, 0.1, 1.0));  // poses, no sigma
    }
    const ReplayReport none = computeReport(t, unsigned_, {}, ReportOptions{});
    EXPECT_THAT(formatReportText(none), HasSubstr("position error vs sigma    no sigma published"));
}

TEST(ReplayReport, SplitsContinuousPosesFromCellAnswersByThePoseSource) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    const double uniformSigmaRad = std::numbers::pi / std::sqrt(3.0);  // 103.9 deg
    for (int i = 0; i < 20; ++i) {
        // Even frames: continuous poses, 0.1 m off with a 0.2 m sigma, heading
        // sigma 1 deg. Odd frames: cell answers, 5 m off with a 1 m sigma and
        // the uniform heading sigma, but frame 1 with a heading bin's 13 deg
        // (the source, not the sigma, tells them apart). Frame 19: a position
        // without sigmas or source.
        const bool cont = i % 2 == 0;
        Estimate x = estimateOf(t[i], 10.0, t[i].placeId, cont ? 0.1 : 5.0, cont ? 0.5 : 90.0);
        if (i != 19) {
            x.positionSigmaM = cont ? 0.2 : 1.0;
            x.headingSigmaRad = cont     ? std::numbers::pi / 180.0
                                : i == 1 ? 13.0 * std::numbers::pi / 180.0
                                         : uniformSigmaRad;
            x.poseSource = cont ? 0 : 1;
        }
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.poses.count, 20u);
    EXPECT_EQ(r.continuous.count, 10u) << "the even frames";
    EXPECT_EQ(r.cellAnswers.count, 10u) << "the odd frames, 19 (no source) included";
    EXPECT_NEAR(r.continuous.positionErrorM.median, 0.1, 1e-9);
    EXPECT_NEAR(r.cellAnswers.positionErrorM.median, 5.0, 1e-9);
    EXPECT_EQ(r.continuous.positionCoverage.within3, 10u) << "0.1 m within 3 x 0.2 m";
    EXPECT_EQ(r.cellAnswers.positionCoverage.count, 9u) << "frame 19 has no sigma";
    EXPECT_EQ(r.cellAnswers.positionCoverage.within3, 0u) << "5 m is beyond 3 x 1 m";
    EXPECT_NEAR(r.continuous.headingErrorDeg.median, 0.5, 1e-6);
    EXPECT_NEAR(r.cellAnswers.headingCoverage.sigma.median, 103.923, 1e-3);
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",0.200,1.00,continuous,,"));
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",1.000,13.00,cell,,"));
    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("frames with a site position 20 (10 continuous poses, 10 cell "
                                "answers)"));
    EXPECT_THAT(text, HasSubstr("continuous poses           10: position median 0.100 m, p90 "
                                "0.100 m, 100.0 % within 3 sigma (sigma median 0.200 m)"));
    EXPECT_THAT(formatReportMarkdown(r),
                HasSubstr("| position error median / p90, cell answers | 5.000 m / 5.000 m |"));

    const ReplayReport none = computeReport(t, {}, {}, ReportOptions{});
    EXPECT_THAT(formatReportText(none), HasSubstr("continuous poses           none"));
}

// The continuous poses that said Mode 6 (the tracker's predictions, no fix
// of their own) are scored again on their own: a cell answer with Mode 6 is
// not one of them.
TEST(ReplayReport, DeadReckonedPosesAreTheContinuousOnesThatSayMode6) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 0; i < 20; ++i) {
        // Frames 0-9: fixes 0.1 m off (Mode 2); frames 10-15: dead reckoned
        // 0.4 m off (Mode 6); 16-19: cell answers 5 m off, frame 16 Mode 6.
        const bool fix = i < 10, dead = i >= 10 && i < 16;
        Estimate x = estimateOf(t[i], 10.0, t[i].placeId, fix ? 0.1 : dead ? 0.4 : 5.0, 0.0);
        x.positionSigmaM = fix ? 0.2 : dead ? 0.3 : 2.0;
        x.headingSigmaRad = std::numbers::pi / 180.0;
        x.poseSource = fix || dead ? 0 : 1;
        x.mode = dead || i == 16 ? Estimate::kModeDeadReckoning : 2;
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.continuous.count, 16u) << "fixes and predictions are both continuous poses";
    EXPECT_EQ(r.deadReckoned.count, 6u) << "frames 10-15; frame 16 is a cell answer";
    EXPECT_NEAR(r.deadReckoned.positionErrorM.median, 0.4, 1e-9);
    EXPECT_EQ(r.deadReckoned.positionCoverage.within3, 6u) << "0.4 m within 3 x 0.3 m";
    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("  of them dead reckoning   6: position median 0.400 m"));
    EXPECT_THAT(formatReportMarkdown(r),
                HasSubstr("| position error median / p90, of them dead reckoning | 0.400 m / "
                          "0.400 m |"));
    const ReplayReport none = computeReport(t, {}, {}, ReportOptions{});
    EXPECT_THAT(formatReportText(none), HasSubstr("  of them dead reckoning   none"));
}

// A window (a whiteout, an odometry fault) is scored on its own: the poses
// captured in it, when the odometry was said not ok, how many frames after
// its end the tracker had a fix again, and the largest jump of the published
// position beyond the truth's motion.
TEST(ReplayReport, AWindowIsScoredOnItsOwn) {
    const std::vector<TruthFrame> t = drive();  // 0.3 m a frame along x, frames 0-9
    std::vector<Estimate> e;
    for (int i = 0; i < 10; ++i) {
        // Frames 2-5 (0.4-1.0 s) dead reckoned with the odometry stale from
        // frame 3; frame 5 jumps 0.5 m ahead (0.2 m off before, 0.7 m after,
        // then 0.1 m); fixes again from frame 7.
        const double dx = i < 2 ? 0.0 : i < 5 ? 0.2 : i == 5 ? 0.7 : 0.1;
        Estimate x = estimateOf(t[i], 10.0, 1, dx, 0.0);
        x.positionSigmaM = 0.1;
        x.poseSource = 0;
        const bool dead = i >= 2 && i <= 6;
        x.mode = dead ? Estimate::kModeDeadReckoning : 2;
        x.trackState = dead ? 3 : Estimate::kTrackStateTracking;
        x.odometryState = i >= 3 && i <= 5 ? 2 : Estimate::kOdometryOk;
        x.trackerSeen = true;
        e.push_back(x);
    }
    ReportOptions o;
    o.windows = {{"dropout", 0.4, 1.2}, {"calm", 1.6, 1.8}};
    const ReplayReport r = computeReport(t, e, {}, o);
    ASSERT_EQ(r.windows.size(), 2u);
    const WindowScore& w = r.windows[0];
    EXPECT_EQ(w.frames, 4u) << "frames 2-5, captured 0.4-1.0 s after the first";
    EXPECT_EQ(w.poses.count, 4u);
    EXPECT_EQ(w.deadReckoned, 4u);
    EXPECT_TRUE(w.trackedBefore) << "frame 1, before the window, was tracking";
    EXPECT_NEAR(w.poses.positionErrorM.max, 0.7, 1e-9) << "frame 5";
    EXPECT_EQ(w.poses.positionCoverage.within3, 3u) << "0.7 m is beyond 3 x 0.1 m";
    ASSERT_TRUE(w.odometryNoticedAfterS.has_value());
    EXPECT_NEAR(*w.odometryNoticedAfterS, 0.2, 1e-9) << "frame 3, 0.2 s into the window";
    EXPECT_EQ(w.odometryNoticedState, 2);
    ASSERT_TRUE(w.framesToTrackingAfter.has_value());
    EXPECT_EQ(*w.framesToTrackingAfter, 2) << "frame 6 is the first after the window, 7 tracks";
    ASSERT_TRUE(w.largestJumpM.has_value());
    EXPECT_NEAR(*w.largestJumpM, 0.5, 1e-9) << "frame 5 moved 0.8 m, the truth 0.3 m";
    const WindowScore& calm = r.windows[1];
    EXPECT_FALSE(calm.odometryNoticedAfterS.has_value()) << "ok from frame 6 on";
    EXPECT_EQ(calm.framesToTrackingAfter, 1);
    EXPECT_THAT(
        formatReportText(r),
        HasSubstr(
            "window dropout 0.4-1.2 s: 4 frames, 4 with a site position (4 dead "
            "reckoning), a track before; position median 0.200 m, max 0.700 m, 75.0 % within 3 "
            "sigma (sigma max 0.100 m); odometry not ok after 0.20 s (state 2); "
            "tracking again 2 frames after; largest jump 0.500 m"));
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",track_state,odometry_state\n"));
}

TEST(ReplayWindow, ParsesLabelStartAndEndAndSaysWhatIsWrong) {
    Result<WindowSpec> w = parseWindowSpec("odometry:dropout:40:42.5");
    ASSERT_TRUE(w) << w.error().message;
    EXPECT_EQ(w->label, "odometry:dropout") << "the label may hold colons; the times are last";
    EXPECT_DOUBLE_EQ(w->startS, 40.0);
    EXPECT_DOUBLE_EQ(w->endS, 42.5);
    for (const char* bad :
         {"40:50", "whiteout:50:40", "whiteout:x:50", "whiteout:-1:5", ":40:50", "whiteout:40:"}) {
        Result<WindowSpec> b = parseWindowSpec(bad);
        ASSERT_FALSE(b) << bad << " should be refused";
        EXPECT_THAT(b.error().message, HasSubstr("LABEL:START_S:END_S")) << bad;
    }
}

TEST(ReplayReport, NeesIsTheSquaredErrorInSigmasAgainstItsChiSquareBound) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    // Frames 0-3: 0.2 m off with a 0.1 m sigma (NEES 4), heading 1 deg off
    // with a 0.5 deg sigma (NEES 4). Frames 4-7: one sigma off in both (NEES
    // 1). Frames 8-9: 0.3 m off (NEES 9), heading exact (NEES 0). Frames 10-19:
    // no estimate.
    for (int i = 0; i < 10; ++i) {
        const double dx = i < 4 ? 0.2 : i < 8 ? 0.1 : 0.3;
        const double dyawDeg = i < 4 ? 1.0 : i < 8 ? 0.5 : 0.0;
        Estimate x = estimateOf(t[i], 10.0, t[i].placeId, dx, dyawDeg);
        x.positionSigmaM = 0.1;
        x.headingSigmaRad = 0.5 * std::numbers::pi / 180.0;
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    ASSERT_TRUE(r.perFrame[0].positionNees.has_value());
    EXPECT_NEAR(*r.perFrame[0].positionNees, 4.0, 1e-9) << "0.2 m error, 0.1 m sigma";
    EXPECT_NEAR(*r.perFrame[0].headingNees, 4.0, 1e-9) << "1 deg error, 0.5 deg sigma";
    EXPECT_NEAR(*r.perFrame[8].positionNees, 9.0, 1e-9) << "0.3 m error, 0.1 m sigma";
    EXPECT_FALSE(r.perFrame[12].positionNees.has_value()) << "no estimate, no NEES";
    const Nees& pn = r.poses.positionCoverage.nees;
    EXPECT_EQ(pn.dof, 2) << "one distance against one position sigma: 2 dof";
    EXPECT_DOUBLE_EQ(pn.bound, 5.991);
    EXPECT_EQ(pn.count, 10u);
    EXPECT_NEAR(pn.mean, (4 * 4.0 + 4 * 1.0 + 2 * 9.0) / 10.0, 1e-9) << "expected 3.8";
    EXPECT_EQ(pn.withinBound, 8u) << "NEES 4 and 1 within 5.991, 9 beyond";
    const Nees& hn = r.poses.headingCoverage.nees;
    EXPECT_EQ(hn.dof, 1);
    EXPECT_DOUBLE_EQ(hn.bound, 3.841);
    EXPECT_NEAR(hn.mean, (4 * 4.0 + 4 * 1.0) / 10.0, 1e-9) << "expected 2.0";
    EXPECT_EQ(hn.withinBound, 6u) << "NEES 1 and 0 within 3.841, 4 beyond";
    EXPECT_EQ(r.continuous.positionCoverage.nees.count, 0u) << "no PoseSource: cell answers";
    EXPECT_NEAR(r.cellAnswers.positionCoverage.nees.mean, 3.8, 1e-9);

    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("position NEES              mean 3.80 (expected about 2 when "
                                "sigma is calibrated), 80.0 % within the chi-square 95 % bound "
                                "5.991 (2 dof, 10 poses)"));
    EXPECT_THAT(text, HasSubstr("heading NEES               mean 2.00 (expected about 1 when "
                                "sigma is calibrated), 60.0 % within the chi-square 95 % bound "
                                "3.841 (1 dof, 10 poses)"));
    EXPECT_THAT(text, HasSubstr("cell answers               10: position median 0.200 m, p90 "
                                "0.300 m, 100.0 % within 3 sigma (sigma median 0.100 m), NEES "
                                "mean 3.80; heading"))
        << "within 3 sigma, yet the NEES says the sigma is too small";
    EXPECT_THAT(text, HasSubstr("% within 3 sigma, NEES mean 2.00\n"))
        << "the cell answers' heading NEES";
    const std::string md = formatReportMarkdown(r);
    EXPECT_THAT(md, HasSubstr("| position NEES | mean 3.80 (expected about 2"));
    EXPECT_THAT(md, HasSubstr("| heading NEES, cell answers | mean 2.00 (expected about 1"));
    const std::string csv = formatReportCsv(r);
    EXPECT_THAT(csv, HasSubstr(",position_nees,heading_nees,track_state,odometry_state\n"))
        << "the last two columns";
    EXPECT_THAT(csv, HasSubstr(",unknown,,4.000,4.000,,\n")) << "frame 0's NEES";
    EXPECT_THAT(csv, HasSubstr(",unknown,,9.000,0.000,,\n")) << "frame 8's NEES";

    const ReplayReport none = computeReport(t, {}, {}, ReportOptions{});
    EXPECT_EQ(none.poses.positionCoverage.nees.count, 0u);
}

TEST(ReplayReport, PositionErrorByEvidenceAgeAndPosesFromTheFirstOne) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    // Frames 0-1 and 7: a place without a position; 5-6: no estimate. Frames
    // 2-4: 50 ms old evidence, 0.1 m off; 8-11: 0.2 s (the bin's lower edge)
    // and 0.5 s old, 0.5 m off; 12-19: 3.2 s old, 2 m off (frame 19: 3 m).
    for (int i = 0; i < 20; ++i) {
        if (i == 5 || i == 6) {
            continue;
        }
        const double ageMs = i < 5 ? 50.0 : i == 8 ? 200.0 : i < 12 ? 500.0 : 3200.0;
        const double dx = i < 5 ? 0.1 : i < 12 ? 0.5 : i < 19 ? 2.0 : 3.0;
        Estimate x = estimateOf(t[i], ageMs, t[i].placeId, dx, 0.0);
        if (i < 2 || i == 7) {
            x.xEastM.reset();
            x.yNorthM.reset();
            x.yawRad.reset();
        }
        e.push_back(x);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.framesFromFirstPose, 18u) << "frames 2 to 19";
    EXPECT_EQ(r.framesWithPoseFromFirstPose, 15u) << "all but frames 5, 6 and 7";
    EXPECT_NEAR(r.poseFractionFromFirstPose(), 15.0 / 18.0, 1e-12);
    ASSERT_EQ(r.byEvidenceAge.size(), 4u) << "< 0.2 s, 0.2-1 s, 1-3 s, >= 3 s";
    const std::size_t counts[4] = {3, 4, 0, 8};
    const double medians[4] = {0.1, 0.5, 0.0, 2.0};
    for (std::size_t b = 0; b < 4; ++b) {
        EXPECT_EQ(r.byEvidenceAge[b].positionErrorM.count, counts[b]) << "bin " << b;
        EXPECT_NEAR(r.byEvidenceAge[b].positionErrorM.median, medians[b], 1e-9) << "bin " << b;
    }
    EXPECT_NEAR(r.byEvidenceAge[3].positionErrorM.p90, 2.3, 1e-9) << "seven 2 m and one 3 m";
    EXPECT_TRUE(std::isinf(r.byEvidenceAge[3].toS)) << "the last bin has no upper end";

    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("pose on 83.3 % of the frames from the first pose on (15 of 18)"));
    EXPECT_THAT(text, HasSubstr("position error by evidence age < 0.2 s: median 0.100 m, p90 "
                                "0.100 m (3 poses); 0.2-1 s: median 0.500 m, p90 0.500 m (4 "
                                "poses); 1-3 s: none; >= 3 s: median 2.000 m, p90 2.300 m (8 "
                                "poses)"));
    const std::string md = formatReportMarkdown(r);
    EXPECT_THAT(md, HasSubstr("| frames with a site position from the first one on | 83.3 % (15 "
                              "of 18) |"));
    EXPECT_THAT(md, HasSubstr("| position error by evidence age | < 0.2 s: median 0.100 m"));

    const ReplayReport none = computeReport(t, {}, {}, ReportOptions{});
    EXPECT_EQ(none.framesFromFirstPose, 0u);
    EXPECT_TRUE(none.byEvidenceAge.empty()) << "no pose, no bins";
}

TEST(ReplayReport, PlacesWithoutPositionsReportNoPositionError) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (const TruthFrame& f : t) {
        Estimate est = estimateOf(f, 10.0, f.placeId, 0, 0);
        est.xEastM.reset();  // stage 1 alone: a place, no site position or heading
        est.yNorthM.reset();
        est.yawRad.reset();
        e.push_back(est);
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    EXPECT_EQ(r.poses.count, 0u);
    const std::string text = formatReportText(r);
    EXPECT_THAT(text, HasSubstr("position and heading error none (no site positions)"));
    EXPECT_THAT(text, Not(HasSubstr("median 0.000 m"))) << "no positions is not a 0 m error";
    const std::string md = formatReportMarkdown(r);
    EXPECT_THAT(md, HasSubstr("| frames with a site position | 0 "));
    EXPECT_THAT(md, Not(HasSubstr("position error median"))) << "no error row without positions";
}

TEST(ReplayReport, NeverRelocalizedIsReported) {
    const std::vector<TruthFrame> t = drive();
    std::vector<Estimate> e;
    for (int i = 0; i < 20; ++i) {
        e.push_back(estimateOf(t[i], 10.0, 1, 0, 0));  // always place 1
    }
    const ReplayReport r = computeReport(t, e, {}, ReportOptions{});
    ASSERT_EQ(r.kidnappings.size(), 1u);
    EXPECT_FALSE(r.kidnappings[0].framesToRelocalize.has_value());
    EXPECT_THAT(formatReportText(r), HasSubstr("not relocalized"));
    EXPECT_THAT(formatReportText(r), HasSubstr("frame rate (heartbeat)     not in the log"));
}

TEST(ReplayPlayed, TimelineRepeatsPassesStampedMidInterval) {
    const std::vector<TruthFrame> truth = drive();  // 20 frames, 200 ms apart
    const MonotonicNs playStartNs = 50 * kNsPerSecond;
    // Two passes of 4 s start before 57 s (50 s and 54 s), the third (58 s) does not.
    const std::vector<TruthFrame> t =
        playedTimeline(truth, playStartNs, kFrameNs, playStartNs + 7 * kNsPerSecond);
    ASSERT_EQ(t.size(), 40u) << "expected two passes of 20 frames";
    EXPECT_EQ(t[0].captureNs, playStartNs + kFrameNs / 2) << "frame 0 shown from 50.0 to 50.2 s";
    EXPECT_EQ(t[19].captureNs, playStartNs + 19 * kFrameNs + kFrameNs / 2)
        << "the last frame is shown for one interval";
    EXPECT_EQ(t[20].captureNs, playStartNs + 20 * kFrameNs + kFrameNs / 2)
        << "pass 2 starts one interval after the last frame of pass 1";
    EXPECT_EQ(t[20].sequence, 0u);
    EXPECT_EQ(t[25].placeId, truth[5].placeId);
    EXPECT_TRUE(playedTimeline({}, playStartNs, kFrameNs, playStartNs + kNsPerSecond).empty());
    EXPECT_TRUE(playedTimeline(truth, playStartNs, 0, playStartNs + kNsPerSecond).empty());
}

TEST(ReplayPlayed, EstimateMatchesTheFrameOnTheDeviceAtItsCapture) {
    const std::vector<TruthFrame> truth = drive();
    const MonotonicNs playStartNs = 50 * kNsPerSecond;
    const std::vector<TruthFrame> t =
        playedTimeline(truth, playStartNs, kFrameNs, playStartNs + 5 * kNsPerSecond);
    // Captured 190 ms into the display of pass 2's frame 12 (just before
    // frame 13 is due), sent 30 ms later.
    Estimate e;
    e.ageS = 0.030;
    const MonotonicNs captureNs = playStartNs + 20 * kFrameNs + 12 * kFrameNs + 190'000'000;
    e.sendNs = captureNs + 30'000'000;
    e.placeId = 2;
    std::size_t unmatched = 99;
    const std::vector<std::optional<Estimate>> m = matchEstimates(t, {e}, kFrameNs / 2, &unmatched);
    EXPECT_EQ(unmatched, 0u);
    for (std::size_t i = 0; i < m.size(); ++i) {
        EXPECT_EQ(m[i].has_value(), i == 32u)
            << "frame " << i << ": expected the estimate on pass 2's frame 12 (index 32) only";
    }
}

}  // namespace
}  // namespace camploc::replay
