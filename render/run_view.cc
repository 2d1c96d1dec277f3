// The view of a typed result: what the pictures draw.
#include "render/run_view.h"

#include <algorithm>
#include <cmath>

#include "render/svg_writer.h"

namespace herd::render::detail {

P to_p(const control::Vec3& v) { return {v.x(), v.y(), v.z()}; }

namespace {

std::vector<P> to_ps(const std::vector<control::Vec3>& vs) {
  std::vector<P> out;
  out.reserve(vs.size());
  for (const auto& v : vs) out.push_back(to_p(v));
  return out;
}

void take_scenario(const mission::Scenario& sc, RunView* r) {
  const control::Model& m = sc.model;
  r->dim = m.controller.dimension;
  r->name = sc.name;
  r->goal = to_p(sc.mission.goal);
  r->tolerance = m.sim.goal_tolerance;
  r->offset = m.controller.offset;
  r->control_radius = m.controller.radius;
  r->herd_body = m.herd.body_radius;
  r->herder_body = m.herders.body_radius;
  r->herd0 = to_ps(sc.sheep);
  r->herders0 = to_ps(sc.herders);
  if (sc.map) {
    r->map_file = sc.map->file;
    r->map_unknown_free = sc.map->unknown_is_free;
  }
  r->scenario_file = sc.file;
  for (const auto& o : sc.moving.obstacles) r->moving_radius.push_back(o.radius);
}

void take_plan(const mission::PlanReport& plan, const mission::Scenario& sc, RunView* r) {
  r->plan_status = mission::to_string(plan.status);
  r->plan_reason = plan.reason;
  r->plan_message = plan.message;
  r->route = to_ps(plan.waypoints);
  if (plan.bottleneck) r->bottleneck = to_p(*plan.bottleneck);
  r->footprint = plan.footprint_radius;
  r->plan_length = plan.length;
  if (plan.min_clearance && std::isfinite(*plan.min_clearance)) r->plan_clearance = plan.min_clearance;
  // No route in the plan: the scenario's own waypoints, then the goal.
  if (r->route.empty() && !sc.mission.waypoints.empty()) {
    r->route = to_ps(sc.mission.waypoints);
    r->route.push_back(r->goal);
  }
}

void take_trajectory(const mission::SimulationReport& sim, RunView* r) {
  const control::Trajectory& tr = sim.outcome.trajectory;
  const std::size_t n = tr.t.size();
  if (n == 0 || tr.herd.size() != n) return;
  r->t = tr.t;
  r->herd.reserve(n);
  for (const auto& h : tr.herd) r->herd.push_back(to_ps(h));
  if (tr.herders.size() == n) {
    r->herders.reserve(n);
    for (const auto& h : tr.herders) r->herders.push_back(to_ps(h));
  }
  if (tr.offset_point.size() == n) r->offset_point = to_ps(tr.offset_point);
  if (tr.offset_distance.size() == n) r->offset_distance = tr.offset_distance;
  if (sim.series.herd_clearance.size() == n) r->clearance.emplace_back("herd clearance", sim.series.herd_clearance);
  if (sim.series.herder_clearance.size() == n)
    r->clearance.emplace_back("herder clearance", sim.series.herder_clearance);
  if (sim.series.route_deviation.size() == n) r->route_deviation = sim.series.route_deviation;
  if (sim.moving && sim.moving->positions.size() == n)
    for (const auto& row : sim.moving->positions) r->moving.push_back(to_ps(row));
}

void take_simulation(const mission::SimulationReport& sim, RunView* r) {
  const control::Outcome& o = sim.outcome;
  r->has_sim = true;
  r->sim_status = control::to_string(o.status);
  r->sim_reason = o.reason;
  r->time_to_goal = o.time_to_goal;
  r->final_goal_distance = o.final_goal_distance;
  r->collisions_herd = sim.collisions.herd_collisions;
  r->collisions_herders = sim.collisions.herder_collisions;
  r->clear_herd = sim.collisions.herd_clearance;
  r->clear_herders = sim.collisions.herder_clearance;
  if (sim.monitored) r->corridor_tolerance = sim.route_deviation.corridor_tolerance;
  std::vector<P> route = to_ps(sim.route);
  if (route != r->route) r->final_route = std::move(route);
  for (const auto& e : sim.replans) r->replans.push_back({e.t, to_p(e.position), e.status, e.footprint_radius});
  take_trajectory(sim, r);
}

}  // namespace

RunView make_run_view(const mission::Result& result) {
  RunView r;
  take_scenario(result.scenario, &r);
  take_plan(result.plan, result.scenario, &r);
  if (result.simulation) take_simulation(*result.simulation, &r);
  return r;
}

P centroid(const std::vector<P>& ps) {
  P c{0.0, 0.0, 0.0};
  if (ps.empty()) return c;
  for (const auto& p : ps)
    for (int k = 0; k < 3; ++k) c[k] += p[k];
  for (int k = 0; k < 3; ++k) c[k] /= static_cast<double>(ps.size());
  return c;
}

std::vector<std::size_t> downsample(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> idx;
  if (n == 0) return idx;
  max_points = std::max<std::size_t>(max_points, 2);
  if (n <= max_points) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  const double step = static_cast<double>(n - 1) / static_cast<double>(max_points - 1);
  for (std::size_t i = 0; i < max_points; ++i) {
    const auto k = static_cast<std::size_t>(std::llround(step * static_cast<double>(i)));
    if (idx.empty() || k != idx.back()) idx.push_back(std::min(k, n - 1));
  }
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

std::vector<std::size_t> time_marks(const std::vector<double>& t) {
  std::vector<std::size_t> out;
  if (t.size() < 2) return out;
  const double t0 = t.front(), t1 = t.back();
  const double step = nice_step(t1 - t0, 6.0);
  for (double m : ticks(t0 + 1e-9 * step, t1 - 0.25 * step, step, 0.0)) {
    const auto it = std::lower_bound(t.begin(), t.end(), m);
    if (it == t.end()) break;
    out.push_back(static_cast<std::size_t>(it - t.begin()));
  }
  return out;
}

void add_run_points(const RunView& r, Extent* e) {
  for (const auto& p : r.route) e->add(p);
  for (const auto& p : r.herd0) e->add(p);
  for (const auto& p : r.herders0) e->add(p);
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    for (const auto& p : r.herd[k]) e->add(p);
    if (!r.herders.empty())
      for (const auto& p : r.herders[k]) e->add(p);
  }
}

}  // namespace herd::render::detail
