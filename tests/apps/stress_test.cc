// The tracking guarantee under stress (docs/closed_loop.md): on generated tight worlds, whenever the planner
// returns an exact route the noise-free closed loop reaches the goal with no body touching an obstacle, the herd
// centre stays within the tracker's bound of its certified triangles, and an independent brute-force check of
// every sampled body against the raw cells agrees. HERD_STRESS_SEED=N runs case N alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "tests/apps/stress_worlds.h"

namespace herd::test {
namespace {

// Smallest distance from p to an occupied cell (or the grid's edge) within `reach` [m], by brute force.
double raw_clearance(const maps::Grid& g, const Eigen::Vector3d& p, double reach) {
  const Eigen::Vector3i c = g.cell_of(p);
  const int w = static_cast<int>(std::ceil(reach / g.resolution)) + 1, dim = g.dimension;
  double best = reach;
  for (int k = dim == 3 ? c.z() - w : 0; k <= (dim == 3 ? c.z() + w : 0); ++k)
    for (int j = c.y() - w; j <= c.y() + w; ++j)
      for (int i = c.x() - w; i <= c.x() + w; ++i) {
        if (g.inside(i, j, k) && g.at(i, j, k) != maps::Cell::kOccupied) continue;
        const Eigen::Vector3d lo = g.origin + Eigen::Vector3d(i, j, k) * g.resolution;
        double d2 = 0.0;
        for (int a = 0; a < dim; ++a) {
          const double e = std::max({lo[a] - p[a], 0.0, p[a] - (lo[a] + g.resolution)});
          d2 += e * e;
        }
        best = std::min(best, std::sqrt(d2));
      }
  return best;
}

struct Tally {
  int exact{0}, cases{0}, reduced{0};
};

void check_case(std::uint64_t seed, const std::vector<std::string>& real, Tally* tally) {
  stress::Case c = stress::make_case(seed, real);
  SCOPED_TRACE(c.describe());
  ++tally->cases;
  mission::RunOptions opt;
  opt.timing = false;
  const mission::Result r = mission::run_mission(c.scenario, c.world.get(), opt);
  if (const char* dump = std::getenv("HERD_STRESS_DUMP")) {  // the result JSON of the case, for herd render/view
    std::ofstream(std::string(dump) + "/stress-" + std::to_string(seed) + ".json") << mission::to_json(r).dump();
  }
  if (r.plan.status != mission::PlanStatus::kExact) return;  // the property is conditional on an exact route
  ++tally->exact;
  ASSERT_TRUE(r.simulation.has_value());
  const mission::SimulationReport& s = *r.simulation;
  // Safety always; progress when the route keeps the bend allowance (else the run warned that it may stall).
  // Reduced: the route keeps less than the single-corner cut 0.52 l of the bend allowance.
  const double least = mission::scenario_footprint(c.scenario, c.grid.resolution, 0.0);
  const bool reduced = *r.plan.footprint_radius - least < 0.52 * c.scenario.model.controller.offset;
  tally->reduced += reduced;
  const std::string status = control::to_string(s.outcome.status);
  if (reduced) {
    EXPECT_TRUE(status == "reached_goal" || status == "stalled") << "HERD_STRESS_SEED=" << seed << ": " << s.outcome.reason;
  } else {
    EXPECT_EQ(status, std::string("reached_goal")) << "HERD_STRESS_SEED=" << seed << ": " << s.outcome.reason;
  }
  EXPECT_EQ(s.outcome.sheep_contacts, 0u) << "HERD_STRESS_SEED=" << seed << ": a herder touched a sheep";
  EXPECT_LE(s.tracking ? s.tracking->max_lag : 0.0, s.tracking ? s.tracking->lag_bound : 0.0)
      << "HERD_STRESS_SEED=" << seed << ": a herder lagged its slot by more than the budget";
  EXPECT_EQ(s.collisions.herd_collisions, 0) << "HERD_STRESS_SEED=" << seed;
  EXPECT_EQ(s.collisions.herder_collisions, 0) << "HERD_STRESS_SEED=" << seed;
  ASSERT_TRUE(s.tracking.has_value());
  // The bounded-deviation claim: the herd centre never left its certified triangle by more than the bound.
  EXPECT_LE(s.tracking->max_deviation, s.tracking->bound) << "HERD_STRESS_SEED=" << seed;
  // Independent check: every sampled body against the raw cells.
  const double rh = c.scenario.model.herders.body_radius, rs = c.scenario.model.herd.body_radius;
  const control::Trajectory& tr = s.outcome.trajectory;
  double worst = 1e9;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    for (const auto& d : tr.herders[k]) worst = std::min(worst, raw_clearance(c.grid, d, rh + 0.5) - rh);
    for (const auto& x : tr.herd[k]) worst = std::min(worst, raw_clearance(c.grid, x, rs + 0.5) - rs);
  }
  EXPECT_GE(worst, 0.0) << "HERD_STRESS_SEED=" << seed << ": a sampled body overlaps an occupied cell";
}

std::vector<std::string> real_maps() {
  const std::string d = std::string(HERD_DATA_DIR) + "/maps/";
  return {d + "depot.yaml", d + "smoothers_world.yaml", d + "room.yaml"};
}

void run_cases(std::uint64_t first, int count) {
  Tally t;
  if (const char* one = std::getenv("HERD_STRESS_SEED")) {
    check_case(std::strtoull(one, nullptr, 10), real_maps(), &t);
    return;
  }
  for (int i = 0; i < count; ++i) check_case(first + static_cast<std::uint64_t>(i), real_maps(), &t);
  // The property must not hold vacuously: most generated worlds get an exact route.
  EXPECT_GE(t.exact, (t.cases * 3) / 5) << t.exact << " of " << t.cases << " cases had an exact route";
  std::printf("stress: %d cases, %d exact routes, %d with a reduced bend allowance\n", t.cases, t.exact, t.reduced);
}

#ifdef HERD_STRESS_HEAVY
// Label heavy (tests/apps/CMakeLists.txt): 300 further worlds.
TEST(StressHeavy, ThreeHundredTightWorldsReachTheGoalWithoutContact) { run_cases(1000, 300); }
#else
TEST(Stress, TwentyTightWorldsReachTheGoalWithoutContact) { run_cases(1, 20); }
#endif

}  // namespace
}  // namespace herd::test
