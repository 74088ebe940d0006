// Writes a candump log as camplocd would for a recorded drive, without a map:
// one publication per recorded frame, stamped at the frame's capture time (as
// in lock-step replay), whose pose is the ground truth moved by a known
// error, for the `camploc replay report` CLI tests.
//
//   replay_can_log_writer RECORDING OUT.log
//
// Frame i: the position 0.2 + 0.05 (i mod 5) m east of the truth with a
// sigma of 0.1 (1 + i mod 4) m; every seventh frame (i mod 7 = 3) a place
// without a position; every fifth (i mod 5 = 4) names the wrong place.
// Exit codes: 0 written, 1 the recording or the output failed, 64 usage.
#include <cstdio>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include <camploc/can/can_publisher.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/recording.h>

int main(int argc, char** argv) {
    using namespace camploc;
    if (argc != 3 || std::string(argv[1]) == "--help") {
        fmt::print(stderr, "usage: replay_can_log_writer RECORDING OUT.log\n");
        return 64;
    }
    Result<hal::RecordingReader> rec = hal::RecordingReader::open(argv[1]);
    if (!rec) {
        fmt::print(stderr, "replay_can_log_writer: {}\n", rec.error().message);
        return 1;
    }
    std::ofstream out(argv[2]);
    can::CanPublisher publisher{can::ProtocolConfig{}};
    int written = 0;
    for (const hal::RecordingEntry& e : rec->entries()) {
        if (!e.truth) {
            continue;
        }
        const int i = written++;
        can::PoseReport r;
        r.captureNs = e.captureNs;
        r.mode = can::LocalizationMode::kTracking;
        r.placeId = i % 5 == 4 ? e.truth->placeId + 1 : e.truth->placeId;
        r.confidence = 0.9;
        if (i % 7 != 3) {
            SitePose pose = e.truth->pose;
            pose.xEastM += 0.2 + 0.05 * (i % 5);
            const double sigma = 0.1 * (1 + i % 4);
            pose.covariance.diagonal() << sigma * sigma, sigma * sigma, 0.0004;
            r.pose = pose;
            r.poseSource = can::PoseSource::kContinuous;
        }
        for (const hal::CanFrame& f : publisher.poseFrames(r, e.captureNs)) {
            out << hal::formatCandumpLine(f, "can0", e.captureNs) << '\n';
        }
    }
    out.close();
    if (!out) {
        fmt::print(stderr, "replay_can_log_writer: cannot write {}\n", argv[2]);
        return 1;
    }
    fmt::print("{}: {} publications\n", argv[2], written);
    return 0;
}
