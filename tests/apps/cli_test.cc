// The herd command as a user meets it: exit codes, one-line errors naming the key, atomic outputs, determinism.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/apps/cli_support.h"

namespace herd::test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

const std::string kData = HERD_DATA_DIR;

json base_scenario() {
  return json::parse(R"({
    "dimension": 2,
    "goal": {"position": [0.0, 0.0]},
    "herd": {"positions": [[6.0, 4.0]]},
    "herders": {"count": 4},
    "simulation": {"duration": 100.0, "seed": 3}
  })");
}

TEST(Cli, SimulateFig5WritesTheInterfaceKeys) {
  const std::string out = temp_dir("sim") + "/fig5.json";
  const CliResult r = run_herd("simulate '" + kData + "/scenarios/fig5.json' -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(slurp(out));
  EXPECT_EQ(j["schema"], "herd.result/1");
  EXPECT_EQ(j["plan"]["status"], "skipped");
  const json& s = j["simulation"];
  EXPECT_EQ(s["status"], "reached_goal");
  for (const char* k : {"time_to_goal", "final_goal_distance", "collisions", "min_clearance", "trajectory"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["collisions"]["herd"], 0);
  const json& tr = s["trajectory"];
  ASSERT_EQ(tr["t"].size(), tr["herd"].size());
  ASSERT_EQ(tr["t"].size(), tr["herders"].size());
  ASSERT_EQ(tr["t"].size(), tr["offset_point"].size());
  EXPECT_EQ(tr["herders"][0].size(), 4u);
  EXPECT_EQ(tr["herd"][0][0].size(), 2u);
  EXPECT_NEAR(tr["t"][1].get<double>() - tr["t"][0].get<double>(), 0.1, 1e-9);
  EXPECT_LT(s["time_to_goal"].get<double>(), 100.0);
  // The resolved scenario is a valid scenario itself, with every default filled in.
  const std::string again = write_file("resolved.json", j["scenario"].dump());
  const CliResult r2 = run_herd("simulate '" + again + "' -o '" + out + ".2'");
  EXPECT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(json::parse(slurp(out + ".2"))["simulation"], s);
}

TEST(Cli, SameScenarioAndSeedGiveByteIdenticalJson) {
  json sc = base_scenario();
  sc["herd"]["noise"] = {{"motion", 0.3}};
  sc["herders"]["measurement_noise"] = 0.2;
  sc["herders"].erase("positions");
  const std::string f = write_file("det.json", sc.dump());
  const std::string dir = temp_dir("det");
  ASSERT_EQ(run_herd("simulate '" + f + "' -o '" + dir + "/a.json'").code, 0);
  ASSERT_EQ(run_herd("simulate '" + f + "' -o '" + dir + "/b.json'").code, 0);
  const std::string a = slurp(dir + "/a.json"), b = slurp(dir + "/b.json");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  sc["simulation"]["seed"] = 4;
  const std::string f2 = write_file("det2.json", sc.dump());
  run_herd("simulate '" + f2 + "' -o '" + dir + "/c.json'");
  EXPECT_NE(slurp(dir + "/c.json"), a);
}

struct BadCase {
  std::string what;
  std::function<void(json&)> edit;
  std::string must_mention;
};

TEST(Cli, BadScenariosExitTwoWithOneLineNamingTheKey) {
  const std::vector<BadCase> cases = {
      {"missing dimension", [](json& j) { j.erase("dimension"); }, "dimension"},
      {"dimension 4", [](json& j) { j["dimension"] = 4; }, "dimension"},
      {"one herder in 2-D", [](json& j) { j["herders"]["count"] = 1; }, "herders.count"},
      {"three herders in 3-D",
       [](json& j) {
         j["dimension"] = 3;
         j["goal"]["position"] = {0, 0, 0};
         j["herd"]["positions"] = {{5, 5, 5}};
         j["herders"]["count"] = 3;
       },
       "herders.count"},
      {"negative radius", [](json& j) { j["controller"] = {{"radius", -1.0}}; }, "controller.radius"},
      {"zero gain", [](json& j) { j["controller"] = {{"gain", 0.0}}; }, "controller.gain"},
      {"zero dt", [](json& j) { j["simulation"]["dt"] = 0.0; }, "simulation.dt"},
      {"infinite number", [](json& j) { j["simulation"]["duration"] = "INF"; }, "1e999"},
      {"unknown key", [](json& j) { j["herd"]["positons"] = json::array(); }, "herd.positons"},
      {"unknown top-level key", [](json& j) { j["wayponts"] = json::array(); }, "wayponts"},
      {"wrong position length", [](json& j) { j["goal"]["position"] = {1, 2, 3}; }, "goal.position"},
      {"string instead of number", [](json& j) { j["herders"]["tracking_gain"] = "fast"; }, "herders.tracking_gain"},
      {"herder positions count", [](json& j) { j["herders"]["positions"] = {{1, 1}}; }, "herders.positions"},
      {"noise distribution", [](json& j) { j["herd"]["noise"] = {{"motion", 0.1}, {"distribution", "cauchy"}}; },
       "herd.noise.distribution"},
      {"negative noise", [](json& j) { j["herd"]["noise"] = {{"motion", -0.1}}; }, "herd.noise.motion"},
      {"unstable Euler", [](json& j) { j["herders"]["tracking_gain"] = 300.0; }, "herders.tracking_gain"},
      {"negative body radius", [](json& j) { j["herders"]["body_radius"] = -0.1; }, "herders.body_radius"},
      {"empty herd", [](json& j) { j["herd"]["positions"] = json::array(); }, "herd.positions"},
  };
  const std::string dir = temp_dir("bad");
  for (const auto& c : cases) {
    json sc = base_scenario();
    c.edit(sc);
    std::string text = sc.dump();
    if (const auto at = text.find("\"INF\""); at != std::string::npos) text.replace(at, 5, "1e999");
    const std::string f = write_file("bad.json", text);
    const std::string out = dir + "/out.json";
    const CliResult r = run_herd("simulate '" + f + "' -o '" + out + "'");
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << c.what << " should name the file: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": nothing may be written";
  }
}

TEST(Cli, UnreadableFilesExitTwo) {
  const std::string dir = temp_dir("unread");
  const std::string truncated = write_file("trunc.json", base_scenario().dump().substr(0, 40));
  for (const std::string& f : {truncated, dir, dir + "/does-not-exist.json", write_file("empty.json", "")}) {
    const CliResult r = run_herd("simulate '" + f + "' -o '" + dir + "/o.json'");
    EXPECT_EQ(r.code, 2) << f << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/o.json"));
}

TEST(Cli, AnOutputThatCannotBeWrittenExitsThreeNamingTheFileAndTheOsError) {
  // /proc accepts no new files, not even from root: the write itself fails, which is the environment's fault.
  const std::string scenario = write_file("ok.json", base_scenario().dump());
  const CliResult r = run_herd("simulate '" + scenario + "' -o /proc/herd-cannot-write.json");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/proc/herd-cannot-write.json"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists("/proc/herd-cannot-write.json"));
}

TEST(Cli, VersionNamesThePackageVersion) {
  const CliResult r = run_herd("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "herd " HERD_VERSION "\n");
}

TEST(Cli, FailedRunLeavesAnExistingOutputUntouchedOnBadInput) {
  const std::string dir = temp_dir("keep");
  const std::string out = dir + "/keep.json";
  std::ofstream(out) << "previous";
  json sc = base_scenario();
  sc["herders"]["count"] = 0;
  const CliResult r = run_herd("simulate '" + write_file("k.json", sc.dump()) + "' -o '" + out + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(out), "previous");
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename(), "keep.json");  // no temp left
}

TEST(Cli, TimeoutIsAMissionFailureWithExitOne) {
  json sc = base_scenario();
  sc["simulation"]["duration"] = 2.0;
  const std::string out = temp_dir("timeout") + "/t.json";
  const CliResult r = run_herd("simulate '" + write_file("t.json", sc.dump()) + "' -o '" + out + "'");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(json::parse(slurp(out))["simulation"]["status"], "timeout");
}

TEST(Cli, SlowTrackingGainWarnsButRuns) {
  json sc = base_scenario();
  sc["herders"]["tracking_gain"] = 1.0;
  sc["simulation"]["duration"] = 1.0;
  const CliResult r = run_herd("simulate '" + write_file("w.json", sc.dump()) + "' -o -");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("warning: herders.tracking_gain"), std::string::npos) << r.err;
}

TEST(Cli, FormationOffsetsReproduceTheRequestedSpeed) {
  for (int dim : {2, 3}) {
    const int m = dim == 2 ? 4 : 7;
    const double r = 1.5, v = 0.8;
    const CliResult run = run_herd("formation --dim " + std::to_string(dim) + " --herders " + std::to_string(m) +
                             " --radius 1.5 --speed 0.8");
    ASSERT_EQ(run.code, 0) << run.err;
    const json j = json::parse(run.out);
    EXPECT_NEAR(j["speed"].get<double>(), v, 1e-12);
    ASSERT_EQ(j["offsets"].size(), static_cast<std::size_t>(m));
    // Independent check: the potential field of the offsets (eq. 2) moves the sheep at v along +x.
    double vel[3] = {0, 0, 0};
    for (const auto& o : j["offsets"]) {
      double d2 = 0;
      for (int k = 0; k < dim; ++k) d2 += o[k].get<double>() * o[k].get<double>();
      EXPECT_NEAR(std::sqrt(d2), r, 1e-12);
      for (int k = 0; k < dim; ++k) vel[k] += -o[k].get<double>() / (d2 * std::sqrt(d2));
    }
    EXPECT_NEAR(vel[0], v, 1e-9);
    EXPECT_NEAR(vel[1], 0.0, 1e-9);
    EXPECT_NEAR(vel[2], 0.0, 1e-9);
    const double vmax = j["speed_range"][1];
    EXPECT_NEAR(vmax, dim == 2 ? m / (r * r) : 3.7320508 / (r * r), 1e-6);
  }
  const CliResult bad = run_herd("formation --dim 3 --herders 3 --radius 1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--herders"), std::string::npos) << bad.err;
  const CliResult fast = run_herd("formation --dim 2 --herders 4 --radius 1 --speed 5");
  EXPECT_EQ(fast.code, 2);
  EXPECT_NE(fast.err.find("--speed"), std::string::npos) << fast.err;
  EXPECT_EQ(run_herd("formation --dim 2 --herders 4 --radius -1").code, 2);
}

TEST(Cli, PlannerShortestFalseGivesTheOmplRouteAndIsEchoed) {
  // The paper's Fig. 6b room: the default near-shortest route, then OMPL's RRTConnect alone (planner.shortest false).
  json sc = json::parse(slurp(kData + "/scenarios/fig6b.json"));
  sc["map"]["file"] = kData + "/maps/room.yaml";
  const CliResult def = run_herd("plan '" + write_file("shortest_default.json", sc.dump()) + "' --no-timing", "sd");
  ASSERT_EQ(def.code, 0) << def.err;
  const json a = json::parse(def.out);
  EXPECT_EQ(a["plan"]["algorithm"], "HerdShortest");
  EXPECT_FALSE(a["scenario"]["planner"].contains("shortest"));  // the default is not echoed
  sc["planner"]["shortest"] = false;
  const CliResult ompl = run_herd("plan '" + write_file("shortest_off.json", sc.dump()) + "' --no-timing", "so");
  ASSERT_EQ(ompl.code, 0) << ompl.err;
  const json b = json::parse(ompl.out);
  EXPECT_EQ(b["plan"]["algorithm"], "RRTConnect");
  EXPECT_EQ(b["scenario"]["planner"]["shortest"], false);
  EXPECT_GT(b["plan"]["length"].get<double>(), a["plan"]["length"].get<double>());
  sc["planner"]["shortest"] = "no";
  const CliResult bad = run_herd("plan '" + write_file("shortest_bad.json", sc.dump()) + "'", "sb");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("planner.shortest"), std::string::npos) << bad.err;
}

TEST(Cli, HelpAndUsage) {
  EXPECT_EQ(run_herd("--help").code, 0);
  for (const char* c : {"simulate", "formation", "summary"}) EXPECT_EQ(run_herd(std::string(c) + " --help").code, 0) << c;
  EXPECT_EQ(run_herd("").code, 2);
  EXPECT_EQ(run_herd("no-such-command").code, 2);
  EXPECT_EQ(run_herd("simulate").code, 2);
}

TEST(Cli, SummaryReadsAResult) {
  const std::string out = temp_dir("sum") + "/fig5.json";
  ASSERT_EQ(run_herd("simulate '" + kData + "/scenarios/fig5.json' -o '" + out + "'").code, 0);
  const CliResult r = run_herd("summary '" + out + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 3);
  EXPECT_NE(r.out.find("reached_goal"), std::string::npos);
  EXPECT_EQ(run_herd("summary '" + write_file("notresult.json", "{}") + "'").code, 2);
}

// `herd summary` reads through the typed result reader: a run whose start check failed (simulation holds only
// status and reason) prints its three lines, a result whose map has moved still reads (the map is never opened),
// and a mistyped key is refused naming it.
TEST(Cli, SummaryReadsTheTypedResult) {
  const std::string out = temp_dir("sum-typed") + "/gate.json";
  ASSERT_EQ(run_herd("plan '" + kData + "/scenarios/gate-approach.json' -o '" + out + "'").code, 0);
  const json plan = json::parse(slurp(out));
  json blocked = plan;
  blocked["simulation"] = {{"status", "collision"}, {"reason", "start blocked"}};
  CliResult r = run_herd("summary '" + write_file("blocked.json", blocked.dump()) + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 3);
  EXPECT_NE(r.out.find("simulation: collision, time to goal - s, final goal distance - m"), std::string::npos) << r.out;
  json moved = plan;
  moved["scenario_file"] = "/no/such/folder/gate-approach.json";
  r = run_herd("summary '" + write_file("moved.json", moved.dump()) + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, run_herd("summary '" + out + "'").out);
  json bad = plan;
  bad["plan"]["length"] = "long";
  r = run_herd("summary '" + write_file("bad.json", bad.dump()) + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("key 'plan.length'"), std::string::npos) << r.err;
}

// OMPL is a plugin loaded on first use (docs/planning.md): the default route never loads it, so `herd plan` works
// with the plugin missing; a plan that needs OMPL then stops with exit 3 naming the file it tried.
// Every route is an OMPL solve (the default one by HerdShortest, docs/planning.md "OMPL as a plugin"): without the
// plugin both the default and a sampling planner's plan are exit 3 with one line naming the file.
TEST(CliOmplPlugin, EveryRouteLoadsOmplAndAMissingPluginIsExitThree) {
  const std::string missing = temp_dir("plugin") + "/libherd_ompl_missing.so";
  const std::string scenario = std::string(HERD_DATA_DIR) + "/scenarios/depot-crossing.json";
  json sc = json::parse(slurp(scenario));
  sc["map"]["file"] = std::string(HERD_DATA_DIR) + "/maps/depot.yaml";
  sc["planner"]["shortest"] = false;
  const std::string ompl_scenario = write_file("depot_ompl.json", sc.dump());
  const CliResult with = run_herd("plan '" + ompl_scenario + "' --no-timing -o -", "ompl_with");
  ASSERT_EQ(with.code, 0) << with.err;
  EXPECT_EQ(json::parse(with.out)["plan"]["status"], "exact");

  ::setenv("HERD_OMPL_PLUGIN", missing.c_str(), 1);
  const CliResult shortest = run_herd("plan '" + scenario + "' --no-timing -o -", "ompl_default");
  const CliResult needs = run_herd("plan '" + ompl_scenario + "' --no-timing -o -", "ompl_missing");
  ::unsetenv("HERD_OMPL_PLUGIN");
  for (const CliResult* r : {&shortest, &needs}) {
    EXPECT_EQ(r->code, 3) << r->err;
    EXPECT_EQ(count_lines(r->err), 1) << r->err;
    EXPECT_NE(r->err.find(missing), std::string::npos) << r->err;
    EXPECT_NE(r->err.find("OMPL planner plugin"), std::string::npos) << r->err;
  }
}

}  // namespace
}  // namespace herd::test
