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
    EXPECT_THAT(text, HasSubstr("frame 10 to place 2: 4 frames"));
    EXPECT_THAT(formatReportMarkdown(r), HasSubstr("| correct place | 80.0 % (16 of 20) |"));
    const std::string csv = formatReportCsv(r);
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 21) << "header + one row per frame";
    EXPECT_THAT(csv, HasSubstr("\n15,4000000000,101.500,50.000,0.00,2,,,,,,,,,,,,,\n"))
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
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",unknown,18.00\n"))
        << "frame 18's border distance is the last column";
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
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",0.550,2.50,unknown,\n")) << "the sigma columns";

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
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",0.200,1.00,continuous,\n"));
    EXPECT_THAT(formatReportCsv(r), HasSubstr(",1.000,13.00,cell,\n"));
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
