// The tracking guarantee under stress (docs/closed_loop.md): on generated tight worlds, whenever the planner
// returns an exact route the noise-free closed loop reaches the goal with no body touching an obstacle, the herd
// centre stays within the tracker's bound of its certified triangles, and an independent brute-force check of
// every sampled body against the raw cells agrees. HERD_STRESS_SEED=N runs case N alone; HERD_STRESS_FIRST=N and
// HERD_STRESS_COUNT=K run K cases from seed N instead of the set's own (worlds nobody tuned for). Measuring aids:
// HERD_STRESS_WARNED=1 checks the warned cases too (outside Assumption 1, the unicycle's small rings), marking them;
// HERD_STRESS_ROWS=1 prints one row per checked case ("stress-row": seed, vehicle 0 integrator / 1 double integrator / 2 unicycle, dimension, r, l, L [m], herd
// spread [m], sheep, herders' largest lag and its bound, deviation and its bound [m], warned, violated, status,
// simulated time [s], herders' acceleration limit a_max [m/s^2] (inf: none), tracking gain K_d [1/s], the speed map's
// v_max [m/s]).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "herd/control/controller.h"
#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "tests/apps/grid_oracle.h"
#include "tests/apps/stress_worlds.h"

namespace herd::test {
namespace {

struct Tally {
  int exact{0}, cases{0}, reduced{0}, failed{0}, unguaranteed{0};
};

// The property's violations in one case (empty: it holds or the plan was not exact).
std::vector<std::string> check_case(std::uint64_t seed, const std::vector<std::string>& real, Tally* tally) {
  stress::Case c = stress::make_case(seed, real);
  ++tally->cases;
  mission::RunOptions opt;
  opt.timing = false;
  const mission::Result r = mission::run_mission(c.scenario, c.world.get(), opt);
  if (const char* dump = std::getenv("HERD_STRESS_DUMP")) {  // the result JSON of the case, for herd render/view
    std::ofstream(std::string(dump) + "/stress-" + std::to_string(seed) + ".json") << mission::to_json(r).dump();
  }
  std::vector<std::string> bad;
  if (r.plan.status != mission::PlanStatus::kExact) return bad;  // the property is conditional on an exact route
  ++tally->exact;
  if (!r.simulation || !r.simulation->tracking) return {"no simulation with certified tracking"};
  const mission::SimulationReport& s = *r.simulation;
  auto expect = [&](bool ok, const std::string& what) {
    if (!ok) bad.push_back(what);
  };
  // Safety always; progress when the route keeps the bend allowance. Reduced: the route keeps less than the
  // single-corner cut 0.52 l (the run warned that the herd may stall at a tight bend).
  const double least = mission::scenario_footprint(c.scenario, c.grid.resolution, 0.0);
  const bool reduced = *r.plan.footprint_radius - least < 0.52 * c.scenario.model.controller.offset;
  // Below the certificate's own minimum the run keeps only part of the tracking allowance, and outside Assumption 1
  // (herd's tracking-gain warning: the herders cannot hold the formation) the herd is no unicycle: nothing to test.
  bool assumption1 = true;
  for (const auto& w : c.scenario.warnings)  // Assumption 1, and the unicycle's swing on a small ring
    assumption1 = assumption1 && w.find("tracking_gain") == std::string::npos && w.find("unicycle_offset") == std::string::npos;
  const bool warned_too = std::getenv("HERD_STRESS_WARNED") != nullptr;
  if (*r.plan.footprint_radius < least - 1e-9 || (!assumption1 && !warned_too)) {
    ++tally->unguaranteed;
    return bad;
  }
  tally->reduced += reduced;
  const std::string status = control::to_string(s.outcome.status);
  expect(status == "reached_goal" || (reduced && status == "stalled"), status + ": " + s.outcome.reason);
  expect(s.outcome.sheep_contacts == 0, "a herder touched a sheep");
  expect(s.tracking->max_lag <= s.tracking->lag_bound,
         "a herder lagged its slot by " + std::to_string(s.tracking->max_lag) + " m > " + std::to_string(s.tracking->lag_bound));
  expect(s.collisions.herd_collisions == 0 && s.collisions.herder_collisions == 0, "a body touched an obstacle");
  // The bounded-deviation claim: the herd centre never left its certified nominal path by more than the bound.
  expect(s.tracking->max_deviation <= s.tracking->bound,
         "deviation " + std::to_string(s.tracking->max_deviation) + " m > bound " + std::to_string(s.tracking->bound));
  // Independent check: every sampled body against the raw cells.
  const double rh = c.scenario.model.herders.body_radius, rs = c.scenario.model.herd.body_radius;
  const control::Trajectory& tr = s.outcome.trajectory;
  double worst = 1e9;
  for (std::size_t k = 0; k < tr.t.size(); ++k)
    worst = std::min({worst, bodies_clearance(c.grid, tr.herders[k], rh, 0.5), bodies_clearance(c.grid, tr.herd[k], rs, 0.5)});
  expect(worst >= 0.0, "a sampled body overlaps an occupied cell by " + std::to_string(-worst) + " m");
  if (std::getenv("HERD_STRESS_ROWS")) {
    const control::Model& m = c.scenario.model;
    std::printf("stress-row %llu %d %d %.6f %.6f %.6f %.6f %zu %.6f %.6f %.6f %.6f %d %d %s %.2f %.4g %.4g %.4g\n",
                static_cast<unsigned long long>(seed), static_cast<int>(m.herders.vehicle),
                m.controller.dimension, m.controller.radius, m.controller.offset, s.tracking->lookahead,
                s.outcome.max_spread, c.scenario.sheep.size(), s.tracking->max_lag, s.tracking->lag_bound,
                s.tracking->max_deviation, s.tracking->bound, assumption1 ? 0 : 1, bad.empty() ? 0 : 1, status.c_str(),
                s.outcome.time, m.herders.max_acceleration, m.herders.tracking_gain,
                control::Controller(m).speed_map().max_speed());
  }
  for (auto& b : bad) b = "HERD_STRESS_SEED=" + std::to_string(seed) + " " + c.describe() + ": " + b;
  return bad;
}

std::vector<std::string> real_maps() {
  const std::string d = std::string(HERD_DATA_DIR) + "/maps/";
  return {d + "depot.yaml", d + "smoothers_world.yaml", d + "room.yaml"};
}

// Runs `count` cases from seed `first`; every violation is printed with its seed. At most `allowed` of the exact
// cases may fail (0 in the normal suite; the heavy set's known failures are listed in docs/closed_loop.md).
void run_seeds(std::vector<std::uint64_t> seeds, double allowed);

void run_cases(std::uint64_t first, int count, double allowed) {
  std::vector<std::uint64_t> seeds;
  if (const char* one = std::getenv("HERD_STRESS_SEED")) {
    seeds.push_back(std::strtoull(one, nullptr, 10));
    allowed = 0.0;
  } else {
    if (const char* f = std::getenv("HERD_STRESS_FIRST")) first = std::strtoull(f, nullptr, 10);  // fresh worlds
    if (const char* n = std::getenv("HERD_STRESS_COUNT")) count = std::atoi(n);
    for (int i = 0; i < count; ++i) seeds.push_back(first + static_cast<std::uint64_t>(i));
  }
  run_seeds(std::move(seeds), allowed);
}

void run_seeds(std::vector<std::uint64_t> seeds, double allowed) {
  Tally t;
  for (std::uint64_t seed : seeds) {
    std::vector<std::string> bad;
    try {
      bad = check_case(seed, real_maps(), &t);
    } catch (const std::exception& e) {  // a generated case herd cannot even set up is a finding too
      bad = {"HERD_STRESS_SEED=" + std::to_string(seed) + ": exception: " + e.what()};
    }
    for (const auto& b : bad) std::printf("stress: %s\n", b.c_str());
    t.failed += !bad.empty();
  }
  std::printf("stress: %d cases, %d exact routes (%d with a reduced bend allowance, %d below the tracking "
              "allowance or outside Assumption 1), %d violate the property\n", t.cases, t.exact, t.reduced, t.unguaranteed, t.failed);
  EXPECT_LE(t.failed, static_cast<int>(allowed * t.exact)) << t.failed << " of " << t.exact << " exact cases failed";
  // The property must not hold vacuously: most generated worlds get an exact route.
  if (seeds.size() > 1) {
    EXPECT_GE(t.exact, (t.cases * 3) / 5) << t.exact << " of " << t.cases << " cases had an exact route";
  }
}

#ifdef HERD_STRESS_HEAVY
// A measuring tool, not a property (run with HERD_STRESS_NOISE_TABLE=1; HERD_STRESS_COUNT cases, default 60, from
// seed 1000): the contact rate of the generated worlds under herd motion noise K_n 1.5 and 3 m/s with 0, 0.2 and
// 0.4 m of extra planner margin (docs/closed_loop.md, Noise). Each world is sized to its own footprint.
TEST(StressNoise, ContactRateAgainstMargin) {
  if (!std::getenv("HERD_STRESS_NOISE_TABLE")) GTEST_SKIP() << "a measurement: HERD_STRESS_NOISE_TABLE=1";
  const int count = std::getenv("HERD_STRESS_COUNT") ? std::atoi(std::getenv("HERD_STRESS_COUNT")) : 60;
  for (double noise : {1.5, 3.0}) {
    for (double margin : {0.0, 0.2, 0.4}) {
      int exact = 0, contact = 0, reached = 0;
      for (int i = 0; i < count; ++i) {
        const stress::Case c = stress::make_case(1000 + static_cast<std::uint64_t>(i), real_maps(), {noise, margin});
        mission::RunOptions opt;
        opt.timing = false;
        const mission::Result r = mission::run_mission(c.scenario, c.world.get(), opt);
        if (r.plan.status != mission::PlanStatus::kExact || !r.simulation) continue;
        ++exact;
        const std::string st = control::to_string(r.simulation->outcome.status);
        contact += st == "collision" || r.simulation->outcome.sheep_contacts > 0;
        reached += st == "reached_goal";
      }
      std::printf("noise K_n %.1f m/s, extra margin %.1f m: %d exact routes, %d with a contact, %d reached the goal\n",
                  noise, margin, exact, contact, reached);
    }
  }
}

// Label heavy (tests/apps/CMakeLists.txt): 300 further worlds.
TEST(StressHeavy, ThreeHundredTightWorlds) { run_cases(1000, 300, 0.02); }
#else
TEST(Stress, TwentyTightWorldsReachTheGoalWithoutContact) { run_cases(1, 20, 0.0); }

// The three fresh cases whose herd of 2-3 sheep ratcheted below rho at every re-choice (deviation 0.209, 0.246 and
// 0.478 m against bounds of 0.19-0.21 m with a certificate that only asked "no closer"); the climb-back slope
// (TrackingBudget::climb) keeps them within their bounds.
TEST(Stress, SeveralSheepBelowRhoClimbBack) { run_seeds({5105, 9135, 9191}, 0.0); }

// A 3-D double integrator on a 0.43 m sphere (a_max 2.05 m/s^2, v_max 17 m/s) turning at a hairpin: turning the
// formation at the point-offset law's 0.36 rad/s slid the slots at 0.15 m/s and the herd ran off its saddle (a
// herder 1.7 m behind, a sheep into the tube); the turn-rate limit a / v_max (TrackingBudget::turn_rate) holds it.
TEST(Stress, SlowHerdersTurnASmallSphereAtTheSaddleRate) { run_seeds({11022}, 0.0); }
#endif

}  // namespace
}  // namespace herd::test
