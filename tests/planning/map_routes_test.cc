// Planning on the real maps in data/maps. Every route is checked independently of the distance field
// the planner uses: resampled every resolution / 4 and tested with FCL (World::collides_exact).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "herd/maps/world.h"
#include "herd/planning/planner.h"

namespace herd::planning {
namespace {

using V = Eigen::Vector3d;

const maps::World& world(const std::string& rel, maps::UnknownPolicy unknown = maps::UnknownPolicy::kObstacle) {
  static std::map<std::string, std::unique_ptr<maps::World>> cache;
  const std::string key = rel + (unknown == maps::UnknownPolicy::kFree ? "#free" : "");
  auto& w = cache[key];
  if (!w) {
    maps::LoadOptions options;
    options.unknown = unknown;
    w = maps::World::load(std::string(HERD_DATA_DIR) + "/maps/" + rel, options);
  }
  return *w;
}

PlanRequest request(const V& s, const V& g, double f, double time_limit = 2.0) {
  PlanRequest r;
  r.start = s;
  r.goal = g;
  r.footprint_radius = f;
  r.params.time_limit = time_limit;
  return r;
}

// Independent check: the footprint disc/ball is free (FCL) at every point of the polyline, every resolution / 4.
void expect_clear_route(const maps::World& w, const PlanRequest& req, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.reason << ": " << r.message;
  ASSERT_GE(r.waypoints.size(), 2u);
  EXPECT_LT((r.waypoints.front() - req.start).norm(), 1e-9);
  EXPECT_LT((r.waypoints.back() - req.goal).norm(), 1e-9);
  const double step = w.resolution() / 4.0;
  std::size_t touching = 0, samples = 0;
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const V a = r.waypoints[i - 1], b = r.waypoints[i];
    EXPECT_LE((b - a).norm(), req.params.waypoint_spacing + 1e-9);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 0; k <= n; ++k) {
      ++samples;
      if (w.collides_exact(a + (b - a) * (double(k) / n), req.footprint_radius)) ++touching;
    }
  }
  EXPECT_EQ(touching, 0u) << "of " << samples << " samples";
  EXPECT_GE(r.min_clearance, req.footprint_radius);
}

struct Case {
  const char* map;
  maps::UnknownPolicy unknown;
  V start, goal;
  double footprint;
};

// Start/goal pairs across each map, chosen by inspecting clearance printouts of the maps (fixed, not random).
// geb079 is a sparse scan: with unknown voxels as obstacles the corridor is closed (max footprint ~0.02 m), so
// it is planned with unknown = free, as a user of that scan would.
const Case kCases[] = {
    {"depot.yaml", maps::UnknownPolicy::kObstacle, V(3, 3, 0), V(28, 13, 0), 1.0},
    {"depot.yaml", maps::UnknownPolicy::kObstacle, V(2.5, 12.5, 0), V(26.5, 9.0, 0), 1.0},
    {"warehouse.yaml", maps::UnknownPolicy::kObstacle, V(-12.4, -20, 0), V(10.4, 14, 0), 1.0},
    {"warehouse.yaml", maps::UnknownPolicy::kObstacle, V(-5.8, -10.5, 0), V(2.0, 22.0, 0), 1.0},
    {"smoothers_world.yaml", maps::UnknownPolicy::kObstacle, V(8, 1.5, 0), V(13.8, 13.6, 0), 0.5},
    {"smoothers_world.yaml", maps::UnknownPolicy::kObstacle, V(1.0, 14.0, 0), V(13.5, 1.5, 0), 0.3},
    {"geb079.bt", maps::UnknownPolicy::kFree, V(-4, 0, 1.2), V(25, 0, 1.2), 0.3},
    {"geb079.bt", maps::UnknownPolicy::kFree, V(0, -0.2, 1.0), V(20, 0, 1.5), 0.3},
};

class MapRoutes : public ::testing::TestWithParam<Case> {};

TEST_P(MapRoutes, RouteKeepsTheFootprintClear) {
  const Case& c = GetParam();
  const maps::World& w = world(c.map, c.unknown);
  const PlanRequest req = request(c.start, c.goal, c.footprint);
  const PlanResult r = plan(w, req);
  expect_clear_route(w, req, r);
}

INSTANTIATE_TEST_SUITE_P(Real, MapRoutes, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string name = info.param.map;
                           name = name.substr(0, name.find('.'));  // "depot.yaml" -> "depot"
                           return name + "_" + std::to_string(info.index);
                         });

TEST(MapFailures, StartInsideAShelf) {
  const maps::World& w = world("warehouse.yaml");
  const PlanResult r = plan(w, request(V(0, 18, 0), V(10.4, 14, 0), 1.0));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "start_blocked") << r.message;
  EXPECT_LT(r.start_clearance, 0.0);
}

TEST(MapFailures, GoalInsideAShelf) {
  const maps::World& w = world("warehouse.yaml");
  const PlanResult r = plan(w, request(V(-12.4, -20, 0), V(0, 9.3, 0), 1.0));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "goal_blocked") << r.message;
}

TEST(MapFailures, GoalOutsideTheMap) {
  const maps::World& w = world("depot.yaml");
  const PlanResult r = plan(w, request(V(3, 3, 0), V(40, 3, 0), 1.0));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "goal_outside_map");
}

// The warehouse's two halves are joined only by passages about 2.4 m wide.
TEST(MapFailures, FootprintWiderThanThePassagesAndTheLargestFeasibleOne) {
  const maps::World& w = world("warehouse.yaml");
  const V s(-12.4, -20, 0), g(10.4, 14, 0);
  const PlanResult r = plan(w, request(s, g, 1.3, 0.5));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "narrow_passage") << r.message;
  ASSERT_TRUE(r.max_feasible_footprint);
  const double feasible = *r.max_feasible_footprint;
  EXPECT_GT(feasible, 0.5);
  EXPECT_LT(feasible, 1.3);

  const PlanRequest ok = request(s, g, feasible, 1.0);
  expect_clear_route(w, ok, plan(w, ok));
  const PlanResult no = plan(w, request(s, g, 1.1 * feasible, 0.5));
  EXPECT_EQ(no.status, PlanStatus::kFailed);
  EXPECT_EQ(no.reason, "narrow_passage") << no.message;
}

TEST(MapDeterminism, SameSeedSameRoute) {
  const maps::World& w = world("warehouse.yaml");
  PlanRequest req = request(V(-5.8, -10.5, 0), V(2.0, 22.0, 0), 1.0);
  req.params.seed = 12345;
  const PlanResult a = plan(w, req);
  const PlanResult b = plan(w, req);
  ASSERT_EQ(a.status, PlanStatus::kExact);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) EXPECT_EQ(a.waypoints[i], b.waypoints[i]) << i;
}

TEST(MapPlanners, EveryRequiredPlannerGivesAClearRoute) {
  const maps::World& w = world("depot.yaml");
  for (const char* name : {"RRTConnect", "RRTstar", "InformedRRTstar", "BITstar", "PRMstar", "LazyPRMstar"}) {
    SCOPED_TRACE(name);
    PlanRequest req = request(V(3, 3, 0), V(28, 13, 0), 1.0, 0.5);
    req.params.shortest = false;  // the OMPL planner itself
    req.params.algorithm = name;
    const PlanResult r = plan(w, req);
    expect_clear_route(w, req, r);
    EXPECT_EQ(r.ompl_solves, 1u);
  }
}

}  // namespace
}  // namespace herd::planning
