#include "herd/mission/result.h"

#include <cmath>

#include "mission/internal/outcome_fields.h"

namespace herd::mission {
using nlohmann::json;

double round6(double v) {
  // From 1e15 on a double has no digit after the sixth decimal to round (and v * 1e6 could overflow to inf, which
  // JSON cannot hold): kept as it is, so every finite value herd writes reads back.
  if (!(std::abs(v) < 1e15)) return v;
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0.0"
}

json position_json(const control::Vec3& p, int dim) {
  json a = json::array();
  for (int k = 0; k < dim; ++k) a.push_back(round6(p[k]));
  return a;
}

const char* to_string(Stage stage) {
  switch (stage) {
    case Stage::kNone: return "";
    case Stage::kPlan: return "plan";
    case Stage::kStart: return "start";
    case Stage::kApproach: return "approach";
    case Stage::kSimulation: return "simulation";
  }
  return "";
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kExact: return "exact";
    case PlanStatus::kApproximate: return "approximate";
    case PlanStatus::kFailed: return "failed";
    case PlanStatus::kSkipped: return "skipped";
  }
  return "";
}

namespace {

json opt(const std::optional<double>& v) { return v ? json(round6(*v)) : json(nullptr); }

json positions_json(const std::vector<control::Vec3>& ps, int dim) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(position_json(p, dim));
  return a;
}

json rounded(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(round6(x));
  return a;
}

// The sampled trajectory of the closed loop (every sample of every sheep and herder). A result read back from a file
// may lack the optional per-sample arrays (herders, offset point, spread, target): each is written only when it holds
// one entry per sample.
json trajectory_json(const control::Trajectory& tr, double sample_interval, int dim) {
  const std::size_t n = tr.t.size();
  json t = json::array(), herd = json::array(), herders = json::array(), target = json::array();
  for (std::size_t k = 0; k < n; ++k) {
    t.push_back(round6(tr.t[k]));
    herd.push_back(positions_json(tr.herd[k], dim));
    if (tr.herders.size() == n) herders.push_back(positions_json(tr.herders[k], dim));
    if (tr.target.size() == n) target.push_back(tr.target[k]);
  }
  json out = {{"sample_interval", sample_interval}, {"t", t}, {"herd", herd}};
  if (tr.herders.size() == n) out["herders"] = herders;
  if (tr.offset_point.size() == n) out["offset_point"] = positions_json(tr.offset_point, dim);
  if (tr.offset_distance.size() == n) out["offset_distance"] = rounded(tr.offset_distance);
  if (tr.spread.size() == n) out["spread"] = rounded(tr.spread);
  if (tr.target.size() == n) out["target"] = target;
  if (n > 0 && tr.herder_heading.size() == n) {  // vehicles with a heading (docs/vehicles.md)
    json a = json::array();
    for (const auto& row : tr.herder_heading) a.push_back(rounded(row));
    out["herder_heading"] = a;
  }
  if (n > 0 && tr.herder_speed.size() == n) {
    json a = json::array();
    for (const auto& row : tr.herder_speed) a.push_back(rounded(row));
    out["herder_speed"] = a;
  }
  return out;
}

// trajectory.herd_sampling, only when a subset was recorded (herd[k] holds the sheep `indices`, in order).
void add_herd_sampling(const std::vector<std::size_t>& indices, std::size_t herd_size, json* trajectory) {
  if (indices.empty()) return;
  (*trajectory)["herd_sampling"] = {{"mode", "subset"}, {"herd_size", herd_size}, {"indices", indices}};
}

json replan_json(const ReplanEvent& e, int dim) {
  json j = {{"t", round6(e.t)}, {"position", position_json(e.position, dim)}, {"deviation", round6(e.deviation)},
            {"status", e.status}};
  if (e.footprint_radius) j["footprint_radius"] = round6(*e.footprint_radius);
  if (e.length) j["length"] = round6(*e.length);
  if (!e.reason.empty()) j["reason"] = e.reason;
  return j;
}

json approach_json(const ApproachEvent& e) {
  json j = {{"herder", e.herder}, {"t", round6(e.t)}, {"status", e.status}};
  if (e.length) j["length"] = round6(*e.length);
  if (!e.reason.empty()) j["reason"] = e.reason;
  return j;
}

// The map metrics of a monitored run, merged into "simulation".
void add_monitor_json(const SimulationReport& s, const Scenario& sc, json* out) {
  const int dim = sc.model.controller.dimension;
  json& x = *out;
  x["route_deviation"] = {{"max", round6(s.route_deviation.max)},
                          {"mean", round6(s.route_deviation.mean)},
                          {"corridor_tolerance", round6(s.route_deviation.corridor_tolerance)}};
  x["replans"] = json::array();
  for (const auto& e : s.replans) x["replans"].push_back(replan_json(e, dim));
  x["approach"] = json::array();
  for (const auto& e : s.approach) x["approach"].push_back(approach_json(e));
  x["route"] = positions_json(s.route, dim);
  if (s.tracking) {
    const TrackingReport& t = *s.tracking;
    x["tracking"] = {{"bound", round6(t.bound)},           {"corridor_clearance", round6(t.corridor_clearance)},
                     {"lookahead", round6(t.lookahead)},   {"max_deviation", round6(t.max_deviation)},
                     {"holds", t.holds},                    {"lag_bound", round6(t.lag_bound)},
                     {"max_lag", round6(t.max_lag)}};
  }
  if (x.contains("trajectory")) {
    json& tr = x["trajectory"];
    const std::size_t n = tr["t"].size();  // a series read back from a file may be absent: written when complete
    if (s.series.herd_clearance.size() == n) tr["herd_clearance"] = rounded(s.series.herd_clearance);
    if (s.series.herder_clearance.size() == n) tr["herder_clearance"] = rounded(s.series.herder_clearance);
    if (s.series.route_deviation.size() == n) tr["route_deviation"] = rounded(s.series.route_deviation);
  }
}

// simulation.moving_obstacles and simulation.trajectory.moving_obstacles (only with moving obstacles).
void add_moving_json(const MovingReport& m, int dim, json* out) {
  json& x = *out;
  x["moving_obstacles"] = {{"policy", m.avoid ? "avoid" : "ignore"}, {"horizon", round6(m.horizon)},
                           {"braking_distance", round6(m.braking_distance)}, {"footprint", round6(m.footprint)},
                           {"min_clearance", round6(m.min_clearance)}, {"hold_time", round6(m.hold_time)},
                           {"holds", m.holds}, {"hold_travel", round6(m.hold_travel)}};
  if (m.contact)
    x["moving_obstacles"]["contact"] = {{"obstacle", m.contact->obstacle}, {"body", m.contact->body},
                                        {"t", round6(m.contact->t)}, {"clearance", round6(m.contact->clearance)}};
  if (!x.contains("trajectory") || m.positions.size() != x["trajectory"]["t"].size()) return;
  json a = json::array();
  for (const auto& row : m.positions) a.push_back(positions_json(row, dim));
  x["trajectory"]["moving_obstacles"] = a;
}

}  // namespace

json to_json(const PlanReport& p, int dim) {
  json j;
  j["status"] = to_string(p.status);
  if (!p.reason.empty()) j["reason"] = p.reason;
  if (p.status == PlanStatus::kSkipped) {
    j["waypoints"] = positions_json(p.waypoints, dim);
  } else {
    j["algorithm"] = p.algorithm;
    if (p.planning_time) j["planning_time"] = *p.planning_time;
    if (p.timing) {
      const PlanTimingReport& t = *p.timing;
      j["timing"] = {{"read", t.read},     {"distance_field", t.distance_field}, {"search", t.search},
                     {"improve", t.improve}, {"solve", t.solve},                 {"verify", t.verify},
                     {"analysis", t.analysis}};
    }
    j["footprint_radius"] = opt(p.footprint_radius);
    j["start_clearance"] = opt(p.start_clearance);
    j["goal_clearance"] = opt(p.goal_clearance);
    if (!p.message.empty()) j["message"] = p.message;
    if (p.status != PlanStatus::kFailed) {
      j["length"] = opt(p.length);
      j["min_clearance"] = p.min_clearance && std::isfinite(*p.min_clearance) ? json(round6(*p.min_clearance)) : json(nullptr);
      j["waypoints"] = positions_json(p.waypoints, dim);
    }
  }
  if (p.max_feasible_footprint) j["max_feasible_footprint"] = round6(*p.max_feasible_footprint);
  if (p.bottleneck) j["bottleneck"] = position_json(*p.bottleneck, dim);
  if (!p.start_check.empty()) j["start_check"] = p.start_check;
  if (!p.approach_failure.empty()) j["approach_failure"] = p.approach_failure;
  return j;
}

json to_json(const SimulationReport& s, const Scenario& sc) {
  const control::Outcome& o = s.outcome;
  json j;
  j["status"] = control::to_string(o.status);
  if (!o.reason.empty()) j["reason"] = o.reason;
  if (!s.started) return j;  // the start check failed: the loop never ran
  j["time_to_goal"] = opt(o.time_to_goal);
  for (const auto& n : outcome_fields::kNumbers) j[n.key] = round6(o.*n.member);
  j["collisions"] = {{"herd", s.collisions.herd_collisions}, {"herders", s.collisions.herder_collisions}};
  j["min_clearance"] = {{"herd", opt(s.collisions.herd_clearance)}, {"herders", opt(s.collisions.herder_clearance)}};
  j["herder_distance"] = rounded(o.herder_distance);
  if (sc.model.controller.strategy == control::StrategyKind::kStrombom) j["strategy"]["name"] = "strombom";
  for (const auto& c : outcome_fields::kCounts) {
    if (!outcome_fields::written(c.when, sc)) continue;
    if (c.parent) j[c.parent][c.key] = o.*c.member;
    else j[c.key] = o.*c.member;
  }
  if (sc.model.sim.record_trajectory) {
    j["trajectory"] = trajectory_json(o.trajectory, sc.model.sim.sample_interval, sc.model.controller.dimension);
    add_herd_sampling(sc.model.sim.herd_sample, sc.sheep.size(), &j["trajectory"]);
  }
  if (s.monitored) add_monitor_json(s, sc, &j);
  if (s.moving) add_moving_json(*s.moving, sc.model.controller.dimension, &j);
  return j;
}

json to_json(const Result& r) {
  json j;
  j["schema"] = "herd.result/1";
  j["scenario"] = to_json(r.scenario);
  j["scenario_file"] = r.scenario.file;  // map.file is relative to this file's folder
  j["plan"] = to_json(r.plan, r.scenario.model.controller.dimension);
  if (r.simulation) j["simulation"] = to_json(*r.simulation, r.scenario);
  if (r.failure.stage != Stage::kNone)
    j["failure"] = {{"stage", to_string(r.failure.stage)}, {"reason", r.failure.reason}, {"message", r.failure.message}};
  j["warnings"] = r.scenario.warnings;
  if (r.timing) {
    json t = {{"load", r.timing->load}};
    if (r.timing->plan) t["plan"] = *r.timing->plan;
    if (r.timing->simulate) t["simulate"] = *r.timing->simulate;
    j["timing"] = t;
  }
  return j;
}

std::string dump_result(const json& result) { return result.dump(1) + "\n"; }

}  // namespace herd::mission
