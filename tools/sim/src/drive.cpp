#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include <camploc/hal/recording.h>
#include <camploc/sim/drive.h>

namespace camploc::sim {

Result<std::vector<DriveFrame>> planDrive(const Scene& scene, const CameraModel& camera,
                                          const DriveOptions& options) {
    if (!(options.rateHz > 0 && options.rateHz <= 1000)) {
        return fail(ErrorCode::kInvalidArgument, "drive: rate must be in (0, 1000] Hz");
    }
    if (!(options.speedMps > 0 && options.speedMps <= 50)) {
        return fail(ErrorCode::kInvalidArgument, "drive: speed must be in (0, 50] m/s");
    }
    if (!(options.turnRateDegPerS > 0 && options.turnRateDegPerS <= 720)) {
        return fail(ErrorCode::kInvalidArgument, "drive: turn rate must be in (0, 720] deg/s");
    }
    if (!(options.dwellS >= 0 && options.dwellS <= 3600)) {
        return fail(ErrorCode::kInvalidArgument, "drive: dwell must be in [0, 3600] s");
    }
    if (options.route.empty()) {
        return fail(ErrorCode::kInvalidArgument, "drive: the route is empty");
    }
    if (!(options.accelerationMps2 > 0 && options.accelerationMps2 <= 20)) {
        return fail(ErrorCode::kInvalidArgument, "drive: acceleration must be in (0, 20] m/s^2");
    }
    if (!(options.arcMaxDeg >= 0 && options.arcMaxDeg < 90)) {
        return fail(ErrorCode::kInvalidArgument, "drive: arc limit must be in [0, 90) deg");
    }
    struct Stop {
        Eigen::Vector2d atM;
        bool teleport;
    };
    std::vector<Stop> stops;
    for (const std::string& raw : options.route) {
        const bool teleport = !raw.empty() && raw.front() == '*';
        const std::string name = teleport ? raw.substr(1) : raw;
        const ScenePlace* p = scene.placeByName(name);
        if (p == nullptr) {
            return fail(ErrorCode::kNotFound,
                        fmt::format("drive: scene '{}' has no place named '{}'", scene.name, name));
        }
        stops.push_back({*p->place.centroidM, teleport && !stops.empty()});
    }
    const double dt = 1.0 / options.rateHz;
    const MonotonicNs periodNs = static_cast<MonotonicNs>(std::llround(1e9 / options.rateHz));
    std::vector<DriveFrame> frames;
    Eigen::Vector2d pos = stops.front().atM;
    double yaw = 0.0;
    if (stops.size() > 1) {
        const Eigen::Vector2d d = stops[1].atM - pos;
        yaw = std::atan2(d.y(), d.x());
    }
    auto emit = [&](double yawRateRadPerS, bool teleported) {
        DriveFrame f;
        f.captureNs = options.startNs + static_cast<MonotonicNs>(frames.size()) * periodNs;
        f.pose.xEastM = pos.x();
        f.pose.yNorthM = pos.y();
        f.pose.yawRad = wrapAngleRad(yaw);
        f.placeId = scene.placeIdAt(pos);
        f.teleported = teleported;
        const double t = static_cast<double>(frames.size()) * dt;
        f.conditions = options.conditions;
        for (const auto& [a, b] : options.whiteoutS) {
            if (t >= a && t < b) {
                Conditions w = options.whiteout;
                w.noiseVariance = options.conditions.noiseVariance;
                f.conditions = w;
            }
        }
        if (yawRateRadPerS != 0.0) {
            // Horizontal smear at the image centre: angular speed x exposure x focal length.
            const double px = std::abs(yawRateRadPerS) * options.exposureS * camera.fxPx;
            if (px >= 1.0) {
                f.conditions.motionBlurPx = std::round(px * 2) / 2;
                f.conditions.motionBlurAngleDeg = 0;
            }
        }
        frames.push_back(f);
    };
    auto dwell = [&] {
        const int n = static_cast<int>(std::lround(options.dwellS * options.rateHz));
        for (int i = 0; i < n; ++i) {
            emit(0.0, false);
        }
    };
    // Rover motion: the kinematics integrated in small steps, a frame
    // emitted every frame period. The rover heads for the stop, turning at
    // up to the turn rate; it drives while the heading error is within the
    // arc limit (slower the larger the error: cos), and on the spot beyond
    // it; its speed changes by at most the acceleration, and it brakes so
    // as to stand at the stop. A hand-written integration: the motion is a
    // few lines of unicycle kinematics, not worth a dependency.
    double speed = 0.0;
    double sinceFrameS = 0.0;
    const double maxYawRate = degToRad(options.turnRateDegPerS);
    const double arcMax = degToRad(options.arcMaxDeg);
    auto driveRover = [&](const Eigen::Vector2d& to) {
        constexpr double kStepS = 0.005;
        constexpr double kArrivedM = 0.05;
        double yawRateNow = 0.0;
        for (int guard = 0; guard < 10'000'000; ++guard) {
            const Eigen::Vector2d d = to - pos;
            const double dist = d.norm();
            if (dist < kArrivedM && speed < 0.05) {
                speed = 0.0;  // there (not moved onto it: that would be a jump)
                if (sinceFrameS > 0.0) {
                    // Standing out the rest of this frame period: frames
                    // keep one period of motion each.
                    sinceFrameS = 0.0;
                    emit(0.0, false);
                }
                return;
            }
            const double error = wrapAngleRad(std::atan2(d.y(), d.x()) - yaw);
            // Turn towards it: proportional near the heading, at the full
            // rate beyond (a tracked vehicle's yaw rate is limited, not its
            // radius).
            yawRateNow = std::clamp(3.0 * error, -maxYawRate, maxYawRate);
            double wanted = std::abs(error) <= arcMax ? options.speedMps * std::cos(error) : 0.0;
            // Braking distance to stand at the stop (aiming a little short
            // of it, so that the last metres end at a crawl, not a jolt).
            wanted = std::min(wanted, std::sqrt(2.0 * options.accelerationMps2 *
                                                std::max(0.0, dist - 0.5 * kArrivedM)));
            const double dv = options.accelerationMps2 * kStepS;
            speed = std::clamp(wanted, speed - dv, speed + dv);
            yaw += yawRateNow * kStepS;
            pos += speed * kStepS * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
            sinceFrameS += kStepS;
            if (sinceFrameS >= dt - 1e-9) {
                sinceFrameS -= dt;
                emit(yawRateNow, false);
            }
        }
    };
    emit(0.0, false);
    dwell();
    const double turnStep = degToRad(options.turnRateDegPerS) * dt;
    for (std::size_t s = 1; s < stops.size(); ++s) {
        const Stop& stop = stops[s];
        if (stop.teleport) {
            pos = stop.atM;
            speed = 0.0;
            if (s + 1 < stops.size()) {
                const Eigen::Vector2d d = stops[s + 1].atM - pos;
                if (d.norm() > 1e-6) {
                    yaw = std::atan2(d.y(), d.x());
                }
            }
            emit(0.0, true);
            dwell();
            continue;
        }
        const Eigen::Vector2d start = pos;
        const Eigen::Vector2d d = stop.atM - start;
        if (d.norm() < 1e-6) {
            dwell();
            continue;
        }
        if (options.motion == DriveMotion::kRover) {
            driveRover(stop.atM);
            dwell();
            continue;
        }
        const double target = std::atan2(d.y(), d.x());
        for (;;) {
            const double diff = wrapAngleRad(target - yaw);
            if (std::abs(diff) <= turnStep) {
                break;
            }
            const double step = diff > 0 ? turnStep : -turnStep;
            yaw += step;
            emit(step / dt, false);
        }
        yaw = target;
        const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / (options.speedMps * dt))));
        for (int k = 1; k <= n; ++k) {
            pos = start + d * (static_cast<double>(k) / n);
            emit(0.0, false);
        }
        dwell();
    }
    return frames;
}

Status writeDrive(const Renderer& renderer, const std::vector<DriveFrame>& frames,
                  const DriveOptions& options, const std::filesystem::path& folder,
                  const ProgressFn& progress) {
    const CameraModel& cam = renderer.camera();
    hal::RecordingHeader header;
    header.source = "sim:" + renderer.scene().name;
    header.widthPx = cam.widthPx;
    header.heightPx = cam.heightPx;
    header.pixelFormat = "bgr8";
    header.frameRateHz = options.rateHz;
    header.intrinsics = cam.intrinsics();
    header.site = renderer.scene().name;
    header.imageCodec = options.imageCodec;
    Result<hal::RecordingWriter> writer = hal::RecordingWriter::create(folder, header);
    if (!writer.ok()) {
        return writer.error();
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const DriveFrame& df = frames[i];
        Frame f;
        f.image = renderer.render(df.pose, df.conditions, deriveSeed(options.seed, i));
        f.captureNs = df.captureNs;
        f.sequence = i;
        f.source = header.source;
        f.truth = GroundTruth{df.pose, df.placeId, formatConditions(df.conditions)};
        if (Status s = writer->append(f); !s.ok()) {
            return s;
        }
        if (progress && (i % 25 == 24 || i + 1 == frames.size())) {
            progress(i + 1, frames.size());
        }
    }
    return writer->close();
}

}  // namespace camploc::sim
