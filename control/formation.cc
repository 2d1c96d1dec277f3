#include "herd/control/formation.h"

#include <cmath>

#include "herd/control/speed_map.h"

namespace herd::control {

Mat3 rotation_zyx(double roll, double pitch, double yaw) {
  const double cf = std::cos(roll), sf = std::sin(roll), ct = std::cos(pitch), st = std::sin(pitch);
  const double cp = std::cos(yaw), sp = std::sin(yaw);
  Mat3 R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Mat3 hat(const Vec3& w) {
  Mat3 H;
  H << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return H;
}

Vec3 euler_rates(double roll, double pitch, const Vec3& w) {
  const double cf = std::cos(roll), sf = std::sin(roll), tt = std::tan(pitch), ct = std::cos(pitch);
  return Vec3(w.x() + sf * tt * w.y() + cf * tt * w.z(), cf * w.y() - sf * w.z(), (sf * w.y() + cf * w.z()) / ct);
}

PolarAngles polar_angles(int m, double spread_beta) {
  PolarAngles p;
  const double c0 = -0.5, dc = 1.0 / (m - 1);
  for (int j = 0; j < m; ++j) {
    const double b = spread_beta * (c0 + j * dc);  // polar angle of herder j [rad]
    p.cos_b.push_back(std::cos(b));
    p.sin_b.push_back(std::sin(b));
  }
  return p;
}

void formation_offsets(int m, double r, double spread, double spread_beta, std::vector<Vec3>* offsets) {
  formation_offsets(r, spread, polar_angles(m, spread_beta), offsets);
}

void formation_offsets(double r, double spread, const PolarAngles& polar, std::vector<Vec3>* offsets) {
  const int m = static_cast<int>(polar.cos_b.size());
  offsets->resize(m);
  // exp(i spread c_j) by recurrence over the equally spaced c_j (as in SpeedMap).
  const double c0 = -0.5, dc = 1.0 / (m - 1);
  double zr = std::cos(spread * c0), zi = std::sin(spread * c0);
  const double wr = std::cos(spread * dc), wi = std::sin(spread * dc);
  for (int j = 0; j < m; ++j) {
    const double cb = polar.cos_b[j], sb = polar.sin_b[j];
    (*offsets)[j] = Vec3(-r * zr * cb, -r * zi * cb, -r * sb);
    const double nr = zr * wr - zi * wi;
    zi = zr * wi + zi * wr;
    zr = nr;
  }
}

Vec3 repulsion_velocity(const Vec3& s, const std::vector<Vec3>& herders, double gain, double min_distance) {
  Vec3 v = Vec3::Zero();
  for (const Vec3& d : herders) {
    const Vec3 e = s - d;
    const double dist = std::max(e.norm(), min_distance);
    v += e / (dist * dist * dist);
  }
  return gain * v;
}

}  // namespace herd::control
