// Cost of reading a large YAML map the way the configuration readers do:
// parsing (with the duplicate-key check), then every key and its value in one
// pass (YamlMap::entries) and the unknown-key check (finish). A map of 1k,
// 10k and 20k keys, e.g. a `log.categories` section, so the figures show
// the reading is linear in the number of keys. Prints figures; never a
// pass/fail timing.
//
//   build/tests/core_benchmark
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <camploc/core/yaml.h>

namespace {

using namespace camploc;

std::string mapOfKeys(std::int64_t count) {
    std::string text = "log:\n  categories:\n";
    for (std::int64_t i = 0; i < count; ++i) {
        text += fmt::format("    component.{}: debug\n", i);
    }
    return text;
}

void BM_YamlMapEntries(benchmark::State& state) {
    const std::string text = mapOfKeys(state.range(0));
    for (auto _ : state) {
        YamlMap root = loadYamlString(text, "bench.yaml");
        YamlMap log = root.required("log").asMap();
        YamlMap categories = log.required("categories").asMap();
        std::size_t levels = 0;
        for (const auto& [key, value] : categories.entries()) {
            levels += value.asString().size() + key.size();
        }
        categories.finish();
        log.finish();
        root.finish();
        benchmark::DoNotOptimize(levels);
    }
    state.SetComplexityN(state.range(0));
    state.counters["keys"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_YamlMapEntries)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
