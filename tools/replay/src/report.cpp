#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include <camploc/core/statistics.h>
#include <camploc/replay/report.h>

namespace camploc::replay {

std::optional<MonotonicNs> Estimate::captureNs() const {
    if (!ageS) {
        return std::nullopt;
    }
    return sendNs - static_cast<MonotonicNs>(std::llround(*ageS * 1e9));
}

double percentile(std::vector<double> values, double q) {
    if (values.empty()) {
        return 0.0;
    }
    return quantile(std::move(values), std::clamp(q, 0.0, 100.0) / 100.0);
}

Distribution distribution(const std::vector<double>& values) {
    Distribution d;
    d.count = values.size();
    if (values.empty()) {
        return d;
    }
    d.median = percentile(values, 50);
    d.p90 = percentile(values, 90);
    d.p99 = percentile(values, 99);
    d.max = *std::max_element(values.begin(), values.end());
    return d;
}

std::vector<std::size_t> findKidnappings(const std::vector<TruthFrame>& truth, double jumpM) {
    std::vector<std::size_t> out;
    for (std::size_t i = 1; i < truth.size(); ++i) {
        const double d = std::hypot(truth[i].pose.xEastM - truth[i - 1].pose.xEastM,
                                    truth[i].pose.yNorthM - truth[i - 1].pose.yNorthM);
        if (d > jumpM) {
            out.push_back(i);
        }
    }
    return out;
}

std::vector<std::optional<Estimate>> matchEstimates(const std::vector<TruthFrame>& truth,
                                                    const std::vector<Estimate>& estimates,
                                                    MonotonicNs toleranceNs,
                                                    std::size_t* unmatched) {
    std::vector<std::optional<Estimate>> out(truth.size());
    std::vector<MonotonicNs> bestDelta(truth.size(), std::numeric_limits<MonotonicNs>::max());
    // Truth frames sorted by capture time, for a binary search.
    std::vector<std::size_t> order(truth.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return truth[a].captureNs < truth[b].captureNs;
    });
    std::vector<const Estimate*> bySend;
    for (const Estimate& e : estimates) {
        bySend.push_back(&e);
    }
    std::stable_sort(bySend.begin(), bySend.end(),
                     [](const Estimate* a, const Estimate* b) { return a->sendNs < b->sendNs; });
    // The frame whose capture time is nearest `c`, with that distance.
    auto nearest = [&](MonotonicNs c) {
        auto it =
            std::lower_bound(order.begin(), order.end(), c,
                             [&](std::size_t i, MonotonicNs t) { return truth[i].captureNs < t; });
        std::size_t best = truth.size();
        MonotonicNs bestD = std::numeric_limits<MonotonicNs>::max();
        for (auto cand : {it, it == order.begin() ? order.end() : it - 1}) {
            if (cand == order.end()) {
                continue;
            }
            const MonotonicNs d = std::llabs(truth[*cand].captureNs - c);
            if (d < bestD) {
                bestD = d;
                best = *cand;
            }
        }
        return std::pair{best, bestD};
    };
    // Frames holding a pose carried forward (below) rather than their own.
    std::vector<bool> carried(truth.size(), false);
    std::size_t missed = 0;
    for (const Estimate* e : bySend) {
        const std::optional<MonotonicNs> c = e->captureNs();
        if (!c || order.empty()) {
            ++missed;
            continue;
        }
        const auto [best, bestD] = nearest(*c);
        if (best == truth.size() || bestD > toleranceNs) {
            ++missed;
            continue;
        }
        // Nearest capture wins; among equally near ones the first sent.
        // Capture times come from EstimateAge (1 ms resolution): those within
        // 1 ms of each other are one capture.
        constexpr MonotonicNs kSameCaptureNs = kNsPerMillisecond;
        if (carried[best] || bestD + kSameCaptureNs < bestDelta[best]) {
            bestDelta[best] = bestD;
            out[best] = *e;
            carried[best] = false;
        } else if (bestD <= bestDelta[best] + kSameCaptureNs && out[best]->hasPosition() &&
                   e->hasPosition()) {
            // A second site position for a capture that already has one: a
            // pose carried forward between fixes (a tracker's prediction,
            // stamped with its evidence's capture time, so its EstimateAge is
            // the time since that evidence). It is the pose of the tick that
            // sent it: scored on the frame captured at its send time, when
            // that frame has no estimate of its own.
            const auto [tick, tickD] = nearest(e->sendNs);
            if (tick != truth.size() && tick != best && tickD <= toleranceNs && !out[tick]) {
                out[tick] = *e;
                carried[tick] = true;
            }
        } else if (bestD <= bestDelta[best] + kSameCaptureNs && !out[best]->hasPosition() &&
                   e->hasPosition()) {
            // A stage-2 pose that finished after its frame's own tick is
            // published later with that frame's capture time: it completes
            // the frame's first estimate.
            Estimate& first = *out[best];
            first.xEastM = e->xEastM;
            first.yNorthM = e->yNorthM;
            first.yawRad = e->yawRad;
            first.positionSigmaM = e->positionSigmaM;
            first.headingSigmaRad = e->headingSigmaRad;
            first.poseSource = e->poseSource;
        }
    }
    if (unmatched != nullptr) {
        *unmatched = missed;
    }
    return out;
}

std::vector<TruthFrame> playedTimeline(const std::vector<TruthFrame>& truth, MonotonicNs startNs,
                                       MonotonicNs intervalNs, MonotonicNs untilNs) {
    std::vector<TruthFrame> out;
    if (truth.empty() || intervalNs <= 0) {
        return out;
    }
    const MonotonicNs firstNs = truth.front().captureNs;
    const MonotonicNs passNs = truth.back().captureNs - firstNs + intervalNs;
    for (MonotonicNs passStart = startNs; passStart < untilNs; passStart += passNs) {
        for (std::size_t i = 0; i < truth.size(); ++i) {
            const MonotonicNs from = passStart + (truth[i].captureNs - firstNs);
            const MonotonicNs to = i + 1 < truth.size()
                                       ? passStart + (truth[i + 1].captureNs - firstNs)
                                       : passStart + passNs;
            TruthFrame f = truth[i];
            f.captureNs = from + (to - from) / 2;
            out.push_back(f);
        }
    }
    return out;
}

std::vector<BorderBand> borderBands() {
    return {{0.0, 3.0}, {3.0, 6.0}, {6.0, 10.0}, {10.0, std::numeric_limits<double>::infinity()}};
}

std::vector<AgeBin> evidenceAgeBins() {
    std::vector<AgeBin> bins(4);
    const double edges[] = {0.0, 0.2, 1.0, 3.0, std::numeric_limits<double>::infinity()};
    for (std::size_t b = 0; b < bins.size(); ++b) {
        bins[b].fromS = edges[b];
        bins[b].toS = edges[b + 1];
    }
    return bins;
}

Result<WindowSpec> parseWindowSpec(const std::string& text) {
    const std::size_t b = text.rfind(':');
    const std::size_t a =
        b == std::string::npos || b == 0 ? std::string::npos : text.rfind(':', b - 1);
    auto bad = [&text](const char* why) {
        return fail(ErrorCode::kInvalidArgument,
                    fmt::format("window '{}': {} (expected LABEL:START_S:END_S, e.g. "
                                "whiteout:40:50)",
                                text, why));
    };
    if (a == std::string::npos || a == 0) {
        return bad("no label and two times");
    }
    auto number = [](std::string_view v, double* out) {
        const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), *out);
        return ec == std::errc() && ptr == v.data() + v.size() && std::isfinite(*out);
    };
    WindowSpec w;
    w.label = text.substr(0, a);
    const std::string_view all(text);
    if (!number(all.substr(a + 1, b - a - 1), &w.startS) || !number(all.substr(b + 1), &w.endS)) {
        return bad("the times are not numbers");
    }
    if (w.startS < 0.0 || w.endS <= w.startS) {
        return bad("the end must come after the start, both at or after 0 s");
    }
    return w;
}

ReplayReport computeReport(const std::vector<TruthFrame>& truth,
                           const std::vector<Estimate>& estimates,
                           const std::vector<HeartbeatSample>& heartbeats,
                           const ReportOptions& options) {
    ReplayReport r;
    r.frames = truth.size();
    r.estimates = estimates.size();
    MonotonicNs tol = options.toleranceNs;
    if (tol <= 0) {
        MonotonicNs minGap = std::numeric_limits<MonotonicNs>::max();
        for (std::size_t i = 1; i < truth.size(); ++i) {
            const MonotonicNs g = truth[i].captureNs - truth[i - 1].captureNs;
            if (g > 0) {
                minGap = std::min(minGap, g);
            }
        }
        tol = minGap == std::numeric_limits<MonotonicNs>::max() ? kNsPerSecond / 2 : minGap / 2;
    }
    const std::vector<std::optional<Estimate>> matched =
        matchEstimates(truth, estimates, tol, &r.unmatchedEstimates);
    // Samples of one PoseErrors, turned into its distributions at the end.
    struct Samples {
        std::vector<double> pos, head, posSigma, headSigma, posNees, headNees;
    };
    Samples all, continuous, deadReckoned, cell;
    std::vector<double> lat;
    r.perFrame.resize(truth.size());
    auto cover = [](Coverage& c, double sigmas) {
        ++c.count;
        c.within1 += sigmas <= 1.0 ? 1 : 0;
        c.within3 += sigmas <= 3.0 ? 1 : 0;
    };
    auto add = [&cover](PoseErrors& p, Samples& s, const MatchedFrame& m, const Estimate& e) {
        ++p.count;
        s.pos.push_back(*m.positionErrorM);
        if (m.positionErrorSigmas) {
            cover(p.positionCoverage, *m.positionErrorSigmas);
            s.posSigma.push_back(*e.positionSigmaM);
            s.posNees.push_back(*m.positionNees);
        }
        if (m.headingErrorDeg) {
            s.head.push_back(*m.headingErrorDeg);
        }
        if (m.headingErrorSigmas) {
            cover(p.headingCoverage, *m.headingErrorSigmas);
            s.headSigma.push_back(*e.headingSigmaRad * 180.0 / std::numbers::pi);
            s.headNees.push_back(*m.headingNees);
        }
    };
    for (std::size_t i = 0; i < truth.size(); ++i) {
        MatchedFrame& m = r.perFrame[i];
        m.truth = truth[i];
        m.estimate = matched[i];
        if (truth[i].placeId >= 0) {
            ++r.inPlace;
        }
        if (!m.estimate) {
            continue;
        }
        ++r.matched;
        const Estimate& e = *m.estimate;
        m.placeCorrect = truth[i].placeId >= 0 && e.placeId && *e.placeId == truth[i].placeId;
        r.placeCorrect += m.placeCorrect ? 1 : 0;
        if (e.hasPosition()) {
            m.positionErrorM =
                std::hypot(*e.xEastM - truth[i].pose.xEastM, *e.yNorthM - truth[i].pose.yNorthM);
            if (e.positionSigmaM && *e.positionSigmaM > 0) {
                m.positionErrorSigmas = *m.positionErrorM / *e.positionSigmaM;
                m.positionNees = *m.positionErrorSigmas * *m.positionErrorSigmas;
            }
            if (e.yawRad) {
                const double errRad = std::abs(wrapAngleRad(*e.yawRad - truth[i].pose.yawRad));
                m.headingErrorDeg = errRad * 180.0 / std::numbers::pi;
                if (e.headingSigmaRad && *e.headingSigmaRad > 0) {
                    m.headingErrorSigmas = errRad / *e.headingSigmaRad;
                    m.headingNees = *m.headingErrorSigmas * *m.headingErrorSigmas;
                }
            }
            add(r.poses, all, m, e);
            if (e.continuousPose()) {
                add(r.continuous, continuous, m, e);
                if (e.deadReckoned()) {
                    add(r.deadReckoned, deadReckoned, m, e);
                }
            } else {
                add(r.cellAnswers, cell, m, e);
            }
        }
        if (e.ageS) {
            lat.push_back(*e.ageS * 1000.0);
        }
    }
    auto nees = [](int dof, double bound, const std::vector<double>& values) {
        Nees n;
        n.dof = dof;
        n.bound = bound;
        n.count = values.size();
        for (const double v : values) {
            n.mean += v;
            n.withinBound += v <= bound ? 1 : 0;
        }
        n.mean = n.count ? n.mean / static_cast<double>(n.count) : 0.0;
        return n;
    };
    auto finish = [&nees](PoseErrors& p, const Samples& s) {
        p.positionErrorM = distribution(s.pos);
        p.headingErrorDeg = distribution(s.head);
        p.positionCoverage.sigma = distribution(s.posSigma);
        p.headingCoverage.sigma = distribution(s.headSigma);
        p.positionCoverage.nees = nees(2, kChiSquare95Dof2, s.posNees);
        p.headingCoverage.nees = nees(1, kChiSquare95Dof1, s.headNees);
    };
    finish(r.poses, all);
    finish(r.continuous, continuous);
    finish(r.cellAnswers, cell);
    finish(r.deadReckoned, deadReckoned);
    r.latencyMs = distribution(lat);
    std::vector<AgeBin> ageBins = evidenceAgeBins();
    std::vector<std::vector<double>> ageErrors(ageBins.size());
    bool anyAge = false;
    for (const MatchedFrame& m : r.perFrame) {
        const bool pose = m.positionErrorM.has_value();
        if (pose || r.framesFromFirstPose > 0) {
            ++r.framesFromFirstPose;
            r.framesWithPoseFromFirstPose += pose ? 1 : 0;
        }
        const std::optional<double> age = pose ? m.estimate->evidenceAgeS() : std::nullopt;
        if (!age) {
            continue;
        }
        anyAge = true;
        for (std::size_t b = 0; b < ageBins.size(); ++b) {
            if (*age < ageBins[b].toS || b + 1 == ageBins.size()) {
                ageErrors[b].push_back(*m.positionErrorM);
                break;
            }
        }
    }
    if (anyAge) {
        for (std::size_t b = 0; b < ageBins.size(); ++b) {
            ageBins[b].positionErrorM = distribution(ageErrors[b]);
        }
        r.byEvidenceAge = std::move(ageBins);
    }
    for (std::size_t i = 0; i < truth.size(); ++i) {
        const std::optional<double>& d = truth[i].borderDistanceM;
        if (truth[i].placeId < 0 || !d) {
            continue;
        }
        if (r.byBorderDistance.empty()) {
            r.byBorderDistance = borderBands();
        }
        for (BorderBand& b : r.byBorderDistance) {
            if (*d >= b.fromM && (*d < b.toM || std::isinf(b.toM))) {
                ++b.frames;
                b.placeCorrect += r.perFrame[i].placeCorrect ? 1 : 0;
                break;
            }
        }
    }
    // Windows: the stretch [start, end) and what the daemon did around it.
    const MonotonicNs firstNs = truth.empty() ? 0 : truth.front().captureNs;
    auto secondsOf = [firstNs](MonotonicNs t) { return static_cast<double>(t - firstNs) / 1e9; };
    constexpr double kAfterS = 2.0;
    for (const WindowSpec& spec : options.windows) {
        WindowScore w;
        w.spec = spec;
        Samples ws;
        for (std::size_t i = 0; i < truth.size(); ++i) {
            const double t = secondsOf(truth[i].captureNs);
            const MatchedFrame& m = r.perFrame[i];
            const Estimate* e = m.estimate ? &*m.estimate : nullptr;
            if (t < spec.startS && e) {
                w.trackedBefore = e->trackState == Estimate::kTrackStateTracking ||
                                  e->trackState == Estimate::kTrackStateDeadReckoning ||
                                  e->trackState == Estimate::kTrackStateRelocalizing;
            }
            if (t >= spec.startS && t < spec.endS) {
                ++w.frames;
                if (e && m.positionErrorM) {
                    add(w.poses, ws, m, *e);
                    w.deadReckoned += e->deadReckoned() ? 1 : 0;
                }
            }
            if (e && t >= spec.startS && t < spec.endS + kAfterS && !w.odometryNoticedAfterS &&
                e->odometryState && *e->odometryState != Estimate::kOdometryOk) {
                w.odometryNoticedAfterS = t - spec.startS;
                w.odometryNoticedState = *e->odometryState;
            }
            if (t >= spec.endS && !w.framesToTrackingAfter && e &&
                e->trackState == Estimate::kTrackStateTracking) {
                std::size_t first = i;
                while (first > 0 && secondsOf(truth[first - 1].captureNs) >= spec.endS) {
                    --first;
                }
                w.framesToTrackingAfter = static_cast<int>(i - first + 1);
            }
            if (i > 0 && t >= spec.startS && t < spec.endS + kAfterS) {
                const MatchedFrame& p = r.perFrame[i - 1];
                if (e && e->continuousPose() && p.estimate && p.estimate->continuousPose()) {
                    const double published = std::hypot(*e->xEastM - *p.estimate->xEastM,
                                                        *e->yNorthM - *p.estimate->yNorthM);
                    const double moved =
                        std::hypot(truth[i].pose.xEastM - truth[i - 1].pose.xEastM,
                                   truth[i].pose.yNorthM - truth[i - 1].pose.yNorthM);
                    const double jump = std::max(0.0, published - moved);
                    w.largestJumpM = std::max(w.largestJumpM.value_or(0.0), jump);
                }
            }
        }
        finish(w.poses, ws);
        r.windows.push_back(std::move(w));
    }
    const std::vector<std::size_t> kidnaps = findKidnappings(truth, options.kidnapJumpM);
    for (std::size_t k = 0; k < kidnaps.size(); ++k) {
        Kidnapping kn;
        kn.frame = kidnaps[k];
        kn.toPlaceId = truth[kn.frame].placeId;
        const std::size_t end = k + 1 < kidnaps.size() ? kidnaps[k + 1] : truth.size();
        for (std::size_t i = kn.frame; i < end; ++i) {
            const MatchedFrame& m = r.perFrame[i];
            const int n = static_cast<int>(i - kn.frame + 1);
            const int state = m.estimate ? m.estimate->trackState.value_or(-1) : -1;
            if (!kn.framesToNotice &&
                (m.placeCorrect || state == Estimate::kTrackStateRelocalizing ||
                 state == Estimate::kTrackStateNoTrack)) {
                kn.framesToNotice = n;
            }
            if (!kn.framesToRelocalize && m.placeCorrect) {
                kn.framesToRelocalize = n;
            }
            if (!kn.framesToPose && m.placeCorrect && m.positionErrorM &&
                *m.positionErrorM <= Kidnapping::kPoseWithinM) {
                kn.framesToPose = n;
            }
            if (!kn.framesToRelocalize && m.positionErrorM && m.estimate &&
                m.estimate->positionSigmaM && *m.positionErrorM > Kidnapping::kWrongM &&
                *m.estimate->positionSigmaM < Kidnapping::kConfidentSigmaM) {
                ++kn.confidentlyWrong;
            }
        }
        r.kidnappings.push_back(kn);
    }
    std::vector<double> rates;
    for (const HeartbeatSample& h : heartbeats) {
        if (h.frameRateHz) {
            rates.push_back(*h.frameRateHz);
        }
        if (h.deadlineMisses) {
            r.deadlineMissesMax = std::max(r.deadlineMissesMax.value_or(0), *h.deadlineMisses);
        }
    }
    if (!rates.empty()) {
        r.frameRateHz = percentile(rates, 50);
    }
    return r;
}

namespace {

std::string kidnapText(const ReplayReport& r) {
    if (r.kidnappings.empty()) {
        return "none in this drive";
    }
    std::string s;
    for (const Kidnapping& k : r.kidnappings) {
        s += s.empty() ? "" : ", ";
        const auto frames = [](const std::optional<int>& n) {
            return n ? fmt::format("{} frames", *n) : std::string("never");
        };
        s += fmt::format("frame {} to place {}: {}", k.frame, k.toPlaceId,
                         k.framesToRelocalize
                             ? fmt::format("{} frames to the right place", *k.framesToRelocalize)
                             : std::string("not relocalized"));
        s += fmt::format(
            " (noticed after {}, within {:.0f} m after {}; {} frames meanwhile over {:.0f} m "
            "off claiming a sigma below {:.0f} m)",
            frames(k.framesToNotice), Kidnapping::kPoseWithinM, frames(k.framesToPose),
            k.confidentlyWrong, Kidnapping::kWrongM, Kidnapping::kConfidentSigmaM);
    }
    return s;
}

std::string coverageText(const Coverage& c, const char* unit) {
    if (c.count == 0) {
        return "no sigma published";
    }
    return fmt::format(
        "{:.1f} % within 1 sigma, {:.1f} % within 3 sigma ({} poses; sigma median "
        "{:.3f} {}, p90 {:.3f} {})",
        100.0 * c.within1Fraction(), 100.0 * c.within3Fraction(), c.count, c.sigma.median, unit,
        c.sigma.p90, unit);
}

// "mean 2.10 (expected about 2 when sigma is calibrated), 94.4 % within the
// chi-square 95 % bound 5.991 (18 poses)".
std::string neesText(const Nees& n) {
    if (n.count == 0) {
        return "no sigma published";
    }
    return fmt::format(
        "mean {:.2f} (expected about {} when sigma is calibrated), {:.1f} % within the chi-square "
        "95 % bound {:.3f} ({} dof, {} poses)",
        n.mean, n.dof, 100.0 * n.withinBoundFraction(), n.bound, n.dof, n.count);
}

// "< 0.2 s: median 0.120 m, p90 0.300 m (40 poses); 0.2-1 s: none; ...".
std::string ageText(const std::vector<AgeBin>& bins) {
    std::string s;
    for (const AgeBin& b : bins) {
        if (!s.empty()) {
            s += "; ";
        }
        s += b.fromS == 0.0      ? fmt::format("< {:g} s", b.toS)
             : std::isinf(b.toS) ? fmt::format(">= {:g} s", b.fromS)
                                 : fmt::format("{:g}-{:g} s", b.fromS, b.toS);
        const Distribution& d = b.positionErrorM;
        s += d.count ? fmt::format(": median {:.3f} m, p90 {:.3f} m ({} poses)", d.median, d.p90,
                                   d.count)
                     : std::string(": none");
    }
    return s;
}

// "0-3 m: 56.0 % of 84, 3-6 m: ..., >= 10 m: ...".
std::string borderText(const std::vector<BorderBand>& bands) {
    std::string s;
    for (const BorderBand& b : bands) {
        if (!s.empty()) {
            s += ", ";
        }
        s += std::isinf(b.toM) ? fmt::format(">= {:g} m", b.fromM)
                               : fmt::format("{:g}-{:g} m", b.fromM, b.toM);
        s += fmt::format(": {:.1f} % of {}", 100.0 * b.fraction(), b.frames);
    }
    return s;
}

// One line: a subset's count, position error and coverage, heading error.
std::string poseSetText(const PoseErrors& p) {
    if (p.count == 0) {
        return "none";
    }
    const Coverage& pc = p.positionCoverage;
    const Coverage& hc = p.headingCoverage;
    auto neesMean = [](const Nees& n) {
        return n.count ? fmt::format(", NEES mean {:.2f}", n.mean) : std::string();
    };
    return fmt::format(
        "{}: position median {:.3f} m, p90 {:.3f} m, {:.1f} % within 3 sigma (sigma median {:.3f} "
        "m){}; heading median {:.2f} deg, p90 {:.2f} deg, {:.1f} % within 3 sigma{}",
        p.count, p.positionErrorM.median, p.positionErrorM.p90, 100.0 * pc.within3Fraction(),
        pc.sigma.median, neesMean(pc.nees), p.headingErrorDeg.median, p.headingErrorDeg.p90,
        100.0 * hc.within3Fraction(), neesMean(hc.nees));
}

}  // namespace

std::string windowText(const WindowScore& w) {
    std::string s =
        fmt::format("{} frames, {} with a site position ({} dead reckoning), {} before", w.frames,
                    w.poses.count, w.deadReckoned, w.trackedBefore ? "a track" : "no track");
    if (w.poses.count) {
        s += fmt::format(
            "; position median {:.3f} m, max {:.3f} m, {:.1f} % within 3 sigma (sigma max "
            "{:.3f} m)",
            w.poses.positionErrorM.median, w.poses.positionErrorM.max,
            100.0 * w.poses.positionCoverage.within3Fraction(), w.poses.positionCoverage.sigma.max);
    }
    s += "; odometry ";
    s += w.odometryNoticedAfterS ? fmt::format("not ok after {:.2f} s (state {})",
                                               *w.odometryNoticedAfterS, *w.odometryNoticedState)
                                 : std::string("ok throughout");
    s += "; tracking again ";
    s += w.framesToTrackingAfter ? fmt::format("{} frames after", *w.framesToTrackingAfter)
                                 : std::string("never after");
    if (w.largestJumpM) {
        s += fmt::format("; largest jump {:.3f} m", *w.largestJumpM);
    }
    return s;
}

std::string formatReportText(const ReplayReport& r) {
    std::string s;
    s += fmt::format("frames with ground truth   {}\n", r.frames);
    s += fmt::format("frames with an estimate    {} ({} estimates, {} unmatched)\n", r.matched,
                     r.estimates, r.unmatchedEstimates);
    s += fmt::format("correct place              {:.1f} % ({} of {} frames inside a place)\n",
                     100.0 * r.placeCorrectFraction(), r.placeCorrect, r.inPlace);
    if (!r.byBorderDistance.empty()) {
        s += fmt::format("correct place by distance to the place's edge {}\n",
                         borderText(r.byBorderDistance));
    }
    s += fmt::format("frames with a site position {} ({} continuous poses, {} cell answers)\n",
                     r.poses.count, r.continuous.count, r.cellAnswers.count);
    if (r.poses.count == 0) {
        // Stage 1 alone publishes places only: no error to report, not 0 m.
        s += "position and heading error none (no site positions)\n";
    } else {
        s += fmt::format("position error             median {:.3f} m, p90 {:.3f} m\n",
                         r.poses.positionErrorM.median, r.poses.positionErrorM.p90);
        s += fmt::format("heading error              median {:.2f} deg, p90 {:.2f} deg\n",
                         r.poses.headingErrorDeg.median, r.poses.headingErrorDeg.p90);
        s += fmt::format("position error vs sigma    {}\n",
                         coverageText(r.poses.positionCoverage, "m"));
        s += fmt::format("heading error vs sigma     {}\n",
                         coverageText(r.poses.headingCoverage, "deg"));
        s +=
            fmt::format("position NEES              {}\n", neesText(r.poses.positionCoverage.nees));
        s += fmt::format("heading NEES               {}\n", neesText(r.poses.headingCoverage.nees));
        s += fmt::format("pose on {:.1f} % of the frames from the first pose on ({} of {})\n",
                         100.0 * r.poseFractionFromFirstPose(), r.framesWithPoseFromFirstPose,
                         r.framesFromFirstPose);
        if (!r.byEvidenceAge.empty()) {
            s += fmt::format("position error by evidence age {}\n", ageText(r.byEvidenceAge));
        }
    }
    s += fmt::format("continuous poses           {}\n", poseSetText(r.continuous));
    s += fmt::format("  of them dead reckoning   {}\n", poseSetText(r.deadReckoned));
    s += fmt::format("cell answers               {}\n", poseSetText(r.cellAnswers));
    s += fmt::format("relocalization after kidnapping: {}\n", kidnapText(r));
    for (const WindowScore& w : r.windows) {
        s += fmt::format("window {} {:g}-{:g} s: {}\n", w.spec.label, w.spec.startS, w.spec.endS,
                         windowText(w));
    }
    // The heartbeat rate is on the daemon's clock: in lock-step replay the
    // recording's rate, not the machine's speed (tools/demo.sh times that).
    s += fmt::format("frame rate (heartbeat)     {}\n",
                     r.frameRateHz ? fmt::format("{:.1f} frames/s on the daemon's clock (median)",
                                                 *r.frameRateHz)
                                   : std::string("not in the log"));
    s += fmt::format("capture-to-publish latency {}\n",
                     r.latencyMs.count
                         ? fmt::format("median {:.1f} ms, p99 {:.1f} ms, max {:.1f} ms",
                                       r.latencyMs.median, r.latencyMs.p99, r.latencyMs.max)
                         : std::string("not in the log"));
    if (r.deadlineMissesMax) {
        s += fmt::format("deadline misses            at most {} per second (heartbeat)\n",
                         *r.deadlineMissesMax);
    }
    return s;
}

std::string formatReportMarkdown(const ReplayReport& r) {
    std::string s = "| measure | value |\n|---|---|\n";
    s += fmt::format("| frames with ground truth | {} |\n", r.frames);
    s += fmt::format("| frames with an estimate | {} |\n", r.matched);
    s += fmt::format("| correct place | {:.1f} % ({} of {}) |\n", 100.0 * r.placeCorrectFraction(),
                     r.placeCorrect, r.inPlace);
    if (!r.byBorderDistance.empty()) {
        s += fmt::format("| correct place by distance to the place's edge | {} |\n",
                         borderText(r.byBorderDistance));
    }
    s +=
        fmt::format("| frames with a site position | {} ({} continuous poses, {} cell answers) |\n",
                    r.poses.count, r.continuous.count, r.cellAnswers.count);
    const std::pair<const char*, const PoseErrors*> sets[] = {
        {"", &r.poses},
        {", continuous poses", &r.continuous},
        {", of them dead reckoning", &r.deadReckoned},
        {", cell answers", &r.cellAnswers}};
    for (const auto& [which, p] : sets) {
        if (p->count == 0) {  // no site positions (stage 1 alone): no error, not 0 m
            continue;
        }
        s += fmt::format("| position error median / p90{} | {:.3f} m / {:.3f} m |\n", which,
                         p->positionErrorM.median, p->positionErrorM.p90);
        s += fmt::format("| heading error median / p90{} | {:.2f} deg / {:.2f} deg |\n", which,
                         p->headingErrorDeg.median, p->headingErrorDeg.p90);
        s += fmt::format("| position error against its published sigma{} | {} |\n", which,
                         coverageText(p->positionCoverage, "m"));
        s += fmt::format("| heading error against its published sigma{} | {} |\n", which,
                         coverageText(p->headingCoverage, "deg"));
        s += fmt::format("| position NEES{} | {} |\n", which, neesText(p->positionCoverage.nees));
        s += fmt::format("| heading NEES{} | {} |\n", which, neesText(p->headingCoverage.nees));
    }
    if (r.poses.count > 0) {
        s += fmt::format(
            "| frames with a site position from the first one on | {:.1f} % ({} of {}) |\n",
            100.0 * r.poseFractionFromFirstPose(), r.framesWithPoseFromFirstPose,
            r.framesFromFirstPose);
    }
    if (!r.byEvidenceAge.empty()) {
        s += fmt::format("| position error by evidence age | {} |\n", ageText(r.byEvidenceAge));
    }
    s += fmt::format("| relocalization after kidnapping | {} |\n", kidnapText(r));
    s += fmt::format("| frame rate (heartbeat, daemon's clock) | {} |\n",
                     r.frameRateHz ? fmt::format("{:.1f} frames/s", *r.frameRateHz)
                                   : std::string("not in the log"));
    s += fmt::format("| capture-to-publish latency median / p99 | {} |\n",
                     r.latencyMs.count
                         ? fmt::format("{:.1f} ms / {:.1f} ms", r.latencyMs.median, r.latencyMs.p99)
                         : std::string("not in the log"));
    return s;
}

std::string formatReportCsv(const ReplayReport& r) {
    std::string s =
        "sequence,capture_ns,truth_x_m,truth_y_m,truth_yaw_deg,truth_place,est_place,mode,"
        "est_x_m,est_y_m,est_yaw_deg,place_correct,position_error_m,heading_error_deg,age_ms,"
        "position_sigma_m,heading_sigma_deg,pose_source,border_distance_m,position_nees,heading_"
        "nees,track_state,odometry_state\n";
    auto opt = [](const auto& v, const char* f) {
        return v ? fmt::format(fmt::runtime(f), *v) : std::string();
    };
    for (const MatchedFrame& m : r.perFrame) {
        const std::optional<Estimate>& e = m.estimate;
        std::optional<double> yawDeg, ageMs, headingSigmaDeg;
        if (e && e->yawRad) {
            yawDeg = *e->yawRad * 180.0 / std::numbers::pi;
        }
        if (e && e->ageS) {
            ageMs = *e->ageS * 1000.0;
        }
        if (e && e->headingSigmaRad) {
            headingSigmaDeg = *e->headingSigmaRad * 180.0 / std::numbers::pi;
        }
        std::string source;
        if (e && e->hasPosition()) {
            source = e->poseSource == 0 ? "continuous" : e->poseSource == 1 ? "cell" : "unknown";
        }
        s += fmt::format(
            "{},{},{:.3f},{:.3f},{:.2f},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            m.truth.sequence, m.truth.captureNs, m.truth.pose.xEastM, m.truth.pose.yNorthM,
            m.truth.pose.yawRad * 180.0 / std::numbers::pi, m.truth.placeId,
            e ? opt(e->placeId, "{}") : "", e ? opt(e->mode, "{}") : "",
            e ? opt(e->xEastM, "{:.3f}") : "", e ? opt(e->yNorthM, "{:.3f}") : "",
            opt(yawDeg, "{:.2f}"), e ? (m.placeCorrect ? "1" : "0") : "",
            opt(m.positionErrorM, "{:.3f}"), opt(m.headingErrorDeg, "{:.2f}"), opt(ageMs, "{:.1f}"),
            e ? opt(e->positionSigmaM, "{:.3f}") : "", opt(headingSigmaDeg, "{:.2f}"), source,
            opt(m.truth.borderDistanceM, "{:.2f}"), opt(m.positionNees, "{:.3f}"),
            opt(m.headingNees, "{:.3f}"), e ? opt(e->trackState, "{}") : "",
            e ? opt(e->odometryState, "{}") : "");
    }
    return s;
}

}  // namespace camploc::replay
