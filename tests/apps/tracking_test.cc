// The closed-loop issue's monitor checks (docs/closed_loop.md): swept body checks, herder-sheep contacts in every
// run, stalls that end, and replans that keep the footprint; the budget's rate limits.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"
#include "herd/mission/run.h"
#include "herd/mission/scenario.h"

namespace herd::test {
namespace {
using nlohmann::json;
using mission::MissionRun;
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";

// A free 10 m x 4 m room (0.05 m cells) with a wall of `thick` cells at x = 5 m across its whole height.
std::unique_ptr<maps::World> walled_room(int thick) {
  maps::Grid g = maps::Grid::filled(2, 200, 80, 1, 0.05, Eigen::Vector3d::Zero(), maps::Cell::kFree);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 100; i < 100 + thick; ++i) g.cells[g.index(i, j)] = maps::Cell::kOccupied;
  return maps::make_grid_world(std::move(g));
}

mission::Scenario three_herders(const json& extra = json::object()) {
  json j = {{"dimension", 2},
            {"goal", {{"position", {2.0, 3.6}}}},
            {"herd", {{"positions", {{2.0, 2.0}}}}},
            {"herders", {{"count", 3}, {"positions", {{4.0, 2.0}, {1.0, 1.0}, {1.0, 3.0}}}}},
            {"simulation", {{"duration", 1.0}}}};
  j.merge_patch(extra);
  return mission::parse_scenario(j, "tracking.json");
}

// Runs one step with herder 0 commanded at `speed` m/s along +x; the status after it.
control::RunStatus one_commanded_step(const maps::World& world, double speed, mission::Result* out) {
  mission::RunOptions opt;
  opt.plan = false;
  const mission::Scenario sc = three_herders();
  MissionRun run(sc, &world, opt);
  control::State& st = run.simulation()->mutable_state();
  st.input.herder_command.assign(st.herders.size(), std::nullopt);
  st.input.herder_command[0] = control::Vec3(speed, 0.0, 0.0);
  run.advance(1);
  *out = run.finish();
  return out->simulation->outcome.status;
}

TEST(Tracking, AHerderCommandedThroughAThinWallInOneStepIsACollision) {
  const auto world = walled_room(2);  // 0.1 m thick, 1 m from herder 0
  mission::Result r;
  EXPECT_EQ(one_commanded_step(*world, 260.0, &r), control::RunStatus::kCollision);  // 4.0 -> 6.6 m in 0.01 s
  EXPECT_NE(r.simulation->outcome.reason.find("herder 0"), std::string::npos) << r.simulation->outcome.reason;
  EXPECT_GE(r.simulation->collisions.herder_collisions, 0);
  // Both ends of that step are clear: only the swept check sees the wall; a slow step is no collision.
  EXPECT_GT(world->clearance(control::Vec3(6.6, 2.0, 0.0)), 1.0);
  EXPECT_EQ(one_commanded_step(*world, 1.0, &r), control::RunStatus::kTimeout);
}

TEST(Tracking, AHerderDrivenThroughASheepIsCountedWithEveryOptionOff) {
  json j = {{"dimension", 2},
            {"goal", {{"position", {10.0, 0.0}}}},
            {"herd", {{"positions", {{0.0, 0.0}}}}},
            {"herders", {{"count", 2}, {"positions", {{-1.3, 0.0}, {0.0, -3.0}}}}},
            {"simulation", {{"duration", 1.0}}}};
  const mission::Scenario sc = mission::parse_scenario(j, "contact.json");
  auto run_with = [&](double speed) {
    MissionRun run(sc, nullptr);
    control::State& st = run.simulation()->mutable_state();
    st.input.herder_command.assign(st.herders.size(), std::nullopt);
    st.input.herder_command[0] = control::Vec3(speed, 0.0, 0.0);
    run.advance(1);
    return run.finish().simulation->outcome.sheep_contacts;
  };
  EXPECT_EQ(run_with(260.0), 1u);  // -1.3 -> 1.3 m through the sheep at 0: neither end touches it
  EXPECT_EQ(run_with(10.0), 0u);   // -1.3 -> -1.2 m: no contact
}

TEST(Tracking, AHerdThatMakesNoProgressEndsStalled) {
  maps::Grid g = maps::Grid::filled(2, 400, 200, 1, 0.05, Eigen::Vector3d::Zero(), maps::Cell::kFree);
  const auto world = maps::make_grid_world(std::move(g));
  json j = {{"dimension", 2},
            {"goal", {{"position", {18.0, 5.0}}}},
            {"herd", {{"positions", {{2.0, 5.0}}}}},
            {"herders", {{"count", 4}, {"placement", "formation"}}}};
  const mission::Scenario sc = mission::parse_scenario(j, "stall.json");
  MissionRun run(sc, world.get());
  std::size_t steps = 0;
  while (!run.done() && steps < 1000000) {
    control::State& st = run.simulation()->mutable_state();
    st.input.herder_command.assign(st.herders.size(), control::Vec3::Zero());  // the herders hold still
    steps += run.advance(1);
  }
  const mission::Result r = run.finish();
  EXPECT_EQ(r.simulation->outcome.status, control::RunStatus::kStalled) << r.simulation->outcome.reason;
  EXPECT_NE(r.simulation->outcome.reason.find("no progress along the route"), std::string::npos);
  EXPECT_LT(r.simulation->outcome.time, 0.5 * r.scenario.model.sim.duration);  // well before the time limit
  EXPECT_EQ(r.failure.stage, mission::Stage::kSimulation);
}

TEST(Tracking, ARouteMovedOutOfTheBendsCrossesADoorTheHuggingRouteStalledAt) {
  // A 24 m x 16 m office (0.05 m cells) split at y = 8 m by a wall with a 2.8 m door centred at x = 17 m. The
  // footprint with the bend allowance (1.89 m) does not fit the door, so the route is planned for the largest that
  // does (1.35 m). As the shortest route at that footprint it bent at the door's jamb, where the trailing herd centre
  // cut below the corridor clearance, and the herd stalled there (main before the route was moved out). Moved out
  // to keep the full footprint where the rooms allow, it crosses the door in its middle and the herd gets through.
  maps::Grid g = maps::Grid::filled(2, 480, 320, 1, 0.05, Eigen::Vector3d::Zero(), maps::Cell::kFree);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const bool border = i < 4 || j < 4 || i >= g.nx - 4 || j >= g.ny - 4;
      const bool wall = j >= 160 && j < 164 && (i < 312 || i >= 368);  // the door: x in [15.6, 18.4) m
      if (border || wall) g.cells[g.index(i, j)] = maps::Cell::kOccupied;
    }
  const auto world = maps::make_grid_world(std::move(g));
  json j = {{"dimension", 2},
            {"goal", {{"position", {21.0, 4.0}}}},
            {"herd", {{"positions", {{5.0, 12.0}}}}},
            {"herders", {{"count", 4}, {"tracking_gain", 20.0}, {"body_radius", 0.1}, {"placement", "formation"}}},
            {"controller", {{"gain", 0.1}, {"offset", 0.8}, {"radius", 0.8}}},
            {"simulation", {{"seed", 1}}}};
  const mission::Scenario sc = mission::parse_scenario(j, "door.json");  // with a map file: formation by default
  mission::RunOptions opt;
  opt.timing = false;
  const mission::Result r = mission::run_mission(sc, world.get(), opt);
  ASSERT_TRUE(r.simulation);
  bool reduced = false;
  for (const auto& w : r.scenario.warnings)
    reduced = reduced || w.find("has no route; planned for") != std::string::npos;
  EXPECT_TRUE(reduced) << "the door is meant to be too narrow for the bend allowance";
  EXPECT_EQ(r.simulation->outcome.status, control::RunStatus::kReachedGoal) << r.simulation->outcome.reason;
  EXPECT_EQ(r.simulation->collisions.herd_collisions + r.simulation->collisions.herder_collisions, 0);
  const std::vector<Eigen::Vector3d>& route = r.plan.waypoints;
  bool crossed = false;
  for (std::size_t i = 1; i < route.size(); ++i) {
    const Eigen::Vector3d a = route[i - 1], b = route[i];
    if ((a.y() - 8.1) * (b.y() - 8.1) > 0.0 || a.y() == b.y()) continue;
    const double x = a.x() + (8.1 - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    EXPECT_NEAR(x, 17.0, 0.1) << "the route crosses the wall's middle line at x = " << x;
    crossed = true;
  }
  EXPECT_TRUE(crossed);
}

TEST(Tracking, ReplansNearWallsKeepTheFootprint) {
  // A tolerance of 1 mm provokes replans wherever the noisy herd leaves its certified path, walls included.
  json j = json::parse(R"({"planner": {"corridor_tolerance": 0.001, "max_replans": 5}})");
  mission::Scenario sc = mission::load_scenario(kScenarios + "room-noisy.json");
  json sj = mission::to_json(sc);
  sj.merge_patch(j);
  sc = mission::parse_scenario(sj, sc.file);
  mission::WorldCache worlds;
  const mission::Result r = mission::run_mission(sc, worlds);
  ASSERT_TRUE(r.simulation);
  ASSERT_GE(r.simulation->replans.size(), 1u);
  for (const auto& e : r.simulation->replans) {
    EXPECT_TRUE(e.status == "exact" || e.status == "failed" || e.status == "deferred") << e.status;
    if (e.status == "deferred") {
      EXPECT_FALSE(e.reason.empty());
      continue;
    }
    ASSERT_TRUE(e.footprint_radius.has_value());
    EXPECT_DOUBLE_EQ(*e.footprint_radius, *r.plan.footprint_radius) << "a replan at t = " << e.t << " s";
  }
}

// The saddle rule of the tracking budget (docs/closed_loop.md, item 5): herders with an acceleration limit a turn
// the formation at most a / v_max and open its spread at most 2 a / v_max, v_max = m G / r^2 (eq. 9 at zero
// spread, 2-D); herders without one get no turn limit.
TEST(Tracking, AccelerationLimitedHerdersTurnTheFormationAtTheSaddleRate) {
  for (double a : {1.5, 4.0}) {
    const mission::Scenario sc = three_herders({{"herders", {{"vehicle", "double_integrator"}, {"max_acceleration", a}}},
                                                {"controller", {{"radius", 0.8}}}, {"herd", {{"repulsion_gain", 2.0}}}});
    const double v_max = 3 * 2.0 / (0.8 * 0.8);  // m G / r^2 [m/s]
    const mission::TrackingBudget b = mission::tracking_budget(sc, 0.05);
    EXPECT_NEAR(b.turn_rate, a / v_max, 1e-12) << a;
    EXPECT_LE(b.spread_rate, 2.0 * a / v_max + 1e-12) << a;
  }
  EXPECT_FALSE(std::isfinite(mission::tracking_budget(three_herders(), 0.05).turn_rate));
}

}  // namespace
}  // namespace herd::test
