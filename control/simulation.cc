#include "herd/control/simulation.h"

#include "herd/control/avoidance.h"
#include "herd/control/corridor.h"
#include "herd/control/flocking.h"
#include "herd/control/formation.h"
#include "herd/control/herd_model.h"
#include "herd/control/strategy.h"
#include "herd/control/vehicle.h"
#include "herd/core/polyline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <string>
#include <limits>
#include <utility>

namespace herd::control {
namespace {

constexpr std::uint64_t kShepherdStream = 0x5348455048455244ULL;  // sub-stream of the shepherd's heading noise

Vec3 draw_unit_noise(Rng& rng, NoiseDistribution dist, int dim) {
  Vec3 x;
  for (int c = 0; c < 3; ++c) {
    double v = 0.0;
    if (c < dim) {
      switch (dist) {
        case NoiseDistribution::kUniformSymmetric: v = rng.uniform(-1.0, 1.0); break;
        case NoiseDistribution::kUniformPositive: v = rng.uniform(); break;
        case NoiseDistribution::kGaussian: v = rng.gaussian(); break;
      }
    }
    x[c] = v;
  }
  return x;
}

void redraw_if_due(const NoiseParams& noise, double t, double dt, int dim, Rng& rng, double* redraw_at,
                   std::vector<Vec3>* draws) {
  if (noise.magnitude == 0.0) return;
  if (t + 0.5 * dt < *redraw_at) return;
  for (Vec3& x : *draws) x = draw_unit_noise(rng, noise.distribution, dim);
  *redraw_at = noise.hold > 0.0 ? t + noise.hold : t;
}

// Lookahead target: project h on the polyline (forward only), then walk `lookahead` further along it.
Vec3 lookahead_target(const Mission& mission, const Vec3& h, double lookahead, State* state, Workspace* ws,
                      double* s_out = nullptr) {
  std::vector<Vec3>& pts = ws->route;
  route_points(mission.waypoints, mission.goal, &pts);
  if (pts.size() == 1) {
    state->target = mission.waypoints.size();
    return pts[0];
  }
  const double window = state->route_progress + 4.0 * lookahead + 1.0;
  double best_d = std::numeric_limits<double>::infinity(), best_s = state->route_progress, acc = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size() && acc <= window; ++i) {
    const Vec3 a = pts[i], ab = pts[i + 1] - pts[i];
    const double len = ab.norm();
    if (acc + len >= state->route_progress && len > 0.0) {
      const double u0 = std::max(0.0, (state->route_progress - acc) / len);
      const double u = std::clamp((h - a).dot(ab) / (len * len), u0, 1.0);
      const double d = (a + u * ab - h).norm();
      if (d < best_d) {
        best_d = d;
        best_s = acc + u * len;
      }
    }
    acc += len;
  }
  const double total = polyline_length(pts);
  state->route_progress = std::max(state->route_progress, best_s);
  // Pure-pursuit guard: walk on from progress + L until the carrot is at least 0.8 L from the herd, so that a
  // hairpin in the route (carrot folded back next to the herd) cannot stall it.
  double s_target = state->route_progress + lookahead;
  const double step = std::max(0.05, 0.05 * lookahead), limit = s_target + 10.0 * lookahead;
  Vec3 carrot = pts.back();
  std::size_t seg = 0;
  for (;;) {
    if (s_target >= total) {
      state->target = mission.waypoints.size();
      if (s_out) *s_out = total;
      return pts.back();
    }
    acc = 0.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const double len = (pts[i + 1] - pts[i]).norm();
      if (acc + len >= s_target) {
        seg = i;
        const double u = len > 0.0 ? (s_target - acc) / len : 0.0;
        carrot = pts[i] + u * (pts[i + 1] - pts[i]);
        break;
      }
      acc += len;
    }
    if ((carrot - h).norm() >= 0.8 * lookahead || s_target >= limit) break;
    s_target += step;
  }
  state->target = std::min(seg, mission.waypoints.size());
  if (s_out) *s_out = s_target;
  return carrot;
}

// The route point at arc length s [m] and the index of its segment.
Vec3 route_point(const std::vector<Vec3>& pts, double s, std::size_t* seg) {
  double acc = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double len = (pts[i + 1] - pts[i]).norm();
    if (acc + len >= s && len > 0.0) {
      *seg = i;
      return pts[i] + std::clamp((s - acc) / len, 0.0, 1.0) * (pts[i + 1] - pts[i]);
    }
    acc += len;
  }
  *seg = pts.size() >= 2 ? pts.size() - 2 : 0;
  return pts.back();
}

// Certified carrot (herd/control/corridor.h): the farthest route point up to the nominal lookahead carrot whose
// nominal rollout keeps the herd centre at the corridor clearance; the carrot never moves back along the route.
// Re-chosen when the offset point has moved half a sampling step; in between the held rollout stays certified.
Vec3 certified_carrot(const Mission& mission, const Corridor& cor, const Controller& controller, const Vec3& h,
                      const Vec3& p, double lookahead, int dim, State* st, Workspace* ws) {
  CorridorState& cs = st->corridor;
  double s_nom = 0.0;
  const Vec3 nominal = lookahead_target(mission, h, lookahead, st, ws, &s_nom);
  const std::vector<Vec3>& pts = ws->route;  // filled by lookahead_target
  const bool first = cs.carrot_s < 0.0;
  if (!first) {
    cs.deviation = std::max(polyline_distance(cs.path, h), cor.clearance - cor.field->clearance(h));
    cs.max_deviation = std::max(cs.max_deviation, cs.deviation);
    // Re-chosen when p has moved half a step, or when the nominal carrot has moved on from an unblocked one.
    const bool moved = (p - cs.checked_at).norm() >= 0.5 * cor.step;
    if (!moved && (cs.blocked || s_nom < cs.carrot_s + cor.step)) {
      if (cs.carrot_s < s_nom) st->target = std::min(st->target, cs.target);
      return cs.carrot;
    }
  }
  cs.checked_at = p;
  std::vector<Vec3>& trial = ws->rollout;
  auto at = [&](double s, std::size_t* seg) { return s >= s_nom ? nominal : route_point(pts, s, seg); };
  auto ok = [&](double s) {
    std::size_t seg = 0;
    ++cs.checks;
    return certify_carrot(cor, controller, st->control, h, at(s, &seg), dim, &trial);
  };
  const double lo0 = first ? st->route_progress : std::max(cs.carrot_s, st->route_progress);
  double s = s_nom;
  if (!ok(s_nom)) {
    if (!ok(lo0)) {
      // Nothing ahead certifies (the herd has left its nominal path): hold the carrot; the herd slows down.
      ++cs.holds;
      cs.blocked = true;
      if (first) {
        std::size_t seg = 0;
        cs.carrot_s = lo0;
        cs.carrot = at(lo0, &seg);
        cs.target = std::min(seg, mission.waypoints.size());
        cs.path = {h};
      }
      st->target = std::min(st->target, cs.target);
      return cs.carrot;
    }
    std::vector<Vec3> best = trial;
    double lo = lo0, hi = s_nom;
    for (int k = 0; k < 8 && hi - lo > cor.step; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (ok(mid)) {
        lo = mid;
        best = trial;
      } else {
        hi = mid;
      }
    }
    s = lo;
    trial.swap(best);
  }
  std::size_t seg = 0;
  cs.carrot = at(s, &seg);
  cs.carrot_s = s;
  cs.blocked = s < s_nom;
  cs.target = s >= s_nom ? st->target : std::min(seg, mission.waypoints.size());
  st->target = cs.target;
  cs.path.swap(trial);
  cs.deviation = 0.0;
  return cs.carrot;
}

// Contacts begun this step: herder pairs closer than two herder bodies, herder-sheep pairs closer than the sum of
// their bodies (each pair counts again only after it has separated).
// Smallest distance between two bodies moving linearly over the step from (a0, b0) to (a1, b1) [m].
double swept_distance(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  const Vec3 d0 = b0 - a0, dd = (b1 - a1) - d0;
  const double l2 = dd.squaredNorm();
  const double u = l2 > 0.0 ? std::clamp(-d0.dot(dd) / l2, 0.0, 1.0) : 0.0;
  return (d0 + u * dd).norm();
}

void count_contacts(const Model& model, const std::vector<Vec3>& herders0, const std::vector<Vec3>& sheep0,
                    State* st, Workspace* ws) {
  const std::size_t m = st->herders.size(), n = st->sheep.size();
  const double rd = model.herders.body_radius, rs = model.herd.body_radius;
  st->herder_touching.resize(m * m, 0);
  st->sheep_touching.resize(n * m, 0);
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = a + 1; b < m; ++b) {
      const bool touch = swept_distance(herders0[a], st->herders[a], herders0[b], st->herders[b]) < 2.0 * rd;
      char& was = st->herder_touching[a * m + b];
      st->report.herder_contacts += touch && !was;
      was = touch;
    }
  }
  // Sheep by sheep, in chunks on the threads (a chunk writes only its sheep's flags; the counts are summed whole):
  // the axis test in lanes for every sheep against all herders (flocking::any_within_reach), then, for the few
  // sheep it keeps, the test pair by pair (flocking::within_reach, the same answers) and the swept distance.
  const int threads = resolve_threads(model.sim.threads, n);
  std::vector<std::size_t>& counts = ws->contact_counts;
  counts.assign(chunk_count(n, threads), 0);
  std::vector<char>& reach = ws->within_reach;  // per sheep: 0 when the axis test keeps it apart from every herder
  reach.resize(n);
  parallel_for(ws->pool, n, threads, [&](std::size_t begin, std::size_t end) {
    flocking::any_within_reach(sheep0.data() + begin, st->sheep.data() + begin, end - begin, herders0, st->herders,
                               rd + rs, reach.data() + begin);
    std::vector<char> pairs;  // the kept sheep's pairs (sized at the first)
    std::size_t count = 0;
    for (std::size_t i = begin; i < end; ++i) {
      char* was = st->sheep_touching.data() + i * m;  // this sheep's flags, one a herder
      if (reach[i] == 0) {  // no pair within reach: none touches (most sheep, most steps)
        if (std::any_of(was, was + m, [](char w) { return w != 0; })) std::fill(was, was + m, char{0});
        continue;
      }
      pairs.resize(m);
      flocking::within_reach(sheep0.data() + i, st->sheep.data() + i, 1, herders0, st->herders, rd + rs, pairs.data());
      for (std::size_t a = 0; a < m; ++a) {
        const bool touch =
            pairs[a] != 0 && swept_distance(herders0[a], st->herders[a], sheep0[i], st->sheep[i]) < rd + rs;
        count += touch && !was[a];
        was[a] = touch;
      }
    }
    counts[chunk_index(begin, n, threads)] = count;
  });
  for (std::size_t c : counts) st->report.sheep_contacts += c;
}

std::string seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", t);
  return buf;
}

}  // namespace

// The herd centre as measured measurement_delay ago: the newest recorded centre at least that old (the first one
// before the delay has elapsed). The history keeps one entry per step back to the delay.
Vec3 delayed_herd_centre(double delay, const Vec3& now, State* st) {
  auto& hist = st->herd_history;
  hist.emplace_back(st->t, now);
  const double due = st->t - delay + 1e-9 * std::max(1.0, delay);
  while (st->history_head + 1 < hist.size() && hist[st->history_head + 1].first <= due) ++st->history_head;
  if (st->history_head > 4096 && st->history_head * 2 > hist.size()) {  // compact now and then
    hist.erase(hist.begin(), hist.begin() + static_cast<std::ptrdiff_t>(st->history_head));
    st->history_head = 0;
  }
  return hist[st->history_head].second;
}

State initial_state(const Model& model, const Controller& controller, const Mission& mission,
                    std::vector<Vec3> sheep, std::vector<Vec3> herders, const std::optional<Vec3>& euler) {
  State s;
  s.sheep = std::move(sheep);
  s.herders = std::move(herders);
  s.rng.reseed(model.sim.seed);
  s.shepherd_rng = Rng::substream(model.sim.seed, kShepherdStream);
  s.motion_x.assign(s.sheep.size(), Vec3::Zero());
  s.measurement_x.assign(s.herders.size(), Vec3::Zero());
  const Vec3 h = herd_mean(s.sheep);
  const Vec3 first = mission.waypoints.empty() ? mission.goal : mission.waypoints.front();
  Vec3 aim = first;
  if ((aim - h).norm() < 1e-9 && mission.waypoints.size() > 1) aim = mission.waypoints[1];
  if ((aim - h).norm() < 1e-9) aim = mission.goal;
  if (euler) {
    s.control.psi = (*euler)[2];
    s.control.q = Eigen::Quaterniond(rotation_zyx((*euler)[0], (*euler)[1], (*euler)[2]));
  } else {
    s.control = controller.facing(h, aim);
  }
  s.report.current_target = first;
  // Vehicles start at rest; a vehicle with a heading faces the herd centre.
  const std::size_t m = s.herders.size();
  s.herder_velocity.assign(m, Vec3::Zero());
  s.herder_speed.assign(m, 0.0);
  s.herder_heading.assign(m, 0.0);
  for (std::size_t j = 0; j < m; ++j) {
    const Vec3 to = h - s.herders[j];
    if (to.head<2>().norm() > 1e-12) s.herder_heading[j] = std::atan2(to.y(), to.x());
  }
  return s;
}

namespace {

// The stages of step(), in chain order; each reads the state at the start of the step and its stage's inputs.

// Herd estimates (eq. 26, delayed by herders.measurement_delay): each herder's into ws->estimates (one entry when
// they all agree); returns their mean h, the shared controller state's estimate [m].
Vec3 estimate_herd(const Model& model, State* st, Workspace* ws) {
  const HerderParams& hd = model.herders;
  const Vec3 mean = hd.measurement_delay > 0.0 ? delayed_herd_centre(hd.measurement_delay, herd_mean(st->sheep), st)
                                               : herd_mean(st->sheep);
  std::vector<Vec3>& estimates = ws->estimates;
  const NoiseParams& meas = hd.measurement_noise;
  if (meas.magnitude <= 0.0) {
    estimates.assign(1, mean);
    return mean;
  }
  const std::size_t m = st->herders.size();
  redraw_if_due(meas, st->t, model.sim.dt, model.controller.dimension, st->rng, &st->measurement_redraw_at,
                &st->measurement_x);
  estimates.resize(m);
  Vec3 h = Vec3::Zero();
  for (std::size_t j = 0; j < m; ++j) {
    estimates[j] = mean + meas.magnitude * st->measurement_x[j];
    h += estimates[j];
  }
  return h / static_cast<double>(m);
}

// Route target [m]: held (the tracked point itself), a certified or plain lookahead carrot, or waypoint switching
// on the tracked point. `certified`: the corridor when the carrot is certified, else null.
Vec3 route_target(const Model& model, const Controller& controller, const Mission& mission,
                  const HerderStrategy& strategy, const Corridor* certified, const Vec3& h, State* st,
                  Workspace* ws) {
  if (st->input.hold) return strategy.tracked_point(model, controller, *st, h);  // speed command 0 [m]
  if (model.sim.lookahead > 0.0 && certified) {
    const Vec3 p = strategy.tracked_point(model, controller, *st, h);
    const double l = model.controller.offset;
    const double grow = certified->ramp > 0.0 ? std::min(1.0, st->t / certified->ramp) : 1.0;
    const double reach = l + (std::max(model.sim.lookahead, l) - l) * grow;
    return certified_carrot(mission, *certified, controller, h, p, reach, model.controller.dimension, st, ws);
  }
  if (model.sim.lookahead > 0.0) return lookahead_target(mission, h, model.sim.lookahead, st, ws);
  const Vec3 tracked = strategy.tracked_point(model, controller, *st, h);
  while (st->target < mission.waypoints.size() &&
         (tracked - mission.waypoints[st->target]).norm() < model.sim.waypoint_tolerance)
    ++st->target;
  return st->target < mission.waypoints.size() ? mission.waypoints[st->target] : mission.goal;
}

// A double integrator with a finite max_acceleration brakes onto its slot and gets the slot's velocity fed.
bool braking(const HerderParams& hd) {
  return hd.vehicle == VehicleKind::kDoubleIntegrator && std::isfinite(hd.max_acceleration) && !hd.perfect_tracking;
}

// Strategy: one slot per herder into st->report.desired (the step before's kept in ws->slots0 for a braking
// vehicle); a monitor's per-herder override (approach routes) replaces it.
void herder_slots(const Model& model, const Controller& controller, const HerderStrategy& strategy,
                  const Corridor* certified, const Vec3& h, const Vec3& target, State* st, Workspace* ws) {
  if (braking(model.herders)) ws->slots0 = st->report.desired;
  const double inf = std::numeric_limits<double>::infinity();
  const double spread_rate = certified ? certified->max_spread_rate : inf;
  const double turn_rate = certified ? certified->max_turn_rate : inf;
  strategy.desired(model, StrategyInput{controller, h, ws->estimates, target, spread_rate, turn_rate}, st);
  const std::size_t m = st->herders.size();
  for (std::size_t j = 0; j < st->input.herder_override.size() && j < m; ++j)
    if (st->input.herder_override[j]) st->report.desired[j] = *st->input.herder_override[j];
}

// Vehicle: corrected tracking law d_dot = K_d (d* - d) (eqs. 13/25, ERRATA row 5), speed-limited, into
// ws->herder_vel [m/s]. Perfect tracking puts each herder not under an external command on its slot instead.
void track_slots(const Model& model, State* st, Workspace* ws) {
  const HerderParams& hd = model.herders;
  const std::size_t m = st->herders.size();
  std::vector<Vec3>& herder_vel = ws->herder_vel;
  herder_vel.resize(m);
  if (hd.perfect_tracking) {
    // A herder under an external command is not placed on its slot: the command moves it (below).
    const auto& command = st->input.herder_command;
    for (std::size_t j = 0; j < m; ++j)
      if (j >= command.size() || !command[j]) st->herders[j] = st->report.desired[j];
    for (auto& v : herder_vel) v.setZero();
    return;
  }
  // A double integrator gets its slot's velocity fed forward and a correction no faster than it can brake to rest
  // on the slot, |K_d e| <= sqrt(2 a |e|) (the braking curve): K_d e alone overshoots a moving slot and can grow
  // into a limit cycle when a_max is low. A slot that jumps farther than max_speed dt in one step (a new
  // formation, an approach route's end) is not fed. (Unicycles keep K_d e: the same law made their start on
  // small rings worse, measured on the stress worlds, docs/closed_loop.md.)
  const double dt = model.sim.dt;
  const bool brake = braking(hd), feed = brake && ws->slots0.size() == m && st->t > 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const Vec3 e = st->report.desired[j] - st->herders[j];
    Vec3 v = hd.tracking_gain * e;
    if (brake) {
      const double cap = std::sqrt(2.0 * hd.max_acceleration * e.norm()), n = v.norm();
      if (n > cap) v *= cap / n;
      if (feed) {
        const Vec3 moved = st->report.desired[j] - ws->slots0[j];
        if (moved.norm() <= hd.max_speed * dt) v += moved / dt;
      }
    }
    const double speed = v.norm();
    if (speed > hd.max_speed) v *= hd.max_speed / speed;
    herder_vel[j] = v;
  }
}

// Zero-order hold: the herder controller runs at its instants (herders.control_period), the command is held in
// between.
void hold_commands(const Model& model, State* st, Workspace* ws) {
  const HerderParams& hd = model.herders;
  if (hd.control_period <= 0.0) return;
  if (st->t + 0.5 * model.sim.dt >= st->control_at || st->held_command.size() != ws->herder_vel.size()) {
    st->held_command = ws->herder_vel;
    st->control_at = st->t + hd.control_period;
  } else {
    ws->herder_vel = st->held_command;
  }
}

// Safety layer: the one given, else HerderAvoidance when herders.avoidance.enabled; counts the herder-steps it
// changed.
void apply_safety(const Model& model, const SafetyLayer* safety, const ObstacleField* obstacles, State* st,
                  Workspace* ws) {
  const HerderAvoidance builtin(obstacles, &ws->planes);
  if (!safety && model.herders.avoidance.enabled) safety = &builtin;
  if (!safety) return;
  const std::size_t m = st->herders.size();
  std::vector<Vec3>& asked = ws->asked;  // the commands before the safety layer, to count its interventions
  asked = ws->herder_vel;
  if (st->herder_velocity.size() != m) st->herder_velocity.assign(m, Vec3::Zero());
  safety->filter(model, *st, &ws->herder_vel);
  for (std::size_t j = 0; j < m; ++j) st->report.safety_interventions += (ws->herder_vel[j] - asked[j]).norm() > 1e-12;
}

// The external command replaces the strategy's velocity (herders.max_speed and then the vehicle model still apply
// to it); then the actuation noise.
void command_herders(const Model& model, State* st, Workspace* ws) {
  const HerderParams& hd = model.herders;
  const std::size_t m = st->herders.size();
  std::vector<Vec3>& herder_vel = ws->herder_vel;
  const auto& command = st->input.herder_command;
  for (std::size_t j = 0; j < command.size() && j < m; ++j)
    if (command[j]) {
      Vec3 u = *command[j];
      const double speed = u.norm();
      if (speed > hd.max_speed) u *= hd.max_speed / speed;
      herder_vel[j] = u;
    }
  if (hd.actuation_noise > 0.0)
    for (std::size_t j = 0; j < m; ++j)
      herder_vel[j] += hd.actuation_noise * draw_unit_noise(st->rng, NoiseDistribution::kUniformSymmetric,
                                                            model.controller.dimension);
}

// Herd model (eq. 2 and flocking, or Stroembom's agents), then motion noise (Sec. V-C) and the wall slide, into
// ws->sheep_vel [m/s]. `walls`: the obstacles when the herd slides along them, else null.
void move_herd(const Model& model, const ObstacleField* walls, State* st, Workspace* ws) {
  const HerdParams& hp = model.herd;
  redraw_if_due(hp.motion_noise, st->t, model.sim.dt, model.controller.dimension, st->rng, &st->motion_redraw_at,
                &st->motion_x);
  std::vector<Vec3>& sheep_vel = ws->sheep_vel;
  herd_model(hp.model).velocities(model, st, ws, &sheep_vel);
  if (hp.motion_noise.magnitude > 0.0)
    for (std::size_t i = 0; i < st->sheep.size(); ++i) sheep_vel[i] += hp.motion_noise.magnitude * st->motion_x[i];
  if (walls) slide_along_walls(hp, *walls, st->sheep, &sheep_vel);
}

// Integration over dt: sheep by Euler, herders through their vehicle model (positions at the start of the step
// kept in ws->herders0 / ws->sheep0 for the contact sweep); 2-D runs stay in z = 0; sheep pushed out of walls.
void integrate(const Model& model, const ObstacleField* walls, State* st, Workspace* ws) {
  const HerderParams& hd = model.herders;
  const double dt = model.sim.dt;
  const std::size_t n = st->sheep.size(), m = st->herders.size();
  ws->herders0 = st->herders;
  // The step's start kept by a swap, the new positions written into the other buffer: every thread has read
  // st->sheep this step (the tree), and a write over it would first take each line out of the other cores' caches.
  std::swap(ws->sheep0, st->sheep);
  st->sheep.resize(n);
  const bool planar = model.controller.dimension == 2;
  parallel_for(ws->pool, n, resolve_threads(model.sim.threads, n), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      st->sheep[i] = ws->sheep0[i] + dt * ws->sheep_vel[i];
      if (planar) st->sheep[i].z() = 0.0;
    }
  });
  const std::vector<Vec3>& herder_vel = ws->herder_vel;
  if (hd.vehicle == VehicleKind::kIntegrator || hd.perfect_tracking) {
    for (std::size_t j = 0; j < m; ++j) st->herders[j] += dt * herder_vel[j];
    st->herder_velocity.assign(herder_vel.begin(), herder_vel.end());
  } else {
    const HerderVehicle& vehicle = herder_vehicle(hd.vehicle);
    st->herder_velocity.resize(m, Vec3::Zero());
    st->herder_heading.resize(m, 0.0);
    st->herder_speed.resize(m, 0.0);
    for (std::size_t j = 0; j < m; ++j) {
      VehicleState v{st->herders[j], st->herder_velocity[j], st->herder_heading[j], st->herder_speed[j]};
      vehicle.advance(hd, dt, herder_vel[j], &v);
      st->herders[j] = v.position;
      st->herder_velocity[j] = v.velocity;
      st->herder_heading[j] = v.heading;
      st->herder_speed[j] = v.speed;
    }
  }
  if (planar)
    for (auto& d : st->herders) d.z() = 0.0;
  if (walls) st->report.wall_corrections += keep_out_of_walls(model.herd, *walls, &st->sheep);
}

}  // namespace

void step(const Model& model, const Controller& controller, const Mission& mission, State* st, Workspace* ws,
          const SafetyLayer* safety, const ObstacleField* obstacles, const Corridor* corridor) {
  const HerderStrategy& strategy = herder_strategy(model.controller.strategy);
  const bool certify = corridor && corridor->field && corridor->clearance > 0.0 &&
                       model.controller.strategy == StrategyKind::kPointOffset;
  const Corridor* certified = certify ? corridor : nullptr;
  const ObstacleField* walls = obstacles && model.herd.walls.response == WallResponse::kSlide ? obstacles : nullptr;
  const Vec3 h = estimate_herd(model, st, ws);
  const Vec3 target = route_target(model, controller, mission, strategy, certified, h, st, ws);
  st->report.current_target = target;
  herder_slots(model, controller, strategy, certified, h, target, st, ws);
  track_slots(model, st, ws);
  hold_commands(model, st, ws);
  apply_safety(model, safety, obstacles, st, ws);
  command_herders(model, st, ws);
  move_herd(model, walls, st, ws);
  integrate(model, walls, st, ws);
  count_contacts(model, ws->herders0, ws->sheep0, st, ws);
  strategy.advance(model, controller, st, model.sim.dt);
  st->t += model.sim.dt;
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::kRunning: return "running";
    case RunStatus::kReachedGoal: return "reached_goal";
    case RunStatus::kTimeout: return "timeout";
    case RunStatus::kCollision: return "collision";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kCancelled: return "cancelled";
    case RunStatus::kStalled: return "stalled";
  }
  return "unknown";
}

Vec3 tracked_point(const Model& model, const Controller& controller, const State& state, const Vec3& herd) {
  return herder_strategy(model.controller.strategy).tracked_point(model, controller, state, herd);
}

bool at_goal(const Model& model, const Controller& controller, const Mission& mission, const State& st) {
  if (st.target < mission.waypoints.size()) return false;
  const double tol = model.sim.goal_tolerance;
  if (model.sim.success == SuccessRule::kAll) {
    for (const Vec3& s : st.sheep)
      if ((s - mission.goal).norm() > tol) return false;
    return true;
  }
  return (tracked_point(model, controller, st, herd_mean(st.sheep)) - mission.goal).norm() <= tol;
}

double standstill_push(const Model& model, const Controller& controller, const State& st) {
  if (model.controller.strategy != StrategyKind::kPointOffset || st.sheep.empty()) return 0.0;
  ControlOutput still;
  still.R = controller.rotation(st.control);
  still.spread = controller.speed_map().spread(0.0);
  std::vector<Vec3> slots;
  controller.desired_positions(still, {herd_mean(st.sheep)}, &slots);
  Vec3 sum = Vec3::Zero();
  for (const Vec3& s : st.sheep) sum += repulsion_velocity(s, slots, model.herd.repulsion_gain, model.herd.min_distance);
  const Vec3 point = controller.speed_map().speed(still.spread) * still.R.col(0);  // 0 unless it cannot stop [m/s]
  return (sum / static_cast<double>(st.sheep.size()) - point).norm();
}

std::string standstill_note(const Model& model, const Controller& controller, const Mission& mission,
                            const State& st) {
  if (st.target < mission.waypoints.size()) return "";  // not yet on the last leg
  const double push = standstill_push(model, controller, st);
  const double settle = model.controller.gain * model.sim.goal_tolerance;  // k x tolerance [m/s]
  if (!(push > settle)) return "";
  std::ostringstream os;
  os << std::fixed << std::setprecision(3) << "; standing still, the formation pushes this herd of " << st.sheep.size()
     << " sheep at " << push << " m/s (eq. 2 over the sheep), more than k x goal.tolerance = " << settle
     << " m/s: the offset point cannot settle on the goal (more herders or a larger controller.radius hold it, "
        "docs/closed_loop.md)";
  return os.str();
}

namespace {
bool finite_state(const State& s) {
  for (const Vec3& v : s.sheep)
    if (!v.allFinite()) return false;
  for (const Vec3& v : s.herders)
    if (!v.allFinite()) return false;
  return std::isfinite(s.control.psi) && s.control.q.coeffs().allFinite();
}

// The recorded sheep (simulation.herd_sampling): positions of `indices`, in that order [m].
std::vector<Vec3> subset(const std::vector<Vec3>& sheep, const std::vector<std::size_t>& indices) {
  std::vector<Vec3> out;
  out.reserve(indices.size());
  for (std::size_t i : indices)
    if (i < sheep.size()) out.push_back(sheep[i]);
  return out;
}

double min_separation(const std::vector<Vec3>& d) {
  // min of squared distances, one sqrt: identical to the min of the norms (sqrt is monotone and exact-rounded).
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < d.size(); ++a)
    for (std::size_t b = a + 1; b < d.size(); ++b) best = std::min(best, (d[a] - d[b]).squaredNorm());
  return std::sqrt(best);
}
}  // namespace

Simulation::Simulation(const Model& model, const Controller& controller, Mission mission, State state,
                       const SimulateOptions& options)
    : model_(model), controller_(controller), mission_(std::move(mission)), st_(std::move(state)), options_(options) {
  const SimParams& sp = model.sim;
  total_steps_ = static_cast<std::size_t>(std::llround(sp.duration / sp.dt));
  stride_ = static_cast<std::size_t>(std::max<long long>(1, std::llround(sp.sample_interval / sp.dt)));
  const double d0 = (herd_mean(st_.sheep) - mission_.goal).norm();
  diverge_at_ = sp.divergence_distance > 0.0 ? sp.divergence_distance : 100.0 + 10.0 * d0;
  out_.herder_distance.assign(st_.herders.size(), 0.0);
  out_.min_herder_separation = min_separation(st_.herders);
  out_.min_offset_distance = std::numeric_limits<double>::infinity();
  sample();
  done_ = total_steps_ == 0;
}

double Simulation::offset_distance() const {
  return (tracked_point(model_, controller_, st_, herd_mean(st_.sheep)) - mission_.goal).norm();
}

void Simulation::sample() {
  if (!model_.sim.record_trajectory) return;
  Trajectory& tr = out_.trajectory;
  const Vec3 op = tracked_point(model_, controller_, st_, herd_mean(st_.sheep));
  tr.t.push_back(st_.t);
  tr.herd.push_back(model_.sim.herd_sample.empty() ? st_.sheep : subset(st_.sheep, model_.sim.herd_sample));
  tr.herders.push_back(st_.herders);
  tr.offset_point.push_back(op);
  tr.offset_distance.push_back((op - mission_.goal).norm());
  tr.spread.push_back(herd_spread(st_.sheep));
  tr.target.push_back(st_.target);
  const VehicleKind vehicle = model_.herders.vehicle;
  if (vehicle != VehicleKind::kIntegrator) tr.herder_speed.push_back(st_.herder_speed);
  if (herder_vehicle(vehicle).has_heading()) tr.herder_heading.push_back(st_.herder_heading);
}

// One pass of the loop of simulate(): step k_, its checks, sampling, progress and cancellation.
void Simulation::step_once() {
  const SimParams& sp = model_.sim;
  const std::size_t k = k_;
  prev_herders_ = st_.herders;
  step(model_, controller_, mission_, &st_, &ws_, options_.safety, options_.obstacles,
       options_.corridor.field ? &options_.corridor : nullptr);
  ++out_.steps;
  ++k_;
  if (!finite_state(st_)) {
    status_ = RunStatus::kDiverged;
    reason_ = "the state became non-finite at t = " + seconds(st_.t) + " s";
    done_ = true;
    return;
  }
  for (std::size_t j = 0; j < st_.herders.size(); ++j)
    out_.herder_distance[j] += (st_.herders[j] - prev_herders_[j]).norm();
  out_.min_herder_separation = std::min(out_.min_herder_separation, min_separation(st_.herders));
  out_.max_spread = std::max(out_.max_spread, herd_spread(st_.sheep));
  out_.min_offset_distance = std::min(out_.min_offset_distance, offset_distance());
  const bool at_goal = control::at_goal(model_, controller_, mission_, st_);
  if (at_goal && !out_.time_to_goal) out_.time_to_goal = st_.t;
  for (int mode : st_.herder_mode) ++(mode == 1 ? out_.collect_steps : out_.drive_steps);
  if (options_.monitor) {
    const RunStatus verdict = options_.monitor->after_step(model_, &mission_, &st_, &reason_);
    if (verdict != RunStatus::kRunning) status_ = verdict;
  }
  if (status_ == RunStatus::kRunning && at_goal && sp.stop_at_goal) status_ = RunStatus::kReachedGoal;
  if (status_ == RunStatus::kRunning && (herd_mean(st_.sheep) - mission_.goal).norm() > diverge_at_) {
    status_ = RunStatus::kDiverged;
    reason_ = "the herd went farther than " + seconds(diverge_at_) + " m from the goal";
  }
  if ((k + 1) % stride_ == 0 && status_ == RunStatus::kRunning) sample();
  if (options_.progress && (k & 1023) == 0) options_.progress(st_.t);
  if (options_.cancel && (k & 255) == 0 && status_ == RunStatus::kRunning && options_.cancel->load()) {
    status_ = RunStatus::kCancelled;
    reason_ = "cancelled at t = " + seconds(st_.t) + " s";
  }
  done_ = status_ != RunStatus::kRunning || k_ >= total_steps_;
}

std::size_t Simulation::advance(std::size_t steps) {
  std::size_t ran = 0;
  for (; ran < steps && !done_; ++ran) step_once();
  return ran;
}

Outcome Simulation::finish() {
  const SimParams& sp = model_.sim;
  done_ = true;
  if (status_ == RunStatus::kRunning) {
    const bool held = control::at_goal(model_, controller_, mission_, st_);
    status_ = held ? RunStatus::kReachedGoal : RunStatus::kTimeout;
    if (!held) reason_ = "the goal was not reached within " + seconds(sp.duration) + " s";
  }
  if (status_ == RunStatus::kStalled || status_ == RunStatus::kTimeout)
    reason_ += standstill_note(model_, controller_, mission_, st_);
  if (sp.record_trajectory && (out_.trajectory.t.empty() || out_.trajectory.t.back() < st_.t)) sample();
  Outcome out = std::move(out_);
  out.status = status_;
  out.reason = status_ == RunStatus::kReachedGoal ? "" : reason_;
  out.time = st_.t;
  out.wall_corrections = st_.report.wall_corrections;
  out.safety_interventions = st_.report.safety_interventions;
  out.herder_contacts = st_.report.herder_contacts;
  out.sheep_contacts = st_.report.sheep_contacts;
  out.final_goal_distance = (herd_mean(st_.sheep) - mission_.goal).norm();
  out.final_offset_distance = offset_distance();
  out.final_all_in_goal = true;
  for (const Vec3& s : st_.sheep) out.final_all_in_goal = out.final_all_in_goal && (s - mission_.goal).norm() <= sp.goal_tolerance;
  if (!std::isfinite(out.min_herder_separation)) out.min_herder_separation = 0.0;
  return out;
}

Outcome simulate(const Model& model, const Controller& controller, Mission mission, State state,
                 const SimulateOptions& options) {
  Simulation sim(model, controller, std::move(mission), std::move(state), options);
  sim.run();
  return sim.finish();
}

}  // namespace herd::control
