// Large herds (docs/large-herds.md): one closed-loop step of the potential herd with flocking, n = 100 ... 100,000
// sheep in 2-D and 3-D, on the exact pairwise path (the quadratic baseline) and the fast path (attraction through
// the mean, repulsion through the tree), on 1 and 2 threads. agent_steps/s = n x steps per wall-clock second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <thread>
#include <vector>

#include "herd/control/flocking.h"
#include "herd/control/parallel.h"

#include "herd/control/random.h"
#include "herd/control/simulation.h"

namespace herd::control {
namespace {

// Sheep uniform in a disc/ball at about the flocking's equilibrium density (radius 0.085 sqrt(n) m in 2-D,
// 0.13 cbrt(n) m in 3-D), 10 herders on a ring 3 m outside it.
void large_herd_step(benchmark::State& bs) {
  const auto n = static_cast<std::size_t>(bs.range(0));
  const int dim = static_cast<int>(bs.range(1));
  const bool exact = bs.range(2) == 1;
  Model m;
  m.controller.dimension = dim;
  m.herders.count = 10;
  m.sim.record_trajectory = false;
  m.sim.threads = static_cast<int>(bs.range(3));
  m.herd.flock_exact_below = exact ? 1000000000 : 0;
  const double radius = dim == 2 ? 0.085 * std::sqrt(static_cast<double>(n)) : 0.13 * std::cbrt(static_cast<double>(n));
  m.controller.radius = radius + 3.0;
  Rng rng(7);
  std::vector<Vec3> sheep, dogs;
  while (sheep.size() < n) {
    Vec3 p = Vec3::Zero();
    for (int a = 0; a < dim; ++a) p[a] = rng.uniform(-radius, radius);
    if (p.norm() <= radius) sheep.push_back(p);
  }
  for (int j = 0; j < 10; ++j)
    dogs.push_back((radius + 3.0) * Vec3(std::cos(0.6 * j), std::sin(0.6 * j), 0.0));
  Mission mission;
  mission.goal = Vec3(10.0 * radius, 0.0, 0.0);
  const Controller ctrl(m);
  State st = initial_state(m, ctrl, mission, sheep, dogs);
  Workspace ws;  // the steps' scratch and worker threads
  for (auto _ : bs) {
    step(m, ctrl, mission, &st, &ws);
    benchmark::DoNotOptimize(st.sheep.data());
  }
  bs.counters["agent_steps/s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(bs.iterations()), benchmark::Counter::kIsRate);
}

// Args: n, dimension, exact (1) or fast (0), threads.
void large_herd_args(benchmark::internal::Benchmark* b) {
  for (int dim : {2, 3})
    for (int threads : {1, 2}) {
      for (int n : {100, 1000, 10000}) b->Args({n, dim, 1, threads});
      for (int n : {100, 1000, 10000, 100000}) b->Args({n, dim, 0, threads});
    }
}
BENCHMARK(large_herd_step)->Apply(large_herd_args)->ArgNames({"n", "dim", "exact", "threads"})->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The repulsion tree alone (build and every sheep's walk, 1 thread) in each instruction set this CPU has, on the
// herd of large_herd_step: the same bits in each (tests/control/large_herd_test.cc), the speed of each against the
// others in one run. Args: n, dimension, flocking::Simd.
void far_field_simd(benchmark::State& bs) {
  const auto n = static_cast<std::size_t>(bs.range(0));
  const int dim = static_cast<int>(bs.range(1));
  const auto simd = static_cast<flocking::Simd>(bs.range(2));
  if (!flocking::simd_available(simd)) {
    bs.SkipWithError("instruction set not available on this CPU");
    return;
  }
  const double radius = dim == 2 ? 0.085 * std::sqrt(static_cast<double>(n)) : 0.13 * std::cbrt(static_cast<double>(n));
  Rng rng(7);
  std::vector<Vec3> sheep;
  while (sheep.size() < n) {
    Vec3 p = Vec3::Zero();
    for (int a = 0; a < dim; ++a) p[a] = rng.uniform(-radius, radius);
    if (p.norm() <= radius) sheep.push_back(p);
  }
  const HerdParams hp;
  flocking::RepulsionTree tree;
  tree.set_simd(simd);
  for (auto _ : bs) {
    tree.build(sheep, dim, hp.flock_tolerance, flocking::cutoff(hp), hp.min_distance);
    benchmark::DoNotOptimize(tree.repulsion(0));
  }
  bs.SetLabel(flocking::simd_name(tree.simd()));
}
void far_field_simd_args(benchmark::internal::Benchmark* b) {
  for (int dim : {2, 3})
    for (auto simd : {flocking::Simd::kPortable, flocking::Simd::kSse2, flocking::Simd::kAvx, flocking::Simd::kAvx512})
      b->Args({10000, dim, static_cast<int>(simd)});
}
BENCHMARK(far_field_simd)->Apply(far_field_simd_args)->ArgNames({"n", "dim", "simd"})->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The cost of handing out one step's work to 2 threads: the pool (parallel_for) against threads started for the
// call and joined (the method before the pool). Arg: 0 = pool, 1 = started per call.
void thread_handout(benchmark::State& bs) {
  std::vector<double> x(2, 0.0);
  auto work = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) x[i] += 1.0;
  };
  ThreadPool pool;
  for (auto _ : bs) {
    if (bs.range(0) == 0) {
      parallel_for(pool, x.size(), 2, work);
    } else {
      std::thread th([&] { work(1, 2); });
      work(0, 1);
      th.join();
    }
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(thread_handout)->Arg(0)->Arg(1)->ArgNames({"per_call"})->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace herd::control

BENCHMARK_MAIN();
