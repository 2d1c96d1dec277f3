#include "herd/control/corridor.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace herd::control {

bool certify_carrot(const Corridor& cor, const Controller& controller, ControlState s, Vec3 h, const Vec3& carrot,
                    int dim, std::vector<Vec3>* path) {
  const SpeedMap& map = controller.speed_map();
  const ControllerParams& cp = controller.params();
  const double horizon = 12.0 / cp.gain;  // |p - c| has shrunk by e^-12 by then [s]
  if (path) {
    path->clear();
    path->push_back(h);
  }
  // A herd centre that has drifted below rho (the realisation error) may follow a rollout that gets no closer.
  // A herd centre below rho must climb back at cor.climb per metre travelled (the level rises with `run`).
  const double start = cor.field->clearance(h);
  double run = 0.0;  // distance the herd centre has travelled [m]
  auto level = [&] { return std::min(cor.clearance, start + cor.climb * run); };
  double t = 0.0, free = 0.0;  // free: distance the herd centre may still move before the next field query [m]
  for (int it = 0; it < 20000 && t < horizon; ++it) {
    if (free <= 0.0) {
      const double c = cor.field->clearance(h);
      if (!(c >= level())) return false;
      free = std::max(cor.step, (c - level()) / (cor.lipschitz + cor.climb));
    }
    ControlOutput out = controller.compute(s, h, carrot);  // out.p = p - c (eq. 12 / 18)
    limit_turn_rate(cor.max_turn_rate, &out);
    if (out.p.norm() < 0.25 * cor.step) break;                      // the offset point has arrived
    const double v = map.speed(out.spread);                         // the speed the formation realises [m/s]
    const double w = out.omega.norm();
    double dt = std::min({0.2 / cp.gain, cor.step / std::max(std::abs(v), 1e-12), 0.05 / std::max(w, 1e-12)});
    dt = std::max(dt, 1e-4);
    const double moved = std::abs(v) * dt;
    h += dt * v * out.R.col(0);
    if (dim == 2) h.z() = 0.0;
    controller.integrate(&s, out, dt);
    t += dt;
    free -= moved;
    run += moved;
    if (path && moved > 0.0) path->push_back(h);
  }
  return cor.field->clearance(h) >= level();
}

void route_points(const std::vector<Vec3>& waypoints, const Vec3& goal, std::vector<Vec3>* pts) {
  *pts = waypoints;
  if (pts->empty() || (pts->back() - goal).norm() > 1e-9) pts->push_back(goal);
}

double polyline_distance(const std::vector<Vec3>& pts, const Vec3& p) {
  if (pts.empty()) return std::numeric_limits<double>::infinity();
  double best = (pts[0] - p).norm();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 ab = pts[i + 1] - pts[i];
    const double l2 = ab.squaredNorm();
    const double u = l2 > 0.0 ? std::clamp((p - pts[i]).dot(ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (pts[i] + u * ab - p).norm());
  }
  return best;
}

}  // namespace herd::control
