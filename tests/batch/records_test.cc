// The typed records of batches (herd/mission/records.h): one JSON form each, read back unchanged, strict readers,
// and the writers' output byte-identical to the golden files in data/golden/. Regenerate those (after a deliberate
// change of the simulation) from the scenario folder with HERD the herd binary and G this test's data/golden:
//   b() { HERD batch $1 -n $2 -j 1 -q -o /tmp/$3 "${@:4}" && tail -n +2 /tmp/$3 > G/$3.jsonl; }
//   b fig5.json 2 fig5 --sweep herd.noise.motion=0,1; b gate-too-narrow.json 1 narrow
//   b gate-approach.json 1 gate; b m3pi-experiment.json 1 m3pi
//   then in G: summarize fig5.jsonl --format json -o fig5.summary.json; --format csv --success within:0.5
//   -o fig5.summary.csv; --format table --success reached -o fig5.summary.txt; compare experiment.json --jobs 1
//   -o cmp (compare.json, compare.md, and the sorted trial lines of cmp/fig5--strombom--potential.jsonl as
//   compare-cell.jsonl).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <functional>

#include "herd/core/error.h"
#include "herd/mission/batch.h"
#include "herd/mission/io.h"
#include "herd/mission/records.h"
#include "herd/mission/result.h"
#include "herd/mission/results_file.h"
#include "mission/internal/outcome_fields.h"
#include "test_support.h"

namespace herd::mission {
namespace {
using nlohmann::json;
namespace test = herd::app::test;

const std::string kGolden = std::string(HERD_TEST_DIR) + "/data/golden/";
const std::string kScenarios = std::string(HERD_DATA_DIR) + "/scenarios/";

std::vector<json> golden_lines(const std::string& name) {
  std::vector<json> out;
  for (const auto& l : test::lines_of(kGolden + name)) out.push_back(json::parse(l));
  return out;
}

// Every trial line the golden files hold: sweeps, a plan failure, a monitored run, vehicles, success flags.
std::vector<json> all_golden_trials() {
  std::vector<json> out;
  for (const char* f : {"fig5.jsonl", "narrow.jsonl", "gate.jsonl", "m3pi.jsonl", "compare-cell.jsonl"})
    for (json& l : golden_lines(f)) out.push_back(std::move(l));
  return out;
}

// Runs `spec` on one thread into memory: the header and the trial lines.
MemorySink run_in_memory(const BatchSpec& spec) {
  MemorySink sink;
  WorldCache worlds;
  BatchControl control;
  control.jobs = 1;
  run_batch(spec, sink, worlds, control);
  return sink;
}

// A real small batch in memory with every optional part on: trajectory, success flags, wall time.
std::vector<json> memory_batch() {
  BatchSpec spec;
  spec.scenario = read_scenario_file(kScenarios + "fig5.json");
  spec.scenario_file = kScenarios + "fig5.json";
  spec.trials = 2;
  spec.trajectory = spec.timing = spec.success_flags = true;
  spec.sweeps.push_back(parse_sweep("herd.noise.motion=0,1"));
  return run_in_memory(spec).lines;
}

TEST(Records, EveryKeyOfARealTrialLineIsAFieldOfTrialRecord) {
  std::vector<json> lines = all_golden_trials();
  for (json& l : memory_batch()) lines.push_back(std::move(l));
  ASSERT_GE(lines.size(), 13u);
  for (const json& line : lines) {
    const json back = to_json(trial_record_from_json(line, "line"));
    for (auto it = line.begin(); it != line.end(); ++it)
      EXPECT_TRUE(back.contains(it.key())) << "TrialRecord does not know the key '" << it.key() << "'";
    EXPECT_EQ(back.dump(), line.dump());  // every value read back and written the same, byte for byte
  }
}

TEST(Records, TrialRecordsRoundTrip) {
  bool failure = false, clearance = false, vehicles = false, trajectory = false, held = false;
  std::vector<json> lines = all_golden_trials();
  for (json& l : memory_batch()) lines.push_back(std::move(l));
  for (const json& line : lines) {
    const TrialRecord r = trial_record_from_json(line, "line");
    EXPECT_EQ(trial_record_from_json(to_json(r)), r);
    EXPECT_EQ(r.status, line["status"].get<std::string>());
    EXPECT_EQ(r.seed, line["seed"].get<std::uint64_t>());
    failure |= r.failure.has_value();
    clearance |= r.min_clearance.has_value();
    vehicles |= r.safety_interventions.has_value();
    trajectory |= r.trajectory && !r.trajectory->t.empty() && r.wall_time.has_value();
    held |= r.held.has_value();
  }
  EXPECT_TRUE(failure && clearance && vehicles && trajectory && held) << "the lines lack a part of TrialRecord";
}

TEST(Records, TheWriterOfATrialLineIsTheType) {
  // batch_line is to_json of trial_record: a key written by hand beside the type would differ here.
  const std::vector<json> lines = memory_batch();
  TrialRecord r = trial_record_from_json(lines.front());
  r.reason = "x";
  EXPECT_EQ(to_json(r)["reason"], "x");
  r.time_to_goal.reset();
  EXPECT_TRUE(to_json(r)["time_to_goal"].is_null());  // written as null, never left out
  r.collisions.reset();
  EXPECT_FALSE(to_json(r).contains("collisions"));
}

// The InputError of reading `j`, or a failure when there is none.
Error refusal(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return Error(Error::Kind::kInput, "", "", "none");
}

TEST(Records, ReadersRefuseAMissingOrMistypedKeyNamingIt) {
  const json line = golden_lines("gate.jsonl").front();
  struct Case {
    const char* key;  // dotted
    json value;       // null: the key removed
    const char* rule;
  };
  const std::vector<Case> cases = {
      {"status", nullptr, "is required"},
      {"trial", nullptr, "is required"},
      {"trial", -1, "must be a non-negative integer"},
      {"seed", "7", "must be a non-negative integer"},
      {"parameters", json::array(), "must be an object"},
      {"time_to_goal", "soon", "must be a number or null"},
      {"collisions.herd", 1.5, "must be a non-negative integer"},
      {"min_clearance.herders", true, "must be a number or null"},
      {"collisions", 3, "must be a JSON object"},
  };
  for (const Case& c : cases) {
    json bad = line;
    std::string path = c.key;
    std::replace(path.begin(), path.end(), '.', '/');
    const json::json_pointer p("/" + path);
    if (c.value.is_null()) bad.at(p.parent_pointer()).erase(p.back());
    else bad[p] = c.value;
    const Error e = refusal([&] { trial_record_from_json(bad, "r.jsonl:2"); });
    EXPECT_EQ(e.file(), "r.jsonl:2");
    EXPECT_EQ(e.key(), c.key);
    EXPECT_EQ(e.rule(), c.rule) << c.key;
  }
  json summary = json::parse(test::read_file(kGolden + "fig5.summary.json"))["groups"][0];
  summary["time_to_goal"]["median"] = "x";
  const Error s = refusal([&] { summary_from_json(summary, "s.json", "groups[0]."); });
  EXPECT_EQ(s.key(), "groups[0].time_to_goal.median");
  json cell = json::parse(test::read_file(kGolden + "compare.json"))["rows"][1];
  cell["success_all"].erase("wilson95");
  const Error c = refusal([&] { compare_cell_from_json(cell, "compare.json", "rows[1]."); });
  EXPECT_EQ(c.key(), "rows[1].success_all.wilson95");
  EXPECT_EQ(c.rule(), "is required");
}

// The header line of a real batch is a BatchHeader: written by it, read back to itself byte for byte.
TEST(Records, TheBatchHeaderIsTheTypeAndReadsBack) {
  BatchSpec spec;
  spec.scenario = read_scenario_file(kScenarios + "fig5.json");
  spec.scenario_file = "fig5.json";
  spec.trials = 1;
  spec.sweeps.push_back(parse_sweep("herd.noise.motion=0"));
  spec.sweeps.push_back(parse_sweep("goal.tolerance=0.5"));
  const MemorySink sink = run_in_memory(spec);
  const BatchHeader h = batch_header_from_json(sink.header, "r.jsonl:1");
  EXPECT_EQ(h.scenario_file, "fig5.json");
  EXPECT_EQ(h.scenario, spec.scenario);
  EXPECT_EQ(h.fingerprint, scenario_fingerprint(spec.scenario));
  EXPECT_EQ(h.sweep_keys, (std::vector<std::string>{"goal.tolerance", "herd.noise.motion"}));
  EXPECT_EQ(to_json(h).dump(), sink.header.dump());
  EXPECT_EQ(batch_header_from_json(to_json(h)), h);
}

// A header missing a key, with a mistyped one or another schema is refused naming file:line, key and rule.
TEST(Records, TheBatchHeaderReaderRefusesAMissingOrMistypedKey) {
  const json good = to_json(BatchHeader{"herd.batch/1", "fnv1a64:0", "s.json", json::object(), {"a.b"}});
  struct Case {
    const char* key;
    json value;  // null: the key removed
    const char* rule;
  };
  const std::vector<Case> cases = {
      {"fingerprint", nullptr, "is required"},
      {"scenario_file", nullptr, "is required"},
      {"scenario", nullptr, "is required"},
      {"sweep_keys", nullptr, "is required"},
      {"fingerprint", 12345, "must be a string"},
      {"scenario_file", json::array({1}), "must be a string"},
      {"scenario", "x", "must be an object"},
      {"sweep_keys", "x", "must be an array of strings"},
      {"sweep_keys", json::array({1}), "must be an array of strings"},
  };
  for (const Case& c : cases) {
    json bad = good;
    if (c.value.is_null()) bad.erase(c.key);
    else bad[c.key] = c.value;
    // Through the results-file reader: the header is line 1.
    const Error e = refusal([&] { parse_results(bad.dump() + "\n", "r.jsonl"); });
    EXPECT_EQ(e.file(), "r.jsonl:1");
    EXPECT_EQ(e.key(), c.key);
    EXPECT_EQ(e.rule(), c.rule) << c.key;
  }
  json other = good;
  other["schema"] = "herd.batch/2";
  const Error s = refusal([&] { batch_header_from_json(other, "r.jsonl:1"); });
  EXPECT_EQ(s.key(), "schema");
  EXPECT_EQ(s.rule(), "must be \"herd.batch/1\", got \"herd.batch/2\"");
}

TEST(Records, SummariesAndCompareCellsRoundTrip) {
  const json summary = json::parse(test::read_file(kGolden + "fig5.summary.json"));
  ASSERT_EQ(summary["groups"].size(), 2u);
  for (const json& g : summary["groups"]) {
    const Summary s = summary_from_json(g);
    EXPECT_EQ(to_json(s).dump(), g.dump());
    EXPECT_EQ(summary_from_json(to_json(s)), s);
    EXPECT_EQ(s.n, 2u);
    EXPECT_EQ(s.time_to_goal.median.has_value(), s.time_to_goal.n > 0);
  }
  const json table = json::parse(test::read_file(kGolden + "compare.json"));
  ASSERT_EQ(table["rows"].size(), 2u);
  for (const json& row : table["rows"]) {
    const CompareCell c = compare_cell_from_json(row);
    EXPECT_EQ(to_json(c).dump(), row.dump());
    EXPECT_EQ(compare_cell_from_json(to_json(c)), c);
    EXPECT_EQ(c.trials, 2u);
  }
}

// Runs `herd ARGS` in `dir`; returns the exit code.
int herd_in(const std::string& dir, const std::string& args) {
  const std::string cmd = "cd '" + dir + "' && '" + HERD_BIN + "' " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// The trial lines of results file `path` (its header dropped), as text.
std::string trial_text(const std::string& path) {
  std::string text;
  for (const auto& l : test::lines_of(path))
    if (l.rfind("{\"fingerprint\"", 0) != 0) text += l + "\n";
  return text;
}

TEST(Records, BatchLinesSummariesAndCompareTablesAreByteIdenticalToTheGoldenFiles) {
  test::TempDir dir("records_golden");
  const std::string out = dir.file("");
  auto batch = [&](const std::string& scenario, const std::string& name, const std::string& more) {
    ASSERT_EQ(herd_in(kScenarios, "batch " + scenario + " -j 1 -q -o '" + out + name + ".jsonl' " + more), 0);
    EXPECT_EQ(trial_text(out + name + ".jsonl"), test::read_file(kGolden + name + ".jsonl")) << name;
  };
  batch("fig5.json", "fig5", "-n 2 --sweep herd.noise.motion=0,1");
  batch("gate-too-narrow.json", "narrow", "-n 1");
  batch("gate-approach.json", "gate", "-n 1");
  batch("m3pi-experiment.json", "m3pi", "-n 1");
  for (const std::string& s : {std::string("json"), std::string("csv --success within:0.5"),
                               std::string("table --success reached")}) {
    const std::string ext = s.substr(0, s.find(' ')) == "table" ? "txt" : s.substr(0, s.find(' '));
    ASSERT_EQ(herd_in(out, "summarize fig5.jsonl -o s." + ext + " --format " + s), 0);
    EXPECT_EQ(test::read_file(out + "s." + ext), test::read_file(kGolden + "fig5.summary." + ext)) << s;
  }
  ASSERT_EQ(herd_in(out, "compare '" + kGolden + "experiment.json' --jobs 1 -o cmp"), 0);
  EXPECT_EQ(test::read_file(out + "cmp/compare.json"), test::read_file(kGolden + "compare.json"));
  EXPECT_EQ(test::read_file(out + "cmp/compare.md"), test::read_file(kGolden + "compare.md"));
  EXPECT_EQ(test::sorted_trial_lines(out + "cmp/fig5--strombom--potential.jsonl"),
            test::lines_of(kGolden + "compare-cell.jsonl"));
}

TEST(Records, EveryOutcomeFigureOfAResultIsWrittenAndReadBack) {
  // Strombom's strategy, sliding walls and vehicles turn on every conditional figure of outcome_fields.h.
  for (const char* name : {"strombom-20.json", "large-herd-gate.json", "m3pi-experiment.json"}) {
    Result r;
    r.scenario = parse_scenario(read_scenario_file(kScenarios + name), kScenarios + name);
    SimulationReport s;
    s.started = true;
    double x = 0.5;
    for (const auto& n : outcome_fields::kNumbers) s.outcome.*n.member = x += 1.25;  // distinct per figure
    std::size_t k = 3;
    for (const auto& c : outcome_fields::kCounts) s.outcome.*c.member = k += 2;
    r.simulation = s;
    const json j = to_json(r);
    const Result back = result_from_json(j, name);
    ASSERT_TRUE(back.simulation.has_value());
    for (const auto& n : outcome_fields::kNumbers)
      EXPECT_EQ(back.simulation->outcome.*n.member, s.outcome.*n.member) << name << " " << n.key;
    for (const auto& c : outcome_fields::kCounts) {
      const bool on = outcome_fields::written(c.when, r.scenario);
      EXPECT_EQ(back.simulation->outcome.*c.member, on ? s.outcome.*c.member : 0u) << name << " " << c.key;
    }
    EXPECT_EQ(to_json(back), j) << name;
  }
}

}  // namespace
}  // namespace herd::mission
