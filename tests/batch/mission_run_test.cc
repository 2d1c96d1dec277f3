// mission::MissionRun: a mission stepped by the caller gives run_mission's Result exactly; an external herder
// command drives a herder and the monitor still reports its collision.
#include <gtest/gtest.h>

#include <stdexcept>

#include "herd/control/corridor.h"
#include "herd/control/simulation.h"
#include "herd/mission/run.h"

namespace herd::mission {
namespace {
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";

std::string stepped_json(const Scenario& sc, const maps::World* world, std::size_t chunk) {
  MissionRun run(sc, world);
  EXPECT_TRUE(run.looping());
  while (!run.done()) EXPECT_GE(run.advance(chunk), 1u);
  EXPECT_EQ(run.advance(1), 0u);
  return dump_result(to_json(run.finish()));
}

TEST(MissionRun, SteppedInChunksIsRunMission) {
  for (const char* name : {"fig5", "fig6b", "room-noisy"}) {
    const Scenario sc = load_scenario(kScenarios + name + ".json");
    WorldCache worlds;
    const auto world = worlds.get(sc);
    const std::string whole = dump_result(to_json(run_mission(sc, world.get())));
    for (std::size_t chunk : {std::size_t{1}, std::size_t{13}, std::size_t{5000}})
      EXPECT_EQ(stepped_json(sc, world.get(), chunk), whole) << name << " in chunks of " << chunk;
  }
}

TEST(MissionRun, CommandedHerderIntoAWallIsACollision) {
  const Scenario sc = load_scenario(kScenarios + "fig6b.json");
  WorldCache worlds;
  const auto world = worlds.get(sc);
  MissionRun run(sc, world.get());
  while (!run.done()) {
    control::State& st = run.simulation()->mutable_state();
    st.input.herder_command.assign(st.herders.size(), std::nullopt);
    st.input.herder_command[0] = control::Vec3(-2.0, 0.0, 0.0);  // west, into the room's wall [m/s]
    run.advance(1);
  }
  const Result r = run.finish();
  ASSERT_TRUE(r.simulation);
  EXPECT_EQ(r.simulation->outcome.status, control::RunStatus::kCollision);
  EXPECT_GE(r.simulation->collisions.herder_collisions, 1);
  EXPECT_EQ(r.failure.stage, Stage::kSimulation);
  EXPECT_THROW(run.finish(), herd::InternalError);
}

TEST(MissionRun, AMissionThatStopsBeforeTheLoopHasNoSimulation) {
  const Scenario sc = load_scenario(kScenarios + "gate-too-narrow.json");
  WorldCache worlds;
  MissionRun run(sc, worlds.get(sc).get());
  EXPECT_FALSE(run.looping());
  EXPECT_TRUE(run.done());
  EXPECT_EQ(run.simulation(), nullptr);
  EXPECT_EQ(run.advance(10), 0u);
  EXPECT_EQ(run.finish().failure.stage, Stage::kPlan);
}

// The route a mission follows has its goal once: a last waypoint at the goal is the goal (control::route_points,
// which the given route of a skipped plan, the closed loop, the moving-obstacle monitor and Python all use; the
// given route once appended the goal again).
TEST(MissionRun, ALastWaypointAtTheGoalIsTheGoalOnce) {
  using control::Vec3;
  const Vec3 goal(10.0, 4.0, 0.0), mid(5.0, 0.0, 0.0);
  EXPECT_EQ(control::route_points({}, goal), std::vector<Vec3>{goal});
  EXPECT_EQ(control::route_points({mid}, goal), (std::vector<Vec3>{mid, goal}));
  EXPECT_EQ(control::route_points({mid, goal}, goal), (std::vector<Vec3>{mid, goal}));
  EXPECT_EQ(control::route_points({mid, goal + Vec3(1e-6, 0, 0)}, goal).size(), 3u);  // 1 um apart: kept

  Scenario sc = load_scenario(kScenarios + "fig5.json");
  sc.mission.waypoints = {mid, sc.mission.goal};  // as a caller may set them (the scenario file drops such a goal)
  sc.waypoints_given = true;
  RunOptions opt;
  opt.plan_only = true;
  const Result r = run_mission(sc, nullptr, opt);
  EXPECT_EQ(r.plan.status, PlanStatus::kSkipped);
  EXPECT_EQ(r.plan.waypoints, (std::vector<Vec3>{mid, sc.mission.goal}));
}

}  // namespace
}  // namespace herd::mission
