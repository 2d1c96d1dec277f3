#include "apps/result.h"

#include <cmath>

namespace herd::app {
using nlohmann::json;

double round6(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0.0"
}

json position_json(const control::Vec3& p, int dim) {
  json a = json::array();
  for (int k = 0; k < dim; ++k) a.push_back(round6(p[k]));
  return a;
}

namespace {
json opt(const std::optional<double>& v) { return v ? json(round6(*v)) : json(nullptr); }
}  // namespace

json simulation_json(const Scenario& sc, const control::Outcome& o, const CollisionSummary& c) {
  const int dim = sc.model.controller.dimension;
  json s;
  s["status"] = control::to_string(o.status);
  if (!o.reason.empty()) s["reason"] = o.reason;
  s["time_to_goal"] = opt(o.time_to_goal);
  s["final_goal_distance"] = round6(o.final_goal_distance);
  s["final_offset_distance"] = round6(o.final_offset_distance);
  s["min_offset_distance"] = round6(o.min_offset_distance);
  s["simulated_time"] = round6(o.time);
  s["steps"] = o.steps;
  s["collisions"] = {{"herd", c.herd_collisions}, {"herders", c.herder_collisions}};
  s["min_clearance"] = {{"herd", opt(c.herd_clearance)}, {"herders", opt(c.herder_clearance)}};
  s["min_herder_separation"] = round6(o.min_herder_separation);
  json dist = json::array();
  for (double d : o.herder_distance) dist.push_back(round6(d));
  s["herder_distance"] = dist;
  s["max_spread"] = round6(o.max_spread);
  if (sc.model.sim.record_trajectory) {
    const control::Trajectory& tr = o.trajectory;
    json t = json::array(), herd = json::array(), herders = json::array(), op = json::array(), od = json::array(),
         spread = json::array(), target = json::array();
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      t.push_back(round6(tr.t[k]));
      json hk = json::array(), dk = json::array();
      for (const auto& p : tr.herd[k]) hk.push_back(position_json(p, dim));
      for (const auto& p : tr.herders[k]) dk.push_back(position_json(p, dim));
      herd.push_back(std::move(hk));
      herders.push_back(std::move(dk));
      op.push_back(position_json(tr.offset_point[k], dim));
      od.push_back(round6(tr.offset_distance[k]));
      spread.push_back(round6(tr.spread[k]));
      target.push_back(tr.target[k]);
    }
    s["trajectory"] = {{"sample_interval", sc.model.sim.sample_interval},
                       {"t", t},
                       {"herd", herd},
                       {"herders", herders},
                       {"offset_point", op},
                       {"offset_distance", od},
                       {"spread", spread},
                       {"target", target}};
  }
  return s;
}

json skipped_plan_json(const Scenario& sc, const std::string& reason) {
  const int dim = sc.model.controller.dimension;
  json wps = json::array();
  for (const auto& w : sc.mission.waypoints) wps.push_back(position_json(w, dim));
  wps.push_back(position_json(sc.mission.goal, dim));
  return {{"status", "skipped"}, {"reason", reason}, {"waypoints", wps}};
}

json result_json(const Scenario& sc, const json& plan, const std::optional<json>& simulation) {
  json r;
  r["schema"] = "herd.result/1";
  r["scenario"] = to_json(sc);
  r["scenario_file"] = sc.file;  // map.file is relative to this file's folder
  r["plan"] = plan;
  if (simulation) r["simulation"] = *simulation;
  r["warnings"] = sc.warnings;
  return r;
}

std::string dump_result(const json& result) { return result.dump(1) + "\n"; }

}  // namespace herd::app
