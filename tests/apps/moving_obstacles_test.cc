// Moving obstacles (docs/closed_loop.md "Moving obstacles"): the geometry against brute-force oracles, the
// monitor's swept checks (a fast obstacle crossing a body within one step), an independent check of sampled
// trajectories against the obstacles' analytic positions (2-D and 3-D), the shipped scenarios with the hold layer
// off (collision) and on (goal, no contact), scenario validation (exit 2, one line) and the JSON round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "herd/control/moving.h"
#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "herd/mission/scenario.h"
#include "tests/apps/cli_support.h"
#include "tests/apps/moving_cases.h"

namespace herd::test {
namespace {
using control::Vec3;
using nlohmann::json;
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";

// Oracle: the obstacle's centre at time t from the scenario JSON, written without control/moving.cc [m].
Vec3 oracle_position(const json& ob, double t, int dim) {
  const json& path = ob["path"];
  auto at = [&](std::size_t k) {
    Vec3 p = Vec3::Zero();
    for (int c = 0; c < dim; ++c) p[c] = path[k][c + 1].get<double>();
    return p;
  };
  const double t0 = path[0][0], tn = path[path.size() - 1][0];
  if (ob.value("repeat", "none") == "loop" && t > t0) t = t0 + std::fmod(t - t0, tn - t0);
  if (t <= t0) return at(0);
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double a = path[k - 1][0], b = path[k][0];
    if (t <= b) return at(k - 1) + (t - a) / (b - a) * (at(k) - at(k - 1));
  }
  return at(path.size() - 1);
}

Vec3 vec(const json& a) {
  Vec3 v = Vec3::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) v[k] = a[k].get<double>();
  return v;
}

// Smallest body-obstacle clearance over the sampled bodies of sample k (herd and herders) [m].
double sample_clearance(const json& sc, const json& tr, std::size_t k) {
  const int dim = sc["dimension"];
  const double t = tr["t"][k], rs = sc["herd"]["body_radius"], rd = sc["herders"]["body_radius"];
  double c = 1e300;
  for (const json& ob : sc["moving_obstacles"]) {
    const Vec3 o = oracle_position(ob, t, dim);
    const double R = ob["radius"];
    for (const json& s : tr["herd"][k]) c = std::min(c, (vec(s) - o).norm() - R - rs);
    for (const json& d : tr["herders"][k]) c = std::min(c, (vec(d) - o).norm() - R - rd);
  }
  return c;
}

mission::Scenario with_policy(const std::string& name, const std::string& policy) {
  mission::Scenario sc = mission::load_scenario(kScenarios + name + ".json");
  sc.moving.avoid = policy == "avoid";
  return sc;
}

json run_json(const mission::Scenario& sc) {
  mission::WorldCache worlds;
  return mission::to_json(mission::run_mission(sc, worlds, mission::RunOptions{}));
}

// ---------------------------------------------------------------------------------------------------------------
// Geometry

TEST(MovingGeometry, PositionIsLinearBetweenKnotsAndHeldOutside) {
  control::MovingObstacle o;
  o.radius = 1.0;
  o.t = std::vector<double>{10.0, 20.0, 30.0};
  o.p = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 5, 0)};
  EXPECT_TRUE(o.position(0.0).isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(o.position(15.0).isApprox(Vec3(5, 0, 0)));
  EXPECT_TRUE(o.position(25.0).isApprox(Vec3(10, 2.5, 0)));
  EXPECT_TRUE(o.position(99.0).isApprox(Vec3(10, 5, 0)));
  EXPECT_DOUBLE_EQ(o.max_speed(), 1.0);
  o.p.back() = o.p.front();  // closed: loop with period 20 s
  o.loop = true;
  EXPECT_TRUE(o.position(15.0 + 20.0 * 7).isApprox(Vec3(5, 0, 0)));
}

TEST(MovingGeometry, ClosestApproachMatchesDenseSampling) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int dim : {2, 3}) {
    for (int trial = 0; trial < 200; ++trial) {
      control::MovingObstacle o;
      o.radius = 0.5;
      const double t0 = 1.0, t1 = 1.0 + 0.5 * (1 + trial % 3);
      o.t = std::vector<double>{0.0, 1.2, 1.6, 5.0};  // knots inside the step for most trials
      for (int k = 0; k < 4; ++k) o.p.push_back(Vec3(u(rng), u(rng), dim == 3 ? u(rng) : 0.0));
      if (trial % 2 == 1) {  // a closed path looping with period 0.35 s: several periods inside one step
        o.t = std::vector<double>{0.0, 0.1, 0.2, 0.35};
        o.p.back() = o.p.front();
        o.loop = true;
      }
      const Vec3 x0(u(rng), u(rng), dim == 3 ? u(rng) : 0.0), x1(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
      const control::Approach a = control::closest_approach(o, x0, x1, t0, t1);
      double best = 1e300;
      const int n = 200000;
      for (int i = 0; i <= n; ++i) {
        const double t = t0 + (t1 - t0) * i / n;
        const Vec3 x = x0 + (t - t0) / (t1 - t0) * (x1 - x0);
        best = std::min(best, (x - o.position(t)).norm());
      }
      EXPECT_LE(a.distance, best + 1e-12) << "dim " << dim << " trial " << trial;
      EXPECT_NEAR(a.distance, best, 5e-3) << "dim " << dim << " trial " << trial;  // sampling: <= 150 m/s x 7.5 us
      const Vec3 xa = x0 + (a.time - t0) / (t1 - t0) * (x1 - x0);
      EXPECT_NEAR((xa - o.position(a.time)).norm(), a.distance, 1e-9);
    }
  }
}

TEST(MovingGeometry, AFastObstacleCrossingWithinOneStepIsCaught) {
  control::MovingObstacle o;
  o.radius = 0.2;
  o.t = std::vector<double>{0.0, 0.01};
  o.p = {Vec3(-5, 0, 0), Vec3(5, 0, 0)};  // 1000 m/s through a body at rest at the origin
  const Vec3 body(0.0, 0.1, 0.0);
  EXPECT_GT((body - o.position(0.0)).norm(), 4.0);  // far at both ends of the step
  EXPECT_GT((body - o.position(0.01)).norm(), 4.0);
  const control::Approach a = control::closest_approach(o, body, body, 0.0, 0.01);
  EXPECT_NEAR(a.distance, 0.1, 1e-12);
  EXPECT_NEAR(a.time, 0.005, 1e-12);
}

// ---------------------------------------------------------------------------------------------------------------
// The monitor in a closed loop

json free_space_scenario(int dim) {
  json j = json::parse(dim == 2 ? R"({"dimension": 2, "goal": {"position": [20.0, 0.0]},
      "herd": {"positions": [[0.0, 0.0]]}, "herders": {"count": 4, "placement": "formation"},
      "controller": {"gain": 0.1, "offset": 0.5, "radius": 1.0},
      "simulation": {"dt": 0.01, "duration": 300, "seed": 3, "sample_interval": 0.1, "lookahead": 2.0}})"
                                : R"({"dimension": 3, "goal": {"position": [20.0, 0.0, 0.0]},
      "herd": {"positions": [[0.0, 0.0, 0.0]]}, "herders": {"count": 8, "placement": "formation"},
      "controller": {"gain": 0.1, "offset": 0.5, "radius": 1.0},
      "simulation": {"dt": 0.01, "duration": 300, "seed": 3, "sample_interval": 0.1, "lookahead": 2.0}})");
  return j;
}

TEST(MovingMonitor, AFastObstacleBetweenTwoStepsIsACollisionAtTheRightTime) {
  for (int dim : {2, 3}) {
    SCOPED_TRACE(dim);
    json j = free_space_scenario(dim);
    // 2000 m/s across the herd's start during the first step [0, 0.01] s: both step ends are 10 m away.
    j["moving_obstacles"] = {{{"radius", 0.1},
                              {"path", dim == 2 ? json::parse("[[0.0, 0.0, -10.0], [0.01, 0.0, 10.0]]")
                                                : json::parse("[[0.0, 0.0, -10.0, 0.0], [0.01, 0.0, 10.0, 0.0]]")}}};
    j["moving_avoidance"] = {{"policy", "ignore"}};
    const mission::Scenario sc = mission::parse_scenario(j, "fast.json");
    const json r = run_json(sc);
    const json& sim = r["simulation"];
    ASSERT_EQ(sim["status"], "collision") << sim["moving_obstacles"].dump();
    EXPECT_NE(sim["reason"].get<std::string>().find("moving obstacle 0"), std::string::npos);
    EXPECT_EQ(sim["moving_obstacles"]["contact"]["obstacle"], 0);
    const double t = sim["moving_obstacles"]["contact"]["t"];
    EXPECT_GT(t, 0.0);
    EXPECT_LT(t, 0.01);
    // The sampled bodies at the step's end are clear of the obstacle: only the sweep sees the contact.
    const json& tr = sim["trajectory"];
    EXPECT_GT(sample_clearance(r["scenario"], tr, tr["t"].size() - 1), 5.0);
  }
}

// The run's sampled trajectory against the obstacles' analytic positions: no sample before the end overlaps an
// obstacle, the reported smallest clearance is at most every sampled one, and a reported contact is real.
void check_against_oracle(const json& r) {
  const json& sc = r["scenario"];
  const json& sim = r["simulation"];
  const json& tr = sim["trajectory"];
  const std::size_t n = tr["t"].size();
  ASSERT_GT(n, 2u);
  ASSERT_EQ(tr["moving_obstacles"].size(), n);
  const int dim = sc["dimension"];
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < sc["moving_obstacles"].size(); ++i)
      ASSERT_LT((vec(tr["moving_obstacles"][k][i]) - oracle_position(sc["moving_obstacles"][i], tr["t"][k], dim)).norm(),
                2e-6);
  const double reported = sim["moving_obstacles"]["min_clearance"];
  const bool contact = sim["status"] == "collision";
  for (std::size_t k = 0; k + (contact ? 1 : 0) < n; ++k) {
    const double c = sample_clearance(sc, tr, k);
    EXPECT_GE(c, -1e-6) << "an overlap at t = " << tr["t"][k] << " s that the run did not report";
    EXPECT_GE(c, reported - 2e-6);
  }
  if (contact) {
    EXPECT_LT(reported, 0.0);
    // The contact step: the sampled bodies at its end are within one step's travel of touching [m].
    const double reach = 0.2 + 0.01 * 50.0;
    EXPECT_LT(sample_clearance(sc, tr, n - 1), reach);
  }
}

struct Shipped {
  std::string name;
  double static_time;  // time to goal of the same scenario without moving obstacles [s], filled by the test
};

class ShippedMoving : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedMoving, FailsWithTheLayerOffAndReachesTheGoalWithoutContactWithItOn) {
  const std::string name = GetParam();
  const json off = run_json(with_policy(name, "ignore"));
  EXPECT_EQ(off["simulation"]["status"], "collision");
  EXPECT_NE(off["simulation"]["reason"].get<std::string>().find("touched moving obstacle"), std::string::npos);
  EXPECT_EQ(off["failure"]["reason"], "collision");
  check_against_oracle(off);

  const json on = run_json(with_policy(name, "avoid"));
  const json& sim = on["simulation"];
  ASSERT_EQ(sim["status"], "reached_goal") << sim.value("reason", "");
  EXPECT_FALSE(on.contains("failure"));
  EXPECT_GE(sim["moving_obstacles"]["min_clearance"].get<double>(), 0.0);
  EXPECT_GE(sim["moving_obstacles"]["holds"].get<int>(), 1);
  // Once held, the herd stops within the braking distance the layer assumes.
  EXPECT_LE(sim["moving_obstacles"]["hold_travel"].get<double>(), sim["moving_obstacles"]["braking_distance"].get<double>());
  check_against_oracle(on);

  mission::Scenario bare = mission::load_scenario(kScenarios + name + ".json");
  bare.moving.obstacles.clear();
  const json none = run_json(bare);
  ASSERT_EQ(none["simulation"]["status"], "reached_goal");
  const double t_static = none["simulation"]["time_to_goal"], t_avoid = sim["time_to_goal"];
  EXPECT_GE(t_avoid, t_static - 1.0);
  std::printf("%s: time to goal %.1f s with the obstacles avoided, %.1f s without obstacles; held %.1f s\n",
              name.c_str(), t_avoid, t_static, sim["moving_obstacles"]["hold_time"].get<double>());
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedMoving,
                         ::testing::Values("depot-vehicle-crossing", "gate-door", "drone-school-aircraft"),
                         [](const auto& info) {
                           std::string s = info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

TEST(MovingMonitor, SameScenarioAndSeedGiveTheSameResult) {
  const mission::Scenario sc = mission::load_scenario(kScenarios + "depot-vehicle-crossing.json");
  EXPECT_EQ(mission::dump_result(run_json(sc)), mission::dump_result(run_json(sc)));
}

// ---------------------------------------------------------------------------------------------------------------
// Scenario keys

TEST(MovingScenario, RoundTripsThroughTheEchoAndTheResultReader) {
  for (const char* name : {"depot-vehicle-crossing", "drone-school-aircraft"}) {
    SCOPED_TRACE(name);
    const mission::Scenario sc = mission::load_scenario(kScenarios + name + ".json");
    const json echo = mission::to_json(sc);
    EXPECT_EQ(mission::to_json(mission::parse_scenario(echo, sc.file)), echo);
    ASSERT_TRUE(echo.contains("moving_obstacles"));
    mission::WorldCache worlds;
    const mission::Result r = mission::run_mission(sc, worlds, mission::RunOptions{});
    const json j = mission::to_json(r);
    json patched = j;
    patched["scenario_file"] = sc.file;
    const mission::Result back = mission::result_from_json(patched, "r.json");
    ASSERT_TRUE(back.simulation && back.simulation->moving);
    EXPECT_EQ(back.simulation->moving->positions.size(), r.simulation->moving->positions.size());
    EXPECT_EQ(back.scenario.moving.obstacles.size(), sc.moving.obstacles.size());
    EXPECT_EQ(mission::to_json(back)["simulation"]["moving_obstacles"], j["simulation"]["moving_obstacles"]);
  }
}

TEST(MovingScenario, NoMovingObstaclesLeavesTheEchoAsBefore) {
  const mission::Scenario sc = mission::load_scenario(kScenarios + "depot-crossing.json");
  const json echo = mission::to_json(sc);
  EXPECT_FALSE(echo.contains("moving_obstacles"));
  EXPECT_FALSE(echo.contains("moving_avoidance"));
}

// Bad input: exit 2 and one line naming the file, the key and the rule.
void expect_refused(const json& patch, const std::string& key, const std::string& rule) {
  json j = free_space_scenario(2);
  j.merge_patch(patch);
  const std::string file = write_file("bad_moving.json", j.dump());
  const CliResult r = run_herd("run '" + file + "' -o -", "bad_moving");
  SCOPED_TRACE(patch.dump());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("bad_moving.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(rule), std::string::npos) << r.err;
}

TEST(MovingScenario, BadInputIsRefusedNamingFileKeyAndRule) {
  auto ob = [](const std::string& s) { return json{{"moving_obstacles", json::parse(s)}}; };
  expect_refused(ob(R"([{"radius": 1, "path": [[0, 1, 1], [0, 2, 2]]}])"), "moving_obstacles[0].path[1]",
                 "strictly increasing");
  expect_refused(ob(R"([{"radius": 1, "path": [[5, 1, 1], [2, 2, 2]]}])"), "moving_obstacles[0].path[1]",
                 "strictly increasing");
  expect_refused(ob(R"([{"radius": 1, "path": [[0, 1, 1, 1]]}])"), "moving_obstacles[0].path[0]", "dimension 2");
  expect_refused(ob(R"([{"radius": 1, "path": [[0, "NaN", 1]]}])"), "moving_obstacles[0].path[0]", "finite");
  expect_refused(ob(R"([{"radius": -1, "path": [[0, 1, 1]]}])"), "moving_obstacles[0].radius", "must be > 0");
  expect_refused(ob(R"([{"path": [[0, 1, 1]]}])"), "moving_obstacles[0].radius", "is required");
  expect_refused(ob(R"([{"radius": 1}])"), "moving_obstacles[0].path", "is required");
  expect_refused(ob(R"([{"radius": 1, "path": []}])"), "moving_obstacles[0].path", "non-empty");
  expect_refused(ob(R"([{"radius": 1, "path": [[0, 1, 1], [1, 2, 2]], "repeat": "loop"}])"),
                 "moving_obstacles[0].repeat", "closed path");
  expect_refused(ob(R"([{"radius": 1, "path": [[0, 1, 1]], "repeat": "bounce"}])"), "moving_obstacles[0].repeat",
                 "must be one of none, loop");
  expect_refused(ob(R"([{"radius": 1, "path": [[0, 1, 1]], "speed": 3}])"), "moving_obstacles[0].speed", "unknown key");
  expect_refused(ob(R"({"radius": 1})"), "moving_obstacles", "must be an array");
  expect_refused(json{{"moving_avoidance", {{"policy", "dodge"}}}}, "moving_avoidance.policy", "must be one of avoid, ignore");
  expect_refused(json{{"moving_avoidance", {{"horizon", -1}}}}, "moving_avoidance.horizon", "must be >= 0");
}


std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MovingRender, RenderDrawsEachObstacleAndViewAnimatesThem) {
  const std::string dir = temp_dir("moving_render");
  const std::string res = dir + "/door.json", svg = dir + "/door.svg", html = dir + "/door.html";
  ASSERT_EQ(run_herd("run --no-timing '" + kScenarios + "gate-door.json' -o '" + res + "'", "door").code, 0);
  ASSERT_EQ(run_herd("render '" + res + "' -o '" + svg + "'", "door_svg").code, 0);
  const std::string picture = slurp(svg);
  // One disc per obstacle at the last sample (fill) and the legend's swatch: the 8 door discs.
  EXPECT_EQ(count_of(picture, "<circle") > 8u, true);
  EXPECT_GE(count_of(picture, "fill=\"#8c564b\""), 8u);
  EXPECT_NE(picture.find("moving obstacles"), std::string::npos);
  ASSERT_EQ(run_herd("view '" + res + "' -o '" + html + "'", "door_html").code, 0);
  const std::string page = slurp(html);
  EXPECT_NE(page.find("\"moving\":[["), std::string::npos);  // the frames of the obstacles' positions
  // A result without moving obstacles draws none.
  const std::string plain = dir + "/plain.json", plain_svg = dir + "/plain.svg";
  ASSERT_EQ(run_herd("run --no-timing '" + kScenarios + "gate-approach.json' -o '" + plain + "'", "plain").code, 0);
  ASSERT_EQ(run_herd("render '" + plain + "' -o '" + plain_svg + "'", "plain_svg").code, 0);
  EXPECT_EQ(count_of(slurp(plain_svg), "#8c564b"), 0u);
}


TEST(MovingScenario, RandomShiftsAndScalesEachPathFromTheSeedAndEchoesTheDrawnPaths) {
  json j = free_space_scenario(2);
  j["moving_obstacles"] = json::parse(R"([{"radius": 1, "path": [[10, 5, 5], [20, 5, -5], [30, 0, 0]]}])");
  j["moving_random"] = {{"time_shift", 10.0}, {"speed_spread", 0.5}};
  const mission::Scenario a = mission::parse_scenario(j, "r.json");
  const auto& t = a.moving.obstacles[0].t;
  // The first time moves by at most 10 s, the legs keep their ratio and their duration is scaled by 1 / U(0.5, 1.5).
  EXPECT_LE(std::abs(t[0] - 10.0), 10.0);
  EXPECT_NEAR((t[2] - t[1]) / (t[1] - t[0]), 1.0, 1e-12);
  EXPECT_GE(t[1] - t[0], 10.0 / 1.5 - 1e-9);
  EXPECT_LE(t[1] - t[0], 10.0 / 0.5 + 1e-9);
  EXPECT_EQ(mission::parse_scenario(j, "r.json").moving.obstacles[0].t, t);  // same seed, same draw
  j["simulation"]["seed"] = 4;
  EXPECT_NE(mission::parse_scenario(j, "r.json").moving.obstacles[0].t, t);  // another trial, another draw
  const json echo = mission::to_json(a);
  EXPECT_FALSE(echo.contains("moving_random"));  // the echo holds the drawn paths
  EXPECT_EQ(mission::parse_scenario(echo, "r.json").moving.obstacles[0].t, t);
  expect_refused(json{{"moving_random", {{"speed_spread", 1.0}}}}, "moving_random.speed_spread", "must be < 1");
}


// The normal suite's share of the heavy randomised crossings (moving_heavy_test.cc): 10 trial seeds.
TEST(MovingScenario, TenRandomisedCrossingsHaveNoContactWithTheLayerOn) {
  const std::vector<json> lines = randomised_crossings(kScenarios + "depot-vehicle-crossing.json", 30.0, 0.5, 10, {});
  ASSERT_EQ(lines.size(), 10u);
  for (const json& line : lines) EXPECT_EQ(line["status"], "reached_goal") << line.value("reason", "");
}


TEST(MovingScenario, ObstaclesCountInTheTrajectoryCapAndTheirNumberIsCapped) {
  json j = free_space_scenario(2);
  json obs = json::array();
  for (int i = 0; i < 43; ++i) obs.push_back({{"radius", 0.1}, {"path", {{0.0, 100.0 + i, 100.0}}}});
  j["moving_obstacles"] = obs;
  // (1 sheep + 4 herders + 43 obstacles + 2) x 2 = 100 numbers a sample: 5e4 samples reach the cap.
  j["simulation"] = {{"duration", 49999.0}, {"sample_interval", 1.0}, {"dt", 0.01}};
  EXPECT_NO_THROW(mission::parse_scenario(j, "cap.json"));
  j["simulation"]["duration"] = 50000.0;
  try {
    mission::parse_scenario(j, "cap.json");
    ADD_FAILURE() << "one sample over the cap was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the trajectory would hold 5000100 numbers"), std::string::npos) << e.what();
  }
  json many = json::array();
  for (long long i = 0; i <= mission::kMaxMovingObstacles; ++i) many.push_back({{"radius", 0.1}, {"path", {{0.0, 1.0, 1.0}}}});
  expect_refused(json{{"moving_obstacles", many}}, "moving_obstacles", "at most 1000 obstacles");
}

}  // namespace
}  // namespace herd::test
