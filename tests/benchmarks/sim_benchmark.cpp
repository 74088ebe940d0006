// Camp simulator speed: images rendered per second at 640x240 (the
// dissertation's camera) and 640x480, on the sample camp, under clean and
// varied conditions. Run: build/tests/sim_benchmark
// Prints images/s as the "items_per_second" counter (and "images/s").
#include <filesystem>
#include <memory>
#include <random>

#include <benchmark/benchmark.h>

#include <camploc/sim/renderer.h>
#include <camploc/sim/scene.h>
#include <camploc/sim/survey.h>

namespace {

using namespace camploc;

const sim::Scene& sampleCamp() {
    static const std::unique_ptr<sim::Scene> scene = sim::loadScene(
        std::filesystem::path(CAMPLOC_SOURCE_DIR) / "config/sites/sample-camp.scene.yaml");
    return *scene;
}

// Survey-like poses: random places, positions and headings, fixed seed.
void renderLoop(benchmark::State& state, int heightPx, bool varied) {
    const sim::Scene& scene = sampleCamp();
    const sim::Renderer renderer(scene, sim::CameraModel::withFieldOfView(640, heightPx, 90.0));
    sim::SurveyOptions o;
    o.imagesPerPlace = 8;
    o.gridImages = false;
    if (!varied) {
        o.varyNothing();
    }
    const std::vector<sim::SurveyTask> tasks = sim::planSurvey(scene, o);
    std::size_t i = 0;
    for (auto _ : state) {
        const sim::SurveyTask& t = tasks[i++ % tasks.size()];
        cv::Mat img = renderer.render(*t.image.pose, t.conditions, t.seed);
        benchmark::DoNotOptimize(img.data);
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["images/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Render640x240Clean(benchmark::State& s) {
    renderLoop(s, 240, false);
}
void BM_Render640x240Varied(benchmark::State& s) {
    renderLoop(s, 240, true);
}
void BM_Render640x480Varied(benchmark::State& s) {
    renderLoop(s, 480, true);
}

}  // namespace

// Images per second of the whole machine: two threads rendering at once
// (as `camploc sim survey -j 2` does), measured in wall-clock time.
BENCHMARK(BM_Render640x240Varied)
    ->Name("BM_Render640x240Varied_2threads")
    ->Threads(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_Render640x240Clean)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Render640x240Varied)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Render640x480Varied)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
