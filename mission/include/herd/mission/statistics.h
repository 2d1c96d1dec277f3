// Statistics of batch results (`herd summarize`): Wilson intervals, quantiles, per-group summaries, tables.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace herd::mission {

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

}  // namespace herd::mission
