#include "apps/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "apps/common.h"

namespace herd::app {
using control::Vec3;
using nlohmann::json;

namespace {

std::string fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

// Distance from p to the polyline pts [m].
double polyline_distance(const std::vector<Vec3>& pts, const Vec3& p) {
  if (pts.empty()) return 0.0;
  double best = (pts[0] - p).norm();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 ab = pts[i + 1] - pts[i];
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - pts[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (pts[i] + u * ab - p).norm());
  }
  return best;
}

std::vector<Vec3> route_of(const control::Mission& m) {
  std::vector<Vec3> pts = m.waypoints;
  if (pts.empty() || (pts.back() - m.goal).norm() > 1e-9) pts.push_back(m.goal);
  return pts;
}

// Body clearance [m]: the distance field, refined by exact geometry within two cells of an obstacle.
double body_clearance(const maps::World& world, const Vec3& p, double body) {
  const double band = world.resolution() > 0.0 ? 2.0 * world.resolution() : 0.05;
  double c = world.clearance(p);
  if (c - body < band) c = world.clearance_exact(p);
  return c - body;
}

// Distance at which a herder following an approach route moves on to the route's next vertex [m].
constexpr double kApproachSwitch = 0.2;

// True if the body of radius `body` sweeping the segment a-b stays clear (sampled at half a cell).
bool segment_clear(const maps::World& world, const Vec3& a, const Vec3& b, double body) {
  const double step = world.resolution() > 0.0 ? 0.5 * world.resolution() : 0.02;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= n; ++k)
    if (body_clearance(world, a + (b - a) * (static_cast<double>(k) / n), body) < 0.0) return false;
  return true;
}

class ObstacleMonitor : public control::StepMonitor {
 public:
  ObstacleMonitor(const Scenario& sc, const maps::World& world, double footprint, bool may_replan)
      : sc_(sc), world_(world), footprint_(footprint), may_replan_(may_replan) {
    const double ring = sc.model.controller.radius + sc.model.herders.body_radius;
    tolerance_ = sc.planner.corridor_tolerance > 0.0 ? sc.planner.corridor_tolerance : std::max(0.1, footprint - ring);
  }

  //! The route the run starts with.
  void set_route(const control::Mission& mission) { route_ = route_of(mission); }

  //! Starts routing the herders whose straight approach is blocked along their planned routes.
  void start_approach(control::State* st, const std::vector<std::vector<Vec3>>& routes) {
    routes_ = routes;
    routes_.resize(st->herders.size());
    next_.assign(routes_.size(), 1);
    mode_.assign(routes_.size(), kFree);
    attempts_.assign(routes_.size(), 0);
    st->herder_override.assign(st->herders.size(), std::nullopt);
    for (std::size_t j = 0; j < routes_.size(); ++j) {
      if (routes_[j].size() < 2) continue;
      mode_[j] = kRouting;
      st->herder_override[j] = routes_[j][1];
      approach_.push_back({{"herder", j}, {"t", 0.0}, {"status", "exact"}, {"length", round6(length(routes_[j]))}});
    }
  }

  control::RunStatus after_step(const control::Model& model, control::Mission* mission, control::State* st,
                                std::string* reason) override {
    const double hb = model.herd.body_radius, db = model.herders.body_radius;
    route_herders(model, st);
    double herd_c = std::numeric_limits<double>::infinity(), herder_c = herd_c;
    int herd_hit = -1, herder_hit = -1;
    for (std::size_t i = 0; i < st->sheep.size(); ++i) {
      const double c = body_clearance(world_, st->sheep[i], hb);
      if (c < herd_c) herd_c = c;
      if (c < 0.0 && herd_hit < 0) herd_hit = static_cast<int>(i);
    }
    for (std::size_t j = 0; j < st->herders.size(); ++j) {
      const double c = body_clearance(world_, st->herders[j], db);
      if (c < herder_c) herder_c = c;
      if (c < 0.0 && herder_hit < 0) herder_hit = static_cast<int>(j);
    }
    min_herd_ = std::min(min_herd_, herd_c);
    min_herder_ = std::min(min_herder_, herder_c);
    const Vec3 mean = control::herd_mean(st->sheep);
    const double dev = polyline_distance(route_of(*mission), mean);
    max_dev_ = std::max(max_dev_, dev);
    sum_dev_ += dev;
    ++steps_;
    t_.push_back(st->t);
    herd_series_.push_back(herd_c);
    herder_series_.push_back(herder_c);
    dev_series_.push_back(dev);

    if (herd_hit >= 0 || herder_hit >= 0) {
      for (std::size_t i = 0; i < st->sheep.size(); ++i) herd_collisions_ += body_clearance(world_, st->sheep[i], hb) < 0.0;
      for (std::size_t j = 0; j < st->herders.size(); ++j)
        herder_collisions_ += body_clearance(world_, st->herders[j], db) < 0.0;
      std::ostringstream os;
      if (herd_hit >= 0)
        os << "sheep " << herd_hit << " touched an obstacle at t = " << fmt(st->t, 2) << " s (clearance " << fmt(herd_c)
           << " m)";
      else
        os << "herder " << herder_hit << " touched an obstacle at t = " << fmt(st->t, 2) << " s (clearance "
           << fmt(herder_c) << " m)";
      *reason = os.str();
      return control::RunStatus::kCollision;
    }

    // Left the corridor the planner cleared: replan from where the herd is (bounded, at most once per 5 s).
    if (may_replan_ && dev > tolerance_ && static_cast<int>(replans_.size()) < sc_.planner.max_replans &&
        st->t - last_replan_ >= 5.0) {
      last_replan_ = st->t;
      const double here = world_.clearance(mean);
      const double ring = model.controller.radius + model.herders.body_radius;
      const double fp = std::min(footprint_, here - 1e-3);
      json event = {{"t", round6(st->t)}, {"position", position_json(mean, model.controller.dimension)},
                    {"deviation", round6(dev)}};
      if (fp < ring) {
        event["status"] = "failed";
        event["reason"] = "the herd is too close to an obstacle to replan for its ring (clearance " + fmt(here) + " m)";
      } else {
        planning::PlanRequest req = plan_request(sc_, mean, fp);
        req.params.seed = sc_.model.sim.seed + 1000003ULL * (replans_.size() + 1);
        const planning::PlanResult res = planning::plan(world_, req);
        event["status"] = planning::to_string(res.status);
        event["footprint_radius"] = round6(fp);
        if (res.status == planning::PlanStatus::kExact) {
          mission->waypoints = res.waypoints;
          if (!mission->waypoints.empty()) mission->waypoints.pop_back();  // the goal is the mission's own
          route_ = route_of(*mission);
          st->route_progress = 0.0;
          st->target = 0;
          event["length"] = round6(res.length);
        } else {
          event["reason"] = res.message;
        }
      }
      replans_.push_back(event);
    }
    return control::RunStatus::kRunning;
  }

  // Herders on approach routes track the route's vertices (moving on within kApproachSwitch); at the end they
  // return to their slot, after checking that the straight remainder is clear (else a new route, up to 3 times).
  void route_herders(const control::Model& model, control::State* st) {
    for (std::size_t j = 0; j < mode_.size(); ++j) {
      if (mode_[j] == kRouting) {
        const auto& r = routes_[j];
        while (next_[j] + 1 < r.size() && (st->herders[j] - r[next_[j]]).norm() < kApproachSwitch) ++next_[j];
        if (next_[j] + 1 >= r.size() && (st->herders[j] - r.back()).norm() < kApproachSwitch) {
          st->herder_override[j].reset();
          mode_[j] = kVerify;
        } else {
          st->herder_override[j] = r[next_[j]];
        }
      } else if (mode_[j] == kVerify) {
        // st->desired[j] is the slot again (computed without the override in this step).
        mode_[j] = kFree;
        if (segment_clear(world_, st->herders[j], st->desired[j], model.herders.body_radius) || attempts_[j] >= 3) continue;
        ++attempts_[j];
        planning::PlanRequest req = plan_request(sc_, st->herders[j], st->desired[j],
                                                 model.herders.body_radius + kApproachSwitch + 0.05);
        req.params.seed = sc_.model.sim.seed + 7919ULL * (j + 1) + 104729ULL * attempts_[j];
        const planning::PlanResult res = planning::plan(world_, req);
        json event = {{"herder", j}, {"t", round6(st->t)}, {"status", planning::to_string(res.status)}};
        if (res.status == planning::PlanStatus::kExact && res.waypoints.size() >= 2) {
          routes_[j] = res.waypoints;
          next_[j] = 1;
          mode_[j] = kRouting;
          st->herder_override[j] = routes_[j][1];
          event["length"] = round6(res.length);
        } else {
          event["reason"] = res.message;
        }
        approach_.push_back(event);
      }
    }
  }

  void fill(const control::Outcome& out, ClosedLoopReport* rep,
            double first_herd, double first_herder, double first_dev) const {
    rep->collisions.herd_collisions = herd_collisions_;
    rep->collisions.herder_collisions = herder_collisions_;
    rep->collisions.herd_clearance = std::min(min_herd_, first_herd);
    rep->collisions.herder_clearance = std::min(min_herder_, first_herder);
    json& x = rep->extra;
    x["route_deviation"] = {{"max", round6(std::max(max_dev_, first_dev))},
                            {"mean", round6(steps_ ? sum_dev_ / steps_ : first_dev)},
                            {"corridor_tolerance", round6(tolerance_)}};
    x["replans"] = replans_;
    x["approach"] = approach_;
    const int dim = sc_.model.controller.dimension;
    json route = json::array();
    for (const auto& p : route_) route.push_back(position_json(p, dim));
    x["route"] = route;
    if (sc_.model.sim.record_trajectory) {
      // Align the per-step series with the sampled trajectory times.
      json hc = json::array(), dc = json::array(), dv = json::array();
      const double dt = sc_.model.sim.dt;
      for (double t : out.trajectory.t) {
        const long long k = std::llround(t / dt);
        if (k <= 0 || t_.empty()) {
          hc.push_back(round6(first_herd));
          dc.push_back(round6(first_herder));
          dv.push_back(round6(first_dev));
          continue;
        }
        const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(k - 1), t_.size() - 1);
        hc.push_back(round6(herd_series_[i]));
        dc.push_back(round6(herder_series_[i]));
        dv.push_back(round6(dev_series_[i]));
      }
      x["trajectory"] = {{"herd_clearance", hc}, {"herder_clearance", dc}, {"route_deviation", dv}};
    }
  }

 private:
  const Scenario& sc_;
  const maps::World& world_;
  double footprint_, tolerance_{0.0};
  bool may_replan_;
  double min_herd_{std::numeric_limits<double>::infinity()}, min_herder_{std::numeric_limits<double>::infinity()};
  int herd_collisions_{0}, herder_collisions_{0};
  double max_dev_{0.0}, sum_dev_{0.0};
  std::size_t steps_{0};
  double last_replan_{-1e9};
  json replans_ = json::array();
  std::vector<Vec3> route_;  // the route followed now (simulate() owns the mission copy the monitor edits)
  enum Mode { kFree, kRouting, kVerify };
  std::vector<std::vector<Vec3>> routes_;
  std::vector<std::size_t> next_;
  std::vector<Mode> mode_;
  std::vector<int> attempts_;
  json approach_ = json::array();
  static double length(const std::vector<Vec3>& r) {
    double l = 0.0;
    for (std::size_t i = 0; i + 1 < r.size(); ++i) l += (r[i + 1] - r[i]).norm();
    return l;
  }
  std::vector<double> t_, herd_series_, herder_series_, dev_series_;
};

}  // namespace

std::unique_ptr<maps::World> load_world(const Scenario& sc) {
  if (!sc.map) return nullptr;
  maps::LoadOptions opt;
  opt.unknown = sc.map->unknown_is_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  auto world = maps::World::load(sc.map->resolved_path, opt);
  if (world->dimension() != sc.model.controller.dimension)
    throw InputError(sc.file + ": key 'map.file': " + sc.map->file + " is a " + std::to_string(world->dimension()) +
                     "-D map but the scenario has dimension " + std::to_string(sc.model.controller.dimension));
  return world;
}

double scenario_footprint(const Scenario& sc) {
  planning::FootprintParams fp;
  fp.control_radius = std::max(sc.model.controller.radius, control::herd_spread(sc.sheep) + sc.model.herd.body_radius);
  fp.herder_body_radius = sc.model.herders.body_radius;
  fp.margin = sc.planner.margin;
  fp.offset = sc.model.controller.offset;
  return planning::footprint_radius(fp);
}

planning::PlanRequest plan_request(const Scenario& sc, const Vec3& start, double footprint) {
  return plan_request(sc, start, sc.mission.goal, footprint);
}

planning::PlanRequest plan_request(const Scenario& sc, const Vec3& start, const Vec3& goal, double footprint) {
  planning::PlanRequest req;
  req.start = start;
  req.goal = goal;
  req.footprint_radius = footprint;
  req.params.algorithm = sc.planner.algorithm;
  req.params.time_limit = sc.planner.time_limit;
  req.params.seed = sc.model.sim.seed;
  req.params.clearance_weight = sc.planner.clearance_weight;
  req.params.waypoint_spacing = sc.planner.waypoint_spacing;
  try {
    planning::validate(req.params);
  } catch (const std::invalid_argument& e) {
    throw InputError(sc.file + ": key " + e.what());
  }
  return req;
}

json plan_json(const Scenario& sc, const planning::PlanResult& r) {
  const int dim = sc.model.controller.dimension;
  json p;
  p["status"] = planning::to_string(r.status);
  p["algorithm"] = r.algorithm;
  p["planning_time"] = r.planning_time;
  p["footprint_radius"] = round6(r.footprint_radius);
  p["start_clearance"] = round6(r.start_clearance);
  p["goal_clearance"] = round6(r.goal_clearance);
  if (!r.reason.empty()) p["reason"] = r.reason;
  if (!r.message.empty()) p["message"] = r.message;
  if (r.status != planning::PlanStatus::kFailed) {
    p["length"] = round6(r.length);
    p["min_clearance"] = std::isfinite(r.min_clearance) ? json(round6(r.min_clearance)) : json(nullptr);
    json w = json::array();
    for (const auto& x : r.waypoints) w.push_back(position_json(x, dim));
    p["waypoints"] = w;
  }
  if (r.max_feasible_footprint) p["max_feasible_footprint"] = round6(*r.max_feasible_footprint);
  if (r.bottleneck) p["bottleneck"] = position_json(*r.bottleneck, dim);
  return p;
}

MapTrialResult run_map_trial(const Scenario& scenario) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, bool>, std::shared_ptr<const maps::World>> cache;
  std::shared_ptr<const maps::World> world;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto& slot = cache[{scenario.map->resolved_path, scenario.map->unknown_is_free}];
    if (!slot) slot = load_world(scenario);
    world = slot;
  }
  Scenario sc = scenario;
  MapTrialResult out;
  std::vector<Vec3> route = sc.mission.waypoints;
  route.push_back(sc.mission.goal);
  const double footprint = scenario_footprint(sc);
  bool planned = false;
  if (!sc.waypoints_given) {
    const planning::PlanResult res = planning::plan(*world, plan_request(sc, control::herd_mean(sc.sheep), footprint));
    if (res.status != planning::PlanStatus::kExact) {
      out.outcome.status = control::RunStatus::kTimeout;
      out.outcome.reason = "no route: " + res.message;
      out.outcome.final_goal_distance = (control::herd_mean(sc.sheep) - sc.mission.goal).norm();
      return out;
    }
    route = res.waypoints;
    planned = true;
  }
  const std::string why = check_start(sc, *world);
  if (!why.empty()) {
    out.outcome.status = control::RunStatus::kCollision;
    out.outcome.reason = why;
    return out;
  }
  ClosedLoopOptions opt;
  json approach;
  const std::string no_way = plan_approach(sc, *world, &opt.approach, &approach);
  if (!no_way.empty()) {
    out.outcome.status = control::RunStatus::kCollision;
    out.outcome.reason = no_way;
    return out;
  }
  size_run(&sc, route, planned);
  opt.planned_route = planned;
  opt.footprint = footprint;
  opt.show_progress = false;
  ClosedLoopReport rep = run_closed_loop(sc, world.get(), route, opt);
  out.outcome = std::move(rep.outcome);
  out.collisions = rep.collisions;
  return out;
}

json closed_loop_json(const Scenario& sc, const ClosedLoopReport& rep) {
  json sim = simulation_json(sc, rep.outcome, rep.collisions);
  for (auto it = rep.extra.begin(); it != rep.extra.end(); ++it) {
    if (it.key() == "trajectory" && sim.contains("trajectory")) sim["trajectory"].update(it.value());
    else sim[it.key()] = it.value();
  }
  return sim;
}

std::string check_start(const Scenario& sc, const maps::World& world) {
  const control::Model& m = sc.model;
  for (std::size_t i = 0; i < sc.sheep.size(); ++i) {
    const double c = body_clearance(world, sc.sheep[i], m.herd.body_radius);
    if (c < 0.0) return "sheep " + std::to_string(i) + " starts inside an obstacle (clearance " + fmt(c) + " m)";
  }
  for (std::size_t j = 0; j < sc.herders.size(); ++j) {
    const double c = body_clearance(world, sc.herders[j], m.herders.body_radius);
    if (c < 0.0) return "herder " + std::to_string(j) + " starts inside an obstacle (clearance " + fmt(c) + " m)";
  }
  return "";
}

std::string plan_approach(const Scenario& sc, const maps::World& world, std::vector<std::vector<Vec3>>* routes,
                          json* report) {
  const control::Model& m = sc.model;
  const control::Controller ctrl(m);
  const control::State st = control::initial_state(m, ctrl, sc.mission, sc.sheep, sc.herders, sc.initial_orientation);
  const Vec3 mean = control::herd_mean(sc.sheep);
  const Vec3 target = sc.mission.waypoints.empty() ? sc.mission.goal : sc.mission.waypoints.front();
  std::vector<Vec3> slots;
  ctrl.desired_positions(ctrl.compute(st.control, mean, target), {mean}, &slots);
  routes->assign(sc.herders.size(), {});
  *report = json::array();
  for (std::size_t j = 0; j < sc.herders.size(); ++j) {
    if (segment_clear(world, sc.herders[j], slots[j], m.herders.body_radius)) continue;
    // Blocked: plan for the herder's body plus the switching distance of route following (see ApproachRouter).
    planning::PlanRequest req = plan_request(sc, sc.herders[j], slots[j], m.herders.body_radius + kApproachSwitch + 0.05);
    req.params.seed = sc.model.sim.seed + 7919ULL * (j + 1);
    const planning::PlanResult res = planning::plan(world, req);
    const int dim = m.controller.dimension;
    if (res.status != planning::PlanStatus::kExact)
      return "herder " + std::to_string(j) + " cannot reach its formation slot " + position_json(slots[j], dim).dump() +
             ": " + res.message;
    (*routes)[j] = res.waypoints;
    report->push_back({{"herder", j}, {"length", round6(res.length)}, {"waypoints", res.waypoints.size()}});
  }
  return "";
}

void size_run(Scenario* sc, const std::vector<Vec3>& route, bool planned_route) {
  control::Model& model = sc->model;
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) length += (route[i + 1] - route[i]).norm();
  if (planned_route && model.sim.lookahead == 0.0) model.sim.lookahead = model.controller.offset + 1.5;
  if (!sc->duration_given && model.sim.lookahead > 0.0) {
    // Cruise speed along a route with a carrot L ahead is about k (L - l); allow twice that time plus settling.
    const double cruise = model.controller.gain * std::max(0.1, model.sim.lookahead - model.controller.offset);
    model.sim.duration = std::max(model.sim.duration, 150.0 + 2.0 * length / cruise);
    sc->duration_given = true;
  }
}

ClosedLoopReport run_closed_loop(const Scenario& sc, const maps::World* world, const std::vector<Vec3>& route,
                                 const ClosedLoopOptions& options) {
  const control::Model& model = sc.model;
  control::Mission mission;
  mission.goal = sc.mission.goal;
  mission.waypoints = route;
  if (!mission.waypoints.empty() && (mission.waypoints.back() - mission.goal).norm() < 1e-9) mission.waypoints.pop_back();
  const control::Controller ctrl(model);
  control::State st = control::initial_state(model, ctrl, mission, sc.sheep, sc.herders, sc.initial_orientation);

  Progress progress("run", model.sim.duration);
  control::SimulateOptions opts;
  if (options.show_progress) opts.progress = [&progress](double t) { progress.update(t); };

  ClosedLoopReport rep;
  if (!world) {
    rep.outcome = control::simulate(model, ctrl, mission, st, opts);
    return rep;
  }
  ObstacleMonitor monitor(sc, *world, options.footprint > 0.0 ? options.footprint : scenario_footprint(sc),
                          options.planned_route);
  opts.monitor = &monitor;
  monitor.set_route(mission);
  monitor.start_approach(&st, options.approach);
  double h0 = std::numeric_limits<double>::infinity(), d0 = h0;
  for (const auto& s : sc.sheep) h0 = std::min(h0, body_clearance(*world, s, model.herd.body_radius));
  for (const auto& d : sc.herders) d0 = std::min(d0, body_clearance(*world, d, model.herders.body_radius));
  const double dev0 = polyline_distance(route_of(mission), control::herd_mean(sc.sheep));
  rep.outcome = control::simulate(model, ctrl, mission, st, opts);
  progress.finish();
  monitor.fill(rep.outcome, &rep, h0, d0, dev0);
  return rep;
}

}  // namespace herd::app
