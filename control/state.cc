#include "herd/control/state.h"

#include <algorithm>

namespace herd::control {

Vec3 herd_mean(const std::vector<Vec3>& sheep) {
  Vec3 m = Vec3::Zero();
  for (const Vec3& s : sheep) m += s;
  return sheep.empty() ? m : Vec3(m / static_cast<double>(sheep.size()));
}

double herd_spread(const std::vector<Vec3>& sheep) {
  const Vec3 m = herd_mean(sheep);
  double r = 0.0;
  for (const Vec3& s : sheep) r = std::max(r, (s - m).norm());
  return r;
}

}  // namespace herd::control
