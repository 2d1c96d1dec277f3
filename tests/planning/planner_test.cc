// Planning on exact analytic worlds, where clearance is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "herd/core/error.h"
#include "planning/internal/ompl_backend.h"
#include "herd/planning/planner.h"
#include "tests/planning/analytic_world.h"

namespace herd::planning {
namespace {

using testing::AnalyticWorld;
using testing::resampled_min_clearance;
using V = Eigen::Vector3d;

// 20 x 10 m room with pillars.
AnalyticWorld room() {
  AnalyticWorld w(2, V(0, 0, 0), V(20, 10, 0));
  w.ball(V(6, 5, 0), 1.5).ball(V(12, 3, 0), 1.0).ball(V(12, 8, 0), 0.8).box(V(15, 4, 0), V(16, 10, 0));
  return w;
}

// A wall across x = 10 with one door between y = 4 and y = 6 (2 m wide: footprints up to 1 m pass).
AnalyticWorld door() {
  AnalyticWorld w(2, V(0, 0, 0), V(20, 10, 0));
  w.box(V(9.8, -1, 0), V(10.2, 4, 0)).box(V(9.8, 6, 0), V(10.2, 11, 0));
  return w;
}

PlanRequest request(const V& s, const V& g, double f) {
  PlanRequest r;
  r.start = s;
  r.goal = g;
  r.footprint_radius = f;
  r.params.time_limit = 2.0;
  return r;
}

// Everything a returned route must satisfy, checked independently of the planner.
void expect_valid_route(const maps::World& w, const PlanRequest& req, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.reason << ": " << r.message;
  ASSERT_GE(r.waypoints.size(), 2u);
  EXPECT_LT((r.waypoints.front() - req.start).norm(), 1e-9);
  EXPECT_LT((r.waypoints.back() - req.goal).norm(), 1e-9);
  double length = 0.0;
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const double gap = (r.waypoints[i] - r.waypoints[i - 1]).norm();
    EXPECT_LE(gap, req.params.waypoint_spacing + 1e-9);
    length += gap;
  }
  EXPECT_NEAR(length, r.length, 1e-6);
  EXPECT_GE(r.length, (req.goal - req.start).norm() - 1e-9);
  const double step = req.footprint_radius / 100.0;
  const double m = resampled_min_clearance(w, r.waypoints, step);
  EXPECT_GE(m, req.footprint_radius) << "route touches an obstacle";
  EXPECT_GE(r.min_clearance, req.footprint_radius);
  EXPECT_NEAR(r.min_clearance, m, step);
  EXPECT_TRUE(r.reason.empty());
}

TEST(Footprint, RuleAddsRingBodyMarginAndOffsetTerm) {
  FootprintParams p;
  p.control_radius = 1.0;
  p.herder_body_radius = 0.1;
  p.margin = 0.2;
  p.offset = 1.0;
  p.offset_factor = 0.7;
  EXPECT_DOUBLE_EQ(footprint_radius(p), 2.0);
  p.offset_factor = 0.0;
  EXPECT_DOUBLE_EQ(footprint_radius(p), 1.3);
  p.margin = -0.1;
  try {
    footprint_radius(p);
    FAIL() << "expected herd::InputError";
  } catch (const herd::InputError& e) {
    EXPECT_EQ(e.key(), "footprint.margin");
  }
}

TEST(Params, UnknownPlannerNamesTheAllowedOnes) {
  const AnalyticWorld w = room();
  PlanRequest req = request(V(2, 2, 0), V(18, 2, 0), 0.5);
  req.params.algorithm = "RRTfoo";
  try {
    plan(w, req);
    FAIL() << "expected herd::InputError";
  } catch (const herd::InputError& e) {
    EXPECT_EQ(e.key(), "planner.algorithm");
    const std::string what = e.rule();
    EXPECT_NE(what.find("RRTfoo"), std::string::npos);
    for (const auto& n : {"RRTConnect", "RRTstar", "InformedRRTstar", "BITstar", "PRMstar", "LazyPRMstar"}) {
      EXPECT_NE(what.find(n), std::string::npos) << n;
    }
  }
}

TEST(Params, BadValuesThrowInputErrorsNamingTheKey) {
  const AnalyticWorld w = room();
  auto key_of = [&w](const PlanRequest& req) {
    try {
      plan(w, req);
    } catch (const herd::InputError& e) {
      return e.key();
    }
    return std::string("(no error)");
  };
  PlanRequest req = request(V(2, 2, 0), V(18, 2, 0), 0.5);
  req.params.time_limit = 0.0;
  EXPECT_EQ(key_of(req), "planner.time_limit");
  EXPECT_EQ(key_of(request(V(2, 2, 0), V(18, 2, 0), -1.0)), "footprint_radius");
  EXPECT_EQ(key_of(request(V(NAN, 2, 0), V(18, 2, 0), 0.5)), "start");
  req = request(V(2, 2, 0), V(18, 2, 0), 0.5);
  req.params.waypoint_spacing = 0.0;
  EXPECT_EQ(key_of(req), "planner.waypoint_spacing");
}

TEST(Plan, RouteAcrossTheRoomKeepsTheFootprintClear) {
  const AnalyticWorld w = room();
  for (const auto& [s, g] : {std::pair{V(1.5, 5, 0), V(18.5, 5, 0)}, std::pair{V(2, 1.5, 0), V(18, 8.5, 0)}}) {
    const PlanRequest req = request(s, g, 0.9);
    const PlanResult r = plan(w, req);
    expect_valid_route(w, req, r);
    EXPECT_LT(r.planning_time, 60.0);
  }
}

TEST(Plan, StartInsideAnObstacleIsBlocked) {
  const AnalyticWorld w = room();
  const PlanResult r = plan(w, request(V(6, 5, 0), V(18, 2, 0), 0.5));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "start_blocked");
  EXPECT_NE(r.message.find("inside an obstacle"), std::string::npos) << r.message;
  EXPECT_NEAR(r.start_clearance, -1.5, 1e-9);
  EXPECT_TRUE(r.waypoints.empty());
}

TEST(Plan, StartTooCloseReportsByHowMuch) {
  const AnalyticWorld w = room();
  const PlanResult r = plan(w, request(V(6, 7.0, 0), V(18, 2, 0), 1.0));  // 0.5 m from the pillar
  EXPECT_EQ(r.reason, "start_blocked");
  EXPECT_NE(r.message.find("clearance 0.50 m"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("short by 0.50 m"), std::string::npos) << r.message;
  ASSERT_TRUE(r.max_feasible_footprint);
  EXPECT_LE(*r.max_feasible_footprint, 0.5);
  EXPECT_GT(*r.max_feasible_footprint, 0.4);
}

TEST(Plan, GoalInsideAnObstacleIsBlocked) {
  const AnalyticWorld w = room();
  const PlanResult r = plan(w, request(V(2, 2, 0), V(15.5, 7, 0), 0.5));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "goal_blocked");
  EXPECT_LT(r.goal_clearance, 0.0);
}

TEST(Plan, GoalOutsideTheMap) {
  const AnalyticWorld w = room();
  const PlanResult r = plan(w, request(V(2, 2, 0), V(25, 5, 0), 0.5));
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "goal_outside_map");
  const PlanResult s = plan(w, request(V(-1, 2, 0), V(5, 5, 0), 0.5));
  EXPECT_EQ(s.reason, "start_outside_map");
}

TEST(Plan, FootprintWiderThanTheOnlyDoorIsANarrowPassage) {
  const AnalyticWorld w = door();
  const V s(3, 2, 0), g(17, 8, 0);
  PlanRequest req = request(s, g, 1.3);
  req.params.time_limit = 0.5;
  const PlanResult r = plan(w, req);
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "narrow_passage") << r.message;
  ASSERT_TRUE(r.max_feasible_footprint);
  const double feasible = *r.max_feasible_footprint;
  EXPECT_LE(feasible, 1.0);
  EXPECT_GT(feasible, 0.9);
  ASSERT_TRUE(r.bottleneck);
  EXPECT_NEAR(r.bottleneck->x(), 10.0, 0.3);
  EXPECT_NEAR(r.bottleneck->y(), 5.0, 0.3);

  // The reported radius has a route ...
  PlanRequest ok = request(s, g, feasible);
  ok.params.time_limit = 1.0;
  expect_valid_route(w, ok, plan(w, ok));
  // ... and one 10% larger has none.
  PlanRequest wide = request(s, g, 1.1 * feasible);
  wide.params.time_limit = 0.5;
  const PlanResult no = plan(w, wide);
  EXPECT_EQ(no.status, PlanStatus::kFailed);
  EXPECT_EQ(no.reason, "narrow_passage");
}

TEST(Plan, DisconnectedHalvesHaveNoRoute) {
  AnalyticWorld w(2, V(0, 0, 0), V(20, 10, 0));
  w.box(V(9.8, -1, 0), V(10.2, 11, 0));
  PlanRequest req = request(V(3, 5, 0), V(17, 5, 0), 0.5);
  req.params.time_limit = 0.2;
  const PlanResult r = plan(w, req);
  EXPECT_EQ(r.status, PlanStatus::kFailed);
  EXPECT_EQ(r.reason, "no_route");
  ASSERT_TRUE(r.max_feasible_footprint);
  EXPECT_EQ(*r.max_feasible_footprint, 0.0);
}

TEST(Plan, SameSeedSameRoute) {
  const AnalyticWorld w = room();
  PlanRequest req = request(V(2, 1.5, 0), V(18, 8.5, 0), 0.9);
  req.params.seed = 42;
  const PlanResult a = plan(w, req);
  const PlanResult b = plan(w, req);
  req.params.seed = 7;
  const PlanResult other = plan(w, req);
  req.params.seed = 42;
  const PlanResult c = plan(w, req);
  ASSERT_EQ(a.status, PlanStatus::kExact);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  ASSERT_EQ(a.waypoints.size(), c.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    EXPECT_EQ(a.waypoints[i], b.waypoints[i]) << i;
    EXPECT_EQ(a.waypoints[i], c.waypoints[i]) << i;
  }
  EXPECT_EQ(other.status, PlanStatus::kExact);
}

TEST(Plan, IterationBudgetMakesOptimizingPlannersReproducible) {
  const AnalyticWorld w = room();
  PlanRequest req = request(V(2, 1.5, 0), V(18, 8.5, 0), 0.9);
  req.params.shortest = false;  // the OMPL planner itself
  req.params.algorithm = "RRTstar";
  req.params.iterations = 3000;
  req.params.time_limit = 30.0;
  const PlanResult a = plan(w, req);
  const PlanResult b = plan(w, req);
  expect_valid_route(w, req, a);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) EXPECT_EQ(a.waypoints[i], b.waypoints[i]) << i;
}

TEST(Plan, EveryPlannerGivesAValidRoute) {
  const AnalyticWorld w = room();
  for (const auto& name : planner_names()) {
    SCOPED_TRACE(name);
    PlanRequest req = request(V(1.5, 5, 0), V(18.5, 5, 0), 0.9);
    req.params.shortest = false;  // the OMPL planner itself
    req.params.algorithm = name;
    req.params.time_limit = 0.5;
    const PlanResult r = plan(w, req);
    expect_valid_route(w, req, r);
    EXPECT_EQ(r.ompl_solves, 1u);
    EXPECT_EQ(r.algorithm.rfind(name, 0), 0u) << r.algorithm;
  }
}

// The names herd validates without loading OMPL are exactly those the plugin's registry makes, in order.
TEST(OmplPlugin, PluginMakesExactlyThePlannersHerdAccepts) {
  EXPECT_EQ(internal::ompl_backend().planners(), planner_names());
}

TEST(Plan, ClearanceWeightKeepsRoutesAwayFromObstacles) {
  const AnalyticWorld w = room();
  PlanRequest req = request(V(1.5, 5, 0), V(18.5, 5, 0), 0.5);
  req.params.shortest = false;  // the clearance weight shapes OMPL's objective
  req.params.algorithm = "RRTstar";
  req.params.iterations = 4000;
  req.params.time_limit = 30.0;
  req.params.clearance_weight = 0.0;
  const PlanResult shortest = plan(w, req);
  req.params.clearance_weight = 2.0;
  const PlanResult wide = plan(w, req);
  expect_valid_route(w, req, shortest);
  expect_valid_route(w, req, wide);
  EXPECT_GE(wide.min_clearance, shortest.min_clearance);
}

// A 12 x 6 x 6 m box with a wall at x = 6 with a 2.4 m square hole centred at (y, z) = (3, 3).
AnalyticWorld wall_with_hole() {
  AnalyticWorld w(3, V(0, 0, 0), V(12, 6, 6));
  w.box(V(5.8, -1, -1), V(6.2, 1.8, 7)).box(V(5.8, 4.2, -1), V(6.2, 7, 7));
  w.box(V(5.8, 1.8, -1), V(6.2, 4.2, 1.8)).box(V(5.8, 1.8, 4.2), V(6.2, 4.2, 7));
  return w;
}

TEST(Plan, ThreeDimensionalWallWithAHole) {
  const AnalyticWorld w = wall_with_hole();
  PlanRequest req = request(V(2, 1.5, 1.5), V(10, 4.5, 4.5), 0.8);
  const PlanResult r = plan(w, req);
  expect_valid_route(w, req, r);
  for (const auto& p : r.waypoints) EXPECT_NE(p.z(), 0.0);

  req.footprint_radius = 1.5;
  const PlanResult no = plan(w, req);
  EXPECT_EQ(no.reason, "narrow_passage") << no.message;
  ASSERT_TRUE(no.max_feasible_footprint);
  EXPECT_NEAR(*no.max_feasible_footprint, 1.2, 0.1);
}

// Where the route's segment between consecutive waypoints crosses the plane x = x0: the crossing point.
V crossing(const std::vector<V>& route, double x0) {
  for (std::size_t i = 1; i < route.size(); ++i) {
    const V a = route[i - 1], b = route[i];
    if ((a.x() - x0) * (b.x() - x0) <= 0.0 && a.x() != b.x()) return a + (x0 - a.x()) / (b.x() - a.x()) * (b - a);
  }
  return V::Constant(std::nan(""));
}

// Consecutive segments of a route never turn back (the carrot's arc length grows along it).
void expect_no_turn_back(const std::vector<V>& route) {
  for (std::size_t i = 2; i < route.size(); ++i)
    EXPECT_GT((route[i] - route[i - 1]).dot(route[i - 1] - route[i - 2]), 0.0) << "at waypoint " << i - 1;
}

TEST(Plan, PreferredRadiusCrossesTheDoorInItsMiddleAndKeepsItInTheOpen) {
  // Start and goal both above the 2 m door (y in [4, 6] at x = 10): the shortest route at f = 0.6 hugs the door's
  // upper jambs (crossing at y = 6 - 0.6); moved out to keep 1.5 m where the room allows, it crosses on the door's
  // middle line y = 5 (the ridge of the distance field, half-width 1 m) and keeps 1.5 m away from the door.
  const AnalyticWorld w = door();
  PlanRequest req = request(V(3, 8, 0), V(17, 8, 0), 0.6);
  const PlanResult shortest = plan(w, req);
  expect_valid_route(w, req, shortest);
  EXPECT_GT(crossing(shortest.waypoints, 10.0).y(), 5.3);
  req.preferred_radius = 1.5;
  const PlanResult wide = plan(w, req);
  expect_valid_route(w, req, wide);
  expect_no_turn_back(wide.waypoints);
  EXPECT_NEAR(crossing(wide.waypoints, 10.0).y(), 5.0, 0.05);
  for (const V& p : wide.waypoints) {
    if (std::abs(p.x() - 10.0) < 3.0) continue;  // by the door, the jambs are closer than 1.5 m
    EXPECT_GE(w.clearance(p), 1.5 - 1e-6) << p.transpose();
  }
  EXPECT_GT(wide.length, shortest.length);
  EXPECT_LT(wide.length, 1.2 * shortest.length);
}

TEST(Plan, PreferredRadiusCrossesTheHoleOfA3dWallOnItsAxis) {
  const AnalyticWorld w = wall_with_hole();  // the hole's axis is the distance field's ridge
  PlanRequest req = request(V(2, 1.8, 1.8), V(10, 1.8, 1.8), 0.8);
  const PlanResult shortest = plan(w, req);
  expect_valid_route(w, req, shortest);
  const V off = crossing(shortest.waypoints, 6.0);
  EXPECT_GT((off - V(6, 3, 3)).norm(), 0.3);
  req.preferred_radius = 1.8;
  const PlanResult wide = plan(w, req);
  expect_valid_route(w, req, wide);
  expect_no_turn_back(wide.waypoints);
  EXPECT_LT((crossing(wide.waypoints, 6.0) - V(6, 3, 3)).norm(), 0.08);
}

TEST(Benchmark, WritesAnOmplLog) {
  const AnalyticWorld w = room();
  const PlanRequest req = request(V(1.5, 5, 0), V(18.5, 5, 0), 0.9);
  const std::string path = ::testing::TempDir() + "herd_planning_bench.log";
  std::remove(path.c_str());
  benchmark_planners(w, req, {"RRTConnect", "PRMstar"}, 2, 0.2, path);
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string log = ss.str();
  EXPECT_NE(log.find("Experiment herd"), std::string::npos);
  EXPECT_NE(log.find("2 planners"), std::string::npos);
  EXPECT_NE(log.find("geometric_RRTConnect"), std::string::npos);
  EXPECT_NE(log.find("geometric_PRMstar"), std::string::npos);
  EXPECT_NE(log.find("route min clearance REAL"), std::string::npos);
  EXPECT_THROW(benchmark_planners(w, req, {"Nope"}, 1, 0.1, path), herd::InputError);
  EXPECT_THROW(benchmark_planners(w, req, {"RRTConnect"}, 1, 0.1, path + "/no/such/folder.log"), herd::EnvironmentError);
}

TEST(Status, Names) {
  EXPECT_EQ(to_string(PlanStatus::kExact), "exact");
  EXPECT_EQ(to_string(PlanStatus::kApproximate), "approximate");
  EXPECT_EQ(to_string(PlanStatus::kFailed), "failed");
}

}  // namespace
}  // namespace herd::planning
