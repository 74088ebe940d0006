#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include <camploc/core/parse.h>
#include <camploc/replay/tum.h>

namespace camploc::replay {

namespace {

TumPose fromPlanar(MonotonicNs captureNs, double x, double y, double yawRad) {
    TumPose p;
    p.timeS = static_cast<double>(captureNs) * 1e-9;
    p.x = x;
    p.y = y;
    p.qz = std::sin(0.5 * yawRad);
    p.qw = std::cos(0.5 * yawRad);
    return p;
}

}  // namespace

double tumYawRad(const TumPose& p) {
    // First column of the rotation matrix: where the body x axis points.
    const double rx = 1.0 - 2.0 * (p.qy * p.qy + p.qz * p.qz);
    const double ry = 2.0 * (p.qx * p.qy + p.qz * p.qw);
    return std::atan2(ry, rx);
}

std::vector<TumPose> estimatedTrajectory(const ReplayReport& report) {
    std::vector<TumPose> out;
    for (const MatchedFrame& m : report.perFrame) {
        if (m.estimate && m.estimate->hasPosition() && m.estimate->yawRad) {
            out.push_back(fromPlanar(m.truth.captureNs, *m.estimate->xEastM, *m.estimate->yNorthM,
                                     *m.estimate->yawRad));
        }
    }
    return out;
}

std::vector<TumPose> truthTrajectory(const ReplayReport& report, bool allFrames) {
    std::vector<TumPose> out;
    for (const MatchedFrame& m : report.perFrame) {
        if (allFrames || (m.estimate && m.estimate->hasPosition() && m.estimate->yawRad)) {
            out.push_back(fromPlanar(m.truth.captureNs, m.truth.pose.xEastM, m.truth.pose.yNorthM,
                                     m.truth.pose.yawRad));
        }
    }
    return out;
}

std::string formatTum(const std::vector<TumPose>& poses) {
    std::string out = "# timestamp tx ty tz qx qy qz qw\n";
    for (const TumPose& p : poses) {
        out += fmt::format("{:.9f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", p.timeS,
                           p.x, p.y, p.z, p.qx, p.qy, p.qz, p.qw);
    }
    return out;
}

Result<std::vector<TumPose>> parseTum(const std::string& text, const std::string& name) {
    std::vector<TumPose> out;
    std::istringstream in(text);
    std::string line;
    int n = 0;
    static const char* kFields[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    while (std::getline(in, line)) {
        ++n;
        std::istringstream ls(line.substr(0, line.find('#')));
        std::vector<std::string> f;
        std::string w;
        while (ls >> w) {
            f.push_back(w);
        }
        if (f.empty()) {
            continue;
        }
        if (f.size() != 8) {
            return fail(ErrorCode::kCorrupt,
                        fmt::format("{}:{}: expected 8 fields (timestamp tx ty tz qx qy qz qw), "
                                    "found {}",
                                    name, n, f.size()));
        }
        double v[8];
        for (int k = 0; k < 8; ++k) {
            const std::optional<double> d = parseFiniteDouble(f[k]);
            if (!d) {
                return fail(ErrorCode::kCorrupt,
                            fmt::format("{}:{}: {}: expected a number, found '{}'", name, n,
                                        kFields[k], f[k]));
            }
            v[k] = *d;
        }
        out.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
    }
    return out;
}

}  // namespace camploc::replay
