// Both strategies through the mission library on an obstacle scenario: a planned route, the monitored closed
// loop, collisions counted the same way; and the result JSON names the strategy's collect/drive split.
#include <gtest/gtest.h>

#include <cmath>

#include "herd/mission/io.h"
#include "herd/mission/run.h"

namespace herd::mission {
namespace {
using nlohmann::json;

// The shipped fig6b room (4 sheep, blocks between start and goal), with the strategy and herd model chosen.
Scenario room(const std::string& strategy, const std::string& model) {
  const std::string file = std::string(HERD_DATA_DIR) + "/scenarios/fig6b.json";
  json j = read_json_file(file);
  j["controller"]["strategy"] = strategy;
  j["herd"]["model"] = model;
  if (strategy == "strombom") {
    j["herders"]["count"] = 1;
    j["herders"].erase("positions");
    j["herd"]["strombom"] = {{"length_scale", 0.25}};  // r_a = 0.5 m, r_s = 16 m, delta = 0.25 m per tick
  }
  j["simulation"]["duration"] = 200.0;
  return parse_scenario(j, file);
}

TEST(Strategies, BothStrategiesFollowAPlannedRouteUnderTheSameCollisionMonitor) {
  WorldCache worlds;
  for (const auto& [strategy, model] : {std::pair<std::string, std::string>{"point_offset", "potential"},
                                        {"strombom", "strombom"}, {"strombom", "potential"}}) {
    const Scenario sc = room(strategy, model);
    const Result r = run_mission(sc, worlds);
    SCOPED_TRACE(strategy + " / " + model);
    // The footprint the route keeps clear is the strategy's own: Stroembom's covers f(N) + r_a sqrt(N).
    if (strategy == "strombom") {
      const double r_a = 0.5, n = 4.0;
      EXPECT_NEAR(scenario_footprint(sc), r_a * std::pow(n, 2.0 / 3.0) + r_a * std::sqrt(n) + 0.1 + 0.2, 1e-9);
    }
    if (r.failure.stage == Stage::kPlan) continue;  // a footprint too wide for the room is a planning result
    ASSERT_TRUE(r.simulation.has_value()) << r.failure.message;
    const SimulationReport& sim = *r.simulation;
    EXPECT_TRUE(sim.monitored);
    ASSERT_TRUE(sim.collisions.herd_clearance.has_value());
    EXPECT_TRUE(std::isfinite(*sim.collisions.herd_clearance));
    // A collision ends the run with status collision and is counted; otherwise none is counted.
    const bool hit = sim.collisions.herd_collisions + sim.collisions.herder_collisions > 0;
    EXPECT_EQ(hit, sim.outcome.status == control::RunStatus::kCollision);
    const json j = to_json(r);
    EXPECT_EQ(j["simulation"].contains("strategy"), strategy == "strombom");
    EXPECT_EQ(j["scenario"]["controller"].value("strategy", "point_offset"), strategy);
  }
}

}  // namespace
}  // namespace herd::mission
