// Typed records of batches (docs/batch.md "Typed records"): a batch header line (BatchHeader), a trial line (TrialRecord), one group of
// `herd summarize` (Summary) and one row of `herd compare` (CompareCell). Each has one JSON form: to_json writes
// it (keys sorted, as every herd JSON), from_json reads it back (InputError naming file, key and rule), and
// from_json(to_json(x)) == x (the operator== of the three records compares their JSON texts). Keys a record does
// not know are ignored by from_json and never written.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace herd::mission {

//! Why a mission stopped before its closed loop (result.failure).
struct TrialFailure {
  std::string stage;    //!< plan, start or approach
  std::string reason;   //!< machine-readable cause
  std::string message;  //!< one line for people
  bool operator==(const TrialFailure& o) const { return stage == o.stage && reason == o.reason && message == o.message; }
};

//! Collision and contact counts of a run.
struct TrialCollisions {
  std::optional<std::uint64_t> herd, herders;                //!< at the end of a monitored run
  std::optional<std::uint64_t> herder_herder, herder_sheep;  //!< body contacts begun, in every run that ran
  bool operator==(const TrialCollisions& o) const {
    return herd == o.herd && herders == o.herders && herder_herder == o.herder_herder && herder_sheep == o.herder_sheep;
  }
};

//! Smallest clearances of a monitored run [m]; nullopt (null): none measured.
struct TrialClearance {
  std::optional<double> herd, herders;
  bool operator==(const TrialClearance& o) const { return herd == o.herd && herders == o.herders; }
};

//! ||p||(t) samples (`herd batch --trajectory`).
struct TrialTrajectory {
  std::optional<double> sample_interval;  //!< [s]
  std::vector<double> t;                  //!< [s]
  std::vector<double> offset_distance;    //!< [m], one per t (NaN: null)
  bool operator==(const TrialTrajectory& o) const {
    return sample_interval == o.sample_interval && t == o.t && offset_distance == o.offset_distance;
  }
};

//! The goal held at the end under each success rule (`herd compare`, BatchSpec::success_flags).
struct TrialHeld {
  bool center{false}, all{false};
  bool operator==(const TrialHeld& o) const { return center == o.center && all == o.all; }
};

//! The first line of a batch results file: what its trials ran. Every key is required; schema is "herd.batch/1".
struct BatchHeader {
  std::string schema{"herd.batch/1"};
  std::string fingerprint;                                //!< scenario_fingerprint() of `scenario`
  std::string scenario_file;                              //!< the scenario file as `herd batch` was given it
  nlohmann::json scenario = nlohmann::json::object();     //!< the scenario JSON as read (before sweeps and seeds)
  std::vector<std::string> sweep_keys;                    //!< the swept dotted keys, sorted
  bool operator==(const BatchHeader& o) const;
};

//! One trial line of a batch results file (herd.batch/1). Required: trial, status; the rest as a run has it.
struct TrialRecord {
  std::uint64_t trial{0};                            //!< index within its sweep combination
  std::optional<std::uint64_t> seed;                 //!< the trial's simulation.seed
  nlohmann::json parameters = nlohmann::json::object();  //!< {swept key: value}
  std::string status;                                //!< simulation.status, or plan_failed / start_blocked / ...
  std::optional<TrialFailure> failure;               //!< when a stage stopped the mission
  std::optional<std::string> reason;
  std::optional<double> time_to_goal;                //!< [s]; null when the goal was not reached (always written)
  std::optional<double> final_goal_distance;         //!< [m]
  std::optional<double> final_offset_distance, min_offset_distance, max_spread;  //!< [m], when the loop ran
  std::optional<double> min_herder_separation, mean_herder_distance;           //!< [m]
  std::optional<double> simulated_time;              //!< [s]
  std::optional<std::uint64_t> steps;
  std::optional<TrialCollisions> collisions;
  std::optional<TrialClearance> min_clearance;       //!< monitored runs
  std::optional<std::uint64_t> safety_interventions; //!< vehicle features on (docs/vehicles.md)
  std::optional<TrialTrajectory> trajectory;
  std::optional<TrialHeld> held;
  std::optional<double> wall_time;                   //!< [s] (`--timing`)
  bool operator==(const TrialRecord& o) const;
};

//! Quantiles of one metric over a group's trials (keys absent when n = 0).
struct MetricStats {
  std::uint64_t n{0};
  std::optional<double> min, q10, q25, median, q75, q90, max;
  bool operator==(const MetricStats& o) const;
};

//! One group of `herd summarize` (herd.summary/1 "groups"): the trials sharing the values of the --by keys.
struct Summary {
  nlohmann::json parameters = nlohmann::json::object();  //!< {by key: value}
  std::uint64_t n{0}, successes{0}, held{0}, reached{0};
  double success_rate{0.0};
  std::vector<double> wilson95;                        //!< [lo, hi]
  std::map<std::string, std::uint64_t> status;         //!< trials per status
  MetricStats time_to_goal, final_offset_distance, final_goal_distance, min_offset_distance;
  bool operator==(const Summary& o) const;
};

//! A success count with its rate and Wilson 95 % interval.
struct SuccessRate {
  std::uint64_t successes{0};
  double rate{0.0};
  std::vector<double> wilson95;  //!< [lo, hi]
  bool operator==(const SuccessRate& o) const { return successes == o.successes && rate == o.rate && wilson95 == o.wilson95; }
};

//! One row of `herd compare` (herd.compare/1 "rows"): a scenario with a strategy and a herd model.
struct CompareCell {
  std::string scenario, strategy, herd_model;
  std::uint64_t trials{0};
  SuccessRate success_center, success_all;
  std::map<std::string, std::uint64_t> status;  //!< trials per status
  std::optional<double> time_to_goal_median;    //!< [s]; null when none reached the goal (always written)
  std::optional<double> herder_distance_mean;   //!< [m]; null when no trial ran
  std::optional<double> max_spread_median;      //!< [m]
  std::optional<double> min_clearance_herd;     //!< [m]
  bool operator==(const CompareCell& o) const;
};

nlohmann::json to_json(const BatchHeader& h);
nlohmann::json to_json(const TrialRecord& r);
nlohmann::json to_json(const Summary& s);
nlohmann::json to_json(const CompareCell& c);
//! Reads a record; the InputError of a missing or mistyped key names `where` ("FILE:LINE") as its file and
//! `prefix` + the key (e.g. prefix "rows[2]." gives key "rows[2].success_all.rate").
//! A header also refuses a schema other than "herd.batch/1".
BatchHeader batch_header_from_json(const nlohmann::json& j, const std::string& where = "", const std::string& prefix = "");
TrialRecord trial_record_from_json(const nlohmann::json& j, const std::string& where = "", const std::string& prefix = "");
Summary summary_from_json(const nlohmann::json& j, const std::string& where = "", const std::string& prefix = "");
CompareCell compare_cell_from_json(const nlohmann::json& j, const std::string& where = "", const std::string& prefix = "");

}  // namespace herd::mission
