// Monte-Carlo batches (`herd batch`) and their summaries (`herd summarize`); the file formats are in docs/batch.md.
//
// A batch is the cartesian product of the sweep values times the trial indices 0..N-1. Trial i of any sweep
// combination uses the seed trial_seed(scenario seed, i), so each results line depends only on (scenario, sweep
// values, trial index): not on --jobs, on sharding, on the order of the work, nor on an interrupted earlier run.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "apps/result.h"
#include "apps/scenario.h"
#include "control/simulation.h"

namespace herd::app {

//! One `--sweep KEY=V1,V2,...`: a dotted scenario key and its values (JSON values; bare words are strings).
struct SweepAxis {
  std::string key;
  std::vector<nlohmann::json> values;
};

//! `--shard I/N`: this process runs the tasks t with t % N == I (0 <= I < N).
struct Shard {
  int index{0};
  int count{1};
};

//! Parses "KEY=V1,V2,..." (commas inside [] or {} or quotes do not split); throws InputError.
SweepAxis parse_sweep(const std::string& spec);
//! Parses "I/N"; throws InputError.
Shard parse_shard(const std::string& spec);

//! Seed of trial `trial` of a batch of a scenario with seed `scenario_seed` (53 bits, so JSON keeps it exact).
std::uint64_t trial_seed(std::uint64_t scenario_seed, std::uint64_t trial);

//! 64-bit FNV-1a fingerprint of a scenario JSON (canonical dump), as "fnv1a64:<16 hex digits>".
std::string scenario_fingerprint(const nlohmann::json& scenario);

//! What runs one trial of a scenario with a map. The closed loop on maps lives in the `herd run` code, which
//! registers itself here (set_map_trial_runner); until it does, batches of map scenarios fail with InputError.
struct MapTrialResult {
  control::Outcome outcome;
  CollisionSummary collisions;
};
using MapTrialRunner = std::function<MapTrialResult(const Scenario&)>;
void set_map_trial_runner(MapTrialRunner runner);

//! Everything `herd batch` needs.
struct BatchOptions {
  std::string scenario_file;          //!< scenario JSON
  int trials{1};                      //!< N: trials 0..N-1 per sweep combination
  std::vector<SweepAxis> sweeps;      //!< cartesian product
  int jobs{0};                        //!< worker threads; 0 = hardware threads
  Shard shard;                        //!< this process's share of the tasks
  std::string output;                 //!< RESULTS.jsonl (appended to; resumed)
  bool trajectory{false};             //!< record t and offset_distance samples in each line
  bool timing{false};                 //!< add wall_time [s] to each line (lines then differ between runs)
  bool progress{true};                //!< progress bar on stderr when it is a terminal
};

//! What a batch did.
struct BatchReport {
  std::size_t tasks{0};      //!< combinations x trials in the whole batch
  std::size_t in_shard{0};   //!< of them, in this shard
  std::size_t skipped{0};    //!< already in the results file
  std::size_t ran{0};        //!< run now
  std::size_t repaired{0};   //!< bytes of a partial last line discarded
  std::vector<std::string> warnings;  //!< scenario warnings (once per distinct text)
};

//! Runs (or resumes) a batch; throws InputError for bad input, before anything is written.
BatchReport run_batch(const BatchOptions& options);

//! One trial, as its results line (without the trailing newline the file adds). `scenario` is the base
//! scenario JSON; `parameters` maps sweep keys to values.
nlohmann::json run_trial(const nlohmann::json& scenario, const std::string& file, const nlohmann::json& parameters,
                         int trial, bool trajectory, bool timing);

//! A results file read back: header lines ("schema": "herd.batch/1") and trial lines, in file order.
struct ResultsFile {
  std::vector<nlohmann::json> headers;
  std::vector<nlohmann::json> trials;
  std::size_t valid_bytes{0};       //!< length of the well-formed prefix (whole lines)
  bool partial_last_line{false};    //!< the file ended in a line cut short (a killed run)
  bool missing_final_newline{false};//!< the last line is complete JSON but lacks its newline
};

//! Reads a results file. A malformed last line without its newline is reported as partial (not an error);
//! any other malformed line is an InputError naming the file and line.
ResultsFile read_results(const std::string& path);

//! Key of a trial line: parameters and trial index ("{...}#i").
std::string trial_key(const nlohmann::json& line);

//! Merges results files (shards, reruns) into `output`: one header, each trial once, sorted by key.
//! Refuses (InputError) files of different scenarios. Returns the number of trial lines written.
std::size_t merge_results(const std::vector<std::string>& inputs, const std::string& output);

//! Wilson score interval for k successes in n trials.
struct Interval {
  double lo{0.0};
  double hi{0.0};
};
Interval wilson_interval(std::size_t successes, std::size_t n, double z = 1.959963984540054);

//! Quantile q in [0, 1] of sorted values, linear interpolation between order statistics (R type 7).
double quantile(const std::vector<double>& sorted, double q);

//! How `herd summarize` counts a success.
struct SuccessRule {
  enum class Kind { kHeld, kReached, kWithin } kind{Kind::kHeld};
  double distance{0.0};  //!< kWithin: final_offset_distance <= this [m]
};
//! "held" (status reached_goal: at the goal when the run ended), "reached" (time_to_goal not null: the goal
//! was reached at some time), "within:D" (final_offset_distance <= D). Throws InputError.
SuccessRule parse_success_rule(const std::string& spec);

struct SummaryOptions {
  std::vector<std::string> by;   //!< group keys (parameters); empty = every swept key
  SuccessRule success;
};

//! Per-group statistics as JSON {"schema": "herd.summary/1", "by": [...], "groups": [...]}.
nlohmann::json summarize(const std::vector<nlohmann::json>& trials, const SummaryOptions& options);
//! The summary as an aligned text table or CSV.
std::string summary_table(const nlohmann::json& summary);
std::string summary_csv(const nlohmann::json& summary);

}  // namespace herd::app
