// Throughput of `herd batch` on the Table I set-up (3-D, m = 7, n = 1, 800 s = 80,000 steps per trial).
//   BM_TableITrial          one trial on one thread
//   BM_TableIBatch/jobs:J   run_batch of 8 trials with J worker threads (items_per_second = trials per second)
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "apps/batch_runner.h"
#include "apps/common.h"

namespace {

using herd::app::BatchOptions;
using nlohmann::json;

const std::string kTable1 = std::string(HERD_DATA_DIR) + "/experiments/table1.json";
// K_n / v_max = 1 with MATLAB-rand noise redrawn every step: the reading that matches the paper.
const json kParams = {{"herd.noise.distribution", "uniform01"}, {"herd.noise.hold", 0}, {"herd.noise.motion", 3.732051}};

void BM_TableITrial(benchmark::State& state) {
  const json scenario = herd::app::read_json_file(kTable1);
  int trial = 0;
  for (auto _ : state) benchmark::DoNotOptimize(herd::app::run_trial(scenario, kTable1, kParams, trial++, false, false));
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
    BatchOptions opt;
    opt.scenario_file = kTable1;
    opt.trials = trials;
    opt.sweeps = {herd::app::parse_sweep("herd.noise.motion=3.732051"),
                  herd::app::parse_sweep("herd.noise.distribution=uniform01")};
    opt.jobs = jobs;
    opt.output = out;
    opt.progress = false;
    benchmark::DoNotOptimize(herd::app::run_batch(opt));
  }
  std::filesystem::remove(out);
  state.SetItemsProcessed(state.iterations() * trials);
}
BENCHMARK(BM_TableIBatch)->ArgName("jobs")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
