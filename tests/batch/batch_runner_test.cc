// Library-level tests of herd/mission/batch.h: seeds, parsing of sweeps and shards, statistics, resumption, failing stages.
#include "herd/mission/batch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

#include "herd/mission/io.h"
#include "herd/mission/results_file.h"
#include "herd/mission/statistics.h"
#include "tests/batch/test_support.h"

namespace herd::mission {
namespace {

namespace test = ::herd::app::test;

// A batch from a scenario file into a results file, as `herd batch` runs it.
struct FileBatch {
  std::string scenario_file;
  int trials{1};
  std::vector<SweepAxis> sweeps;
  int jobs{0};
  Shard shard;
  std::string output;
  bool trajectory{false};
};
BatchReport run_file_batch(const FileBatch& b, std::size_t* repaired = nullptr) {
  BatchSpec spec;
  spec.scenario_file = b.scenario_file;
  spec.scenario = read_json_file(b.scenario_file);
  spec.trials = b.trials;
  spec.sweeps = b.sweeps;
  spec.shard = b.shard;
  spec.trajectory = b.trajectory;
  JsonlFileSink sink(b.output);
  WorldCache worlds;
  BatchControl control;
  control.jobs = b.jobs;
  const BatchReport report = run_batch(spec, sink, worlds, control);
  if (repaired) *repaired = sink.repaired();
  return report;
}
nlohmann::json trial_line(const nlohmann::json& scenario, const std::string& file, const nlohmann::json& params,
                          int trial, bool trajectory, bool timing) {
  BatchSpec spec;
  spec.scenario = scenario;
  spec.scenario_file = file;
  spec.trajectory = trajectory;
  spec.timing = timing;
  WorldCache worlds;
  return run_trial(spec, params, trial, worlds);
}

using nlohmann::json;
using test::TempDir;

TEST(Statistics, WilsonIntervalMatchesHandComputedValues) {
  // 7 of 10, z = 1.959964, z^2 = 3.841459: centre (0.7 + z^2/20) / (1 + z^2/10) = 0.892073 / 1.384146 = 0.644493,
  // half-width z / (1 + z^2/10) * sqrt(0.021 + z^2/400) = 1.416009 * 0.174940 = 0.247715 -> [0.396778, 0.892209].
  const Interval a = wilson_interval(7, 10);
  EXPECT_NEAR(a.lo, 0.396778, 2e-6);
  EXPECT_NEAR(a.hi, 0.892209, 2e-6);
  // 0 of 10: [0, z^2/(n + z^2)] = [0, 0.277533].
  const Interval b = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(b.lo, 0.0);
  EXPECT_NEAR(b.hi, 0.277533, 2e-6);
  // 70 of 70: [1 - 0.052073, 1] (the rule of three, sharpened).
  const Interval c = wilson_interval(70, 70);
  EXPECT_NEAR(c.lo, 70.0 / (70.0 + 1.959963984540054 * 1.959963984540054), 1e-12);
  EXPECT_DOUBLE_EQ(c.hi, 1.0);
  const Interval none = wilson_interval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
}

TEST(Statistics, QuantilesInterpolateLinearly) {
  const std::vector<double> v{1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(quantile({5.0}, 0.9), 5.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(Seeds, TrialSeedsAreDeterministicDistinctAndExactInJson) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const std::uint64_t s = trial_seed(42, i);
    EXPECT_EQ(s, trial_seed(42, i));
    EXPECT_LT(s, std::uint64_t{1} << 53);
    seen.insert(s);
  }
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_NE(trial_seed(42, 0), trial_seed(43, 0));
}

TEST(Parsing, SweepValuesAreJsonOrBareWords) {
  const SweepAxis a = parse_sweep("herd.noise.motion=0,0.5, 1e1");
  EXPECT_EQ(a.key, "herd.noise.motion");
  ASSERT_EQ(a.values.size(), 3u);
  EXPECT_EQ(a.values[1], json(0.5));
  EXPECT_EQ(a.values[2], json(10.0));
  const SweepAxis b = parse_sweep("herd.noise.distribution=uniform,uniform01");
  EXPECT_EQ(b.values[1], json("uniform01"));
  const SweepAxis c = parse_sweep("goal.position=[1,2],[3,4]");
  ASSERT_EQ(c.values.size(), 2u);
  EXPECT_EQ(c.values[0], json::array({1, 2}));
  const SweepAxis d = parse_sweep("name=\"a,b\",c");
  ASSERT_EQ(d.values.size(), 2u);
  EXPECT_EQ(d.values[0], json("a,b"));
}

TEST(Parsing, BadSweepsAndShardsAreInputErrors) {
  for (const char* bad : {"herd.noise.motion", "=1,2", "herd.noise.motion=", "herd.noise.motion=1,,2",
                          "herd.noise.motion=1,1", "herd..motion=1", "herd noise=1", "simulation.seed=1,2"})
    EXPECT_THROW(parse_sweep(bad), InputError) << bad;
  for (const char* bad : {"2/2", "3/2", "0/0", "-1/2", "1", "a/b", "1/2/3", "", "1/"})
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  const Shard s = parse_shard("1/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_THROW(parse_success_rule("within:-1"), InputError);
  EXPECT_THROW(parse_success_rule("sometimes"), InputError);
  EXPECT_EQ(parse_success_rule("within:0.5").distance, 0.5);
}

TEST(Batch, BadSweepKeysAndValuesNameTheKeyAndWriteNothing) {
  TempDir dir("badsweep");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl");
  test::write_file(sc, test::small_scenario(5.0));
  FileBatch opt;
  opt.scenario_file = sc;
  opt.trials = 2;
  opt.output = out;
  auto message = [&](const std::string& sweep) -> std::string {
    opt.sweeps = {parse_sweep(sweep)};
    try {
      run_file_batch(opt);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(message("herd.noise.motio=1").find("herd.noise.motio"), std::string::npos);
  EXPECT_NE(message("herd.noise.motio=1").find("unknown key"), std::string::npos);
  EXPECT_NE(message("herd.noise.motion=abc").find("herd.noise.motion"), std::string::npos);
  EXPECT_NE(message("herd.noise.motion=1,-1").find(">= 0"), std::string::npos);
  EXPECT_NE(message("herders.count=4,1").find("herders.count"), std::string::npos);
  EXPECT_NE(message("dimension.x=1").find("dimension"), std::string::npos);
  EXPECT_FALSE(test::fs::exists(out));
}

// A map scenario in a temporary folder: the shipped gate map (a wall with a 1.9 m gap at x = 20) and a herd
// west of it; `edit` changes the scenario before it is written.
std::string gate_scenario(const TempDir& dir, const std::function<void(json&)>& edit) {
  json j = read_json_file(std::string(HERD_DATA_DIR) + "/scenarios/gate-too-narrow.json");
  j["map"]["file"] = std::string(HERD_DATA_DIR) + "/maps/gate.yaml";
  j["planner"]["time_limit"] = 0.5;
  j["simulation"]["duration"] = 5.0;
  edit(j);
  const std::string path = dir.file("gate.json");
  test::write_file(path, j.dump());
  return path;
}

// What a batch line says about a mission that stopped before its closed loop, next to what run_mission says.
void expect_line_matches_mission(const std::string& scenario_file, const std::string& status, Stage stage) {
  TempDir dir("stage");
  FileBatch opt;
  opt.scenario_file = scenario_file;
  opt.trials = 2;
  opt.jobs = 1;
  opt.output = dir.file("r.jsonl");
  EXPECT_EQ(run_file_batch(opt).ran, 2u);
  const ResultsFile rf = read_results(opt.output);
  ASSERT_EQ(rf.trials.size(), 2u);
  const json& line = rf.trials[0];
  EXPECT_EQ(line["status"], status) << line.dump();
  ASSERT_TRUE(line.contains("failure")) << line.dump();
  EXPECT_EQ(line["failure"]["stage"], to_string(stage));
  EXPECT_FALSE(line.contains("steps")) << "the closed loop did not run";
  // The same scenario and seed through run_mission (what `herd run` calls) stops at the same stage.
  json j = read_json_file(scenario_file);
  j["simulation"]["seed"] = line["seed"];
  WorldCache worlds;
  const Result r = run_mission(parse_scenario(j, scenario_file), worlds);
  EXPECT_EQ(r.failure.stage, stage);
  EXPECT_EQ(json(r.failure.reason), line["failure"]["reason"]);
  EXPECT_EQ(json(r.failure.message), line["failure"]["message"]);
}

TEST(Batch, MapBatchWithoutARouteReportsThePlanStage) {
  TempDir dir("noroute");
  // Ring radius 2.5 m with 8 herders: the footprint (3.6 m) cannot pass the 1.9 m gap.
  expect_line_matches_mission(gate_scenario(dir, [](json&) {}), "plan_failed", Stage::kPlan);
}

TEST(Batch, MapBatchWithABlockedStartReportsTheStartStage) {
  TempDir dir("blocked");
  // Herder 0 inside the wall (x = 20 m, well away from the gap at y = 15 m).
  const std::string sc = gate_scenario(dir, [](json& j) {
    j["waypoints"] = json::array({{36.0, 15.0}});
    j["herders"]["positions"] = {{20.0, 5.0}, {3.0, 12.0}, {3.0, 18.0}, {5.0, 12.0},
                                 {5.0, 18.0}, {2.0, 15.0}, {6.0, 12.5}, {6.0, 17.5}};
  });
  expect_line_matches_mission(sc, "start_blocked", Stage::kStart);
}

TEST(Batch, MapBatchWhoseHerderCannotReachTheRingReportsTheApproachStage) {
  TempDir dir("approach");
  // Herder 0 starts east of the wall, the herd west of it. Its approach route is planned for its body plus the
  // routing margin, 2.25 m: the gap leaves room for 1.9 m at most, so no route to its slot exists.
  const std::string sc = gate_scenario(dir, [](json& j) {
    j["waypoints"] = json::array({{10.0, 15.0}});
    j["goal"]["position"] = {10.0, 15.0};
    j["herders"]["body_radius"] = 2.0;
    j["herders"]["positions"] = {{30.0, 5.0}, {3.0, 12.0}, {3.0, 18.0}, {5.0, 12.0},
                                 {5.0, 18.0}, {3.5, 15.0}, {6.0, 12.5}, {6.0, 17.5}};
  });
  expect_line_matches_mission(sc, "approach_failed", Stage::kApproach);
}

TEST(Batch, ResultsDependOnlyOnScenarioParametersAndTrial) {
  TempDir dir("determinism");
  const std::string sc = dir.file("s.json");
  test::write_file(sc, test::small_scenario(10.0));
  const json scenario = read_json_file(sc);
  const json p = {{"herd.noise.motion", 0.5}};
  const json a = trial_line(scenario, sc, p, 3, false, false);
  const json b = trial_line(scenario, sc, p, 3, false, false);
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_EQ(a["seed"].get<std::uint64_t>(), trial_seed(3, 3));
  EXPECT_EQ(a["parameters"], p);
  EXPECT_NE(a["seed"], trial_line(scenario, sc, p, 4, false, false)["seed"]);
  EXPECT_FALSE(a.contains("wall_time"));
  EXPECT_FALSE(a.contains("trajectory"));
  const json t = trial_line(scenario, sc, p, 3, true, true);
  ASSERT_TRUE(t.contains("trajectory"));
  EXPECT_EQ(t["trajectory"]["t"].size(), t["trajectory"]["offset_distance"].size());
  EXPECT_GT(t["trajectory"]["t"].size(), 10u);
  EXPECT_TRUE(t.contains("wall_time"));
  EXPECT_EQ(t["final_offset_distance"], a["final_offset_distance"]);  // the trajectory does not change the run
}

TEST(Batch, ReadResultsRepairsOnlyACutLastLine) {
  TempDir dir("read");
  const std::string f = dir.file("r.jsonl");
  const std::string header =
      "{\"schema\":\"herd.batch/1\",\"fingerprint\":\"x\",\"scenario_file\":\"s.json\",\"scenario\":{},\"sweep_keys\":[]}\n";
  test::write_file(f, header + "{\"status\":\"timeout\",\"trial\":0}\n{\"trial\":1,\"sta");
  ResultsFile rf = read_results(f);
  EXPECT_TRUE(rf.partial_last_line);
  EXPECT_EQ(rf.trials.size(), 1u);
  EXPECT_EQ(rf.valid_bytes, (header + "{\"status\":\"timeout\",\"trial\":0}\n").size());
  test::write_file(f, header + "{\"status\":\"timeout\",\"trial\":0}");
  rf = read_results(f);
  EXPECT_TRUE(rf.missing_final_newline);
  EXPECT_EQ(rf.trials.size(), 1u);
  test::write_file(f, header + "{\"tri\n{\"trial\":0}\n");
  EXPECT_THROW(read_results(f), InputError);
}

TEST(Batch, TruncatedRunResumesWithEveryTrialExactlyOnce) {
  TempDir dir("resume");
  const std::string sc = dir.file("s.json"), full = dir.file("full.jsonl"), cut = dir.file("cut.jsonl");
  test::write_file(sc, test::small_scenario(10.0));
  FileBatch opt;
  opt.scenario_file = sc;
  opt.trials = 5;
  opt.sweeps = {parse_sweep("herd.noise.motion=0,2")};
  opt.jobs = 2;
  opt.output = full;
  EXPECT_EQ(run_file_batch(opt).ran, 10u);
  // A run killed after 4 trials, half-way through writing the 5th line.
  const auto lines = test::lines_of(full);
  ASSERT_EQ(lines.size(), 11u);
  std::string text;
  for (int i = 0; i < 5; ++i) text += lines[i] + "\n";
  text += lines[5].substr(0, lines[5].size() / 2);
  test::write_file(cut, text);
  opt.output = cut;
  opt.jobs = 1;
  std::size_t repaired = 0;
  const BatchReport rep = run_file_batch(opt, &repaired);
  EXPECT_EQ(rep.skipped, 4u);
  EXPECT_EQ(rep.ran, 6u);
  EXPECT_GT(repaired, 0u);
  EXPECT_EQ(test::sorted_trial_lines(cut), test::sorted_trial_lines(full));
  // A third run has nothing to do.
  EXPECT_EQ(run_file_batch(opt).ran, 0u);
  EXPECT_EQ(test::lines_of(cut).size(), 11u);
}

TEST(Batch, RefusesResultsOfAnotherScenarioOrOtherSweepKeys) {
  TempDir dir("mix");
  const std::string a = dir.file("a.json"), b = dir.file("b.json"), out = dir.file("r.jsonl");
  test::write_file(a, test::small_scenario(5.0, 3));
  test::write_file(b, test::small_scenario(5.0, 4));
  FileBatch opt;
  opt.scenario_file = a;
  opt.trials = 2;
  opt.output = out;
  run_file_batch(opt);
  const std::string before = test::read_file(out);
  opt.scenario_file = b;
  EXPECT_THROW(run_file_batch(opt), InputError);
  opt.scenario_file = a;
  opt.sweeps = {parse_sweep("controller.gain=0.1,0.2")};
  EXPECT_THROW(run_file_batch(opt), InputError);
  EXPECT_EQ(test::read_file(out), before);
}

TEST(Batch, SuccessFallsAsMotionNoiseGrows) {
  // 2-D, m = 4, r = 1: v_max = 4 m/s. U[0, 1] noise drifts the sheep at 0.5 K_n sqrt(2) on average.
  TempDir dir("noise");
  const std::string sc = dir.file("s.json"), out = dir.file("r.jsonl");
  test::write_file(sc, test::small_scenario(80.0, 11));
  FileBatch opt;
  opt.scenario_file = sc;
  opt.trials = 10;
  opt.sweeps = {parse_sweep("herd.noise.motion=0,3,6")};
  opt.output = out;
  run_file_batch(opt);
  SummaryOptions so;
  so.success = parse_success_rule("held");
  const json s = summarize(read_results(out).trials, so);
  ASSERT_EQ(s["groups"].size(), 3u);
  const double r0 = s["groups"][0]["success_rate"], r1 = s["groups"][1]["success_rate"],
               r2 = s["groups"][2]["success_rate"];
  EXPECT_EQ(s["groups"][0]["parameters"]["herd.noise.motion"], 0);
  EXPECT_DOUBLE_EQ(r0, 1.0);
  EXPECT_GE(r0, r1);
  EXPECT_GE(r1, r2);
  EXPECT_DOUBLE_EQ(r2, 0.0);
  EXPECT_EQ(s["groups"][0]["time_to_goal"]["n"], 10);
}

TEST(Summary, GroupsByKeyAndRejectsUnknownKeys) {
  std::vector<json> trials;
  for (int i = 0; i < 4; ++i)
    trials.push_back({{"trial", i},
                      {"parameters", {{"a", i % 2}, {"b", "x"}}},
                      {"status", i < 3 ? "reached_goal" : "timeout"},
                      {"time_to_goal", i < 3 ? json(10.0 + i) : json(nullptr)},
                      {"final_offset_distance", 0.05 * i}});
  SummaryOptions so;
  so.by = {"a"};
  const json s = summarize(trials, so);
  ASSERT_EQ(s["groups"].size(), 2u);
  EXPECT_EQ(s["groups"][0]["successes"], 2);  // a = 0: trials 0 and 2
  EXPECT_EQ(s["groups"][1]["successes"], 1);  // a = 1: trials 1 and 3
  EXPECT_DOUBLE_EQ(s["groups"][0]["time_to_goal"]["median"].get<double>(), 11.0);
  so.success = parse_success_rule("within:0.07");
  EXPECT_EQ(summarize(trials, so)["groups"][1]["successes"], 1);  // 0.05 yes, 0.15 no
  so.by = {"c"};
  EXPECT_THROW(summarize(trials, so), InputError);
  so.by = {};
  EXPECT_EQ(summarize(trials, so)["by"].size(), 2u);
  EXPECT_NE(summary_table(s).find("wilson95"), std::string::npos);
  EXPECT_NE(summary_csv(s).find("wilson95_lo"), std::string::npos);
}

}  // namespace
}  // namespace herd::mission
