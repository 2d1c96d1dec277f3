// `herd run` end to end on the project's maps and on the real maps in data/maps: the herd reaches the goal
// and, checked independently of the run's own monitor, no sampled sheep or herder body overlaps an occupied cell.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "herd/maps/grid.h"
#include "herd/maps/world.h"
#include "tests/apps/cli_support.h"
#include "tests/apps/grid_oracle.h"

namespace herd::test {
namespace {
using nlohmann::json;
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";

Eigen::Vector3d vec(const json& a) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) v[k] = a[k].get<double>();
  return v;
}

struct Expect {
  std::string scenario;
  bool expect_replan{false};
};

void run_and_verify(const Expect& e) {
  SCOPED_TRACE(e.scenario);
  const std::string out = temp_dir("run") + "/" + e.scenario + ".json";
  const CliResult r = run_herd("run --no-timing '" + kScenarios + e.scenario + ".json' -o '" + out + "'", e.scenario);
  ASSERT_EQ(r.code, 0) << r.err;
  const json res = json::parse(slurp(out));
  const json& sim = res["simulation"];
  EXPECT_EQ(sim["status"], "reached_goal");
  EXPECT_EQ(sim["collisions"]["herd"], 0);
  EXPECT_EQ(sim["collisions"]["herders"], 0);
  EXPECT_GE(sim["min_clearance"]["herd"].get<double>(), 0.0);
  EXPECT_GE(sim["min_clearance"]["herders"].get<double>(), 0.0);
  if (e.expect_replan) {
    EXPECT_GE(sim["replans"].size(), 1u);
  }
  if (res["plan"]["status"] != "skipped") {
    EXPECT_EQ(res["plan"]["status"], "exact");
    EXPECT_GE(res["plan"]["min_clearance"].get<double>(), res["plan"]["footprint_radius"].get<double>());
  }

  // Independent check of every sampled body against the raw occupancy grid of the map.
  const json& sc = res["scenario"];
  const std::string map_file = kScenarios + sc["map"]["file"].get<std::string>();
  const bool unknown_obstacle = sc["map"]["unknown"] == "obstacle";
  const auto world = maps::World::load(map_file, {unknown_obstacle ? maps::UnknownPolicy::kObstacle
                                                                   : maps::UnknownPolicy::kFree});
  const maps::Grid grid = world->to_grid(0.0);
  const double herd_body = sc["herd"]["body_radius"], herder_body = sc["herders"]["body_radius"];
  const json& tr = sim["trajectory"];
  ASSERT_GT(tr["t"].size(), 10u);
  double worst_herd = 1e9, worst_herder = 1e9;
  for (std::size_t k = 0; k < tr["t"].size(); ++k) {
    for (const auto& s : tr["herd"][k]) worst_herd = std::min(worst_herd, grid_clearance(grid, unknown_obstacle, vec(s), 1.0) - herd_body);
    for (const auto& d : tr["herders"][k])
      worst_herder = std::min(worst_herder, grid_clearance(grid, unknown_obstacle, vec(d), 1.0) - herder_body);
  }
  EXPECT_GT(worst_herd, 0.0) << "a sampled sheep overlaps an obstacle cell";
  EXPECT_GT(worst_herder, 0.0) << "a sampled herder overlaps an obstacle cell";
  // The goal: the offset point within the tolerance, the herd about l from the goal.
  EXPECT_LE(sim["final_offset_distance"].get<double>(), sc["goal"]["tolerance"].get<double>() + 1e-9);
}

TEST(ClosedLoop, Fig6bRoomWithObstacles) { run_and_verify({"fig6b"}); }
TEST(ClosedLoop, ForestOfPillarsWithThreeSheep) { run_and_verify({"forest"}); }
TEST(ClosedLoop, Fig9ThreeDObstacleBetweenHerdAndGoal) { run_and_verify({"fig9"}); }
TEST(ClosedLoop, ThreeDColumns) { run_and_verify({"columns3d"}); }
TEST(ClosedLoop, RealDepotBetweenShelvingBlocks) { run_and_verify({"depot-crossing"}); }
TEST(ClosedLoop, RealWarehouseAisleToAisle) { run_and_verify({"warehouse-aisles"}); }
TEST(ClosedLoop, RealSmoothersWorld) { run_and_verify({"smoothers-crossing"}); }
TEST(ClosedLoop, RealGeb079CorridorIn3D) { run_and_verify({"geb079-corridor"}); }
// With certified route following the noisy room needs no replan any more (docs/closed_loop.md).
TEST(ClosedLoop, MotionNoiseWithinTableIRangeArrives) { run_and_verify({"room-noisy", false}); }
TEST(ClosedLoop, M3piUnicyclesInTheWalledArena) { run_and_verify({"m3pi-experiment"}); }

TEST(ClosedLoop, HerderBehindAWallIsRoutedThroughTheDoor) {
  run_and_verify({"gate-approach"});
  const std::string out = temp_dir("approach") + "/a.json";
  ASSERT_EQ(run_herd("run --no-timing '" + kScenarios + "gate-approach.json' -o '" + out + "'").code, 0);
  const json sim = json::parse(slurp(out))["simulation"];
  ASSERT_GE(sim["approach"].size(), 1u);
  EXPECT_EQ(sim["approach"][0]["herder"], 3);  // the one that starts east of the wall
  // Its sampled path crosses the wall (x = 19.75..20.25) only through the door (y 13..17).
  bool crossed = false;
  const json& tr = sim["trajectory"]["herders"];
  for (std::size_t k = 1; k < tr.size(); ++k) {
    const double x0 = tr[k - 1][3][0], x1 = tr[k][3][0], y = tr[k][3][1];
    if ((x0 - 20.0) * (x1 - 20.0) <= 0.0) {
      crossed = true;
      EXPECT_GT(y, 13.0);
      EXPECT_LT(y, 17.0);
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(ClosedLoop, DoorNarrowerThanTheFootprintFailsInPlanning) {
  const std::string out = temp_dir("gate") + "/gate.json";
  const CliResult r = run_herd("run --no-timing '" + kScenarios + "gate-too-narrow.json' -o '" + out + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("use a smaller ring or fewer herders"), std::string::npos) << r.err;
  const json res = json::parse(slurp(out));
  EXPECT_EQ(res["plan"]["status"], "failed");
  EXPECT_EQ(res["plan"]["reason"], "narrow_passage");
  EXPECT_FALSE(res.contains("simulation"));
  // The door is 4 m wide: at most a 2 m footprint fits through it.
  const double fits = res["plan"]["max_feasible_footprint"];
  EXPECT_LT(fits, res["plan"]["footprint_radius"].get<double>());
  EXPECT_GT(fits, 1.7);
  EXPECT_LE(fits, 2.0);
  // ... and the reported bottleneck is the door itself (x = 20, y 13..17).
  const Eigen::Vector3d at = vec(res["plan"]["bottleneck"]);
  EXPECT_NEAR(at.x(), 20.0, 0.5);
  EXPECT_NEAR(at.y(), 15.0, 2.0);
}

TEST(ClosedLoop, SameScenarioSameResultBytes) {
  const std::string dir = temp_dir("det_run");
  const std::string cmd = "run --no-timing '" + kScenarios + "fig6b.json' -o '" + dir;
  ASSERT_EQ(run_herd(cmd + "/a.json'").code, 0);
  ASSERT_EQ(run_herd(cmd + "/b.json'").code, 0);
  EXPECT_EQ(slurp(dir + "/a.json"), slurp(dir + "/b.json"));
}

TEST(ClosedLoop, StartInsideAnObstacleIsAMissionFailure) {
  json sc = json::parse(slurp(kScenarios + "fig6b.json"));
  sc["map"]["file"] = kScenarios + "../maps/room.yaml";
  sc["herd"] = {{"positions", {{0.05, 0.05}}}};  // in the outer wall
  const std::string f = write_file("inwall.json", sc.dump());
  const std::string out = temp_dir("inwall") + "/o.json";
  const CliResult r = run_herd("run '" + f + "' -o '" + out + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  const json res = json::parse(slurp(out));
  EXPECT_EQ(res["plan"]["status"], "failed");
  EXPECT_EQ(res["plan"]["reason"], "start_blocked");
}

TEST(ClosedLoop, MapOfTheWrongDimensionIsBadInput) {
  json sc = json::parse(slurp(kScenarios + "fig9.json"));
  sc["map"]["file"] = kScenarios + "../maps/room.yaml";
  const CliResult r = run_herd("run '" + write_file("dim.json", sc.dump()) + "' -o -");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("map.file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace herd::test

namespace herd::test {
namespace {

TEST(PlanCommand, RouteKeysAndDeterminism) {
  const std::string dir = temp_dir("plan");
  const std::string cmd = "plan --no-timing '" + kScenarios + "fig6b.json' -o '" + dir;
  ASSERT_EQ(run_herd(cmd + "/a.json'").code, 0);
  ASSERT_EQ(run_herd(cmd + "/b.json'").code, 0);
  EXPECT_EQ(slurp(dir + "/a.json"), slurp(dir + "/b.json"));
  const json res = json::parse(slurp(dir + "/a.json"));
  EXPECT_FALSE(res.contains("simulation"));
  const json& p = res["plan"];
  EXPECT_EQ(p["status"], "exact");
  for (const char* k : {"algorithm", "footprint_radius", "length", "min_clearance", "waypoints"}) EXPECT_TRUE(p.contains(k)) << k;
  EXPECT_GE(p["min_clearance"].get<double>(), p["footprint_radius"].get<double>());
  // Footprint: control radius + herder body + margin + the point-offset allowance (docs/planning.md).
  EXPECT_GE(p["footprint_radius"].get<double>(), 1.5 + 0.1 + 0.2);
  const json& w = p["waypoints"];
  EXPECT_LT((vec(w.front()) - vec(res["scenario"]["herd"]["positions"][0])).norm(), 1.0);  // starts at the herd
  EXPECT_LT((vec(w.back()) - Eigen::Vector3d(36, 15, 0)).norm(), 1e-6);                   // ends at the goal
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) length += (vec(w[i + 1]) - vec(w[i])).norm();
  EXPECT_NEAR(length, p["length"].get<double>(), 1e-3);
}

TEST(PlanCommand, GoalOutsideTheMapIsAMissionFailure) {
  json sc = json::parse(slurp(kScenarios + "fig6b.json"));
  sc["map"]["file"] = kScenarios + "../maps/room.yaml";
  sc["goal"]["position"] = {60.0, 15.0};
  const std::string out = temp_dir("plan_out") + "/o.json";
  const CliResult r = run_herd("plan '" + write_file("outside.json", sc.dump()) + "' -o '" + out + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(json::parse(slurp(out))["plan"]["reason"], "goal_outside_map");
}

TEST(PlanCommand, NeedsAMapAndAKnownPlanner) {
  EXPECT_EQ(run_herd("plan '" + kScenarios + "fig5.json' -o -").code, 2);
  json sc = json::parse(slurp(kScenarios + "fig6b.json"));
  sc["map"]["file"] = kScenarios + "../maps/room.yaml";
  sc["planner"]["algorithm"] = "RRTSlow";
  const CliResult r = run_herd("plan '" + write_file("badplanner.json", sc.dump()) + "' -o -");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("RRTConnect"), std::string::npos) << "the message lists the planners: " << r.err;
}

TEST(BenchPlanCommand, WritesOmplBenchmarkLog) {
  const std::string log = temp_dir("bench") + "/b.log";
  const CliResult r = run_herd("bench-plan '" + kScenarios + "depot-crossing.json' --planners "
                               "HerdShortest,RRTConnect,RRTstar,BITstar --runs 2 --time 0.2 -o '" + log + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(log);
  // The fields ompl_benchmark_statistics.py reads.
  for (const char* k : {"Experiment", "planners", "HerdShortest", "RRTConnect", "RRTstar", "BITstar", "runs",
                        "time REAL", "solved BOOLEAN"})
    EXPECT_NE(text.find(k), std::string::npos) << k;
  // BIT*'s graph-walking progress properties are not sampled: OMPL reads them on a second thread mid-run (a crash).
  for (const char* k : {"current free states INTEGER", "current graph vertices INTEGER"})
    EXPECT_EQ(text.find(k), std::string::npos) << k;
  EXPECT_EQ(run_herd("bench-plan '" + kScenarios + "depot-crossing.json' --planners Nope -o '" + log + "'").code, 2);
  // OMPL's own reader (Debian ompl-demos, installed by scripts/deps.sh) turns it into a database.
  ASSERT_TRUE(std::filesystem::exists("/usr/bin/ompl_benchmark_statistics")) << "ompl-demos: run scripts/deps.sh";
  const std::string db = log + ".db", outp = log + ".stats";
  const std::string cmd = "/usr/bin/python3 /usr/bin/ompl_benchmark_statistics '" + log + "' -d '" + db + "' > '" + outp + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(outp);
  for (const char* p : {"HerdShortest", "RRTConnect", "RRTstar", "kBITstar"})  // (OMPL 1.5.2 names BIT* kBITstar)
    EXPECT_NE(slurp(outp).find(std::string("Parsing data for geometric_") + p), std::string::npos) << slurp(outp);
  EXPECT_TRUE(std::filesystem::exists(db));
  // Every HerdShortest run solved the query (the route exists).
  const std::string q = "/usr/bin/python3 -c \"import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); "
                        "print(c.execute(\\\"select min(r.solved), count(*) from runs r join plannerConfigs p on "
                        "r.plannerid=p.id where p.name like '%HerdShortest%'\\\").fetchone())\" '" + db + "' > '" + outp +
                        ".q' 2>&1";
  EXPECT_EQ(std::system(q.c_str()), 0) << slurp(outp + ".q");
  EXPECT_EQ(slurp(outp + ".q"), "(1, 2)\n");
}

TEST(BatchCommand, MapScenarioTrialsRunTheClosedLoop) {
  const std::string out = temp_dir("mapbatch") + "/b.jsonl";
  const CliResult r = run_herd("batch '" + kScenarios + "smoothers-crossing.json' --trials 2 --jobs 2 -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  int trials = 0;
  std::istringstream in(slurp(out));
  for (std::string line; std::getline(in, line);) {
    const json j = json::parse(line);
    if (!j.contains("trial")) continue;
    ++trials;
    EXPECT_EQ(j["status"], "reached_goal") << line;
  }
  EXPECT_EQ(trials, 2);
}

}  // namespace
}  // namespace herd::test
