#include "herd/control/avoidance.h"

#include <algorithm>
#include <cmath>

namespace herd::control {
namespace {

Vec3 flat(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }
double cross(const Vec3& a, const Vec3& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

// RVO2's construction: the truncated velocity obstacle of b for a (cone of apex 0 and legs tangent to the disc of
// radius R around p_b - p_a, cut off by the disc of radius R/tau around (p_b - p_a)/tau); u is the smallest change
// of the relative velocity that leaves it; a takes half of u.
OrcaPlane orca_plane(const Vec3& p_a, const Vec3& v_a, const Vec3& p_b, const Vec3& v_b, double R, double tau,
                     double dt) {
  const Vec3 rel_p = flat(p_b - p_a), rel_v = flat(v_a - v_b);
  const double dist2 = rel_p.squaredNorm(), R2 = R * R;
  Vec3 u, normal;
  if (dist2 > R2) {
    const Vec3 w = rel_v - rel_p / tau;
    const double w2 = w.squaredNorm(), dot1 = w.dot(rel_p);
    if (dot1 < 0.0 && dot1 * dot1 > R2 * w2) {  // nearest boundary point on the cut-off circle
      const double wl = std::sqrt(w2);
      const Vec3 unit = wl > 0.0 ? Vec3(w / wl) : Vec3(-rel_p.normalized());
      normal = unit;
      u = (R / tau - wl) * unit;
    } else {  // on a leg
      const double leg = std::sqrt(dist2 - R2);
      Vec3 dir;
      if (cross(rel_p, w) > 0.0)
        dir = Vec3(rel_p.x() * leg - rel_p.y() * R, rel_p.x() * R + rel_p.y() * leg, 0.0) / dist2;
      else
        dir = -Vec3(rel_p.x() * leg + rel_p.y() * R, -rel_p.x() * R + rel_p.y() * leg, 0.0) / dist2;
      u = rel_v.dot(dir) * dir - rel_v;
      // The allowed side of the leg line is away from the cone's axis.
      normal = Vec3(-dir.y(), dir.x(), 0.0);
      if (normal.dot(rel_p) > 0.0) normal = -normal;
    }
  } else {  // already overlapping: get out within one step
    const Vec3 w = rel_v - rel_p / dt;
    const double wl = w.norm();
    const Vec3 unit = wl > 0.0 ? Vec3(w / wl) : Vec3(-rel_p.normalized());
    normal = unit;
    u = (R / dt - wl) * unit;
  }
  return {flat(v_a) + 0.5 * u, normal};
}

void HerderAvoidance::filter(const Model& model, const State& st, std::vector<Vec3>* vel) const {
  const AvoidanceParams& a = model.herders.avoidance;
  const std::size_t m = st.herders.size();
  const double R = 2.0 * model.herders.body_radius + a.margin, dt = model.sim.dt;
  const double vmax = std::isfinite(model.herders.max_speed) ? model.herders.max_speed : 1e300;
  const double reach = R + 2.0 * vmax * a.time_horizon;
  std::vector<OrcaPlane> own;
  std::vector<OrcaPlane>& planes = planes_ ? *planes_ : own;
  std::vector<Vec3>& out = *vel;  // out[j] depends on (*vel)[j] only: filtered in place
  for (std::size_t j = 0; j < m; ++j) {
    planes.clear();
    const Vec3 vj = j < st.herder_velocity.size() ? st.herder_velocity[j] : Vec3::Zero();
    for (std::size_t k = 0; k < m; ++k) {
      if (k == j || (st.herders[k] - st.herders[j]).norm() > reach) continue;
      const Vec3 vk = k < st.herder_velocity.size() ? st.herder_velocity[k] : Vec3::Zero();
      planes.push_back(orca_plane(st.herders[j], vj, st.herders[k], vk, R, a.time_horizon, dt));
    }
    // Cyclic projection onto the half-planes (a few sweeps) from the preferred velocity u_j.
    Vec3 v = out[j];
    for (int sweep = 0; sweep < 8 && !planes.empty(); ++sweep) {
      bool moved = false;
      for (const OrcaPlane& h : planes) {
        const double g = (v - h.point).dot(h.normal);
        if (g < 0.0) {
          v -= g * h.normal;
          moved = true;
        }
      }
      if (!moved) break;
    }
    const double s = v.norm();
    if (s > vmax) v *= vmax / s;
    out[j] = v;
  }
  // Obstacle push: within obstacle_range of body clearance, the inward component of the command is faded out and
  // an outward speed up to obstacle_push is added (both weighted by min(1, (range - c)/range)).
  if (obstacles_) {
    for (std::size_t j = 0; j < m; ++j) {
      const double c = obstacles_->clearance(st.herders[j]) - model.herders.body_radius;
      if (c >= a.obstacle_range) continue;
      const Vec3 n = obstacles_->gradient(st.herders[j]);
      if (n.squaredNorm() == 0.0) continue;
      const double w = std::min(1.0, (a.obstacle_range - c) / a.obstacle_range);
      const double inward = -out[j].dot(n);
      if (inward > 0.0) out[j] += w * inward * n;
      out[j] += w * a.obstacle_push * n;
    }
  }
}

}  // namespace herd::control
