#include "herd/mission/records.h"

#include <tuple>

#include "herd/core/error.h"
#include "mission/internal/record_archive.h"

namespace herd::mission {
using records::Rule;

// The keys of each record, once (docs/batch.md "Typed records"). The visits live in herd::mission so that the
// archives find them by argument-dependent lookup.

HERD_RECORD_FIELDS(BatchHeader) {
  a.field("schema", s.schema);
  a.field("fingerprint", s.fingerprint);
  a.field("scenario_file", s.scenario_file);
  a.field("scenario", s.scenario);
  a.field("sweep_keys", s.sweep_keys);
}

HERD_RECORD_FIELDS(TrialFailure) {
  a.field("stage", s.stage);
  a.field("reason", s.reason);
  a.field("message", s.message);
}

HERD_RECORD_FIELDS(TrialCollisions) {
  a.field("herd", s.herd);
  a.field("herders", s.herders);
  a.field("herder_herder", s.herder_herder);
  a.field("herder_sheep", s.herder_sheep);
}

HERD_RECORD_FIELDS(TrialClearance) {
  a.field("herd", s.herd, Rule::kNull);
  a.field("herders", s.herders, Rule::kNull);
}

HERD_RECORD_FIELDS(TrialTrajectory) {
  a.field("sample_interval", s.sample_interval);
  a.field("t", s.t);
  a.field("offset_distance", s.offset_distance);
}

HERD_RECORD_FIELDS(TrialHeld) {
  a.field("center", s.center);
  a.field("all", s.all);
}

HERD_RECORD_FIELDS(TrialRecord) {
  a.field("trial", s.trial);
  a.field("seed", s.seed);
  a.field("parameters", s.parameters, Rule::kDefaulted);
  a.field("status", s.status);
  a.object("failure", s.failure);
  a.field("reason", s.reason);
  a.field("time_to_goal", s.time_to_goal, Rule::kNull);
  a.field("final_goal_distance", s.final_goal_distance);
  a.field("final_offset_distance", s.final_offset_distance);
  a.field("min_offset_distance", s.min_offset_distance);
  a.field("max_spread", s.max_spread);
  a.field("min_herder_separation", s.min_herder_separation);
  a.field("mean_herder_distance", s.mean_herder_distance);
  a.field("simulated_time", s.simulated_time);
  a.field("steps", s.steps);
  a.object("collisions", s.collisions);
  a.object("min_clearance", s.min_clearance);
  a.field("safety_interventions", s.safety_interventions);
  a.object("trajectory", s.trajectory);
  a.object("held", s.held);
  a.field("wall_time", s.wall_time);
}

HERD_RECORD_FIELDS(MetricStats) {
  a.field("n", s.n);
  a.field("min", s.min);
  a.field("q10", s.q10);
  a.field("q25", s.q25);
  a.field("median", s.median);
  a.field("q75", s.q75);
  a.field("q90", s.q90);
  a.field("max", s.max);
}

HERD_RECORD_FIELDS(Summary) {
  a.field("parameters", s.parameters);
  a.field("n", s.n);
  a.field("successes", s.successes);
  a.field("success_rate", s.success_rate);
  a.field("wilson95", s.wilson95);
  a.field("held", s.held);
  a.field("reached", s.reached);
  a.field("status", s.status);
  a.object("time_to_goal", s.time_to_goal);
  a.object("final_offset_distance", s.final_offset_distance);
  a.object("final_goal_distance", s.final_goal_distance);
  a.object("min_offset_distance", s.min_offset_distance);
}

HERD_RECORD_FIELDS(SuccessRate) {
  a.field("successes", s.successes);
  a.field("rate", s.rate);
  a.field("wilson95", s.wilson95);
}

HERD_RECORD_FIELDS(CompareCell) {
  a.field("scenario", s.scenario);
  a.field("strategy", s.strategy);
  a.field("herd_model", s.herd_model);
  a.field("trials", s.trials);
  a.object("success_center", s.success_center);
  a.object("success_all", s.success_all);
  a.field("status", s.status);
  a.field("time_to_goal_median", s.time_to_goal_median, Rule::kNull);
  a.field("herder_distance_mean", s.herder_distance_mean, Rule::kNull);
  a.field("max_spread_median", s.max_spread_median, Rule::kNull);
  a.field("min_clearance_herd", s.min_clearance_herd, Rule::kNull);
}

namespace {

template <class T>
nlohmann::json write(const T& x) {
  records::RecordWriter w;
  visit(w, x);
  return std::move(w.out);
}

template <class T>
T read(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  T x;
  records::RecordReader r(j, where, prefix);
  visit(r, x);
  return x;
}

// Equal when their JSON texts are: one comparison for every field the visit names (NaN samples, written as null,
// compare equal).
template <class T>
bool same(const T& a, const T& b) {
  return write(a).dump() == write(b).dump();
}

}  // namespace

bool BatchHeader::operator==(const BatchHeader& o) const { return same(*this, o); }
bool TrialRecord::operator==(const TrialRecord& o) const { return same(*this, o); }
bool MetricStats::operator==(const MetricStats& o) const { return same(*this, o); }
bool Summary::operator==(const Summary& o) const { return same(*this, o); }
bool CompareCell::operator==(const CompareCell& o) const { return same(*this, o); }

nlohmann::json to_json(const BatchHeader& h) { return write(h); }
nlohmann::json to_json(const TrialRecord& r) { return write(r); }
nlohmann::json to_json(const Summary& s) { return write(s); }
nlohmann::json to_json(const CompareCell& c) { return write(c); }

BatchHeader batch_header_from_json(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  BatchHeader h = read<BatchHeader>(j, where, prefix);
  if (h.schema != BatchHeader{}.schema)
    throw InputError(where, prefix + "schema", "must be \"" + BatchHeader{}.schema + "\", got " + j.at("schema").dump());
  return h;
}
TrialRecord trial_record_from_json(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  return read<TrialRecord>(j, where, prefix);
}
Summary summary_from_json(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  return read<Summary>(j, where, prefix);
}
CompareCell compare_cell_from_json(const nlohmann::json& j, const std::string& where, const std::string& prefix) {
  return read<CompareCell>(j, where, prefix);
}

}  // namespace herd::mission
