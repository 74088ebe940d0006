// Camera-layer throughput: pixel conversion per frame and lock-step replay
// rate. Prints figures; never run by ctest as a timing check.
//   build/tests/hal_benchmark [--benchmark_filter=...]
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include <camploc/hal/camera.h>
#include <camploc/hal/pixel_convert.h>
#include <camploc/hal/recording.h>

namespace camploc::hal {
namespace {

std::vector<std::uint8_t> yuyvFrame(int w, int h) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(w) * h * 2);
    for (std::size_t i = 0; i < data.size(); ++i) {
        data[i] = static_cast<std::uint8_t>((i * 7) % 220 + 16);
    }
    return data;
}

void BM_YuyvToBgr(benchmark::State& state) {
    const int w = static_cast<int>(state.range(0));
    const int h = static_cast<int>(state.range(1));
    const std::vector<std::uint8_t> data = yuyvFrame(w, h);
    for (auto _ : state) {
        Result<cv::Mat> img = convertYuyv(data, w, h, 0, OutputFormat::kBgr8);
        benchmark::DoNotOptimize(img.ok());
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_YuyvToBgr)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMicrosecond);

void BM_MjpegDecode(benchmark::State& state) {
    const int w = static_cast<int>(state.range(0));
    const int h = static_cast<int>(state.range(1));
    cv::Mat src(h, w, CV_8UC3);
    cv::randu(src, 0, 255);
    cv::GaussianBlur(src, src, cv::Size(9, 9), 3.0);  // camera-like, compressible
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", src, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    for (auto _ : state) {
        Result<cv::Mat> img = decodeMjpeg(jpeg, OutputFormat::kBgr8);
        benchmark::DoNotOptimize(img.ok());
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MjpegDecode)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMicrosecond);

void BM_LockStepReplay(benchmark::State& state) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("camploc-camera-bench-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    RecordingHeader h;
    h.source = "bench";
    h.widthPx = 320;
    h.heightPx = 240;
    h.frameRateHz = 10.0;
    {
        Result<RecordingWriter> w = RecordingWriter::create(dir, h);
        if (!w) {
            state.SkipWithError(w.error().message.c_str());
            return;
        }
        for (int i = 0; i < 50; ++i) {
            Frame f;
            f.image = cv::Mat(240, 320, CV_8UC3);
            cv::randu(f.image, 0, 255);
            f.sequence = static_cast<std::uint64_t>(i);
            f.captureNs = i * 100'000'000LL;
            (void)w->append(f);
        }
    }
    CameraConfig c;
    c.driver = "recording";
    c.recording.path = dir;
    c.recording.loop = true;
    SimulatedClock clock;
    Result<std::unique_ptr<FrameSource>> src =
        FrameSourceRegistry::withBuiltinDrivers().create(c, clock);
    if (!src || !(*src)->start().ok()) {
        state.SkipWithError("cannot start the replay");
        return;
    }
    for (auto _ : state) {
        Result<Frame> f = (*src)->next(0);
        benchmark::DoNotOptimize(f.ok());
    }
    state.SetItemsProcessed(state.iterations());
    std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LockStepReplay)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace camploc::hal

BENCHMARK_MAIN();
