#include "herd/control/obstacles.h"

#include <algorithm>

#include "herd/core/differences.h"

namespace herd::control {

Vec3 ObstacleField::gradient(const Vec3& p) const {
  const auto field = [this](const Vec3& q) { return clearance(q); };
  const Vec3 g = central_differences(field, dimension(), p, gradient_step());  // scale dropped: normalised below
  const double norm = g.norm();
  return norm > 0.0 ? Vec3(g / norm) : Vec3::Zero();
}

void slide_along_walls(const HerdParams& herd, const ObstacleField& field, const std::vector<Vec3>& sheep,
                       std::vector<Vec3>* velocity) {
  const double range = herd.walls.range, reach = herd.body_radius + range;
  for (std::size_t i = 0; i < sheep.size(); ++i) {
    const double c = field.clearance(sheep[i]);
    if (c >= reach) continue;
    const Vec3 n = field.gradient(sheep[i]);
    Vec3& v = (*velocity)[i];
    const double inward = v.dot(n);  // < 0: towards the wall [m/s]
    if (inward >= 0.0) continue;
    const double w = range > 0.0 ? std::min(1.0, (reach - c) / range) : 1.0;
    v -= w * inward * n;
  }
}

std::size_t keep_out_of_walls(const HerdParams& herd, const ObstacleField& field, std::vector<Vec3>* sheep) {
  const double body = herd.body_radius;
  const double slack = 1e-3 * field.gradient_step();  // land just outside the body radius, not on it [m]
  std::size_t moved = 0;
  for (Vec3& s : *sheep) {
    double c = field.clearance(s);
    if (c >= body) continue;
    ++moved;
    for (int k = 0; k < 4 && c < body; ++k) {
      const Vec3 n = field.gradient(s);
      if (n.isZero()) break;
      s += (body - c + slack) * n;
      c = field.clearance(s);
    }
  }
  return moved;
}

}  // namespace herd::control
