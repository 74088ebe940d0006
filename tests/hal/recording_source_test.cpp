// The recorded-video driver: recordings, image folders and video files, in
// lock-step and real-time replay, with truncated and corrupt inputs.
#include <cstdlib>
#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <camploc/hal/camera.h>
#include <camploc/hal/recording.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

constexpr MonotonicNs kPeriodNs = 100'000'000;  // recordings here run at 10 Hz
constexpr MonotonicNs kFirstNs = 7'000'000'000;

std::filesystem::path tempDir(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() /
             ("camploc-camera-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    return d;
}

cv::Mat testImage(std::uint64_t i) {
    cv::Mat img(24, 32, CV_8UC3, cv::Scalar(static_cast<double>(i * 11 % 256), 50, 200));
    img.at<cv::Vec3b>(static_cast<int>(i % 24), 5) = cv::Vec3b(255, 255, 255);
    return img;
}

/// Writes a recording of `n` frames at 10 Hz with ground truth.
std::filesystem::path makeRecording(const std::string& name, int n) {
    const auto dir = tempDir(name);
    RecordingHeader h;
    h.source = "test";
    h.widthPx = 32;
    h.heightPx = 24;
    h.frameRateHz = 10.0;
    h.intrinsics = CameraIntrinsics{100.0, 100.0, 16.0, 12.0};
    Result<RecordingWriter> w = RecordingWriter::create(dir, h);
    EXPECT_TRUE(w.ok()) << w.error().message;
    for (int i = 0; i < n; ++i) {
        Frame f;
        f.image = testImage(static_cast<std::uint64_t>(i));
        f.sequence = static_cast<std::uint64_t>(i);
        f.captureNs = kFirstNs + i * kPeriodNs;
        f.truth = GroundTruth{SitePose{1.0 * i, -2.0, degToRad(10.0 * i)}, i % 3, "overcast"};
        EXPECT_TRUE(w->append(f).ok());
    }
    EXPECT_TRUE(w->close().ok());
    return dir;
}

std::unique_ptr<FrameSource> makeReplay(const std::filesystem::path& path, ReplayMode mode,
                                        Clock& clock, bool loop = false) {
    CameraConfig c;
    c.driver = "recording";
    c.recording.path = path;
    c.recording.mode = mode;
    c.recording.loop = loop;
    Result<std::unique_ptr<FrameSource>> s =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return s.ok() ? std::move(*s) : nullptr;
}

/// Writes a recording of `n` frames at 10 Hz (no ground truth) through the
/// real writer, after `edit` has changed frame i's fields.
std::filesystem::path makeRecordingWith(const std::string& name, int n,
                                        const std::function<void(int, Frame&)>& edit) {
    const auto dir = tempDir(name);
    RecordingHeader h;
    h.source = "test";
    h.widthPx = 32;
    h.heightPx = 24;
    h.frameRateHz = 10.0;
    Result<RecordingWriter> w = RecordingWriter::create(dir, h);
    EXPECT_TRUE(w.ok()) << w.error().message;
    for (int i = 0; i < n; ++i) {
        Frame f;
        f.image = testImage(static_cast<std::uint64_t>(i));
        f.sequence = static_cast<std::uint64_t>(i);
        f.captureNs = kFirstNs + i * kPeriodNs;
        edit(i, f);
        const Status st = w->append(f);
        EXPECT_TRUE(st.ok()) << st.error().message;
    }
    EXPECT_TRUE(w->close().ok());
    return dir;
}

/// The sequences of every frame a lock-step replay hands out, checking that
/// the clock moves by one period per frame (never more than `maxStepNs`).
std::vector<std::uint64_t> lockStepSequences(const std::filesystem::path& dir,
                                             MonotonicNs maxStepNs) {
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    std::vector<std::uint64_t> got;
    if (!src || !src->start().ok()) {
        ADD_FAILURE() << dir << ": replay does not start";
        return got;
    }
    MonotonicNs lastNs = clock.nowNs();
    for (int calls = 0; calls < 100; ++calls) {
        Result<Frame> f = src->next(0);
        if (!f) {
            if (src->status().state == SourceState::kEnded) {
                break;
            }
            continue;
        }
        got.push_back(f->sequence);
        EXPECT_LE(clock.nowNs() - lastNs, maxStepNs)
            << "frame " << f->sequence << " moved the clock from " << lastNs << " to "
            << clock.nowNs() << "; expected at most " << maxStepNs << " ns per frame";
        EXPECT_EQ(f->captureNs, clock.nowNs()) << "frame " << f->sequence;
        lastNs = clock.nowNs();
    }
    return got;
}

/// The same through a real-time replay whose consumer takes a frame every
/// period: every frame's time has come and none is in the future.
std::vector<std::uint64_t> realTimeSequences(const std::filesystem::path& dir) {
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kRealTime, clock);
    std::vector<std::uint64_t> got;
    if (!src || !src->start().ok()) {
        ADD_FAILURE() << dir << ": replay does not start";
        return got;
    }
    for (int calls = 0; calls < 100 && src->status().state != SourceState::kEnded; ++calls) {
        Result<Frame> f = src->next(0);
        if (f) {
            got.push_back(f->sequence);
            EXPECT_LE(f->captureNs, clock.nowNs())
                << "frame " << f->sequence << " carries a time after the clock's";
            EXPECT_LE(clock.nowNs(), calls * kPeriodNs)
                << "the replay moved the clock ahead of the consumer at frame " << f->sequence;
        }
        clock.advance(kPeriodNs);
    }
    return got;
}

std::string joinedWarnings(const std::filesystem::path& dir) {
    Result<RecordingReader> r = RecordingReader::open(dir);
    if (!r) {
        return "cannot open: " + r.error().message;
    }
    std::string out;
    for (const std::string& w : r->warnings()) {
        out += w + "\n";
    }
    return out;
}

/// FNV-1a over everything a frame carries.
void mix(std::uint64_t* h, const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
        *h = (*h ^ p[i]) * 1099511628211ull;
    }
}

std::uint64_t replayHash(const std::filesystem::path& path, int* frames) {
    SimulatedClock clock;
    auto src = makeReplay(path, ReplayMode::kLockStep, clock);
    std::uint64_t h = 1469598103934665603ull;
    *frames = 0;
    if (!src || !src->start().ok()) {
        return 0;
    }
    while (true) {
        Result<Frame> f = src->next(0);
        if (!f) {
            break;
        }
        ++*frames;
        const cv::Mat img = f->image.isContinuous() ? f->image : f->image.clone();
        mix(&h, img.data, img.total() * img.elemSize());
        mix(&h, &f->sequence, sizeof f->sequence);
        mix(&h, &f->captureNs, sizeof f->captureNs);
        if (f->truth) {
            mix(&h, &f->truth->pose.xEastM, sizeof(double));
            mix(&h, &f->truth->pose.yawRad, sizeof(double));
            mix(&h, &f->truth->placeId, sizeof(int));
        }
    }
    return h;
}

TEST(RecordingSource, LockStepDeliversEveryFrameWithTruthAndMovesTheClock) {
    const auto dir = makeRecording("lockstep", 12);
    SimulatedClock clock(1000);
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src);
    EXPECT_EQ(src->streamInfo().widthPx, 0) << "nothing is known before start()";
    Result<Frame> early = src->next(0);
    ASSERT_FALSE(early.ok()) << "no frames before start()";
    ASSERT_TRUE(src->start().ok());
    EXPECT_EQ(src->streamInfo().widthPx, 32);
    ASSERT_TRUE(src->streamInfo().intrinsics.has_value()) << "intrinsics come from the header";
    for (int i = 0; i < 12; ++i) {
        Result<Frame> f = src->next(0);
        ASSERT_TRUE(f.ok()) << "frame " << i << ": " << f.error().message;
        EXPECT_EQ(f->sequence, static_cast<std::uint64_t>(i));
        EXPECT_EQ(f->captureNs, 1000 + i * kPeriodNs)
            << "the replay timeline starts at the clock's time at start()";
        EXPECT_EQ(clock.nowNs(), f->captureNs)
            << "lock-step moves the simulated clock to the frame";
        ASSERT_TRUE(f->truth.has_value()) << "ground truth must come out with the frame";
        EXPECT_NEAR(f->truth->pose.xEastM, 1.0 * i, 1e-6);
        EXPECT_EQ(f->truth->placeId, i % 3);
        EXPECT_EQ(f->truth->conditions, "overcast");
        EXPECT_EQ(cv::norm(f->image, testImage(static_cast<std::uint64_t>(i)), cv::NORM_L1), 0.0)
            << "PNG frames are lossless";
    }
    Result<Frame> end = src->next(0);
    ASSERT_FALSE(end.ok());
    EXPECT_EQ(end.error().code, ErrorCode::kUnavailable);
    EXPECT_EQ(src->status().state, SourceState::kEnded);
    EXPECT_EQ(src->status().framesDelivered, 12u);
    EXPECT_EQ(src->status().framesDropped, 0u);
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, LockStepReplayIsDeterministic) {
    const auto dir = makeRecording("determinism", 15);
    int n1 = 0;
    int n2 = 0;
    const std::uint64_t h1 = replayHash(dir, &n1);
    const std::uint64_t h2 = replayHash(dir, &n2);
    EXPECT_EQ(n1, 15);
    EXPECT_EQ(n2, 15);
    EXPECT_NE(h1, 0u);
    EXPECT_EQ(h1, h2) << "two lock-step replays of the same recording must be identical";
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, RealTimeReplayDropsFramesASlowConsumerMissed) {
    const auto dir = makeRecording("realtime-slow", 20);
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kRealTime, clock);
    ASSERT_TRUE(src && src->start().ok());
    std::vector<std::uint64_t> got;
    while (true) {
        Result<Frame> f = src->next(0);
        if (!f) {
            ASSERT_EQ(src->status().state, SourceState::kEnded) << f.error().message;
            break;
        }
        got.push_back(f->sequence);
        clock.advance(250'000'000);  // the consumer needs 2.5 frame periods per frame
    }
    // At 0, 250, 500 ... ms the newest frames due are 0, 2, 5, 7, 10, 12, 15, 17, 19.
    EXPECT_EQ(got, (std::vector<std::uint64_t>{0, 2, 5, 7, 10, 12, 15, 17, 19}));
    EXPECT_EQ(src->status().framesDelivered, 9u);
    EXPECT_EQ(src->status().framesDropped, 11u) << "the 11 frames not taken in time are drops";
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, RealTimeReplayWaitsForAFastConsumer) {
    const auto dir = makeRecording("realtime-fast", 6);
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kRealTime, clock);
    ASSERT_TRUE(src && src->start().ok());
    ASSERT_TRUE(src->next(0).ok());
    Result<Frame> early = src->next(50'000'000);
    ASSERT_FALSE(early.ok()) << "the next frame is 100 ms away, beyond a 50 ms timeout";
    EXPECT_EQ(early.error().code, ErrorCode::kUnavailable);
    EXPECT_EQ(clock.nowNs(), 50'000'000);
    for (std::uint64_t i = 1; i < 6; ++i) {
        Result<Frame> f = src->next(kNsPerSecond);
        ASSERT_TRUE(f.ok()) << f.error().message;
        EXPECT_EQ(f->sequence, i);
        EXPECT_EQ(clock.nowNs(), static_cast<MonotonicNs>(i) * kPeriodNs);
    }
    EXPECT_EQ(src->status().framesDropped, 0u);
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, TruncatedRecordingStopsAtTheLastCompleteFrame) {
    const auto dir = makeRecording("truncated", 8);
    const auto index = dir / "index.tsv";
    std::filesystem::resize_file(index, std::filesystem::file_size(index) - 20);
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src && src->start().ok());
    EXPECT_THAT(src->status().lastError, HasSubstr("index.tsv:9: incomplete last line"));
    int n = 0;
    while (src->next(0).ok()) {
        ++n;
    }
    EXPECT_EQ(n, 7) << "the cut-off eighth frame must not be replayed";
    EXPECT_EQ(src->status().state, SourceState::kEnded);
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, BadIndexLineIsNamedAndEndsTheTrustedFrames) {
    const auto dir = makeRecording("badline", 6);
    const auto index = dir / "index.tsv";
    std::string text;
    {
        std::ifstream in(index);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    // Line 5 (frame 3): damage the capture time; its CRC no longer matches.
    std::size_t pos = 0;
    for (int line = 1; line < 5; ++line) {
        pos = text.find('\n', pos) + 1;
    }
    text[text.find('\t', pos) + 2] = 'x';
    std::ofstream(index, std::ios::trunc) << text;
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src && src->start().ok());
    EXPECT_THAT(src->status().lastError, HasSubstr("index.tsv:5: CRC mismatch"));
    int n = 0;
    while (src->next(0).ok()) {
        ++n;
    }
    EXPECT_EQ(n, 3);
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, CorruptFrameIsReportedAndTheReplayGoesOn) {
    const auto dir = makeRecording("corrupt-frame", 5);
    std::ofstream(dir / "frames/00000002.png", std::ios::trunc) << "not a png";
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src && src->start().ok());
    std::vector<std::uint64_t> got;
    int errors = 0;
    for (int i = 0; i < 6; ++i) {
        Result<Frame> f = src->next(0);
        if (f) {
            got.push_back(f->sequence);
        } else if (src->status().state != SourceState::kEnded) {
            ++errors;
            EXPECT_EQ(f.error().code, ErrorCode::kCorrupt);
            EXPECT_THAT(f.error().message, HasSubstr("frames/00000002.png: cannot decode"));
        }
    }
    EXPECT_EQ(got, (std::vector<std::uint64_t>{0, 1, 3, 4}));
    EXPECT_EQ(errors, 1);
    EXPECT_EQ(src->status().framesDropped, 1u) << "the undecodable frame is a gap";
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, TimestampFarAheadIsSkippedAndDoesNotMoveTheClock) {
    // Frame 3 (index line 5) is 10^18 ns ahead, with a valid CRC.
    const auto dir = makeRecordingWith("jump", 8, [](int i, Frame& f) {
        if (i == 3) {
            f.captureNs += 1'000'000'000'000'000'000;
        }
    });
    const std::vector<std::uint64_t> kept{0, 1, 2, 4, 5, 6, 7};
    EXPECT_EQ(lockStepSequences(dir, 2 * kPeriodNs), kept) << "lock-step skips frame 3";
    EXPECT_EQ(realTimeSequences(dir), kept) << "real time skips frame 3";
    const std::string w = joinedWarnings(dir);
    EXPECT_THAT(w, HasSubstr("index.tsv:5: frames/00000003.png (sequence 3): capture_ns "
                             "1000000007300000000 is"));
    EXPECT_THAT(w, HasSubstr("(expected 7200000001 .. 17200000000, at most 10.000 s later); "
                             "frame skipped"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, AGapThatTheNextFramesFollowIsKeptWithAWarning) {
    // The camera was lost for a minute before frame 4: frames 4-7 are 60 s
    // later and follow each other, so they are a gap, not one bad time.
    const auto dir = makeRecordingWith("gap", 8, [](int i, Frame& f) {
        if (i >= 4) {
            f.captureNs += 60 * kNsPerSecond;
        }
    });
    const std::vector<std::uint64_t> all{0, 1, 2, 3, 4, 5, 6, 7};
    EXPECT_EQ(lockStepSequences(dir, 61 * kNsPerSecond), all);
    EXPECT_THAT(joinedWarnings(dir),
                HasSubstr("index.tsv:6: frames/00000004.png (sequence 4): capture_ns 67400000000 "
                          "is 60.100 s after the previous frame's 7300000000"));
    EXPECT_THAT(joinedWarnings(dir), HasSubstr("so it is kept as a gap in the recording"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, BackwardOrRepeatedTimesAndSequencesAreEachSkippedAndNamed) {
    const auto dir = makeRecordingWith("backward", 12, [](int i, Frame& f) {
        if (i == 3) {
            f.captureNs -= kPeriodNs;  // the same time as frame 2
        } else if (i == 5) {
            f.captureNs -= 3 * kPeriodNs;  // before frame 4
        } else if (i == 6) {
            f.captureNs -= 3 * kPeriodNs;  // a run: still before frame 4
        } else if (i == 8) {
            f.sequence = 7;  // repeats frame 7's sequence
        } else if (i == 9) {
            f.sequence = 2;  // goes back
        }
    });
    const std::vector<std::uint64_t> kept{0, 1, 2, 4, 7, 10, 11};
    EXPECT_EQ(lockStepSequences(dir, 4 * kPeriodNs), kept);
    EXPECT_EQ(realTimeSequences(dir), kept);
    const std::string w = joinedWarnings(dir);
    EXPECT_THAT(w, HasSubstr("index.tsv:5: frames/00000003.png (sequence 3): capture_ns 7200000000 "
                             "is not after the previous frame's 7200000000"));
    EXPECT_THAT(w, HasSubstr("index.tsv:7: frames/00000005.png (sequence 5): capture_ns 7200000000 "
                             "is not after the previous frame's 7400000000"));
    EXPECT_THAT(w, HasSubstr("index.tsv:8: frames/00000006.png (sequence 6): capture_ns 7300000000 "
                             "is not after the previous frame's 7400000000"))
        << "the second frame of a run is named too";
    EXPECT_THAT(w, HasSubstr("index.tsv:10: frames/00000008.png (sequence 7): sequence 7 is not "
                             "after the previous frame's 7 (expected 8 or more)"));
    EXPECT_THAT(w, HasSubstr("index.tsv:11: frames/00000009.png (sequence 2): sequence 2 is not "
                             "after the previous frame's 7"));
    EXPECT_THAT(w, HasSubstr("5 of 12 frames skipped"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, FirstFrameFarOffIsSkippedNotTheRest) {
    const auto dir = makeRecordingWith("first-off", 5, [](int i, Frame& f) {
        if (i == 0) {
            f.captureNs = 1'000'000'000'000'000'000;
        }
    });
    const std::vector<std::uint64_t> kept{1, 2, 3, 4};
    EXPECT_EQ(lockStepSequences(dir, kPeriodNs), kept);
    EXPECT_EQ(realTimeSequences(dir), kept);
    EXPECT_THAT(joinedWarnings(dir),
                HasSubstr("index.tsv:2: frames/00000000.png (sequence 0): does not fit the frames "
                          "after it"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, FrameOfAnotherSizeThanTheHeaderIsRefusedInBothModes) {
    const auto dir = makeRecordingWith("size", 6, [](int i, Frame& f) {
        if (i == 2 || i == 3) {
            f.image = cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, 3));
        }
    });
    for (const ReplayMode mode : {ReplayMode::kLockStep, ReplayMode::kRealTime}) {
        SimulatedClock clock;
        auto src = makeReplay(dir, mode, clock);
        ASSERT_TRUE(src && src->start().ok());
        std::vector<std::uint64_t> got;
        std::vector<std::string> errors;
        for (int calls = 0; calls < 20 && src->status().state != SourceState::kEnded; ++calls) {
            Result<Frame> f = src->next(0);
            if (f) {
                got.push_back(f->sequence);
                EXPECT_EQ(f->image.size(), cv::Size(32, 24));
            } else if (f.error().code != ErrorCode::kUnavailable) {
                errors.push_back(f.error().message);
            }
            if (mode == ReplayMode::kRealTime) {
                clock.advance(kPeriodNs);
            }
        }
        EXPECT_EQ(got, (std::vector<std::uint64_t>{0, 1, 4, 5}))
            << "frames 2 and 3 (16x12) must not be handed out";
        ASSERT_EQ(errors.size(), 2u) << "each refused frame is named";
        EXPECT_THAT(errors[0], HasSubstr("frames/00000002.png (index.tsv:4, sequence 2): image is "
                                         "16x12, the header says 32x24; frame refused"));
        EXPECT_THAT(errors[1], HasSubstr("frames/00000003.png (index.tsv:5, sequence 3)"));
    }
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, MissingOrEmptyInputsAreClearErrors) {
    SimulatedClock clock;
    CameraConfig c;
    c.driver = "recording";
    c.recording.path = tempDir("does-not-exist");
    Result<std::unique_ptr<FrameSource>> s =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(s.error().message, HasSubstr("no such file or folder"))
        << "message must name the path";
    EXPECT_THAT(s.error().message, HasSubstr("does-not-exist"));

    const auto empty = tempDir("empty-folder");
    std::filesystem::create_directories(empty);
    std::ofstream(empty / "notes.txt") << "no images here";
    auto src = makeReplay(empty, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src);
    Status st = src->start();
    ASSERT_FALSE(st.ok());
    EXPECT_THAT(st.error().message, HasSubstr("no image files"));
    EXPECT_EQ(src->status().state, SourceState::kFailed);

    const auto header = makeRecording("header-only", 0);
    auto src2 = makeReplay(header, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src2);
    Status st2 = src2->start();
    ASSERT_FALSE(st2.ok());
    EXPECT_THAT(st2.error().message, HasSubstr("holds no complete frame"));
    std::filesystem::remove_all(empty);
    std::filesystem::remove_all(header);
}

TEST(RecordingSource, ImageFolderReplaysInNameOrderAndReportsBadImages) {
    const auto dir = tempDir("image-folder");
    std::filesystem::create_directories(dir);
    for (int i = 0; i < 4; ++i) {
        cv::imwrite((dir / ("img-" + std::to_string(i) + ".png")).string(), testImage(i));
    }
    std::ofstream(dir / "img-2b.jpg") << "garbage";  // sorts between 2 and 3
    std::ofstream(dir / "ground_truth.csv") << "not an image\n";
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src && src->start().ok());
    EXPECT_EQ(src->streamInfo().widthPx, 32);
    EXPECT_EQ(src->streamInfo().heightPx, 24);
    std::vector<std::uint64_t> got;
    std::string error;
    for (int i = 0; i < 6; ++i) {
        Result<Frame> f = src->next(0);
        if (f) {
            EXPECT_EQ(f->captureNs, static_cast<MonotonicNs>(f->sequence) * kPeriodNs)
                << "image folders are paced at frame_rate_hz (10 Hz by default)";
            EXPECT_FALSE(f->truth.has_value());
            got.push_back(f->sequence);
        } else if (f.error().code == ErrorCode::kCorrupt) {
            error = f.error().message;
        }
    }
    EXPECT_EQ(got, (std::vector<std::uint64_t>{0, 1, 2, 4}));
    EXPECT_THAT(error, HasSubstr("img-2b.jpg: cannot decode the image"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, LoopingStartsOverWithTimeMovingOn) {
    const auto dir = tempDir("loop");
    std::filesystem::create_directories(dir);
    for (int i = 0; i < 3; ++i) {
        cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), testImage(i));
    }
    SimulatedClock clock;
    auto src = makeReplay(dir, ReplayMode::kLockStep, clock, /*loop=*/true);
    ASSERT_TRUE(src && src->start().ok());
    std::vector<MonotonicNs> times;
    for (int i = 0; i < 7; ++i) {
        Result<Frame> f = src->next(0);
        ASSERT_TRUE(f.ok()) << "call " << i << ": " << f.error().message;
        times.push_back(f->captureNs);
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
        EXPECT_EQ(times[i], static_cast<MonotonicNs>(i) * kPeriodNs) << "frame " << i;
    }
    EXPECT_EQ(src->status().framesDropped, 0u) << "looping back is not a drop";
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, VideoFileIsReadThroughVideoCapture) {
    const auto dir = tempDir("video");
    std::filesystem::create_directories(dir);
    const auto file = dir / "clip.avi";
    {
        cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0,
                          cv::Size(64, 48));
        if (!w.isOpened()) {
            GTEST_SKIP() << "OpenCV in this build has no MJPG/AVI video encoder";
        }
        for (int i = 0; i < 10; ++i) {
            w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(20.0 + 20.0 * i)));
        }
    }
    SimulatedClock clock;
    auto src = makeReplay(file, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src);
    EXPECT_EQ(src->streamInfo().heightPx, 0) << "streamInfo() before start() must be safe";
    Status st = src->start();
    if (!st.ok()) {
        GTEST_SKIP() << "OpenCV cannot read back its own video: " << st.error().message;
    }
    EXPECT_DOUBLE_EQ(src->streamInfo().frameRateHz, 25.0);
    std::vector<double> brightness;
    while (true) {
        Result<Frame> f = src->next(0);
        if (!f) {
            EXPECT_EQ(src->status().state, SourceState::kEnded) << f.error().message;
            break;
        }
        EXPECT_EQ(f->image.size(), cv::Size(64, 48));
        EXPECT_EQ(f->captureNs, static_cast<MonotonicNs>(f->sequence) * 40'000'000);
        brightness.push_back(cv::mean(f->image)[0]);
    }
    ASSERT_EQ(brightness.size(), 10u);
    for (std::size_t i = 0; i < brightness.size(); ++i) {
        EXPECT_NEAR(brightness[i], 20.0 + 20.0 * static_cast<double>(i), 3.0) << "frame " << i;
    }
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, CorruptVideoFileIsAClearError) {
    const auto dir = tempDir("bad-video");
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "clip.mp4") << "this is not a video";
    SimulatedClock clock;
    auto src = makeReplay(dir / "clip.mp4", ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src);
    Status st = src->start();
    ASSERT_FALSE(st.ok());
    EXPECT_THAT(st.error().message, HasSubstr("clip.mp4: OpenCV cannot open it as a video"));
    std::filesystem::remove_all(dir);
}

TEST(RecordingSource, PublicCorridorDatasetReplaysAsAnImageFolder) {
    std::filesystem::path root = CAMPLOC_SOURCE_DIR "/../shared/datasets";
    if (const char* env = std::getenv("CAMPLOC_DATASETS")) {
        root = env;
    }
    const auto ref = root / "corridor" / "ref";
    if (!std::filesystem::is_directory(ref)) {
        GTEST_SKIP() << "public dataset folder " << ref << " is absent";
    }
    SimulatedClock clock;
    auto src = makeReplay(ref, ReplayMode::kLockStep, clock);
    ASSERT_TRUE(src && src->start().ok());
    int n = 0;
    while (true) {
        Result<Frame> f = src->next(0);
        if (!f) {
            ASSERT_EQ(src->status().state, SourceState::kEnded) << f.error().message;
            break;
        }
        EXPECT_EQ(f->image.size(), cv::Size(160, 120));
        ++n;
    }
    EXPECT_EQ(n, 111) << "corridor/ref holds 111 frames";
}

}  // namespace
}  // namespace camploc::hal
