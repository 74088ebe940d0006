// See replay_can_log.h.
#include "replay_can_log.h"

#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include <camploc/daemon/can_protocol.h>
#include <camploc/hal/candump.h>

namespace camploc::tools {

namespace can = daemon::can;

namespace {

// A decoded message waiting for the LocalizationStatus of its publication.
template <typename M>
struct Pending {
    std::optional<M> message;
    MonotonicNs t = 0;

    // The message if it belongs to the status with this counter sent at t.
    const M* takeFor(std::uint8_t counter, MonotonicNs statusT) {
        const M* out = message && message->counter == counter && statusT >= t &&
                               statusT - t <= kPublicationGapNs
                           ? &*message
                           : nullptr;
        return out;
    }
};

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
            Result<can::LocalizationStatus> m = can::decodeLocalizationStatus(f);
            if (!m) {
                ++out.badCrc;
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
            Result<can::SitePosition> m = can::decodeSitePosition(f);
            if (!m) {
                ++out.badCrc;
                continue;
            }
            position = {*m, t};
        } else if (pgn == can::kPgnSiteHeading) {
            Result<can::SiteHeading> m = can::decodeSiteHeading(f);
            if (!m) {
                ++out.badCrc;
                continue;
            }
            heading = {*m, t};
        } else if (pgn == can::kPgnHeartbeat) {
            Result<can::Heartbeat> m = can::decodeHeartbeat(f);
            if (!m) {
                ++out.badCrc;
                continue;
            }
            out.heartbeats.push_back({t, m->frameRateHz, m->deadlineMisses});
        }
    }
    return out;
}

}  // namespace camploc::tools
