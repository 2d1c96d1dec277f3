// mission::MissionRun: a mission stepped by the caller gives run_mission's Result exactly; an external herder
// command drives a herder and the monitor still reports its collision.
#include <gtest/gtest.h>

#include <stdexcept>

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
    st.herder_command.assign(st.herders.size(), std::nullopt);
    st.herder_command[0] = control::Vec3(-2.0, 0.0, 0.0);  // west, into the room's wall [m/s]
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

}  // namespace
}  // namespace herd::mission
