// camploc-bench-probe: the bench's checkers, run inside the qemu guest
// against real kernel drivers (docs/bench.md). Each subcommand prints what it
// saw and exits non-zero with a message saying what was expected.
//
//   check-recording DIR --width W --height H [--min-frames N]
//       a recording made from a V4L2 device: sequence numbers increase,
//       capture times are monotonic, every frame has the expected size.
//   stall --device D --width W --height H --pixel-format F --frames N --stall-ms M
//       streams with the V4L2 driver (registry "v4l2"), sleeping M ms after
//       each frame; the driver's framesDropped must equal the sequence gaps of
//       the frames handed out and, with a stall, be positive.
//   compare PLAYED CAPTURED [--max-mad X] [--max-roundtrip-mad Y] ...
//       [--played-from-ns T]
//       frames captured from vivid's output-to-capture loop against the
//       recording played into it; with T, also the loop's lag.
//   can-receiver --interface IF [--commands N] [--timeout S]
//       camploc's CommandReceiver on a SocketCAN interface: acknowledges
//       every command addressed to camploc and prints its CommandStats.
//   yuyv-roundtrip IN [OUT]
//       a copy of recording IN whose frames went through our YUYV encoding
//       and decoding: what vivid's loop hands the V4L2 driver (it copies the
//       bytes), for a lock-step reference on the same images. Without OUT,
//       every PNG under folder IN (a survey) is rewritten in place.
//   now
//       prints CLOCK_MONOTONIC in ns (the clock of camplocd's CAN log).
//   press-control --device D --name NAME
//       presses a V4L2 button control (e.g. vivid's "Disconnect") and prints
//       CLOCK_MONOTONIC just before the press.
//   check-camera-loss --can LOG --lost-at NS --back-at NS
//       camplocd's CAN log around a camera loss: the heartbeat kept coming,
//       reported the camera not ok soon after the loss, and poses came back
//       after the camera did.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <linux/videodev2.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sys/ioctl.h>
#include <unistd.h>

#include <camploc/can/can_protocol.h>
#include <camploc/can/command_receiver.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/candump.h>
#include <camploc/hal/clock.h>
#include <camploc/hal/pixel_convert.h>
#include <camploc/hal/recording.h>
#include <camploc/hal/socketcan_bus.h>
#include <camploc/hal/v4l2_output.h>

namespace {

using namespace camploc;

int failWith(const std::string& message) {
    fmt::print(stderr, "FAIL: {}\n", message);
    return 1;
}

// ---------------------------------------------------------- check-recording ---

struct CheckRecordingArgs {
    std::string dir;
    int widthPx = 0;
    int heightPx = 0;
    std::size_t minFrames = 1;
};

int checkRecording(const CheckRecordingArgs& a) {
    Result<hal::RecordingReader> r = hal::RecordingReader::open(a.dir);
    if (!r) {
        return failWith(r.error().message);
    }
    if (!r->warnings().empty()) {
        return failWith(fmt::format("{}: index warnings: {}", a.dir, r->warnings().front()));
    }
    const auto& e = r->entries();
    if (e.size() < a.minFrames) {
        return failWith(
            fmt::format("{}: {} frames, expected at least {}", a.dir, e.size(), a.minFrames));
    }
    if (r->header().widthPx != a.widthPx || r->header().heightPx != a.heightPx) {
        return failWith(fmt::format("{}: header says {}x{}, expected {}x{}", a.dir,
                                    r->header().widthPx, r->header().heightPx, a.widthPx,
                                    a.heightPx));
    }
    std::uint64_t gaps = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
        if (i > 0) {
            if (e[i].sequence <= e[i - 1].sequence) {
                return failWith(
                    fmt::format("{}: frame {}: sequence {} after {}, expected an "
                                "increase",
                                a.dir, i, e[i].sequence, e[i - 1].sequence));
            }
            if (e[i].captureNs <= e[i - 1].captureNs) {
                return failWith(
                    fmt::format("{}: frame {}: capture_ns {} after {}, expected "
                                "monotonic timestamps",
                                a.dir, i, e[i].captureNs, e[i - 1].captureNs));
            }
            gaps += e[i].sequence - e[i - 1].sequence - 1;
        }
        Result<Frame> f = r->loadFrame(i);
        if (!f) {
            return failWith(f.error().message);
        }
        if (f->image.cols != a.widthPx || f->image.rows != a.heightPx) {
            return failWith(fmt::format("{}: {} is {}x{}, expected {}x{}", a.dir, e[i].file,
                                        f->image.cols, f->image.rows, a.widthPx, a.heightPx));
        }
    }
    const double spanS = nsToSeconds(e.back().captureNs - e.front().captureNs);
    fmt::print(
        "{}: {} frames {}x{}, sequences {}..{} ({} missing between them), {:.2f} s, "
        "{:.1f} Hz recorded; source {}\n",
        a.dir, e.size(), a.widthPx, a.heightPx, e.front().sequence, e.back().sequence, gaps, spanS,
        spanS > 0 ? static_cast<double>(e.size() - 1) / spanS : 0.0, r->header().source);
    return 0;
}

// -------------------------------------------------------------------- stall ---

struct StallArgs {
    std::string device;
    int widthPx = 640;
    int heightPx = 480;
    double rateHz = 30.0;
    std::string pixelFormat = "yuyv";
    int frames = 10;
    int stallMs = 0;
};

int stall(const StallArgs& a) {
    hal::CameraConfig c;
    c.driver = "v4l2";
    c.widthPx = a.widthPx;
    c.heightPx = a.heightPx;
    c.frameRateHz = a.rateHz;
    c.v4l2.device = a.device;
    const std::vector<std::pair<std::string, hal::V4l2PixelFormat>> formats = {
        {"yuyv", hal::V4l2PixelFormat::kYuyv},   {"grey", hal::V4l2PixelFormat::kGrey},
        {"rgb24", hal::V4l2PixelFormat::kRgb24}, {"bgr24", hal::V4l2PixelFormat::kBgr24},
        {"mjpeg", hal::V4l2PixelFormat::kMjpeg},
    };
    for (const auto& [name, f] : formats) {
        if (name == a.pixelFormat) {
            c.v4l2.pixelFormat = f;
        }
    }
    hal::SystemClock clock;
    const hal::FrameSourceRegistry registry = hal::FrameSourceRegistry::withBuiltinDrivers();
    Result<std::unique_ptr<hal::FrameSource>> src = registry.create(c, clock);
    if (!src) {
        return failWith(src.error().message);
    }
    hal::FrameSource& s = **src;
    if (Status st = s.start(); !st) {
        return failWith(st.error().message);
    }
    const hal::StreamInfo info = s.streamInfo();
    fmt::print("streaming {} ({}), stalling {} ms after each frame\n", info.source,
               info.deviceFormat, a.stallMs);
    std::vector<Frame> got;
    int errors = 0;
    while (static_cast<int>(got.size()) < a.frames) {
        Result<Frame> f = s.next(2 * kNsPerSecond);
        if (!f) {
            fmt::print("next(): {}\n", f.error().message);
            if (++errors > 3) {
                return failWith("the V4L2 driver failed more than 3 times; expected frames");
            }
            continue;
        }
        got.push_back(*f);
        if (a.stallMs > 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(a.stallMs));
        }
    }
    const hal::FrameSourceStatus st = s.status();
    s.stop();
    std::uint64_t gaps = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        const Frame& f = got[i];
        fmt::print("frame {:3} sequence {:6} capture {:.6f} s {}x{}x{}\n", i, f.sequence,
                   nsToSeconds(f.captureNs), f.image.cols, f.image.rows, f.image.channels());
        if (f.image.cols != info.widthPx || f.image.rows != info.heightPx ||
            f.image.cols != a.widthPx || f.image.rows != a.heightPx) {
            return failWith(fmt::format("frame {} is {}x{}, expected {}x{}", i, f.image.cols,
                                        f.image.rows, a.widthPx, a.heightPx));
        }
        if (i > 0) {
            if (f.sequence <= got[i - 1].sequence) {
                return failWith(fmt::format("frame {}: sequence {} after {}, expected an increase",
                                            i, f.sequence, got[i - 1].sequence));
            }
            if (f.captureNs <= got[i - 1].captureNs) {
                return failWith(fmt::format("frame {}: capture time did not increase", i));
            }
            gaps += f.sequence - got[i - 1].sequence - 1;
        }
    }
    fmt::print("delivered {}, dropped {} (sequence gaps between delivered frames {}), state {}\n",
               st.framesDelivered, st.framesDropped, gaps, hal::toString(st.state));
    if (st.framesDropped != gaps) {
        return failWith(fmt::format("the driver counted {} drops, the sequence gaps say {}",
                                    st.framesDropped, gaps));
    }
    if (a.stallMs > 0 && st.framesDropped == 0) {
        return failWith(
            fmt::format("a consumer stalling {} ms per frame at {} Hz must drop "
                        "frames, the driver counted none",
                        a.stallMs, info.frameRateHz));
    }
    return 0;
}

// ------------------------------------------------------------------ compare ---

struct CompareArgs {
    std::string played;
    std::string captured;
    double maxMad = 6.0;
    double maxRoundTripMad = 1.0;
    double minMatchedFraction = 0.8;
    std::size_t minDistinct = 3;
    /// `camera play`'s "playing from monotonic" time: also print the loop's
    /// lag (capture stamp minus the played frame's due time).
    std::int64_t playedFromNs = -1;
};

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar m = cv::mean(d);
    return (m[0] + m[1] + m[2]) / 3.0;
}

Result<std::vector<cv::Mat>> loadAll(const hal::RecordingReader& r) {
    std::vector<cv::Mat> out;
    for (std::size_t i = 0; i < r.entries().size(); ++i) {
        Result<Frame> f = r.loadFrame(i);
        if (!f) {
            return f.error();
        }
        cv::Mat bgr = f->image;
        if (bgr.channels() == 1) {
            cv::cvtColor(bgr, bgr, cv::COLOR_GRAY2BGR);
        }
        out.push_back(bgr);
    }
    return out;
}

// Where two frames differ by more than 24 grey levels in some channel: the
// bounding box and the share of such pixels, e.g. ", differs in 16..639 x
// 16..175 (12.1 % of the pixels)". Tells a uniform offset (the whole frame)
// from an overlay drawn by the device (a box), the first question when a
// captured frame does not match.
std::string differingRegion(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    std::vector<cv::Mat> ch;
    cv::split(d, ch);
    cv::Mat m = ch[0];
    for (std::size_t k = 1; k < ch.size(); ++k) {
        m = cv::max(m, ch[k]);
    }
    cv::Mat mask = m > 24;
    const int n = cv::countNonZero(mask);
    if (n == 0) {
        return ", no pixel differs by more than 24";
    }
    const cv::Rect r = cv::boundingRect(mask);
    return fmt::format(", differs by more than 24 in x {}..{}, y {}..{} ({:.1f} % of the pixels)",
                       r.x, r.x + r.width - 1, r.y, r.y + r.height - 1,
                       100.0 * n / static_cast<double>(mask.total()));
}

cv::Mat small(const cv::Mat& m) {
    cv::Mat s;
    cv::resize(m, s, cv::Size(m.cols / 4, m.rows / 4), 0, 0, cv::INTER_AREA);
    return s;
}

int compare(const CompareArgs& a) {
    Result<hal::RecordingReader> played = hal::RecordingReader::open(a.played);
    Result<hal::RecordingReader> captured = hal::RecordingReader::open(a.captured);
    if (!played) {
        return failWith(played.error().message);
    }
    if (!captured) {
        return failWith(captured.error().message);
    }
    Result<std::vector<cv::Mat>> p = loadAll(*played);
    Result<std::vector<cv::Mat>> c = loadAll(*captured);
    if (!p) {
        return failWith(p.error().message);
    }
    if (!c) {
        return failWith(c.error().message);
    }
    if (p->empty() || c->empty()) {
        return failWith("expected frames in both recordings");
    }
    if (p->front().size() != c->front().size()) {
        return failWith(fmt::format("played frames are {}x{}, captured {}x{}; expected the same",
                                    p->front().cols, p->front().rows, c->front().cols,
                                    c->front().rows));
    }
    // What the loop should hand back: the played frame after our own YUYV
    // encoding and decoding (the device copies the bytes).
    std::vector<cv::Mat> roundTrip;
    std::vector<cv::Mat> pSmall;
    for (const cv::Mat& m : *p) {
        std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(m.cols) * m.rows * 2);
        if (Status s = hal::convertBgrToYuyv(m, yuyv); !s) {
            return failWith(s.error().message);
        }
        Result<cv::Mat> back = hal::convertYuyv(yuyv, m.cols, m.rows, 0, hal::OutputFormat::kBgr8);
        if (!back) {
            return failWith(back.error().message);
        }
        roundTrip.push_back(back->clone());
        pSmall.push_back(small(roundTrip.back()));
    }
    // The played frame's due time in the pass the capture falls in.
    const auto& pe0 = played->entries();
    const MonotonicNs passNs =
        pe0.back().captureNs - pe0.front().captureNs +
        (played->header().frameRateHz > 0 ? secondsToNs(1.0 / played->header().frameRateHz) : 0);
    std::map<std::size_t, MonotonicNs> firstLag;  // played frame -> its smallest lag
    std::size_t matched = 0;
    std::vector<std::size_t> order;
    double worstMad = 0.0;
    double worstRoundTrip = 0.0;
    double sumMad = 0.0;
    for (std::size_t i = 0; i < c->size(); ++i) {
        const cv::Mat cs = small((*c)[i]);
        std::size_t best = 0;
        double bestD = 1e9;
        for (std::size_t j = 0; j < pSmall.size(); ++j) {
            const double d = meanAbsDiff(cs, pSmall[j]);
            if (d < bestD) {
                bestD = d;
                best = j;
            }
        }
        const double rt = meanAbsDiff((*c)[i], roundTrip[best]);
        const double mad = meanAbsDiff((*c)[i], (*p)[best]);
        const bool ok = rt <= a.maxRoundTripMad && mad <= a.maxMad;
        std::string lagText;
        if (ok && a.playedFromNs >= 0 && passNs > 0) {
            const MonotonicNs due = a.playedFromNs + (pe0[best].captureNs - pe0.front().captureNs);
            MonotonicNs lag = captured->entries()[i].captureNs - due;
            lag -= (lag >= 0 ? lag / passNs : lag / passNs - 1) * passNs;  // into [0, pass)
            auto [it, inserted] = firstLag.try_emplace(best, lag);
            if (!inserted) {
                it->second = std::min(it->second, lag);
            }
            lagText = fmt::format(", {:.1f} ms after it was due", nsToSeconds(lag) * 1000.0);
        }
        fmt::print(
            "captured {:3} (sequence {:6}): played frame {:3}, MAD {:.3f} vs the original, "
            "{:.3f} vs its YUYV round trip{}{}{}\n",
            i, captured->entries()[i].sequence, best, mad, rt, lagText, ok ? "" : "  NO MATCH",
            ok ? "" : differingRegion((*c)[i], roundTrip[best]));
        if (ok) {
            ++matched;
            order.push_back(best);
            worstMad = std::max(worstMad, mad);
            worstRoundTrip = std::max(worstRoundTrip, rt);
            sumMad += mad;
        }
    }
    std::size_t backward = 0;
    for (std::size_t k = 1; k < order.size(); ++k) {
        backward += order[k] < order[k - 1] ? 1 : 0;
    }
    std::vector<std::size_t> distinct = order;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    // The played recording loops: each pass may go back once.
    const auto& ce = captured->entries();
    const auto& pe = played->entries();
    const double passS =
        nsToSeconds(pe.back().captureNs - pe.front().captureNs) +
        (played->header().frameRateHz > 0 ? 1.0 / played->header().frameRateHz : 0.0);
    const double capturedS = nsToSeconds(ce.back().captureNs - ce.front().captureNs);
    const auto allowedBackward = static_cast<std::size_t>(std::ceil(capturedS / passS)) + 1;
    const double fraction = static_cast<double>(matched) / static_cast<double>(c->size());
    fmt::print(
        "matched {}/{} captured frames ({:.0f} %) to {} distinct played frames of {}; MAD vs "
        "original mean {:.3f} worst {:.3f} (limit {}), vs YUYV round trip worst {:.3f} (limit "
        "{}); {} backward steps in the played order (allowed {})\n",
        matched, c->size(), 100 * fraction, distinct.size(), p->size(),
        matched > 0 ? sumMad / static_cast<double>(matched) : 0.0, worstMad, a.maxMad,
        worstRoundTrip, a.maxRoundTripMad, backward, allowedBackward);
    if (!firstLag.empty()) {
        // The first capture showing a played frame bounds the loop's latency
        // from above by at most one capture interval.
        std::vector<double> lags;
        for (const auto& [frame, lag] : firstLag) {
            lags.push_back(nsToSeconds(lag) * 1000.0);
        }
        std::sort(lags.begin(), lags.end());
        fmt::print(
            "loop lag (first capture showing a played frame minus its due time) over {} played "
            "frames: min {:.1f} ms, median {:.1f} ms, max {:.1f} ms\n",
            lags.size(), lags.front(), lags[lags.size() / 2], lags.back());
    }
    if (fraction < a.minMatchedFraction) {
        return failWith(
            fmt::format("{:.0f} % of the captured frames match a played frame, "
                        "expected at least {:.0f} %",
                        100 * fraction, 100 * a.minMatchedFraction));
    }
    if (distinct.size() < a.minDistinct) {
        return failWith(
            fmt::format("the captured frames show {} distinct played frames, expected "
                        "at least {} (is the output advancing?)",
                        distinct.size(), a.minDistinct));
    }
    if (backward > allowedBackward) {
        return failWith(
            fmt::format("the captured frames go back {} times in the played order, "
                        "expected at most {} (one per pass)",
                        backward, allowedBackward));
    }
    return 0;
}

// ------------------------------------------------------------- can-receiver ---

struct CanReceiverArgs {
    std::string interface = "vcan0";
    int commands = 1;
    double timeoutS = 20.0;
    std::string readyFile;
};

int canReceiver(const CanReceiverArgs& a) {
    namespace can = camploc::can;
    Result<std::unique_ptr<hal::SocketCanBus>> bus = hal::SocketCanBus::open(a.interface, false);
    if (!bus) {
        return failWith(bus.error().message);
    }
    can::CommandReceiver receiver{can::ProtocolConfig{}};
    hal::SystemClock clock;
    fmt::print("listening on {} for {} command frame(s)\n", a.interface, a.commands);
    std::fflush(stdout);
    if (!a.readyFile.empty()) {
        std::FILE* f = std::fopen(a.readyFile.c_str(), "w");
        if (f != nullptr) {
            std::fclose(f);
        }
    }
    const MonotonicNs deadline = clock.nowNs() + secondsToNs(a.timeoutS);
    int seen = 0;
    while (seen < a.commands && clock.nowNs() < deadline) {
        Result<std::optional<hal::CanFrame>> r = (*bus)->receive();
        if (!r) {
            fmt::print("receive: {}\n", r.error().message);
            continue;
        }
        if (!r->has_value()) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            continue;
        }
        std::optional<can::CommandOutcome> out = receiver.handle(**r);
        if (!out) {
            continue;  // other traffic (our own acknowledgements, ...)
        }
        ++seen;
        if (Status s = (*bus)->send(out->ackFrame); !s) {
            return failWith(fmt::format("sending the acknowledgement: {}", s.error().message));
        }
        if (out->command) {
            const auto code = static_cast<can::CommandCode>(out->command->code);
            fmt::print("command {}: accepted {} (counter {})\n", seen, can::toString(code),
                       out->command->counter);
        } else {
            fmt::print("command {}: rejected: {} ({})\n", seen, can::toString(out->result),
                       out->reason);
        }
        std::fflush(stdout);
    }
    const can::CommandStats& st = receiver.stats();
    fmt::print(
        "stats: accepted={} bad_crc={} bad_counter={} unknown_command={} wrong_length={} "
        "invalid_argument={} rejected={}\n",
        st.accepted, st.badCrc, st.badCounter, st.unknownCommand, st.wrongLength,
        st.invalidArgument, st.rejected());
    if (seen < a.commands) {
        return failWith(fmt::format("saw {} command frame(s) within {} s, expected {}", seen,
                                    a.timeoutS, a.commands));
    }
    return 0;
}

// ----------------------------------------------------------- yuyv-roundtrip ---

Result<cv::Mat> throughYuyv(const cv::Mat& m) {
    std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(m.cols) * m.rows * 2);
    if (Status st = hal::convertBgrToYuyv(m, yuyv); !st) {
        return st.error();
    }
    Result<cv::Mat> back = hal::convertYuyv(yuyv, m.cols, m.rows, 0, hal::OutputFormat::kBgr8);
    if (!back) {
        return back.error();
    }
    return back->clone();
}

/// Every PNG under `dir` (a survey's images) rewritten through YUYV.
int yuyvRoundTripImages(const std::string& dir) {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file() || e.path().extension() != ".png") {
            continue;
        }
        const cv::Mat m = cv::imread(e.path().string(), cv::IMREAD_COLOR);
        if (m.empty()) {
            return failWith(fmt::format("{}: cannot read", e.path().string()));
        }
        Result<cv::Mat> back = throughYuyv(m);
        if (!back) {
            return failWith(fmt::format("{}: {}", e.path().string(), back.error().message));
        }
        if (!cv::imwrite(e.path().string(), *back)) {
            return failWith(fmt::format("{}: cannot write", e.path().string()));
        }
        ++n;
    }
    fmt::print("{}: {} images rewritten through YUYV and back\n", dir, n);
    return n > 0 ? 0 : failWith(fmt::format("{}: no PNG images", dir));
}

int yuyvRoundTrip(const std::string& inDir, const std::string& outDir) {
    if (outDir.empty()) {
        return yuyvRoundTripImages(inDir);
    }
    Result<hal::RecordingReader> in = hal::RecordingReader::open(inDir);
    if (!in) {
        return failWith(in.error().message);
    }
    Result<hal::RecordingWriter> out = hal::RecordingWriter::create(outDir, in->header());
    if (!out) {
        return failWith(out.error().message);
    }
    for (std::size_t i = 0; i < in->entries().size(); ++i) {
        Result<Frame> f = in->loadFrame(i);
        if (!f) {
            return failWith(f.error().message);
        }
        Result<cv::Mat> back = throughYuyv(f->image);
        if (!back) {
            return failWith(back.error().message);
        }
        f->image = *back;
        if (Status st = out->append(*f); !st) {
            return failWith(st.error().message);
        }
    }
    if (Status st = out->close(); !st) {
        return failWith(st.error().message);
    }
    fmt::print("{}: {} frames through YUYV and back into {}\n", inDir, in->entries().size(),
               outDir);
    return 0;
}

// ------------------------------------------------------------ press-control ---

int pressControl(const std::string& device, const std::string& name) {
    const int fd = ::open(device.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        return failWith(fmt::format("{}: cannot open: {}", device, std::strerror(errno)));
    }
    auto lower = [](std::string t) {
        std::transform(t.begin(), t.end(), t.begin(),
                       [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
        return t;
    };
    v4l2_queryctrl q{};
    q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
    std::vector<std::string> names;
    while (::ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
        const std::string n(reinterpret_cast<const char*>(q.name),
                            strnlen(reinterpret_cast<const char*>(q.name), sizeof q.name));
        if (q.type == V4L2_CTRL_TYPE_BUTTON) {
            names.push_back(n);
            if (lower(n) == lower(name)) {
                v4l2_control c{};
                c.id = q.id;
                c.value = 1;
                hal::SystemClock clock;
                const MonotonicNs t = clock.nowNs();
                const int r = ::ioctl(fd, VIDIOC_S_CTRL, &c);
                const int err = errno;
                ::close(fd);
                if (r < 0) {
                    return failWith(
                        fmt::format("{}: pressing '{}': {}", device, n, std::strerror(err)));
                }
                fmt::print("pressed '{}' on {} at monotonic {} ns\n", n, device, t);
                return 0;
            }
        }
        q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
    }
    ::close(fd);
    return failWith(fmt::format("{}: no button control named '{}' (buttons: {})", device, name,
                                fmt::join(names, ", ")));
}

// -------------------------------------------------------- check-camera-loss ---

struct CameraLossArgs {
    std::string canLog;
    std::int64_t lostAtNs = 0;
    std::int64_t backAtNs = 0;
    std::int64_t playingAtNs = 0;  ///< the writer feeds the drive again (0: back-at)
    double maxReportS = 1.0;
    double maxResumeS = 30.0;
    double maxHeartbeatGapS = 1.5;
};

int checkCameraLoss(const CameraLossArgs& a) {
    namespace can = camploc::can;
    std::ifstream in(a.canLog);
    if (!in) {
        return failWith(fmt::format("{}: cannot open", a.canLog));
    }
    struct Hb {
        MonotonicNs t;
        std::optional<can::CameraState> camera;
        std::optional<can::DaemonState> state;
    };
    struct St {
        MonotonicNs t;
        std::optional<can::LocalizationMode> mode;
        std::optional<int> placeId;
    };
    std::vector<Hb> hbs;
    std::vector<St> sts;
    std::string line;
    std::size_t bad = 0;
    while (std::getline(in, line)) {
        Result<hal::CandumpRecord> r = hal::parseCandumpLine(line);
        if (!r) {
            ++bad;
            continue;
        }
        const std::uint32_t pgn = can::parseJ1939Id(r->frame.id).pgn;
        if (pgn == can::kPgnHeartbeat) {
            if (Result<can::Heartbeat> m = can::decodeHeartbeat(r->frame)) {
                hbs.push_back({r->timestampNs, m->camera, m->state});
            } else {
                ++bad;
            }
        } else if (pgn == can::kPgnLocalizationStatus) {
            if (Result<can::LocalizationStatus> m = can::decodeLocalizationStatus(r->frame)) {
                sts.push_back({r->timestampNs, m->mode, m->placeId});
            } else {
                ++bad;
            }
        }
    }
    if (hbs.empty() || sts.empty()) {
        return failWith(
            fmt::format("{}: {} heartbeats and {} LocalizationStatus frames; "
                        "expected both",
                        a.canLog, hbs.size(), sts.size()));
    }
    auto rel = [](MonotonicNs t, MonotonicNs from) { return nsToSeconds(t - from); };
    fmt::print(
        "{}: {} heartbeats from {:+.2f} s to {:+.2f} s around the loss, {} status frames, "
        "{} undecodable lines\n",
        a.canLog, hbs.size(), rel(hbs.front().t, a.lostAtNs), rel(hbs.back().t, a.lostAtNs),
        sts.size(), bad);
    double worstGapS = 0.0;
    for (std::size_t i = 1; i < hbs.size(); ++i) {
        worstGapS = std::max(worstGapS, nsToSeconds(hbs[i].t - hbs[i - 1].t));
    }
    // The heartbeat's camera state and the status's mode over time.
    std::string trace;
    std::optional<can::CameraState> lastCam;
    for (const Hb& h : hbs) {
        if (h.camera != lastCam) {
            trace += fmt::format(" {:+.2f}s:{}", rel(h.t, a.lostAtNs),
                                 h.camera ? std::string(can::toString(*h.camera)) : "n/a");
            lastCam = h.camera;
        }
    }
    fmt::print("heartbeat camera state changes (s after the loss):{}\n", trace);
    fmt::print("largest gap between heartbeats {:.2f} s (limit {:.2f} s)\n", worstGapS,
               a.maxHeartbeatGapS);
    const auto firstHb = std::find_if(hbs.begin(), hbs.end(), [&](const Hb& h) {
        return h.t >= a.lostAtNs && h.camera && *h.camera != can::CameraState::kOk;
    });
    const auto firstDegraded = std::find_if(sts.begin(), sts.end(), [&](const St& s) {
        return s.t >= a.lostAtNs && s.mode == can::LocalizationMode::kDegraded;
    });
    const auto hasPlace = [](const St& s) {
        return s.placeId.has_value() && s.mode != can::LocalizationMode::kDegraded &&
               s.mode != can::LocalizationMode::kLost;
    };
    const bool placeBefore = std::any_of(
        sts.begin(), sts.end(), [&](const St& s) { return s.t < a.lostAtNs && hasPlace(s); });
    const MonotonicNs inputNs = std::max(a.backAtNs, a.playingAtNs);
    const auto resumed = std::find_if(sts.begin(), sts.end(),
                                      [&](const St& s) { return s.t >= inputNs && hasPlace(s); });
    const auto cameraOk = std::find_if(hbs.begin(), hbs.end(), [&](const Hb& h) {
        return h.t >= a.backAtNs && h.camera == can::CameraState::kOk;
    });
    auto after = [&](bool found, MonotonicNs t, MonotonicNs from) {
        return found ? fmt::format("{:.3f} s", rel(t, from)) : std::string("never");
    };
    fmt::print(
        "heartbeat reports the camera not ok {} after the loss (limit {:.1f} s); status "
        "mode degraded {} after it\n",
        after(firstHb != hbs.end(), firstHb != hbs.end() ? firstHb->t : 0, a.lostAtNs),
        a.maxReportS,
        after(firstDegraded != sts.end(), firstDegraded != sts.end() ? firstDegraded->t : 0,
              a.lostAtNs));
    fmt::print(
        "camera back at {:+.2f} s: heartbeat camera ok {} later; the drive on the device "
        "again at {:+.2f} s, a place again {} after that (limit {:.0f} s)\n",
        rel(a.backAtNs, a.lostAtNs),
        after(cameraOk != hbs.end(), cameraOk != hbs.end() ? cameraOk->t : 0, a.backAtNs),
        rel(inputNs, a.lostAtNs),
        after(resumed != sts.end(), resumed != sts.end() ? resumed->t : 0, inputNs), a.maxResumeS);
    if (!placeBefore) {
        return failWith(
            "no LocalizationStatus with a place before the loss; expected the daemon "
            "to localize from the camera first");
    }
    if (worstGapS > a.maxHeartbeatGapS) {
        return failWith(fmt::format("the heartbeat stopped for {:.2f} s, expected at most {:.2f} s",
                                    worstGapS, a.maxHeartbeatGapS));
    }
    if (hbs.back().t < a.backAtNs) {
        return failWith("no heartbeat after the camera came back");
    }
    if (firstHb == hbs.end() || rel(firstHb->t, a.lostAtNs) > a.maxReportS) {
        return failWith(
            fmt::format("expected a heartbeat with the camera not ok within {:.1f} s "
                        "of the loss",
                        a.maxReportS));
    }
    if (cameraOk == hbs.end()) {
        return failWith("no heartbeat with the camera ok after its return");
    }
    if (resumed == sts.end() || rel(resumed->t, inputNs) > a.maxResumeS) {
        return failWith(
            fmt::format("expected a place again within {:.0f} s of the drive being "
                        "on the device again",
                        a.maxResumeS));
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"camploc-bench-probe: checkers the bench runs against real kernel drivers"};
    app.require_subcommand(1);

    CheckRecordingArgs cr;
    CLI::App* c1 = app.add_subcommand("check-recording", "check a recording made from a device");
    c1->add_option("dir", cr.dir, "recording folder")->required();
    c1->add_option("--width", cr.widthPx, "expected width")->required();
    c1->add_option("--height", cr.heightPx, "expected height")->required();
    c1->add_option("--min-frames", cr.minFrames, "expected at least this many frames");

    StallArgs sa;
    CLI::App* c2 = app.add_subcommand("stall", "stream with a stalling consumer, check drops");
    c2->add_option("-d,--device", sa.device, "capture node")->required();
    c2->add_option("--width", sa.widthPx, "width")->capture_default_str();
    c2->add_option("--height", sa.heightPx, "height")->capture_default_str();
    c2->add_option("--rate", sa.rateHz, "requested rate, Hz")->capture_default_str();
    c2->add_option("--pixel-format", sa.pixelFormat, "yuyv, grey, rgb24, bgr24, mjpeg")
        ->check(CLI::IsMember({"yuyv", "grey", "rgb24", "bgr24", "mjpeg"}))
        ->capture_default_str();
    c2->add_option("-n,--frames", sa.frames, "frames to take")->capture_default_str();
    c2->add_option("--stall-ms", sa.stallMs, "sleep after each frame, ms")->capture_default_str();

    CompareArgs ca;
    CLI::App* c3 =
        app.add_subcommand("compare", "match captured frames to the recording played into vivid");
    c3->add_option("played", ca.played, "the recording played")->required();
    c3->add_option("captured", ca.captured, "the recording captured")->required();
    c3->add_option("--max-mad", ca.maxMad, "grey levels vs the original")->capture_default_str();
    c3->add_option("--max-roundtrip-mad", ca.maxRoundTripMad,
                   "grey levels vs the original after our YUYV encode+decode")
        ->capture_default_str();
    c3->add_option("--min-matched", ca.minMatchedFraction, "fraction of captured frames")
        ->capture_default_str();
    c3->add_option("--min-distinct", ca.minDistinct, "distinct played frames seen")
        ->capture_default_str();
    c3->add_option("--played-from-ns", ca.playedFromNs,
                   "camera play's start (CLOCK_MONOTONIC): also print the loop's lag");

    CanReceiverArgs cv;
    CLI::App* c4 = app.add_subcommand("can-receiver", "camploc's command receiver on SocketCAN");
    c4->add_option("-i,--interface", cv.interface, "interface")->capture_default_str();
    c4->add_option("-n,--commands", cv.commands, "command frames to handle")->capture_default_str();
    c4->add_option("--timeout", cv.timeoutS, "seconds")->capture_default_str();
    c4->add_option("--ready-file", cv.readyFile, "created once the socket is bound");

    std::string rtIn;
    std::string rtOut;
    CLI::App* c8 = app.add_subcommand("yuyv-roundtrip", "a recording's frames through YUYV");
    c8->add_option("in", rtIn, "recording")->required();
    c8->add_option("out", rtOut,
                   "new recording folder (none: IN is a folder of PNG images, "
                   "rewritten in place)");

    CLI::App* c5 = app.add_subcommand("now", "print CLOCK_MONOTONIC in ns");

    std::string pcDevice;
    std::string pcName;
    CLI::App* c6 = app.add_subcommand("press-control", "press a V4L2 button control");
    c6->add_option("-d,--device", pcDevice, "video node")->required();
    c6->add_option("--name", pcName, "control name, e.g. Disconnect")->required();

    CameraLossArgs cl;
    CLI::App* c7 =
        app.add_subcommand("check-camera-loss", "camplocd's CAN log around a camera loss");
    c7->add_option("--can", cl.canLog, "camplocd's candump log")->required();
    c7->add_option("--lost-at", cl.lostAtNs, "CLOCK_MONOTONIC ns of the loss")->required();
    c7->add_option("--back-at", cl.backAtNs, "CLOCK_MONOTONIC ns of the camera's return")
        ->required();
    c7->add_option("--playing-at", cl.playingAtNs,
                   "CLOCK_MONOTONIC ns when the writer fed the drive again (default: back-at)");
    c7->add_option("--max-report-s", cl.maxReportS, "loss to a heartbeat saying so")
        ->capture_default_str();
    c7->add_option("--max-resume-s", cl.maxResumeS, "return to a place again")
        ->capture_default_str();
    c7->add_option("--max-heartbeat-gap-s", cl.maxHeartbeatGapS, "between heartbeats")
        ->capture_default_str();

    CLI11_PARSE(app, argc, argv);
    if (c8->parsed()) {
        return yuyvRoundTrip(rtIn, rtOut);
    }
    if (c5->parsed()) {
        hal::SystemClock clock;
        fmt::print("{}\n", clock.nowNs());
        return 0;
    }
    if (c6->parsed()) {
        return pressControl(pcDevice, pcName);
    }
    if (c7->parsed()) {
        return checkCameraLoss(cl);
    }
    if (c1->parsed()) {
        return checkRecording(cr);
    }
    if (c2->parsed()) {
        return stall(sa);
    }
    if (c3->parsed()) {
        return compare(ca);
    }
    return canReceiver(cv);
}
