// Cost of the closed loop: per step, and one whole 800 s 3-D trial (the Table I set-up).
#include <benchmark/benchmark.h>

#include <cmath>

#include "herd/control/herd_model.h"
#include "herd/control/neighbours.h"
#include "herd/control/random.h"
#include "herd/control/simulation.h"

namespace herd::control {
namespace {

struct Setup {
  Model model;
  Mission mission;
  std::vector<Vec3> sheep, dogs;
};

Setup make(int dim, int m, int n, double r) {
  Setup s;
  s.model.controller.dimension = dim;
  s.model.controller.radius = r;
  s.model.herders.count = m;
  s.model.sim.record_trajectory = false;
  Rng rng(11);
  auto draw = [&] {
    Vec3 p = Vec3::Zero();
    for (int k = 0; k < dim; ++k) p[k] = rng.uniform(-10, 10);
    return p;
  };
  for (int i = 0; i < n; ++i) s.sheep.push_back(draw());
  for (int j = 0; j < m; ++j) s.dogs.push_back(draw());
  return s;
}

void step_bench(benchmark::State& bs, int dim, int m, int n, double r) {
  const Setup s = make(dim, m, n, r);
  const Controller ctrl(s.model);
  State st = initial_state(s.model, ctrl, s.mission, s.sheep, s.dogs);
  Workspace ws;  // the steps' scratch
  for (auto _ : bs) {
    step(s.model, ctrl, s.mission, &st, &ws);
    benchmark::DoNotOptimize(st.sheep.data());
  }
  bs.SetItemsProcessed(bs.iterations());
}

void BM_Step2D_m4_n1(benchmark::State& bs) { step_bench(bs, 2, 4, 1, 1.0); }
void BM_Step3D_m7_n1(benchmark::State& bs) { step_bench(bs, 3, 7, 1, 1.0); }
void BM_Step2D_m10_n100_flocking(benchmark::State& bs) { step_bench(bs, 2, 10, 100, 6.0); }
BENCHMARK(BM_Step2D_m4_n1);
BENCHMARK(BM_Step3D_m7_n1);
BENCHMARK(BM_Step2D_m10_n100_flocking);

// Stroembom agents and shepherd: the cost of a step that is a tick (every agent decides: O(N^2) neighbour search)
// and of one between ticks (positions move along held headings). The potential herd of the same N is the baseline.
void strombom_bench(benchmark::State& bs, bool tick) {
  const int n = static_cast<int>(bs.range(0));
  Setup s = make(2, 1, n, 1.0);
  s.model.herd.model = HerdModelKind::kStrombom;
  s.model.controller.strategy = StrategyKind::kStrombom;
  s.model.sim.dt = 0.05;
  for (auto& p : s.sheep) p *= 0.2 * std::sqrt(static_cast<double>(n));  // the same density for every N
  const Controller ctrl(s.model);
  State st = initial_state(s.model, ctrl, s.mission, s.sheep, s.dogs);
  Workspace ws;  // the steps' scratch
  for (auto _ : bs) {
    if (tick) st.herd_tick_at = st.t;  // force the decision step
    else st.herd_tick_at = st.t + 1e9;
    step(s.model, ctrl, s.mission, &st, &ws);
    benchmark::DoNotOptimize(st.sheep.data());
  }
  bs.SetItemsProcessed(bs.iterations() * n);
}
void BM_StrombomTickStep(benchmark::State& bs) { strombom_bench(bs, true); }
void BM_StrombomPlainStep(benchmark::State& bs) { strombom_bench(bs, false); }
void BM_PotentialFlockingStep(benchmark::State& bs) {
  step_bench(bs, 2, 1 + 1, static_cast<int>(bs.range(0)), 6.0);
  bs.SetItemsProcessed(bs.iterations() * bs.range(0));
}
BENCHMARK(BM_StrombomTickStep)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// The tick's neighbour search alone, every agent's R_a (r_a = 2 m) and local centre (of all the others, the
// default, when range(2) = 0, else of the range(2) nearest): pair by pair (the method before the k-d tree,
// range(1) = 0) against the k-d tree (range(1) = 1), same herd, same run.
void BM_StrombomNeighbourSearch(benchmark::State& bs) {
  const int n = static_cast<int>(bs.range(0));
  Setup s = make(2, 1, n, 1.0);
  for (auto& p : s.sheep) p *= 0.2 * std::sqrt(static_cast<double>(n));
  Vec3 total = Vec3::Zero();
  for (const Vec3& a : s.sheep) total += a;
  const int k = bs.range(2) == 0 ? n : static_cast<int>(bs.range(2));  // neighbours of the local centre
  NeighbourIndex index;
  NeighbourScratch scratch;
  for (auto _ : bs) {
    Vec3 acc = Vec3::Zero();
    if (bs.range(1) == 1) index.build(s.sheep, 2);
    for (std::size_t i = 0; i < s.sheep.size(); ++i) {
      if (bs.range(1) == 0) {
        acc += strombom::agent_repulsion(s.sheep, i, 2.0) + strombom::local_centre(s.sheep, i, k);
      } else {
        acc += strombom::agent_repulsion(s.sheep, index, i, 2.0, &scratch) +
               strombom::local_centre(s.sheep, index, total, i, k, &scratch);
      }
    }
    benchmark::DoNotOptimize(acc);
  }
  bs.SetItemsProcessed(bs.iterations() * n);
}
BENCHMARK(BM_StrombomNeighbourSearch)->Args({1000, 0, 0})->Args({1000, 1, 0})->Args({1000, 0, 20})
    ->Args({1000, 1, 20})->ArgNames({"n", "kdtree", "neighbours"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StrombomPlainStep)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PotentialFlockingStep)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// One Table I trial: 3-D, m = 7, n = 1, 800 s at dt = 0.01 (80 000 steps), motion noise on, full duration.
void BM_Trial3D_800s(benchmark::State& bs) {
  Setup s = make(3, 7, 1, 1.0);
  s.model.sim.duration = 800.0;
  s.model.sim.stop_at_goal = false;
  s.model.herd.motion_noise.magnitude = 0.5 * 3.732;
  const Controller ctrl(s.model);
  for (auto _ : bs) {
    const Outcome out = simulate(s.model, ctrl, s.mission, initial_state(s.model, ctrl, s.mission, s.sheep, s.dogs));
    benchmark::DoNotOptimize(out.final_offset_distance);
  }
  bs.SetItemsProcessed(bs.iterations() * 80000);
}
BENCHMARK(BM_Trial3D_800s)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace herd::control

BENCHMARK_MAIN();
