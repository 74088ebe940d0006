// Cost of the CAN and geodesy work of one loop tick: building the five 10 Hz
// frames of an estimate, decoding a frame, one geodetic fix (UTM and UPS),
// and formatting a candump line. Prints figures; never a pass/fail timing.
//
//   build/tests/can_benchmark
#include <numbers>

#include <benchmark/benchmark.h>

#include <camploc/can/can_publisher.h>
#include <camploc/hal/candump.h>
#include <camploc/site/geodesy.h>

namespace {

using namespace camploc;

void BM_GeodeticFixNorthGrip(benchmark::State& state) {
    const localize::SiteGeodesy geo(localize::GeodeticOrigin{75.10, -42.32, 2917, 0});
    double x = 0;
    for (auto _ : state) {
        Result<localize::GeodeticFix> fix = geo.toGeodetic(x, 250.0, 0.3);
        benchmark::DoNotOptimize(fix);
        x = x > 500 ? 0 : x + 0.1;
    }
}
BENCHMARK(BM_GeodeticFixNorthGrip);

void BM_GeodeticFixSouthPoleUps(benchmark::State& state) {
    const localize::SiteGeodesy geo(localize::GeodeticOrigin{-90.0, 0.0, 2835, 0});
    double x = 1;
    for (auto _ : state) {
        Result<localize::GeodeticFix> fix = geo.toGeodetic(x, 40.0, 1.2);
        benchmark::DoNotOptimize(fix);
        x = x > 500 ? 1 : x + 0.1;
    }
}
BENCHMARK(BM_GeodeticFixSouthPoleUps);

void BM_PoseFramesOfOneEstimate(benchmark::State& state) {
    const localize::SiteGeodesy geo(localize::GeodeticOrigin{72.58, -38.46, 3216, 0});
    can::CanPublisher pub(can::ProtocolConfig{});
    can::PoseReport r;
    r.mode = can::LocalizationMode::kTracking;
    r.captureNs = 1'000'000;
    SitePose pose;
    pose.xEastM = 12.0;
    pose.yNorthM = -4.0;
    pose.yawRad = 0.7;
    pose.covariance.diagonal() << 0.01, 0.01, 0.001;
    r.pose = pose;
    r.fix = *geo.toGeodetic(pose);
    r.placeId = 3;
    r.confidence = 0.8;
    r.nearRestricted = false;
    r.inlierCount = 40;
    for (auto _ : state) {
        std::vector<hal::CanFrame> frames = pub.poseFrames(r, 90'000'000);
        benchmark::DoNotOptimize(frames);
    }
}
BENCHMARK(BM_PoseFramesOfOneEstimate);

void BM_DecodeAny(benchmark::State& state) {
    const hal::CanFrame f =
        *can::encode(can::SiteHeading{1, 0.5, 0.02, 0.01}, can::ProtocolConfig{});
    for (auto _ : state) {
        Result<can::DecodedMessage> m = can::decodeAny(f);
        benchmark::DoNotOptimize(m);
    }
}
BENCHMARK(BM_DecodeAny);

void BM_CandumpLine(benchmark::State& state) {
    const hal::CanFrame f = *can::encode(can::SitePosition{1, 10.0, 20.0}, can::ProtocolConfig{});
    MonotonicNs t = 0;
    for (auto _ : state) {
        std::string line = hal::formatCandumpLine(f, "can0", t);
        benchmark::DoNotOptimize(line);
        t += 100'000'000;
    }
}
BENCHMARK(BM_CandumpLine);

}  // namespace
