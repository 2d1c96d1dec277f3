#include "mission/internal/closed_loop.h"
#include "mission/internal/moving_monitor.h"
#include "mission/internal/world_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "herd/control/corridor.h"
#include "herd/core/error.h"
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
  return pts.empty() ? 0.0 : control::polyline_distance(pts, p);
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
    st->input.herder_override.assign(st->herders.size(), std::nullopt);
    for (std::size_t j = 0; j < routes_.size(); ++j) {
      if (routes_[j].size() < 2) continue;
      mode_[j] = kRouting;
      st->input.herder_override[j] = routes_[j][1];
      events->push_back({static_cast<int>(j), 0.0, "exact", planning::polyline_length(routes_[j]), ""});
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
      st->input.herder_override[j].reset();
      mode_[j] = kVerify;
    } else {
      st->input.herder_override[j] = r[next_[j]];
    }
  }

  // st->report.desired[j] is the slot again (computed without the override in this step).
  void verify(std::size_t j, const control::Model& model, control::State* st, std::vector<ApproachEvent>* events) {
    mode_[j] = kFree;
    const Vec3& slot = st->report.desired[j];
    if (segment_clear(world_, st->herders[j], slot, model.herders.body_radius) || attempts_[j] >= 3) return;
    ++attempts_[j];
    planning::PlanRequest req =
        plan_request(sc_, st->herders[j], slot, model.herders.body_radius + kApproachSwitch + 0.05);
    req.params.seed = sc_.model.sim.seed + 7919ULL * (j + 1) + 104729ULL * attempts_[j];
    const planning::PlanResult res = planning::plan(world_, req);
    ApproachEvent e{static_cast<int>(j), st->t, planning::to_string(res.status), std::nullopt, ""};
    if (res.status == planning::PlanStatus::kExact && res.waypoints.size() >= 2) {
      routes_[j] = res.waypoints;
      next_[j] = 1;
      mode_[j] = kRouting;
      st->input.herder_override[j] = routes_[j][1];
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
  ObstacleMonitor(const Scenario& sc, const maps::World& world, double footprint, bool may_replan,
                  const TrackingBudget* certified)
      : sc_(sc), world_(world), footprint_(footprint), may_replan_(may_replan), router_(sc, world) {
    const double ring = sc.model.controller.radius + sc.model.herders.body_radius;
    if (certified) {
      budget_ = *certified;
      // Certified following: replan when the herd is farther from its certified triangle than the tracker's bound.
      tolerance_ = sc.planner.corridor_tolerance > 0.0 ? sc.planner.corridor_tolerance : budget_->tracking();
    } else {
      tolerance_ = sc.planner.corridor_tolerance > 0.0 ? sc.planner.corridor_tolerance : std::max(0.1, footprint - ring);
    }
    const control::Model& m = sc.model;
    const double L = std::max(m.sim.lookahead, 1.5 * m.controller.offset);
    stall_time_ = (10.0 + 4.0 * L / std::max(1e-3, L - m.controller.offset)) / m.controller.gain;
    stall_progress_ = 0.1 * m.controller.offset;
  }

  double stall_time() const { return stall_time_; }

  void start(const control::Mission& mission, control::State* st, const std::vector<std::vector<Vec3>>& routes) {
    route_ = control::route_points(mission.waypoints, mission.goal);
    router_.start(st, routes, &report_.approach);
    prev_sheep_ = st->sheep;  // the first step's sweep starts here
    prev_herders_ = st->herders;
  }

  control::RunStatus after_step(const control::Model& model, control::Mission* mission, control::State* st,
                                std::string* reason) override {
    router_.update(model, st, &report_.approach);
    auto [herd_c, herd_hit] = min_clearance(world_, st->sheep, model.herd.body_radius);
    auto [herder_c, herder_hit] = min_clearance(world_, st->herders, model.herders.body_radius);
    if (herd_hit < 0) herd_hit = swept_hit(prev_sheep_, st->sheep, model.herd.body_radius, &herd_c);
    if (herder_hit < 0) herder_hit = swept_hit(prev_herders_, st->herders, model.herders.body_radius, &herder_c);
    prev_sheep_ = st->sheep;
    prev_herders_ = st->herders;
    min_herd_ = std::min(min_herd_, herd_c);
    min_herder_ = std::min(min_herder_, herder_c);
    const Vec3 mean = control::herd_mean(st->sheep);
    const double dev = polyline_distance(control::route_points(mission->waypoints, mission->goal), mean);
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
    // Certified following: how far the herd is from its last certified triangle (the tracker's deviation).
    const control::CorridorState& cs = st->corridor;
    const double off = budget_ ? cs.deviation : dev;
    max_tracking_ = std::max(max_tracking_, budget_ ? cs.max_deviation : 0.0);
    // Herders behind their slots, from the step when every herder has first reached its slot (the ring formed).
    double lag = 0.0;
    for (std::size_t j = 0; j < st->herders.size() && j < st->report.desired.size(); ++j)
      lag = std::max(lag, (st->herders[j] - st->report.desired[j]).norm());
    if (budget_ && !ring_formed_) ring_formed_ = lag <= budget_->lag;
    if (ring_formed_) max_lag_ = std::max(max_lag_, lag);
    // Left the corridor: replan from where the herd is (bounded, at most once per 5 s).
    if (may_replan_ && off > tolerance_ && static_cast<int>(report_.replans.size()) < sc_.planner.max_replans &&
        st->t - last_replan_ >= 5.0)
      replan(model, mission, st, mean, off);
    return stalled(*st, reason) ? control::RunStatus::kStalled : control::RunStatus::kRunning;
  }

  //! The report of the run, with the series aligned to the sampled trajectory times.
  SimulationReport finish(control::Outcome outcome, double first_herd, double first_herder, double first_dev) {
    SimulationReport& rep = report_;
    rep.monitored = true;
    rep.collisions.herd_clearance = std::min(min_herd_, first_herd);
    rep.collisions.herder_clearance = std::min(min_herder_, first_herder);
    rep.route_deviation = {std::max(max_dev_, first_dev), t_.empty() ? first_dev : sum_dev_ / t_.size(), tolerance_};
    rep.route = route_;
    if (budget_) {
      TrackingReport tr;
      tr.bound = budget_->tracking();
      tr.corridor_clearance = budget_->corridor_level();
      tr.lookahead = budget_->lookahead;
      tr.max_deviation = max_tracking_;
      tr.lag_bound = budget_->lag;
      tr.max_lag = max_lag_;
      tr.holds = last_holds_;
      rep.tracking = tr;
    }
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
    (void)model;
    const double here = world_.clearance(mean);
    const double fp = footprint_;  // a replan never spends the safety the tracker needs
    ReplanEvent e;
    e.t = st->t;
    e.position = mean;
    e.deviation = dev;
    if (here < fp) {
      // Too close to an obstacle for a route with the full footprint: keep the certified carrot (the herd slows
      // and moves back into the corridor) and try again later.
      e.status = "deferred";
      e.reason = "the herd's clearance " + fmt(here) + " m is below the footprint " + fmt(fp) +
                 " m: holding the current route until it is back in its corridor";
    } else {
      planning::PlanRequest req = plan_request(sc_, mean, sc_.mission.goal, fp);
      req.preferred_radius = scenario_footprint(sc_, world_.resolution());  // as the first route (mission/run.cc)
      req.params.seed = sc_.model.sim.seed + 1000003ULL * (report_.replans.size() + 1);
      const planning::PlanResult res = planning::plan(world_, req);
      e.status = planning::to_string(res.status);
      e.footprint_radius = fp;
      if (res.status == planning::PlanStatus::kExact) {
        mission->waypoints = res.waypoints;
        if (!mission->waypoints.empty()) mission->waypoints.pop_back();  // the goal is the mission's own
        route_ = control::route_points(mission->waypoints, mission->goal);
        st->route_progress = 0.0;
        st->target = 0;
        st->corridor = control::CorridorState{};  // a new carrot is certified on the new route
        e.length = res.length;
      } else {
        e.reason = res.message;
      }
    }
    report_.replans.push_back(e);
  }

  // A body that moved farther than its clearance in one step is checked along its swept segment: the index of
  // the first that touched on the way (-1 if none); lowers *c_min to the clearance found there.
  int swept_hit(const std::vector<Vec3>& before, const std::vector<Vec3>& after, double body, double* c_min) const {
    if (before.size() != after.size()) return -1;
    for (std::size_t i = 0; i < after.size(); ++i) {
      const double moved = (after[i] - before[i]).norm();
      if (moved <= 0.0 || moved < body_clearance(world_, before[i], body)) continue;
      const double step = world_.resolution() > 0.0 ? 0.5 * world_.resolution() : 0.02;
      const int n = static_cast<int>(std::clamp(std::ceil(moved / step), 1.0, 1e5));  // <= 10^5 samples a body
      for (int k = 1; k < n; ++k) {
        const double c = body_clearance(world_, before[i] + (after[i] - before[i]) * (double(k) / n), body);
        if (c < 0.0) {
          *c_min = std::min(*c_min, c);
          return static_cast<int>(i);
        }
      }
    }
    return -1;
  }

  // No progress along the route (carrot or herd projection) by stall_progress_ within stall_time_.
  bool stalled(const control::State& st, std::string* reason) {
    last_holds_ = st.corridor.holds;
    if (st.input.hold) progress_at_ = st.t;  // held for a moving obstacle: not a stall
    const double progress = std::max(st.route_progress, st.corridor.carrot_s);
    if (progress > best_progress_ + stall_progress_ || route_ != last_route_) {
      best_progress_ = progress;
      progress_at_ = st.t;
      last_route_ = route_;
      return false;
    }
    if (st.t - progress_at_ < stall_time_) return false;
    const Vec3 mean = control::herd_mean(st.sheep);
    *reason = "no progress along the route for " + fmt(stall_time_, 1) + " s (herd at " +
              position_json(mean, sc_.model.controller.dimension).dump() + ", " + fmt(progress, 2) + " m along a " +
              fmt(planning::polyline_length(route_), 2) + " m route, clearance " + fmt(world_.clearance(mean)) + " m)";
    return true;
  }

  const Scenario& sc_;
  const maps::World& world_;
  double footprint_, tolerance_{0.0};
  std::optional<TrackingBudget> budget_;  // set when the carrot is certified
  double max_tracking_{0.0}, max_lag_{0.0};
  bool ring_formed_{false};
  std::size_t last_holds_{0};
  double stall_time_{0.0}, stall_progress_{0.0}, best_progress_{-1.0}, progress_at_{0.0};
  std::vector<Vec3> last_route_, prev_sheep_, prev_herders_;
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
  } catch (const Error& e) {
    throw InputError(e.in_file(sc.file));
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
    TrackingBudget budget = tracking_budget(sc, world->resolution());
    const double fp = options.footprint > 0.0 ? options.footprint : scenario_footprint(sc, world->resolution());
    // A route planned below the full footprint keeps less: the level its clearance supports, and the allowance
    // that is left of the tracking budget (response first).
    const double supported = fp - sc.planner.margin - budget.grid + budget.field_error + 0.5 * budget.step;
    if (supported < budget.corridor_level()) {
      const double kept = std::max(0.0, supported - (budget.ring + budget.field_error + 0.5 * budget.step));
      budget.response = std::max(0.0, kept - budget.lag);
      budget.lag = std::min(budget.lag, kept);
    }
    const bool certified = options.planned_route && options.certify && model.controller.strategy == control::StrategyKind::kPointOffset &&
                           model.sim.lookahead > 0.0;
    if (certified) {
      opts_.corridor.field = field_.get();
      opts_.corridor.clearance = budget.corridor_level();
      opts_.corridor.step = budget.step;
      opts_.corridor.max_spread_rate = budget.spread_rate;
      opts_.corridor.max_turn_rate = budget.turn_rate;
      opts_.corridor.climb = budget.climb;
      opts_.corridor.lipschitz = world->resolution() > 0.0 ? std::sqrt(static_cast<double>(world->dimension())) : 1.0;
      opts_.corridor.ramp = 1.0 / model.controller.gain;  // the controller's time constant [s]
    }
    monitor_ = std::make_unique<ObstacleMonitor>(sc, *world, fp, options.planned_route, certified ? &budget : nullptr);
    opts_.monitor = monitor_.get();
    monitor_->start(mission, &st, options.approach);
    h0_ = min_clearance(*world, sc.sheep, model.herd.body_radius).first;
    d0_ = min_clearance(*world, sc.herders, model.herders.body_radius).first;
    dev0_ = polyline_distance(control::route_points(mission.waypoints, mission.goal), control::herd_mean(sc.sheep));
  }
  if (!sc.moving.obstacles.empty()) {
    const double fp = options.footprint > 0.0 ? options.footprint : scenario_footprint(sc, world ? world->resolution() : 0.0);
    moving_ = std::make_unique<MovingMonitor>(sc, fp, world ? world->resolution() : 0.0, monitor_.get());
    moving_->start(mission, &st);
    opts_.monitor = moving_.get();
  }
  sim_ = std::make_unique<control::Simulation>(model, controller_, std::move(mission), std::move(st), opts_);
}

ClosedLoop::~ClosedLoop() = default;

SimulationReport ClosedLoop::finish() {
  control::Outcome out = sim_->finish();
  SimulationReport rep;
  if (monitor_) {
    rep = monitor_->finish(std::move(out), h0_, d0_, dev0_);
  } else {
    rep.outcome = std::move(out);
  }
  if (moving_) rep.moving = moving_->finish(rep.outcome.trajectory);
  return rep;
}

SimulationReport run_closed_loop(const Scenario& sc, const maps::World* world, const std::vector<Vec3>& route,
                                 const LoopOptions& options) {
  ClosedLoop loop(sc, world, route, options);
  loop.simulation().run();
  return loop.finish();
}

}  // namespace herd::mission::internal
