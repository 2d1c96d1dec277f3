// The shipped 10,000-sheep gate scenario (data/scenarios/large-herd-gate.json, docs/large-herds.md): planned on its map
// and run in closed loop with the herd's wall response, the herd goes through the door and no sheep ever enters an
// obstacle; the free-space large scenarios reach their goals. A separate binary (CTest label "heavy", about a
// minute): the sanitized suite leaves it out.
#include <gtest/gtest.h>

#include <string>

#include "herd/mission/run.h"
#include "herd/mission/scenario.h"

namespace herd::mission {
namespace {

TEST(LargeHerdGate, TenThousandSheepPassTheDoorAndNoneEntersAWall) {
  const Scenario sc = load_scenario(std::string(HERD_DATA_DIR) + "/scenarios/large-herd-gate.json");
  ASSERT_EQ(sc.sheep.size(), 10000u);
  ASSERT_EQ(sc.model.herd.walls.response, control::WallResponse::kSlide);
  const auto world = load_world(sc);
  ASSERT_TRUE(world);
  const Result r = run_mission(sc, world.get());
  ASSERT_EQ(r.plan.status, PlanStatus::kExact) << r.plan.message;
  ASSERT_TRUE(r.simulation.has_value());
  const SimulationReport& s = *r.simulation;
  EXPECT_EQ(s.outcome.status, control::RunStatus::kReachedGoal) << s.outcome.reason;
  // The monitor looks every sheep up in the map at every step: none touched an obstacle ...
  EXPECT_EQ(s.collisions.herd_collisions, 0);
  EXPECT_EQ(s.collisions.herder_collisions, 0);
  ASSERT_TRUE(s.collisions.herd_clearance.has_value());
  EXPECT_GE(*s.collisions.herd_clearance, 0.0);
  // ... and at the end the herd is through the door: every recorded sheep (an even subset of 1,000) is past the
  // wall (x > 45.5 m) and within the goal region's reach.
  const auto& last = s.outcome.trajectory.herd.back();
  ASSERT_EQ(last.size(), 1000u);
  for (const auto& p : last) EXPECT_GT(p.x(), 45.5 + sc.model.herd.body_radius);
  EXPECT_LT(s.outcome.final_goal_distance, 2.0 + sc.model.controller.offset);
}

// The two free-space large scenarios (10,000 sheep in 2-D, a 3-D school of 5,000) run to their goals on the fast
// path: reached, every sample finite, the herd's mean l +- goal.tolerance from the goal.
TEST(LargeHerdGate, ShippedFreeSpaceLargeScenariosReachTheirGoals) {
  for (const char* file : {"large-herd-10000.json", "large-school-5000-3d.json"}) {
    const Scenario sc = load_scenario(std::string(HERD_DATA_DIR) + "/scenarios/" + file);
    ASSERT_GE(sc.sheep.size(), static_cast<std::size_t>(sc.model.herd.flock_exact_below)) << file;  // the tree
    const Result r = run_mission(sc, nullptr);
    ASSERT_TRUE(r.simulation.has_value()) << file;
    const control::Outcome& o = r.simulation->outcome;
    EXPECT_EQ(o.status, control::RunStatus::kReachedGoal) << file << ": " << o.reason;
    EXPECT_LE(o.final_offset_distance, sc.model.sim.goal_tolerance) << file;
    EXPECT_NEAR(o.final_goal_distance, sc.model.controller.offset, sc.model.sim.goal_tolerance + 1e-9) << file;  // h = p - l b_x
    for (const auto& sample : o.trajectory.herd)
      for (const auto& p : sample) ASSERT_TRUE(p.allFinite()) << file;
  }
}

}  // namespace
}  // namespace herd::mission
