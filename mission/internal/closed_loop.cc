#include "herd/mission/internal/closed_loop.h"
#include "herd/mission/internal/world_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "herd/control/error.h"
#include "herd/mission/run.h"

namespace herd::mission::internal {
using control::Vec3;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

double polyline_length(const std::vector<Vec3>& r) {
  double l = 0.0;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) l += (r[i + 1] - r[i]).norm();
  return l;
}

std::vector<Vec3> route_of(const control::Mission& m) {
  std::vector<Vec3> pts = m.waypoints;
  if (pts.empty() || (pts.back() - m.goal).norm() > 1e-9) pts.push_back(m.goal);
  return pts;
}

// True if the body of radius `body` sweeping the segment a-b stays clear (sampled at half a cell).
bool segment_clear(const maps::World& world, const Vec3& a, const Vec3& b, double body) {
  const double step = world.resolution() > 0.0 ? 0.5 * world.resolution() : 0.02;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int k = 0; k <= n; ++k)
    if (body_clearance(world, a + (b - a) * (static_cast<double>(k) / n), body) < 0.0) return false;
  return true;
}

// Smallest body clearance over `bodies` and the index of the first one touching an obstacle (-1 if none).
std::pair<double, int> min_clearance(const maps::World& world, const std::vector<Vec3>& bodies, double radius) {
  double c_min = kInf;
  int hit = -1;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const double c = body_clearance(world, bodies[i], radius);
    c_min = std::min(c_min, c);
    if (c < 0.0 && hit < 0) hit = static_cast<int>(i);
  }
  return {c_min, hit};
}

int count_touching(const maps::World& world, const std::vector<Vec3>& bodies, double radius) {
  int n = 0;
  for (const auto& b : bodies) n += body_clearance(world, b, radius) < 0.0;
  return n;
}

//! Herders on approach routes track the route's vertices; at the end they return to their slot after checking
//! that the straight remainder is clear (else a new route, up to 3 times).
class ApproachRouter {
 public:
  ApproachRouter(const Scenario& sc, const maps::World& world) : sc_(sc), world_(world) {}

  void start(control::State* st, const std::vector<std::vector<Vec3>>& routes, std::vector<ApproachEvent>* events) {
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
      events->push_back({static_cast<int>(j), 0.0, "exact", polyline_length(routes_[j]), ""});
    }
  }

  void update(const control::Model& model, control::State* st, std::vector<ApproachEvent>* events) {
    for (std::size_t j = 0; j < mode_.size(); ++j) {
      if (mode_[j] == kRouting) follow(j, st);
      else if (mode_[j] == kVerify) verify(j, model, st, events);
    }
  }

 private:
  enum Mode { kFree, kRouting, kVerify };

  void follow(std::size_t j, control::State* st) {
    const auto& r = routes_[j];
    while (next_[j] + 1 < r.size() && (st->herders[j] - r[next_[j]]).norm() < kApproachSwitch) ++next_[j];
    if (next_[j] + 1 >= r.size() && (st->herders[j] - r.back()).norm() < kApproachSwitch) {
      st->herder_override[j].reset();
      mode_[j] = kVerify;
    } else {
      st->herder_override[j] = r[next_[j]];
    }
  }

  // st->desired[j] is the slot again (computed without the override in this step).
  void verify(std::size_t j, const control::Model& model, control::State* st, std::vector<ApproachEvent>* events) {
    mode_[j] = kFree;
    if (segment_clear(world_, st->herders[j], st->desired[j], model.herders.body_radius) || attempts_[j] >= 3) return;
    ++attempts_[j];
    planning::PlanRequest req =
        plan_request(sc_, st->herders[j], st->desired[j], model.herders.body_radius + kApproachSwitch + 0.05);
    req.params.seed = sc_.model.sim.seed + 7919ULL * (j + 1) + 104729ULL * attempts_[j];
    const planning::PlanResult res = planning::plan(world_, req);
    ApproachEvent e{static_cast<int>(j), st->t, planning::to_string(res.status), std::nullopt, ""};
    if (res.status == planning::PlanStatus::kExact && res.waypoints.size() >= 2) {
      routes_[j] = res.waypoints;
      next_[j] = 1;
      mode_[j] = kRouting;
      st->herder_override[j] = routes_[j][1];
      e.length = res.length;
    } else {
      e.reason = res.message;
    }
    events->push_back(e);
  }

  const Scenario& sc_;
  const maps::World& world_;
  std::vector<std::vector<Vec3>> routes_;
  std::vector<std::size_t> next_;
  std::vector<Mode> mode_;
  std::vector<int> attempts_;
};

}  // namespace

//! Checks every body against the world after every step, measures the deviation from the route and replans
//! when the herd leaves the corridor the planner cleared.
class ObstacleMonitor : public control::StepMonitor {
 public:
  ObstacleMonitor(const Scenario& sc, const maps::World& world, double footprint, bool may_replan)
      : sc_(sc), world_(world), footprint_(footprint), may_replan_(may_replan), router_(sc, world) {
    const double ring = sc.model.controller.radius + sc.model.herders.body_radius;
    tolerance_ = sc.planner.corridor_tolerance > 0.0 ? sc.planner.corridor_tolerance : std::max(0.1, footprint - ring);
  }

  void start(const control::Mission& mission, control::State* st, const std::vector<std::vector<Vec3>>& routes) {
    route_ = route_of(mission);
    router_.start(st, routes, &report_.approach);
  }

  control::RunStatus after_step(const control::Model& model, control::Mission* mission, control::State* st,
                                std::string* reason) override {
    router_.update(model, st, &report_.approach);
    const auto [herd_c, herd_hit] = min_clearance(world_, st->sheep, model.herd.body_radius);
    const auto [herder_c, herder_hit] = min_clearance(world_, st->herders, model.herders.body_radius);
    min_herd_ = std::min(min_herd_, herd_c);
    min_herder_ = std::min(min_herder_, herder_c);
    const Vec3 mean = control::herd_mean(st->sheep);
    const double dev = polyline_distance(route_of(*mission), mean);
    max_dev_ = std::max(max_dev_, dev);
    sum_dev_ += dev;
    t_.push_back(st->t);
    herd_series_.push_back(herd_c);
    herder_series_.push_back(herder_c);
    dev_series_.push_back(dev);
    if (herd_hit >= 0 || herder_hit >= 0) {
      report_.collisions.herd_collisions += count_touching(world_, st->sheep, model.herd.body_radius);
      report_.collisions.herder_collisions += count_touching(world_, st->herders, model.herders.body_radius);
      const bool sheep = herd_hit >= 0;
      *reason = std::string(sheep ? "sheep " : "herder ") + std::to_string(sheep ? herd_hit : herder_hit) +
                " touched an obstacle at t = " + fmt(st->t, 2) + " s (clearance " + fmt(sheep ? herd_c : herder_c) +
                " m)";
      return control::RunStatus::kCollision;
    }
    // Left the corridor the planner cleared: replan from where the herd is (bounded, at most once per 5 s).
    if (may_replan_ && dev > tolerance_ && static_cast<int>(report_.replans.size()) < sc_.planner.max_replans &&
        st->t - last_replan_ >= 5.0)
      replan(model, mission, st, mean, dev);
    return control::RunStatus::kRunning;
  }

  //! The report of the run, with the series aligned to the sampled trajectory times.
  SimulationReport finish(control::Outcome outcome, double first_herd, double first_herder, double first_dev) {
    SimulationReport& rep = report_;
    rep.monitored = true;
    rep.collisions.herd_clearance = std::min(min_herd_, first_herd);
    rep.collisions.herder_clearance = std::min(min_herder_, first_herder);
    rep.route_deviation = {std::max(max_dev_, first_dev), t_.empty() ? first_dev : sum_dev_ / t_.size(), tolerance_};
    rep.route = route_;
    if (sc_.model.sim.record_trajectory) {
      const double dt = sc_.model.sim.dt;
      for (double t : outcome.trajectory.t) {
        const long long k = std::llround(t / dt);
        const bool first = k <= 0 || t_.empty();
        const std::size_t i = first ? 0 : std::min<std::size_t>(static_cast<std::size_t>(k - 1), t_.size() - 1);
        rep.series.herd_clearance.push_back(first ? first_herd : herd_series_[i]);
        rep.series.herder_clearance.push_back(first ? first_herder : herder_series_[i]);
        rep.series.route_deviation.push_back(first ? first_dev : dev_series_[i]);
      }
    }
    rep.outcome = std::move(outcome);
    return std::move(rep);
  }

 private:
  void replan(const control::Model& model, control::Mission* mission, control::State* st, const Vec3& mean,
              double dev) {
    last_replan_ = st->t;
    const double here = world_.clearance(mean);
    const double ring = model.controller.radius + model.herders.body_radius;
    const double fp = std::min(footprint_, here - 1e-3);
    ReplanEvent e;
    e.t = st->t;
    e.position = mean;
    e.deviation = dev;
    if (fp < ring) {
      e.status = "failed";
      e.reason = "the herd is too close to an obstacle to replan for its ring (clearance " + fmt(here) + " m)";
    } else {
      planning::PlanRequest req = plan_request(sc_, mean, sc_.mission.goal, fp);
      req.params.seed = sc_.model.sim.seed + 1000003ULL * (report_.replans.size() + 1);
      const planning::PlanResult res = planning::plan(world_, req);
      e.status = planning::to_string(res.status);
      e.footprint_radius = fp;
      if (res.status == planning::PlanStatus::kExact) {
        mission->waypoints = res.waypoints;
        if (!mission->waypoints.empty()) mission->waypoints.pop_back();  // the goal is the mission's own
        route_ = route_of(*mission);
        st->route_progress = 0.0;
        st->target = 0;
        e.length = res.length;
      } else {
        e.reason = res.message;
      }
    }
    report_.replans.push_back(e);
  }

  const Scenario& sc_;
  const maps::World& world_;
  double footprint_, tolerance_{0.0};
  bool may_replan_;
  ApproachRouter router_;
  SimulationReport report_;
  double min_herd_{kInf}, min_herder_{kInf};
  double max_dev_{0.0}, sum_dev_{0.0};
  double last_replan_{-1e9};
  std::vector<Vec3> route_;  // the route followed now (simulate() owns the mission copy the monitor edits)
  std::vector<double> t_, herd_series_, herder_series_, dev_series_;
};


double body_clearance(const maps::World& world, const Vec3& p, double body) {
  const double band = world.resolution() > 0.0 ? 2.0 * world.resolution() : 0.05;
  double c = world.clearance(p);
  if (c - body < band) c = world.clearance_exact(p);
  return c - body;
}

planning::PlanRequest plan_request(const Scenario& sc, const Vec3& start, const Vec3& goal, double footprint) {
  planning::PlanRequest req;
  req.start = start;
  req.goal = goal;
  req.footprint_radius = footprint;
  req.params.shortest = sc.planner.shortest;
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

std::string plan_approach(const Scenario& sc, const maps::World& world, std::vector<std::vector<Vec3>>* routes) {
  const control::Model& m = sc.model;
  const control::Controller ctrl(m);
  const control::State st = control::initial_state(m, ctrl, sc.mission, sc.sheep, sc.herders, sc.initial_orientation);
  const Vec3 mean = control::herd_mean(sc.sheep);
  const Vec3 target = sc.mission.waypoints.empty() ? sc.mission.goal : sc.mission.waypoints.front();
  std::vector<Vec3> slots;
  ctrl.desired_positions(ctrl.compute(st.control, mean, target), {mean}, &slots);
  routes->assign(sc.herders.size(), {});
  for (std::size_t j = 0; j < sc.herders.size(); ++j) {
    if (segment_clear(world, sc.herders[j], slots[j], m.herders.body_radius)) continue;
    // Blocked: plan for the herder's body plus the switching distance of route following (ApproachRouter).
    planning::PlanRequest req = plan_request(sc, sc.herders[j], slots[j], m.herders.body_radius + kApproachSwitch + 0.05);
    req.params.seed = sc.model.sim.seed + 7919ULL * (j + 1);
    const planning::PlanResult res = planning::plan(world, req);
    if (res.status != planning::PlanStatus::kExact)
      return "herder " + std::to_string(j) + " cannot reach its formation slot " +
             position_json(slots[j], m.controller.dimension).dump() + ": " + res.message;
    (*routes)[j] = res.waypoints;
  }
  return "";
}

ClosedLoop::ClosedLoop(const Scenario& sc, const maps::World* world, const std::vector<Vec3>& route,
                       const LoopOptions& options)
    : controller_(sc.model) {
  const control::Model& model = sc.model;
  control::Mission mission;
  mission.goal = sc.mission.goal;
  mission.waypoints = route;
  if (!mission.waypoints.empty() && (mission.waypoints.back() - mission.goal).norm() < 1e-9) mission.waypoints.pop_back();
  control::State st = control::initial_state(model, controller_, mission, sc.sheep, sc.herders, sc.initial_orientation);
  opts_.progress = options.progress;
  opts_.cancel = options.cancel;
  if (world) {
    field_ = std::make_unique<WorldField>(*world);
    opts_.obstacles = field_.get();  // used by the herd's wall response only (herd.walls)
    monitor_ = std::make_unique<ObstacleMonitor>(sc, *world, options.footprint > 0.0 ? options.footprint : scenario_footprint(sc),
                                                 options.planned_route);
    opts_.monitor = monitor_.get();
    monitor_->start(mission, &st, options.approach);
    h0_ = min_clearance(*world, sc.sheep, model.herd.body_radius).first;
    d0_ = min_clearance(*world, sc.herders, model.herders.body_radius).first;
    dev0_ = polyline_distance(route_of(mission), control::herd_mean(sc.sheep));
  }
  sim_ = std::make_unique<control::Simulation>(model, controller_, std::move(mission), std::move(st), opts_);
}

ClosedLoop::~ClosedLoop() = default;

SimulationReport ClosedLoop::finish() {
  control::Outcome out = sim_->finish();
  if (!monitor_) {
    SimulationReport rep;
    rep.outcome = std::move(out);
    return rep;
  }
  return monitor_->finish(std::move(out), h0_, d0_, dev0_);
}

SimulationReport run_closed_loop(const Scenario& sc, const maps::World* world, const std::vector<Vec3>& route,
                                 const LoopOptions& options) {
  ClosedLoop loop(sc, world, route, options);
  loop.simulation().run();
  return loop.finish();
}

}  // namespace herd::mission::internal
