// Monte-Carlo batches as a library call (`herd batch`, Python's herd.batch): trials of run_mission over the
// cartesian product of sweep values, results to a sink (the JSONL file of docs/batch.md, or memory).
//
// Trial i of any sweep combination uses the seed trial_seed(scenario seed, i), so each results line depends only
// on (scenario, sweep values, trial index): not on the job count, on sharding, on the order of the work, nor on an
// interrupted earlier run.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "herd/mission/records.h"
#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "herd/mission/scenario.h"

namespace herd::mission {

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

//! A trial's scenario JSON: the scenario with the trial's seed (simulation.seed), the trajectory switch
//! (simulation.record_trajectory), then the sweep values (dotted keys). `herd view` re-runs a trial with it.
nlohmann::json trial_scenario_json(const nlohmann::json& scenario, const nlohmann::json& parameters,
                                   std::uint64_t seed, bool trajectory);

//! A result's status (a batch line's "status", Python's Result.status): the stage that stopped the mission
//! (plan_failed, start_blocked, approach_failed), else simulation.status when the loop ran, else the plan's status.
std::string result_status(const Result& r);

//! Seed of trial `trial` of a batch of a scenario with seed `scenario_seed` (53 bits, so JSON keeps it exact).
std::uint64_t trial_seed(std::uint64_t scenario_seed, std::uint64_t trial);

//! 64-bit FNV-1a fingerprint of a scenario JSON (canonical dump), as "fnv1a64:<16 hex digits>".
std::string scenario_fingerprint(const nlohmann::json& scenario);

//! Key of a trial line: parameters and trial index ("{...}#i").
std::string trial_key(const nlohmann::json& line);

//! Where trial lines go. Lines arrive one at a time (the batch holds a lock around write()).
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  //! Before any trial runs: `header` is the batch's herd.batch/1 header line. Returns the trial keys
  //! (trial_key) already recorded, which the batch skips (resume). Throws InputError when the sink holds
  //! another batch's results.
  virtual std::set<std::string> open(const nlohmann::json& header) = 0;
  //! One finished trial. Throws EnvironmentError when it cannot be recorded.
  virtual void write(const nlohmann::json& line) = 0;
  //! After the last trial (also after a failure or cancellation): flush what was written.
  virtual void close() {}
};

//! Keeps the lines in memory (`lines`, in completion order).
class MemorySink : public ResultSink {
 public:
  std::set<std::string> open(const nlohmann::json& header) override;
  void write(const nlohmann::json& line) override;
  nlohmann::json header;
  std::vector<nlohmann::json> lines;
};

//! A batch: the scenario, how many trials, the sweeps.
struct BatchSpec {
  nlohmann::json scenario;          //!< scenario JSON (as read from its file)
  std::string scenario_file;        //!< where it came from: map paths are relative to its folder
  int trials{1};                    //!< N: trials 0..N-1 per sweep combination
  std::vector<SweepAxis> sweeps;    //!< cartesian product (first axis slowest)
  Shard shard;                      //!< this process's share of the tasks
  bool trajectory{false};           //!< record t and offset_distance samples in each line
  bool timing{false};               //!< add wall_time [s] to each line (lines then differ between runs)
  //! add "held": {"center", "all"}: the goal held at the end under each success rule (`herd compare`)
  bool success_flags{false};
};

//! How to run it.
struct BatchControl {
  int jobs{0};  //!< worker threads; 0 = hardware threads
  //! Called after each finished trial with (trials done now, trials to run now), from a worker thread.
  std::function<void(std::size_t done, std::size_t total)> progress;
  //! When it becomes true no new trial starts and running ones stop; finished lines stay in the sink.
  const std::atomic<bool>* cancel{nullptr};
};

//! What a batch did.
struct BatchReport {
  std::size_t tasks{0};      //!< combinations x trials in the whole batch
  std::size_t in_shard{0};   //!< of them, in this shard
  std::size_t skipped{0};    //!< already in the sink
  std::size_t ran{0};        //!< run now and written
  bool cancelled{false};     //!< stopped by BatchControl::cancel
  std::vector<std::string> warnings;  //!< scenario warnings (once per distinct text)
};

//! Runs (or resumes) a batch into `sink`, loading worlds through `worlds`. Every sweep combination is checked
//! before anything is written (InputError). Trials run run_mission; a trial whose mission fails is a line with
//! its failure, not an error.
BatchReport run_batch(const BatchSpec& spec, ResultSink& sink, WorldCache& worlds, const BatchControl& control = {});

//! One trial of the batch as its results line: trial, seed, parameters, status (simulation.status when the loop
//! ran, else plan_failed / start_blocked / approach_failed), failure, and the metrics of docs/batch.md.
nlohmann::json run_trial(const BatchSpec& spec, const nlohmann::json& parameters, int trial, WorldCache& worlds,
                         const std::atomic<bool>* cancel = nullptr);

//! The results line of a finished mission, typed (docs/batch.md "Typed records").
TrialRecord trial_record(const Result& result, int trial, std::uint64_t seed, const nlohmann::json& parameters,
                         bool trajectory);
//! The results line of a finished mission: to_json(trial_record(...)).
nlohmann::json batch_line(const Result& result, int trial, std::uint64_t seed, const nlohmann::json& parameters,
                          bool trajectory);

}  // namespace herd::mission
