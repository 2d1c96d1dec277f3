// Throughput of `herd batch` on the Table I set-up (3-D, m = 7, n = 1, 800 s = 80,000 steps per trial).
//   BM_TableITrial          one trial on one thread
//   BM_TableIBatch/jobs:J   run_batch of 8 trials with J worker threads (items_per_second = trials per second)
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "herd/mission/results_file.h"

namespace {

namespace hm = herd::mission;
using nlohmann::json;

const std::string kTable1 = std::string(HERD_DATA_DIR) + "/experiments/table1.json";
// K_n / v_max = 1 with MATLAB-rand noise redrawn every step: the reading that matches the paper.
const json kParams = {{"herd.noise.distribution", "uniform01"}, {"herd.noise.hold", 0}, {"herd.noise.motion", 3.732051}};

void BM_TableITrial(benchmark::State& state) {
  hm::BatchSpec spec;
  spec.scenario = hm::read_json_file(kTable1);
  spec.scenario_file = kTable1;
  hm::WorldCache worlds;
  int trial = 0;
  for (auto _ : state) benchmark::DoNotOptimize(hm::run_trial(spec, kParams, trial++, worlds));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TableITrial)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TableIBatch(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const int trials = 8;
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("herd_batch_bench_" + std::to_string(::getpid()) + ".jsonl")).string();
  for (auto _ : state) {
    std::filesystem::remove(out);
    hm::BatchSpec spec;
    spec.scenario = hm::read_json_file(kTable1);
    spec.scenario_file = kTable1;
    spec.trials = trials;
    spec.sweeps = {hm::parse_sweep("herd.noise.motion=3.732051"), hm::parse_sweep("herd.noise.distribution=uniform01")};
    hm::JsonlFileSink sink(out);
    hm::WorldCache worlds;
    hm::BatchControl control;
    control.jobs = jobs;
    benchmark::DoNotOptimize(hm::run_batch(spec, sink, worlds, control));
  }
  std::filesystem::remove(out);
  state.SetItemsProcessed(state.iterations() * trials);
}
BENCHMARK(BM_TableIBatch)->ArgName("jobs")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
