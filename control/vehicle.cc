#include "herd/control/vehicle.h"

#include <algorithm>
#include <cmath>

namespace herd::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// d_dot = u: the paper's herder. The arithmetic is the step chain's before vehicles existed (bit for bit).
class Integrator final : public HerderVehicle {
 public:
  void advance(const HerderParams&, double dt, const Vec3& u, VehicleState* s) const override {
    s->position += dt * u;
    s->velocity = u;
    s->speed = u.norm();
  }
};

// v_dot = a: the velocity moves toward u by at most max_acceleration dt per step, then |v| <= max_speed;
// semi-implicit Euler (the new velocity moves the position).
class DoubleIntegrator final : public HerderVehicle {
 public:
  void advance(const HerderParams& p, double dt, const Vec3& u, VehicleState* s) const override {
    Vec3 v = u;  // within the limit the command is reached in one step (exactly: no round-off through u - v)
    const Vec3 dv = u - s->velocity;
    const double dv_max = p.max_acceleration * dt, n = dv.norm();
    if (n > dv_max) v = s->velocity + dv * (dv_max / n);
    const double speed = v.norm();
    if (speed > p.max_speed) v *= p.max_speed / speed;
    s->velocity = v;
    s->speed = v.norm();
    s->position += dt * v;
  }
};

// Differential drive: the point-offset law gives (v, omega), clipped to the acceleration (on v), speed and turn
// limits, then one exact arc.
class Unicycle final : public HerderVehicle {
 public:
  void advance(const HerderParams& p, double dt, const Vec3& u, VehicleState* s) const override {
    UnicycleCommand c = point_offset_law(s->heading, u, p.unicycle_offset);
    if (std::isfinite(p.max_acceleration))
      c.v = std::clamp(c.v, s->speed - p.max_acceleration * dt, s->speed + p.max_acceleration * dt);
    c.v = std::clamp(c.v, -p.max_speed, p.max_speed);
    c.omega = std::clamp(c.omega, -p.max_turn_rate, p.max_turn_rate);
    const Vec3 before = s->position;
    unicycle_step(c.v, c.omega, dt, &s->position, &s->heading);
    s->velocity = (s->position - before) / dt;
    s->speed = c.v;
  }
  bool has_heading() const override { return true; }
};

}  // namespace

UnicycleCommand point_offset_law(double psi, const Vec3& u, double offset) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * u.x() + s * u.y(), (-s * u.x() + c * u.y()) / offset};
}

void unicycle_step(double v, double omega, double dt, Vec3* position, double* psi) {
  const double a = *psi, b = a + omega * dt;
  if (std::abs(omega * dt) > 1e-9) {
    const double r = v / omega;
    position->x() += r * (std::sin(b) - std::sin(a));
    position->y() -= r * (std::cos(b) - std::cos(a));
  } else {  // the arc's limit, to second order in omega dt
    const double m = 0.5 * (a + b);
    position->x() += v * dt * std::cos(m);
    position->y() += v * dt * std::sin(m);
  }
  *psi = wrap(b);
}

const HerderVehicle& herder_vehicle(VehicleKind kind) {
  static const Integrator integrator;
  static const DoubleIntegrator double_integrator;
  static const Unicycle unicycle;
  switch (kind) {
    case VehicleKind::kDoubleIntegrator: return double_integrator;
    case VehicleKind::kUnicycle: return unicycle;
    case VehicleKind::kIntegrator: break;
  }
  return integrator;
}

}  // namespace herd::control
