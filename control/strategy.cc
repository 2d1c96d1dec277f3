#include "herd/control/strategy.h"

#include <algorithm>
#include <cmath>

#include "herd/control/herd_model.h"
#include "herd/control/state.h"

namespace herd::control {
namespace {

//! The paper's point-offset controller (Algorithms 1 and 2): slots on the arc / sphere formation around each
//! herder's herd estimate, the heading integrated as the controller's state.
class PointOffset : public HerderStrategy {
 public:
  void desired(const Model& model, const StrategyInput& in, State* st) const override {
    ControlOutput out = in.controller.compute(st->control, in.herd, in.target);
    if (std::isfinite(in.max_spread_rate) && st->t > 0.0) {  // the spread of the step before, moved at most so far
      const double prev = st->report.last_control.spread, d = in.max_spread_rate * model.sim.dt;
      out.spread = std::clamp(out.spread, prev - d, prev + d);
    }
    limit_turn_rate(in.max_turn_rate, &out);
    in.controller.desired_positions(out, in.estimates, &st->report.desired);
    st->report.last_control = out;
  }
  Vec3 tracked_point(const Model& model, const Controller& controller, const State& st,
                     const Vec3& herd) const override {
    return herd + model.controller.offset * controller.rotation(st.control).col(0);
  }
  void advance(const Model&, const Controller& controller, State* st, double dt) const override {
    controller.integrate(&st->control, st->report.last_control, dt);
  }
};

//! Stroembom's shepherd: while an agent is farther than f(N) from the centre of mass, collect it (go r_a behind
//! it); otherwise drive (go r_a sqrt(N) behind the centre of mass, away from the target); stop while an agent is
//! within stop_factor r_a. Several herders: the first k herders collect the k farthest strays (one each), the
//! others drive from points spread evenly over drive_arc behind the herd. Each moving herder heads for its slot
//! along unit(unit(slot - d) + e eps), eps a random unit vector redrawn every tick (the paper's shepherd noise).
class StrombomShepherd : public HerderStrategy {
 public:
  void desired(const Model& model, const StrategyInput& in, State* st) const override {
    const StrombomStrategyParams& p = model.controller.strombom;
    const double r_a = p.agent_radius * model.herd.strombom.length_scale;
    const std::size_t m = st->herders.size(), n = st->sheep.size();
    const Vec3 centre = in.herd;
    const std::vector<std::size_t> far = strombom::strays(st->sheep, centre, r_a);
    const std::size_t collectors = std::min(m, far.size());
    const std::size_t drivers = m - collectors;
    st->report.desired.resize(m);
    st->herder_mode.assign(m, 0);
    if (p.noise > 0.0) redraw_noise(model, st);
    for (std::size_t j = 0; j < m; ++j) {
      if (j < collectors) {
        st->report.desired[j] = strombom::collecting_point(st->sheep[far[j]], centre, r_a);
        st->herder_mode[j] = 1;
      } else {
        const std::size_t k = j - collectors;
        const double angle = drivers > 1 ? (static_cast<double>(k) / (drivers - 1) - 0.5) * p.drive_arc : 0.0;
        st->report.desired[j] = strombom::driving_point(centre, in.target, r_a, n, angle);
      }
      if (near_an_agent(st->herders[j], st->sheep, p.stop_factor * r_a)) st->report.desired[j] = st->herders[j];
      else if (p.noise > 0.0)
        st->report.desired[j] =
            strombom::noisy_slot(st->herders[j], st->report.desired[j], p.noise, st->herder_noise[j]);
    }
  }
  Vec3 tracked_point(const Model&, const Controller&, const State&, const Vec3& herd) const override { return herd; }

 private:
  // eps_j: one random unit vector per herder per herd.strombom.tick (the paper's time step), from its own stream.
  static void redraw_noise(const Model& model, State* st) {
    const double dt = model.sim.dt, tick = model.herd.strombom.tick;
    if (st->herder_noise.size() == st->herders.size() && st->t + 0.5 * dt < st->shepherd_tick_at) return;
    st->herder_noise.resize(st->herders.size());
    for (Vec3& e : st->herder_noise) e = strombom::random_unit(st->shepherd_rng, model.controller.dimension);
    while (st->shepherd_tick_at <= st->t + 0.5 * dt) st->shepherd_tick_at += tick;
  }
  static bool near_an_agent(const Vec3& herder, const std::vector<Vec3>& agents, double radius) {
    for (const Vec3& a : agents)
      if ((a - herder).norm() < radius) return true;
    return false;
  }
};

}  // namespace

const HerderStrategy& herder_strategy(StrategyKind kind) {
  static const PointOffset point_offset;
  static const StrombomShepherd shepherd;
  return kind == StrategyKind::kStrombom ? static_cast<const HerderStrategy&>(shepherd) : point_offset;
}

namespace strombom {

double collect_threshold(double r_a, std::size_t n) { return r_a * std::pow(static_cast<double>(n), 2.0 / 3.0); }

Vec3 collecting_point(const Vec3& agent, const Vec3& centre, double r_a) { return agent + r_a * unit(agent - centre); }

Vec3 driving_point(const Vec3& centre, const Vec3& target, double r_a, std::size_t n, double angle) {
  Vec3 away = unit(centre - target);
  if (angle != 0.0) away = Eigen::AngleAxisd(angle, Vec3::UnitZ()) * away;
  return centre + r_a * std::sqrt(static_cast<double>(n)) * away;
}

Vec3 noisy_slot(const Vec3& herder, const Vec3& slot, double e, const Vec3& eps) {
  const Vec3 to = slot - herder;
  const Vec3 heading = unit(unit(to) + e * eps);
  return herder + to.norm() * heading;
}

std::vector<std::size_t> strays(const std::vector<Vec3>& agents, const Vec3& centre, double r_a) {
  const double f = collect_threshold(r_a, agents.size());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < agents.size(); ++i)
    if ((agents[i] - centre).norm() > f) out.push_back(i);
  std::sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
    const double da = (agents[a] - centre).norm(), db = (agents[b] - centre).norm();
    return da != db ? da > db : a < b;
  });
  return out;
}

}  // namespace strombom
}  // namespace herd::control
