#include "herd/control/controller.h"

#include <algorithm>

#include <cmath>

namespace herd::control {

namespace {
// Herders the speed map is built for: the team's, or (for strategies that use no formation, e.g. a single
// Stroembom shepherd) the smallest usable team, so that the formation helpers stay defined.
int formation_count(const Model& model) {
  if (model.controller.strategy == StrategyKind::kPointOffset) return model.herders.count;
  return std::max(model.herders.count, model.controller.dimension == 2 ? 2 : 4);
}
}  // namespace

Controller::Controller(const Model& model)
    : p_(model.controller),
      map_(model.controller.dimension, formation_count(model), model.controller.radius, model.herd.repulsion_gain,
           model.controller.branch, model.controller.spread_beta),
      polar_(polar_angles(map_.herders(), map_.spread_beta())) {}

Mat3 Controller::rotation(const ControlState& s) const {
  if (p_.dimension == 2) return rotation_zyx(0.0, 0.0, s.psi);
  return s.q.toRotationMatrix();
}

ControlOutput Controller::compute(const ControlState& s, const Vec3& h, const Vec3& g) const {
  ControlOutput out;
  out.R = rotation(s);
  const Vec3 bx = out.R.col(0), by = out.R.col(1), bz = out.R.col(2);
  out.p = h - g + p_.offset * bx;
  out.v = -p_.gain * bx.dot(out.p);                              // eq. 12 / 18
  const double wz = -(p_.gain / p_.offset) * by.dot(out.p);      // eq. 12 / 18
  const double wy = p_.dimension == 3 ? (p_.gain / p_.offset) * bz.dot(out.p) : 0.0;  // eq. 18 (ERRATA row 9)
  out.omega = Vec3(0.0, wy, wz);
  out.spread = map_.spread(out.v);                               // eq. 9 / 22 inverted, saturated
  return out;
}

void limit_turn_rate(double max_turn_rate, ControlOutput* out) {
  const double w = out->omega.norm();  // [rad/s]
  if (std::isfinite(max_turn_rate) && w > max_turn_rate) out->omega *= max_turn_rate / w;
}

void Controller::integrate(ControlState* s, const ControlOutput& out, double dt) const {
  if (p_.dimension == 2) {
    s->psi = std::remainder(s->psi + out.omega.z() * dt, 2.0 * 3.14159265358979323846);
    return;
  }
  // Exponential map of the body rotation over one step keeps R orthonormal.
  const Vec3 phi = out.omega * dt;
  const double angle = phi.norm();
  Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
  if (angle > 1e-15) dq = Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
  s->q = (s->q * dq).normalized();
}

void Controller::desired_positions(const ControlOutput& out, const std::vector<Vec3>& est,
                                   std::vector<Vec3>* desired) const {
  formation_offsets(p_.radius, out.spread, polar_, desired);  // rho_j, then d_j* in place
  for (std::size_t j = 0; j < desired->size(); ++j)
    (*desired)[j] = est[est.size() == 1 ? 0 : j] + out.R * (*desired)[j];
}

ControlState Controller::facing(const Vec3& from, const Vec3& to) const {
  ControlState s;
  const Vec3 d = to - from;
  const double yaw = (d.x() == 0.0 && d.y() == 0.0) ? 0.0 : std::atan2(d.y(), d.x());
  s.psi = yaw;
  const double pitch = p_.dimension == 3 ? -std::atan2(d.z(), std::hypot(d.x(), d.y())) : 0.0;
  s.q = Eigen::Quaterniond(rotation_zyx(0.0, pitch, yaw));
  return s;
}

}  // namespace herd::control
