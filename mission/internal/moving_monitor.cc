#include "mission/internal/moving_monitor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "herd/control/corridor.h"
#include "herd/mission/run.h"

namespace herd::mission::internal {
using control::Vec3;

namespace {

constexpr double kCheckPeriod = 0.05;  // hold decisions at most this often [s]
constexpr int kMaxSamples = 4000;      // predicted instants per obstacle and decision

std::string fmt(double v, int prec) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(prec);
  os << v;
  return os.str();
}

// Distance from p to the part of the polyline between arc lengths s0 and s1 [m].
double piece_distance(const std::vector<Vec3>& pts, double s0, double s1, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity(), acc = 0.0;
  if (pts.size() == 1) return (pts[0] - p).norm();
  for (std::size_t i = 0; i + 1 < pts.size() && acc <= s1; ++i) {
    const Vec3 ab = pts[i + 1] - pts[i];
    const double len = ab.norm();
    const double a = std::max(s0, acc), b = std::min(s1, acc + len);  // the segment's part inside [s0, s1] [m]
    if (b >= a && len > 0.0) {
      const double u = std::clamp((p - pts[i]).dot(ab) / (len * len), (a - acc) / len, (b - acc) / len);
      best = std::min(best, (pts[i] + u * ab - p).norm());
    }
    acc += len;
  }
  if (!std::isfinite(best)) best = (pts.back() - p).norm();  // s0 beyond the end: the goal
  return best;
}

// Arc length of the point of `pts` nearest to p among arcs in [lo, hi] [m].
double project(const std::vector<Vec3>& pts, const Vec3& p, double lo, double hi) {
  double best = std::numeric_limits<double>::infinity(), best_s = lo, acc = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 ab = pts[i + 1] - pts[i];
    const double len = ab.norm();
    const double a = std::max(lo, acc), b = std::min(hi, acc + len);
    if (b >= a && len > 0.0) {
      const double u = std::clamp((p - pts[i]).dot(ab) / (len * len), (a - acc) / len, (b - acc) / len);
      const double d = (pts[i] + u * ab - p).norm();
      if (d < best) best = d, best_s = acc + u * len;
    }
    acc += len;
  }
  return best_s;
}

}  // namespace

MovingMonitor::MovingMonitor(const Scenario& sc, double footprint, double resolution, control::StepMonitor* inner)
    : sc_(sc), inner_(inner) {
  rep_.avoid = sc.moving.avoid;
  rep_.footprint = footprint + sc.moving.margin;
  rep_.min_clearance = std::numeric_limits<double>::infinity();
  const double t_stop = size_speeds(tracking_budget(sc, resolution));
  rep_.braking_distance = v_cap_ * t_stop;
  // Auto horizon: stopping, plus the time the herd at cruise speed needs to cross the widest obstacle's zone
  // (2 (footprint + R) + braking distance), so that it enters a crossing only when it can also leave it.
  double widest = 0.0;  // [m]
  for (const control::MovingObstacle& o : sc.moving.obstacles) widest = std::max(widest, o.radius);
  const double zone = 2.0 * (rep_.footprint + widest) + rep_.braking_distance;  // [m]
  rep_.horizon = sc.moving.horizon > 0.0 ? sc.moving.horizon : t_stop + kCheckPeriod + zone / v_cruise_;
}

// v_cap (offset point speed bound k (L + l), at most v_max) and the cruise speed k (L - l); returns the stopping
// time: the spread slides to the rest spread at the budget's rate and the herders follow within 2 / K_d [s].
double MovingMonitor::size_speeds(const TrackingBudget& b) {
  const control::Model& m = sc_.model;
  const control::Controller ctrl(m);
  const double k = m.controller.gain, l = m.controller.offset;
  v_cap_ = std::min(ctrl.speed_map().max_speed(), k * (b.lookahead + l));  // [m/s]
  v_cruise_ = k * std::max(0.1 * l, b.lookahead - l);                      // [m/s]
  const double dspread = std::abs(ctrl.speed_map().spread(0.0) - ctrl.speed_map().spread(v_cap_));  // [rad]
  const double t_spread = std::isfinite(b.spread_rate) && b.spread_rate > 0.0 ? dspread / b.spread_rate : 0.0;
  const double t_stop = t_spread + 2.0 / m.herders.tracking_gain;  // [s]
  if (m.controller.strategy == control::StrategyKind::kStrombom) {
    // The shepherd moves the herd about half a step per tick (mission/run.cc's sizing); no braking bound is derived.
    const control::StrombomHerdParams& sp = m.herd.strombom;
    v_cruise_ = 0.5 * sp.step * sp.length_scale / sp.tick;
    const double braking = v_cap_ * t_stop;  // [m], kept from the point-offset rule
    v_cap_ = std::max(v_cap_, 2.0 * v_cruise_);
    return braking / v_cap_;
  }
  return t_stop;
}

void MovingMonitor::start(const control::Mission& mission, control::State* st) {
  first_route_ = control::route_points(mission.waypoints, mission.goal);
  start_ = control::herd_mean(st->sheep);
  prev_sheep_ = st->sheep;
  prev_herders_ = st->herders;
  if (rep_.avoid) set_hold(blocked(mission, *st), st);
}

// The route the herd follows, from where it started when it is the first one (free space: start, goal).
std::vector<Vec3> MovingMonitor::route(const control::Mission& mission) const {
  std::vector<Vec3> r = control::route_points(mission.waypoints, mission.goal);
  if (r == first_route_ && (r.front() - start_).norm() > 1e-9) r.insert(r.begin(), start_);
  return r;
}

void MovingMonitor::set_hold(bool hold, control::State* st) {
  if (hold && !held_) {
    ++rep_.holds;
    hold_from_ = control::herd_mean(st->sheep);
  }
  st->input.hold = held_ = hold;
}

control::RunStatus MovingMonitor::after_step(const control::Model& model, control::Mission* mission,
                                             control::State* st, std::string* reason) {
  if (inner_) {
    const control::RunStatus s = inner_->after_step(model, mission, st, reason);
    if (s != control::RunStatus::kRunning) return s;
  }
  if (st->input.hold) {
    rep_.hold_time += model.sim.dt;
    rep_.hold_travel = std::max(rep_.hold_travel, (control::herd_mean(st->sheep) - hold_from_).norm());
  }
  if (contact(model, *st, reason)) return control::RunStatus::kCollision;
  const double t = st->t, dt = model.sim.dt;
  const bool due = std::floor(t / std::max(dt, kCheckPeriod)) != std::floor((t - dt) / std::max(dt, kCheckPeriod));
  if (rep_.avoid && due) set_hold(blocked(*mission, *st), st);
  return control::RunStatus::kRunning;
}

// Every body against every obstacle over the step just taken; the first contact ends the run.
bool MovingMonitor::contact(const control::Model& model, const control::State& st, std::string* reason) {
  const double t1 = st.t, t0 = st.t - model.sim.dt;
  check_bodies(prev_sheep_, st.sheep, model.herd.body_radius, "sheep", t0, t1);
  check_bodies(prev_herders_, st.herders, model.herders.body_radius, "herder", t0, t1);
  prev_sheep_ = st.sheep;
  prev_herders_ = st.herders;
  if (!rep_.contact) return false;
  const MovingContact& c = *rep_.contact;
  *reason = c.body + " touched moving obstacle " + std::to_string(c.obstacle) + " at t = " + fmt(c.t, 2) +
            " s (clearance " + fmt(c.clearance, 3) + " m)";
  return true;
}

void MovingMonitor::check_bodies(const std::vector<Vec3>& before, const std::vector<Vec3>& after, double body,
                                 const char* what, double t0, double t1) {
  const auto& obstacles = sc_.moving.obstacles;
  for (std::size_t i = 0; i < after.size(); ++i) {
    const Vec3& x0 = i < before.size() ? before[i] : after[i];
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const control::Approach a = control::closest_approach(obstacles[k], x0, after[i], t0, t1);
      const double c = a.distance - obstacles[k].radius - body;  // [m]
      rep_.min_clearance = std::min(rep_.min_clearance, c);
      if (c < 0.0 && !rep_.contact)
        rep_.contact = MovingContact{static_cast<int>(k), std::string(what) + " " + std::to_string(i), a.time, c};
    }
  }
}

// Hold or go: go when no obstacle meets the route the herd can reach at any forward speed within the horizon; else
// hold when the held herd (its progress to the braking distance) stays clear; else (the herd is inside an
// obstacle's zone, holding would wait in its way) whichever of holding and going on at cruise speed meets the
// obstacle later.
bool MovingMonitor::blocked(const control::Mission& mission, const control::State& st) {
  const std::vector<Vec3> route = this->route(mission);
  const Vec3 h = control::herd_mean(st.sheep);
  const double reach_step = v_cap_ * std::max(sc_.model.sim.dt, kCheckPeriod) + rep_.footprint;  // [m]
  s_herd_ = route == route_key_ ? project(route, h, s_herd_ - rep_.footprint, s_herd_ + reach_step)
                                : project(route, h, 0.0, std::numeric_limits<double>::infinity());
  route_key_ = route;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (first_conflict(route, st.t, 0.0, v_cap_) == kNever) return false;
  const double held = first_conflict(route, st.t, 0.0, 0.0);
  if (held == kNever) return true;
  return held > first_conflict(route, st.t, v_cruise_, v_cap_);
}

// First instant tau of the horizon at which an obstacle's predicted disc (radius + footprint) meets the route piece
// from s + v_lo tau to s + braking distance + v_hi tau (s: the herd's progress; v in m/s), or +inf [s].
double MovingMonitor::first_conflict(const std::vector<Vec3>& route, double t, double v_lo, double v_hi) const {
  double first = std::numeric_limits<double>::infinity();
  for (const control::MovingObstacle& o : sc_.moving.obstacles) {
    const double v = o.max_speed() + v_cap_;  // closing speed bound [m/s]
    const double dtau = std::max(std::min(0.25 * rep_.footprint / std::max(v, 1e-9), 0.5), rep_.horizon / kMaxSamples);
    const double slack = 0.5 * v * dtau;  // what the sampling may miss between two instants [m]
    const double reach = rep_.footprint + o.radius + slack;
    for (double tau = 0.0; tau <= std::min(rep_.horizon, first) + 1e-12; tau += dtau) {
      const double s0 = s_herd_ + v_lo * tau, s1 = s_herd_ + rep_.braking_distance + v_hi * tau;
      if (piece_distance(route, s0, std::max(s0, s1), o.position(t + tau)) < reach) {
        first = tau;
        break;
      }
    }
  }
  return first;
}

MovingReport MovingMonitor::finish(const control::Trajectory& trajectory) const {
  MovingReport r = rep_;
  if (!std::isfinite(r.min_clearance)) r.min_clearance = 0.0;
  for (double t : trajectory.t) {
    std::vector<Vec3> at;
    for (const control::MovingObstacle& o : sc_.moving.obstacles) at.push_back(o.position(t));
    r.positions.push_back(std::move(at));
  }
  return r;
}

}  // namespace herd::mission::internal
