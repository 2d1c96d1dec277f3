// Bottleneck consistency on generated passages of known exact width: a door in a wall and a corridor between two
// walls (2-D), a rectangular hole in a wall (3-D), as raster maps (the maps library's rasteriser and grid world)
// and as exact primitive worlds. Footprints are swept finely across the true half-width W; for every request:
//   - a returned route keeps the footprint clear by an independent clearance (tests/planning/analytic_world.h
//     over the raster's occupied blocks, not the planner's field or FCL) and its footprint is <= W;
//   - max_feasible_footprint (analyze_on_success) is >= the footprint of every route returned, and within one
//     cell of W;
//   - a refusal is narrow_passage with max_feasible_footprint below the footprint, and only above W - one cell
//     (no false "no route": a route with clearance W exists, so W - one cell must succeed);
//   - no OMPL solve runs: the grid search answers every one of these requests (ompl_solves == 0);
//   - successes and refusals do not interleave along the sweep (one boundary; within one cell on exact worlds,
//     whose analysis grid follows the footprint).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"
#include "herd/maps/primitives.h"
#include "herd/planning/planner.h"
#include "tests/planning/analytic_world.h"

namespace herd::planning {
namespace {

using testing::AnalyticWorld;
using V = Eigen::Vector3d;

// A generated passage: the scene, the start and goal on either side, and the oracle.
struct Passage {
  std::string name;
  maps::Scene scene;
  V start, goal;
};

// Uniform in [lo, hi) from a fixed-seed engine (identical on every platform).
struct Random {
  explicit Random(std::uint64_t seed) : engine(seed) {}
  double operator()(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  std::mt19937_64 engine;
};

maps::Scene empty(int dim, const V& size, double h) {
  maps::Scene s;
  s.dimension = dim;
  s.resolution = h;
  s.bounds.min = V::Zero();
  s.bounds.max = size;
  if (dim == 2) s.bounds.max.z() = 0.0;
  return s;
}

// 2-D: a wall across x (thickness t) with one door of width d, at random sub-cell offsets.
Passage door2d(std::uint64_t seed, double h) {
  Random u(seed);
  Passage p;
  p.name = "door2d/" + std::to_string(seed);
  p.scene = empty(2, V(8, 6, 0), h);
  const double d = u(0.7, 1.3), y0 = u(1.8, 6.0 - 1.8 - d), x0 = u(3.5, 4.0), t = u(3.0 * h, 0.5);
  p.scene.boxes.push_back({V(x0, -1, 0), V(x0 + t, y0, 0)});
  p.scene.boxes.push_back({V(x0, y0 + d, 0), V(x0 + t, 7, 0)});
  p.start = V(1.5, u(2.0, 4.0), 0);
  p.goal = V(6.5, u(2.0, 4.0), 0);
  return p;
}

// 2-D: a corridor 2.5 m long between two walls, width d, joining two rooms.
Passage corridor2d(std::uint64_t seed, double h) {
  Random u(seed);
  Passage p;
  p.name = "corridor2d/" + std::to_string(seed);
  p.scene = empty(2, V(9, 6, 0), h);
  const double d = u(0.7, 1.3), y0 = u(2.0, 6.0 - 2.0 - d), x0 = u(3.0, 3.5);
  p.scene.boxes.push_back({V(x0, -1, 0), V(x0 + 2.5, y0, 0)});
  p.scene.boxes.push_back({V(x0, y0 + d, 0), V(x0 + 2.5, 7, 0)});
  p.start = V(1.5, u(2.0, 4.0), 0);
  p.goal = V(7.5, u(2.0, 4.0), 0);
  return p;
}

// 3-D: a wall across x with a rectangular hole dy x dz.
Passage hole3d(std::uint64_t seed, double h) {
  Random u(seed);
  Passage p;
  p.name = "hole3d/" + std::to_string(seed);
  p.scene = empty(3, V(6, 4, 4), h);
  const double dy = u(0.8, 1.4), dz = u(0.8, 1.4);
  const double y0 = u(1.2, 4.0 - 1.2 - dy), z0 = u(1.2, 4.0 - 1.2 - dz), x0 = u(2.6, 3.0), t = u(3.0 * h, 0.5);
  const double x1 = x0 + t;
  p.scene.boxes.push_back({V(x0, -1, -1), V(x1, y0, 5)});
  p.scene.boxes.push_back({V(x0, y0 + dy, -1), V(x1, 5, 5)});
  p.scene.boxes.push_back({V(x0, y0, -1), V(x1, y0 + dy, z0)});
  p.scene.boxes.push_back({V(x0, y0, z0 + dz), V(x1, y0 + dy, 5)});
  p.start = V(1.2, u(1.6, 2.4), u(1.6, 2.4));
  p.goal = V(4.8, u(1.6, 2.4), u(1.6, 2.4));
  return p;
}

// The exact geometry a world stands for, built independently of the planner and of the maps library's fields: for a
// raster, its occupied cells merged into boxes along the cell edges (every solid of these scenes is a box, so the
// occupied cells of one solid form one block); for an exact world, the solids themselves.
AnalyticWorld oracle(const maps::Scene& s, double h) {
  AnalyticWorld w(s.dimension, s.bounds.min, s.bounds.max);
  for (const maps::Box& b : s.boxes) {
    if (h <= 0.0) {
      w.box(b.min, b.max);
      continue;
    }
    V lo = b.min, hi = b.max;
    for (int a = 0; a < s.dimension; ++a) {
      // Cells whose centre lies strictly inside the box are occupied (maps::rasterize).
      const double first = std::floor(b.min[a] / h - 0.5) + 1.0, last = std::ceil(b.max[a] / h - 0.5) - 1.0;
      lo[a] = first * h;
      hi[a] = (last + 1.0) * h;
    }
    w.box(lo, hi);
  }
  return w;
}

// The true half-width: the largest clearance on the wall's middle plane (a cut every route crosses), by the oracle,
// on a lattice of half cells (the widest point of an axis-aligned raster gap lies on it) or fine steps.
double true_half_width(const AnalyticWorld& w, const maps::Scene& s, double h) {
  const maps::Box& b = s.boxes.front();
  const double x = 0.5 * (b.min.x() + b.max.x());
  const double step = h > 0.0 ? h / 2.0 : 0.0005;
  double best = 0.0;
  const int dim = s.dimension;
  for (double y = 0.0; y <= s.bounds.max.y(); y += step)
    for (double z = 0.0; z <= (dim == 3 ? s.bounds.max.z() : 0.0); z += step)
      best = std::max(best, w.clearance(V(x, y, dim == 3 ? z : 0.0)));
  return best;
}

struct SweepStats {
  int cases{0}, routes{0}, refusals{0};
  double worst_refusal_below{0.0};  // largest W - f of a refusal [cells]
  double worst_report_error{0.0};   // largest |max_feasible - W| of a refusal [cells]
};

// Sweeps footprints from W - 2 cells to W + 1 cell in eighths of a cell and checks every answer.
void sweep(const Passage& p, bool raster, SweepStats& stats) {
  SCOPED_TRACE(p.name + (raster ? " (raster)" : " (exact)"));
  std::unique_ptr<maps::World> world =
      raster ? maps::make_grid_world(maps::rasterize(p.scene, p.scene.resolution)) : maps::make_scene_world(p.scene);
  const double h = raster ? p.scene.resolution : 0.0;
  const AnalyticWorld truth = oracle(p.scene, h);
  const double W = true_half_width(truth, p.scene, h);
  ASSERT_GT(W, 0.3);
  ASSERT_GT(truth.clearance(p.start), W + 0.2);
  ASSERT_GT(truth.clearance(p.goal), W + 0.2);
  // One cell: the map's resolution, or the analysis grid's cell on exact worlds (footprint / 40).
  auto cell = [&](double f) { return raster ? h : f / 40.0; };
  const int steps = 24;
  double last_ok = -1.0, first_refusal = 1e9;
  for (int k = 0; k <= steps; ++k) {
    const double f = W - 2.0 * cell(W) + 3.0 * cell(W) * k / steps;
    PlanRequest req;
    req.start = p.start;
    req.goal = p.goal;
    req.footprint_radius = f;
    req.params.time_limit = 2.0;
    req.params.analyze_on_success = true;
    const PlanResult r = plan(*world, req);
    SCOPED_TRACE("footprint " + std::to_string(f) + ", W " + std::to_string(W) + ": " + r.reason + " " + r.message);
    ++stats.cases;
    EXPECT_EQ(r.ompl_solves, 0u) << r.algorithm;
    ASSERT_TRUE(r.max_feasible_footprint);
    const double reported = *r.max_feasible_footprint;
    EXPECT_LE(reported, W + 1e-6) << "more than the true width";
    EXPECT_GE(reported, W - cell(W)) << "more than one cell below the true width";
    if (r.status == PlanStatus::kExact) {
      ++stats.routes;
      last_ok = f;
      EXPECT_GE(reported, f) << "max_feasible_footprint below the footprint of the route returned";
      EXPECT_LE(f, W + 1e-9) << "a route for a footprint wider than the passage";
      EXPECT_GE(testing::resampled_min_clearance(truth, r.waypoints, 0.01), f - 1e-6) << "route touches an obstacle";
    } else {
      ++stats.refusals;
      first_refusal = std::min(first_refusal, f);
      EXPECT_EQ(r.reason, "narrow_passage");
      EXPECT_LT(reported, f) << "refused although the reported largest footprint fits";
      EXPECT_GT(f, W - cell(f)) << "false no route: a route with clearance W exists";
      EXPECT_EQ(r.solve_time, 0.0);
      stats.worst_refusal_below = std::max(stats.worst_refusal_below, (W - f) / cell(f));
      stats.worst_report_error = std::max(stats.worst_report_error, std::abs(W - reported) / cell(f));
    }
  }
  // On a raster the analysis grid is the map's: one boundary. On exact worlds its cell follows the footprint
  // (footprint / 40), so the lattice shifts with it and the boundary may jitter, within one cell.
  if (raster) {
    EXPECT_LT(last_ok, first_refusal) << "a route above a refusal: more than one boundary";
  } else {
    EXPECT_LT(last_ok, first_refusal + cell(W)) << "a route more than one cell above a refusal";
  }
  EXPECT_GT(last_ok, 0.0) << "no footprint of the sweep had a route";
  EXPECT_LT(first_refusal, 1e9) << "no footprint of the sweep was refused";
}

void report(const char* what, const SweepStats& s) {
  std::printf("    %s: %d requests, %d routes, %d refusals; refusals at most %.2f cells below W, report within %.2f cells\n",
              what, s.cases, s.routes, s.refusals, s.worst_refusal_below, s.worst_report_error);
}

TEST(BottleneckConsistency, DoorInAWall2d) {
  SweepStats raster, fine, exact;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) sweep(door2d(seed, 0.05), true, raster);
  // 0.02 m cells: the footprint spans about 25 cells, so the search runs coarse to fine (an optimistic search on
  // cells 3 times larger first), and a refusal can come from the coarse search alone.
  for (std::uint64_t seed = 6; seed <= 7; ++seed) sweep(door2d(seed, 0.02), true, fine);
  sweep(door2d(2, 0.05), false, exact);  // an exact world
  report("raster", raster);
  report("raster 0.02 m", fine);
  report("exact", exact);
}

TEST(BottleneckConsistency, CorridorBetweenTwoWalls2d) {
  SweepStats raster;
  for (std::uint64_t seed = 11; seed <= 14; ++seed) sweep(corridor2d(seed, 0.05), true, raster);
  report("raster", raster);
}

TEST(BottleneckConsistency, HoleInAWall3d) {
  SweepStats raster;
  for (std::uint64_t seed = 21; seed <= 23; ++seed) sweep(hole3d(seed, 0.1), true, raster);
  report("raster", raster);
}

// The oracle agrees with the maps library's exact geometry at the passage (the two are built independently).
TEST(BottleneckConsistency, OracleMatchesTheRastersExactGeometry) {
  for (const Passage& p : {door2d(1, 0.05), corridor2d(11, 0.05), hole3d(21, 0.1)}) {
    SCOPED_TRACE(p.name);
    const double h = p.scene.resolution;
    const auto world = maps::make_grid_world(maps::rasterize(p.scene, h));
    const AnalyticWorld truth = oracle(p.scene, h);
    Random u(7);
    const maps::Box& b = p.scene.boxes.front();
    for (int i = 0; i < 40; ++i) {
      const double dim3 = p.scene.dimension == 3 ? u(0.5, 3.5) : 0.0;
      const V q(u(b.min.x() - 0.5, b.max.x() + 0.5), u(0.5, p.scene.bounds.max.y() - 0.5), dim3);
      const double want = truth.clearance(q);
      if (want <= 0.0) continue;
      EXPECT_NEAR(world->clearance_exact(q), want, 1e-6) << q.transpose();
    }
  }
}

}  // namespace
}  // namespace herd::planning
