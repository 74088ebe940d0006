#include <cmath>

#include <camploc/can/can_protocol.h>
#include <camploc/can/odometry_monitor.h>

namespace camploc::can {

namespace {

/// The raw bytes [first, first + count) of a frame, little-endian: what a
/// stuck sender repeats exactly.
std::uint64_t rawBytes(const hal::CanFrame& f, std::size_t first, std::size_t count) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < count; ++i) {
        v |= static_cast<std::uint64_t>(f.data[first + i]) << (8 * i);
    }
    return v;
}

MonotonicNs secondsToNs(double s) {
    return static_cast<MonotonicNs>(std::llround(s * 1e9));
}

}  // namespace

bool OdometryMonitor::accept(Signal& s, std::optional<double> value, std::uint64_t raw,
                             double maxAbs, bool zeroMayStay, MonotonicNs tNs) {
    ++counts_.messages;
    // After a gap the value is a new reading, whatever it is.
    const bool afterGap = !s.lastNs || tNs - *s.lastNs > secondsToNs(c_.staleAfterS);
    s.lastNs = tNs;
    s.stale = false;
    if (afterGap || raw != s.raw) {
        s.raw = raw;
        s.rawSinceNs = tNs;
    }
    s.refusedOutOfRange = !value || !std::isfinite(*value) || std::abs(*value) > maxAbs;
    // A wheel standing still reads 0 as long as it stands; any other value
    // held bit for bit is a frozen sender (a real sensor's noise moves its
    // lowest bit).
    s.refusedStuck = !s.refusedOutOfRange && !(zeroMayStay && *value == 0.0) &&
                     tNs - s.rawSinceNs >= secondsToNs(c_.stuckAfterS);
    if (s.refusedOutOfRange) {
        ++counts_.outOfRange;
    } else if (s.refusedStuck) {
        ++counts_.stuck;
    }
    const bool ok = !s.refusedOutOfRange && !s.refusedStuck;
    s.value = ok ? value : std::nullopt;
    return ok;
}

std::optional<OdometryReading> OdometryMonitor::receive(const hal::CanFrame& f, MonotonicNs nowNs) {
    if (!configured() || !f.extended || f.error || f.remote || f.fd || f.length != 8) {
        return std::nullopt;
    }
    const J1939Id id = parseJ1939Id(f.id);
    if (c_.sourceAddress && id.source != *c_.sourceAddress) {
        return std::nullopt;
    }
    const MonotonicNs t = f.timestampNs != 0 ? f.timestampNs : nowNs;
    const double yawSign = c_.invertYawRate ? -1.0 : 1.0;
    const bool j1939 = c_.protocol == OdometryProtocol::kJ1939;
    std::optional<double> speed, yawRate;
    bool isSpeed = false;
    if (j1939 && id.pgn == kPgnCcvs1) {
        Result<Ccvs1> m = decodeCcvs1(f);
        if (!m) {
            return std::nullopt;
        }
        isSpeed = true;
        speed = m->wheelSpeedMps;
        if (!accept(speed_, speed, rawBytes(f, 1, 2), c_.maxSpeedMps, true, t)) {
            speed.reset();
        }
    } else if (j1939 && id.pgn == kPgnVdc2) {
        Result<Vdc2> m = decodeVdc2(f);
        if (!m) {
            return std::nullopt;
        }
        yawRate = m->yawRateRadS ? std::optional<double>(yawSign * *m->yawRateRadS) : std::nullopt;
        if (!accept(yaw_, yawRate, rawBytes(f, 3, 2), c_.maxYawRateRadS, false, t)) {
            yawRate.reset();
        }
    } else if (!j1939 && id.pgn == kPgnSpeed) {
        Result<SpeedOverGround> m = decodeSpeedOverGround(f);
        if (!m) {
            return std::nullopt;
        }
        isSpeed = true;
        speed = m->groundSpeedMps;
        if (!accept(speed_, speed, rawBytes(f, 3, 2), c_.maxSpeedMps, true, t)) {
            speed.reset();
        }
    } else if (!j1939 && id.pgn == kPgnRateOfTurn) {
        Result<RateOfTurn> m = decodeRateOfTurn(f);
        if (!m) {
            return std::nullopt;
        }
        // NMEA 2000 turns clockwise positive; the tracker's yaw is
        // counter-clockwise.
        yawRate = m->rateRadS ? std::optional<double>(-yawSign * *m->rateRadS) : std::nullopt;
        if (!accept(yaw_, yawRate, rawBytes(f, 1, 4), c_.maxYawRateRadS, false, t)) {
            yawRate.reset();
        }
    } else {
        return std::nullopt;
    }
    OdometryReading r;
    r.tNs = t;
    const MonotonicNs staleNs = secondsToNs(c_.staleAfterS);
    if (isSpeed) {
        // A speed message is a reading of its own only while the yaw rate is
        // not coming: otherwise the next yaw-rate message takes it along.
        const bool yawFresh = yaw_.lastNs && t - *yaw_.lastNs <= staleNs;
        if (yawFresh || !speed) {
            return std::nullopt;
        }
        r.speedMps = speed;
        return r;
    }
    r.yawRateRadS = yawRate;
    if (speed_.value && speed_.lastNs && t - *speed_.lastNs <= staleNs) {
        r.speedMps = speed_.value;
    }
    if (!r.speedMps && !r.yawRateRadS) {
        return std::nullopt;
    }
    return r;
}

OdometryState OdometryMonitor::stateOf(Signal& s, MonotonicNs nowNs) {
    if (!configured()) {
        return OdometryState::kNotConfigured;
    }
    if (!s.lastNs || nowNs - *s.lastNs > secondsToNs(c_.staleAfterS)) {
        if (!s.stale) {
            s.stale = true;
            ++counts_.staleSpells;
        }
        return OdometryState::kStale;
    }
    if (s.refusedOutOfRange) {
        return OdometryState::kOutOfRange;
    }
    return s.refusedStuck ? OdometryState::kStuck : OdometryState::kOk;
}

OdometryState OdometryMonitor::speedState(MonotonicNs nowNs) {
    return stateOf(speed_, nowNs);
}

OdometryState OdometryMonitor::yawRateState(MonotonicNs nowNs) {
    return stateOf(yaw_, nowNs);
}

OdometryState OdometryMonitor::state(MonotonicNs nowNs) {
    return worse(speedState(nowNs), yawRateState(nowNs));
}

}  // namespace camploc::can
