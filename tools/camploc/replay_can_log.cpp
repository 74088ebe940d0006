// See replay_can_log.h.
#include "replay_can_log.h"

#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include <camploc/can/can_protocol.h>
#include <camploc/hal/candump.h>

namespace camploc::tools {

namespace can = camploc::can;

namespace {

// A decoded message waiting for the LocalizationStatus of its publication.
template <typename M>
struct Pending {
    std::optional<M> message;
    MonotonicNs t = 0;

    // The message if it belongs to the status with this counter sent at t.
    const M* takeFor(std::uint8_t counter, MonotonicNs statusT) const {
        const bool ours = message && message->counter == counter && statusT >= t &&
                          statusT - t <= kPublicationGapNs;
        return ours ? &*message : nullptr;
    }
};

// The decoded message, or nothing with the CRC failure counted.
template <typename M>
std::optional<M> decoded(Result<M> r, std::size_t& badCrc) {
    if (!r) {
        ++badCrc;
        return std::nullopt;
    }
    return std::move(*r);
}

}  // namespace

ReplayCanLog decodeReplayCanLog(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error(fmt::format("{}: cannot open the CAN log", path.string()));
    }
    ReplayCanLog out;
    Pending<can::SitePosition> position;
    Pending<can::SiteHeading> heading;
    std::string line;
    while (std::getline(in, line)) {
        ++out.lines;
        if (line.empty()) {
            continue;
        }
        Result<hal::CandumpRecord> rec = hal::parseCandumpLine(line);
        if (!rec) {
            if (out.badLines++ == 0) {
                fmt::print(stderr, "{}:{}: {} (skipped)\n", path.string(), out.lines,
                           rec.error().message);
            }
            continue;
        }
        const hal::CanFrame& f = rec->frame;
        if (f.error || !f.extended) {
            continue;
        }
        const std::uint32_t pgn = can::parseJ1939Id(f.id).pgn;
        const MonotonicNs t = rec->timestampNs;
        if (pgn == can::kPgnLocalizationStatus) {
            const std::optional<can::LocalizationStatus> m =
                decoded(can::decodeLocalizationStatus(f), out.badCrc);
            if (!m) {
                continue;
            }
            replay::Estimate e;
            e.sendNs = t;
            e.ageS = m->estimateAgeS;
            if (m->mode) {
                e.mode = static_cast<int>(*m->mode);
            }
            e.placeId = m->placeId;
            e.confidence = m->confidence;
            if (m->poseSource) {
                e.poseSource = static_cast<int>(*m->poseSource);
            }
            if (const can::SitePosition* p = position.takeFor(m->counter, t)) {
                e.xEastM = p->xEastM;
                e.yNorthM = p->yNorthM;
            }
            if (const can::SiteHeading* h = heading.takeFor(m->counter, t)) {
                e.yawRad = h->yawRad;
                e.positionSigmaM = h->positionSigmaM;
                e.headingSigmaRad = h->headingSigmaRad;
            }
            position.message.reset();
            heading.message.reset();
            out.estimates.push_back(e);
        } else if (pgn == can::kPgnSitePosition) {
            if (auto m = decoded(can::decodeSitePosition(f), out.badCrc)) {
                position = {*m, t};
            }
        } else if (pgn == can::kPgnSiteHeading) {
            if (auto m = decoded(can::decodeSiteHeading(f), out.badCrc)) {
                heading = {*m, t};
            }
        } else if (pgn == can::kPgnTrackerStatus) {
            // Sent right after its tick's LocalizationStatus: it belongs to
            // the last estimate when that is from the same tick (sent within
            // a few milliseconds before it) and has none yet.
            constexpr MonotonicNs kSameTickNs = 20 * kNsPerMillisecond;
            if (auto m = decoded(can::decodeTrackerStatus(f), out.badCrc);
                m && !out.estimates.empty() && !out.estimates.back().trackerSeen &&
                t >= out.estimates.back().sendNs && t - out.estimates.back().sendNs < kSameTickNs) {
                replay::Estimate& e = out.estimates.back();
                e.fixAgeS = m->fixAgeS;
                e.trackerSeen = true;
                if (m->state) {
                    e.trackState = static_cast<int>(*m->state);
                }
                if (m->odometry) {
                    e.odometryState = static_cast<int>(*m->odometry);
                }
            }
        } else if (pgn == can::kPgnHeartbeat) {
            if (auto m = decoded(can::decodeHeartbeat(f), out.badCrc)) {
                out.heartbeats.push_back({t, m->frameRateHz, m->deadlineMisses});
            }
        }
    }
    return out;
}

}  // namespace camploc::tools
