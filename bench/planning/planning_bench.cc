// Planner benchmarks on the real maps: time to the first exact solution per planner, route length and clearance
// after a fixed budget, the full plan() call, and validity checks per second.
// Run: build-plan/bench/planning/planning_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <ompl/base/PlannerTerminationCondition.h>

#include "herd/maps/world.h"
#include "planning/internal/ompl_problem.h"
#include "herd/planning/planner.h"

namespace {

using herd::maps::World;
using namespace herd::planning;
using V = Eigen::Vector3d;

struct Scene {
  const char* name;
  const char* file;
  herd::maps::UnknownPolicy unknown;
  V start, goal;
  double footprint;
};

// Across each map (the same pairs as tests/planning/map_routes_test.cc).
const Scene kScenes[] = {
    {"depot", "depot.yaml", herd::maps::UnknownPolicy::kObstacle, V(3, 3, 0), V(28, 13, 0), 1.0},
    {"warehouse", "warehouse.yaml", herd::maps::UnknownPolicy::kObstacle, V(-12.4, -20, 0), V(10.4, 14, 0), 1.0},
    {"geb079", "geb079.bt", herd::maps::UnknownPolicy::kFree, V(-4, 0, 1.2), V(25, 0, 1.2), 0.3},
};
// Refusals: footprints wider than the narrowest passage between start and goal (narrow_passage), on the office
// scan (3-D, 3.5 M voxels: a refusal must take at most a quarter of planner.time_limit, 0.5 s of the 2 s here)
// and on a 2-D map. Pairs found by sweeping random queries; the largest feasible footprints are 0.34 m (office a),
// 0.39 m (office b) and 0.63 m (smoothers).
const Scene kRefusals[] = {
    {"geb079_a", "geb079.bt", herd::maps::UnknownPolicy::kFree, V(1.59, -0.26, 1.44), V(16.78, -0.65, 1.93), 0.36},
    {"geb079_b", "geb079.bt", herd::maps::UnknownPolicy::kFree, V(14.46, 6.11, 0.40), V(30.45, 3.90, 2.02), 0.42},
    {"smoothers", "smoothers_world.yaml", herd::maps::UnknownPolicy::kObstacle, V(8.34, 1.34, 0), V(9.72, 10.42, 0),
     0.66},
};
const char* kPlanners[] = {"RRTConnect", "RRTstar", "InformedRRTstar", "BITstar", "PRMstar", "LazyPRMstar"};

const World& world(const Scene& s) {
  static std::map<std::string, std::unique_ptr<World>> cache;
  auto& w = cache[s.name];
  if (!w) {
    herd::maps::LoadOptions o;
    o.unknown = s.unknown;
    w = World::load(std::string(HERD_DATA_DIR) + "/maps/" + s.file, o);
    // Warm the lazily built exact geometry so that timings measure planning.
    w->collides_exact(s.start, s.footprint);
  }
  return *w;
}

std::shared_ptr<herd::planning::internal::Clearance> clearance(const World& w, const Scene& s) {
  auto c = std::make_shared<herd::planning::internal::Clearance>();
  c->world = &w;
  c->dimension = w.dimension();
  c->radius = s.footprint + w.resolution() / 4.0;
  c->step = w.resolution() / 2.0;
  c->lipschitz = std::sqrt(static_cast<double>(w.dimension()));
  return c;
}

// Time from solve() to the first exact solution (OMPL alone, as plan() configures it).
void BM_FirstSolution(benchmark::State& st, const Scene* s, std::string planner) {
  const World& w = world(*s);
  std::uint64_t seed = 1;
  double length = 0.0;
  int solved = 0;
  for (auto _ : st) {
    st.PauseTiming();
    herd::planning::internal::seed_ompl(seed++);
    auto c = clearance(w, *s);
    auto ss = herd::planning::internal::make_setup(
        c, herd::planning::internal::weighs_clearance(planner) ? 0.1 : 0.0, s->start, s->goal);
    auto p = herd::planning::internal::make_planner(planner, ss->getSpaceInformation());
    ss->setPlanner(p);
    ss->setup();
    // Optimizing planners publish their first solution only through the "best cost" progress property.
    const auto props = p->getPlannerProgressProperties();
    std::function<std::string()> best_cost;
    for (const auto& [key, fn] : props) {
      if (key.rfind("best cost", 0) == 0) best_cost = fn;
    }
    auto pdef = ss->getProblemDefinition();
    auto first = ompl::base::PlannerTerminationCondition([pdef, best_cost] {
      if (pdef->hasExactSolution()) return true;
      if (!best_cost) return false;
      const double c = std::strtod(best_cost().c_str(), nullptr);
      return std::isfinite(c) && c > 0.0;
    });
    auto ptc = ompl::base::plannerOrTerminationCondition(ompl::base::timedPlannerTerminationCondition(10.0), first);
    st.ResumeTiming();
    ss->solve(ptc);
    st.PauseTiming();
    if (ss->haveSolutionPath()) {
      ++solved;
      length += ss->getSolutionPath().length();
    }
    st.ResumeTiming();
  }
  st.counters["solved"] = benchmark::Counter(solved, benchmark::Counter::kAvgIterations);
  st.counters["length_m"] = solved ? length / solved : 0.0;
}

// The whole facade: plan() with a fixed budget; length and clearance of the emitted route.
// planner "shortest": the default pipeline (no OMPL solve); any other name: that OMPL planner alone.
void BM_Plan(benchmark::State& st, const Scene* s, std::string planner, double budget) {
  const World& w = world(*s);
  PlanRequest req;
  req.start = s->start;
  req.goal = s->goal;
  req.footprint_radius = s->footprint;
  req.params.shortest = planner == "shortest";
  if (!req.params.shortest) req.params.algorithm = planner;
  req.params.time_limit = budget;
  double length = 0.0, min_clearance = 0.0, solve = 0.0;
  int exact = 0;
  for (auto _ : st) {
    req.params.seed++;
    const PlanResult r = plan(w, req);
    if (r.status == PlanStatus::kExact) {
      ++exact;
      length += r.length;
      min_clearance += r.min_clearance;
    }
    solve += r.solve_time;
  }
  st.counters["exact"] = benchmark::Counter(exact, benchmark::Counter::kAvgIterations);
  st.counters["length_m"] = exact ? length / exact : 0.0;
  st.counters["min_clear_m"] = exact ? min_clearance / exact : 0.0;
  st.counters["solve_s"] = benchmark::Counter(solve, benchmark::Counter::kAvgIterations);
}

// A refusal: the whole plan() call (after the map is loaded), the reason and the OMPL solves it ran.
void BM_Refusal(benchmark::State& st, const Scene* s) {
  const World& w = world(*s);
  PlanRequest req;
  req.start = s->start;
  req.goal = s->goal;
  req.footprint_radius = s->footprint;
  req.params.time_limit = 2.0;
  int refused = 0;
  double solves = 0.0, fits = 0.0;
  for (auto _ : st) {
    const PlanResult r = plan(w, req);
    refused += r.reason == "narrow_passage";
    solves += r.ompl_solves;
    fits = r.max_feasible_footprint.value_or(-1.0);
  }
  st.counters["narrow_passage"] = benchmark::Counter(refused, benchmark::Counter::kAvgIterations);
  st.counters["ompl_solves"] = benchmark::Counter(solves, benchmark::Counter::kAvgIterations);
  st.counters["max_feasible_m"] = fits;
}

// N plans (kScenes in turn: the near-shortest route, and with `sampling` RRTConnect with an iteration cap) shared
// by `threads` threads: wall clock of all N. `whole_call` holds one lock around each plan() call, as plan() itself
// did before its lock shrank to OMPL's seeding and the sampling solve (the "before" of docs/planning.md).
void BM_PlansInThreads(benchmark::State& st, int threads, bool sampling, bool whole_call) {
  constexpr int kPlans = 12;
  for (const Scene& s : kScenes) (void)world(s);  // loaded once, before the clock
  std::mutex call;
  for (auto _ : st) {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (int i = t; i < kPlans; i += threads) {
          const Scene& s = kScenes[i % 3];
          PlanRequest req;
          req.start = s.start;
          req.goal = s.goal;
          req.footprint_radius = s.footprint;
          req.params.shortest = !sampling;
          req.params.iterations = 3000;
          req.params.time_limit = 10.0;
          std::unique_lock<std::mutex> lock(call, std::defer_lock);
          if (whole_call) lock.lock();
          benchmark::DoNotOptimize(plan(world(s), req).length);
        }
      });
    }
    for (auto& th : pool) th.join();
  }
  st.counters["plans"] = kPlans;
}

// State validity checks (fast clearance against the footprint) per second.
void BM_ValidityChecks(benchmark::State& st, const Scene* s) {
  const World& w = world(*s);
  auto c = clearance(w, *s);
  auto ss = herd::planning::internal::make_setup(c, 0.0, s->start, s->goal);
  const auto& si = ss->getSpaceInformation();
  auto sampler = si->allocStateSampler();
  std::vector<ompl::base::State*> states(4096);
  for (auto*& x : states) {
    x = si->allocState();
    sampler->sampleUniform(x);
  }
  std::size_t i = 0, valid = 0;
  for (auto _ : st) {
    valid += si->isValid(states[i++ & 4095]);
  }
  benchmark::DoNotOptimize(valid);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()));
  for (auto* x : states) si->freeState(x);
}

int register_all() {
  for (const bool sampling : {false, true})
    for (const bool whole_call : {true, false})
      for (int threads : {1, 2}) {
        const std::string name = std::string("PlansInThreads/") + (sampling ? "RRTConnect" : "shortest") +
                                 (whole_call ? "/whole_call_lock/" : "/ompl_lock/") + std::to_string(threads);
        benchmark::RegisterBenchmark(name.c_str(), BM_PlansInThreads, threads, sampling, whole_call)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->Iterations(3);
      }
  for (const Scene& s : kRefusals) {
    benchmark::RegisterBenchmark((std::string("PlanRefusal/") + s.name).c_str(), BM_Refusal, &s)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(5);
  }
  for (const Scene& s : kScenes) {
    benchmark::RegisterBenchmark((std::string("ValidityChecks/") + s.name).c_str(), BM_ValidityChecks, &s);
    benchmark::RegisterBenchmark((std::string("PlanShortest/") + s.name).c_str(), BM_Plan, &s,
                                 std::string("shortest"), 2.0)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(20);
    benchmark::RegisterBenchmark((std::string("PlanRRTConnect/") + s.name).c_str(), BM_Plan, &s,
                                 std::string("RRTConnect"), 2.0)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(20);
    for (const char* p : kPlanners) {
      benchmark::RegisterBenchmark((std::string("FirstSolution/") + s.name + "/" + p).c_str(), BM_FirstSolution, &s,
                                   std::string(p))
          ->Unit(benchmark::kMillisecond)
          ->Iterations(10);
      benchmark::RegisterBenchmark((std::string("Budget1s/") + s.name + "/" + p).c_str(), BM_Plan, &s,
                                   std::string(p), 1.0)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(3);
    }
  }
  return 0;
}
const int registered = register_all();

}  // namespace

BENCHMARK_MAIN();
