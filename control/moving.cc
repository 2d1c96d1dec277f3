#include "herd/control/moving.h"

#include <algorithm>
#include <cmath>

namespace herd::control {
namespace {

constexpr int kMaxPieces = 4096;  // knots inside one step considered at most (a faster loop is sampled coarser)

// Position on the non-repeating polyline at time `time` (held before the first and after the last knot) [m].
Vec3 polyline_at(const MovingObstacle& o, double time) {
  if (time <= o.t.front()) return o.p.front();
  if (time >= o.t.back()) return o.p.back();
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(o.t.begin(), o.t.end(), time) - o.t.begin());
  const double u = (time - o.t[k - 1]) / (o.t[k] - o.t[k - 1]);
  return o.p[k - 1] + u * (o.p[k] - o.p[k - 1]);
}

// Time mapped into the first period of a looping path [s].
double phase(const MovingObstacle& o, double time) {
  const double t0 = o.t.front(), period = o.t.back() - t0;
  if (!o.loop || time <= t0 || !(period > 0.0)) return time;
  return t0 + std::fmod(time - t0, period);
}

// Knot times strictly inside (t0, t1), in order, at most kMaxPieces [s].
std::vector<double> knots_inside(const MovingObstacle& o, double t0, double t1) {
  std::vector<double> out;
  const double first = o.t.front(), period = o.t.back() - first;
  const bool loop = o.loop && period > 0.0;
  double cycle = loop ? std::floor((std::max(t0, first) - first) / period) : 0.0;
  for (; out.size() < static_cast<std::size_t>(kMaxPieces); cycle += 1.0) {
    const double shift = cycle * period;  // [s]
    if (first + shift >= t1) break;
    for (double k : o.t) {
      const double tk = k + shift;
      if (tk > t0 && tk < t1 && (out.empty() || tk > out.back())) out.push_back(tk);
    }
    if (!loop) break;
  }
  return out;
}

}  // namespace

Vec3 MovingObstacle::position(double time) const { return polyline_at(*this, phase(*this, time)); }

double MovingObstacle::max_speed() const {
  double v = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) v = std::max(v, (p[k + 1] - p[k]).norm() / (t[k + 1] - t[k]));
  return v;
}

double closest_approach(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, double* u) {
  const Vec3 d0 = b0 - a0, dd = (b1 - a1) - d0;  // relative position at the start and its change [m]
  const double l2 = dd.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp(-d0.dot(dd) / l2, 0.0, 1.0) : 0.0;
  if (u) *u = s;
  return (d0 + s * dd).norm();
}

Approach closest_approach(const MovingObstacle& o, const Vec3& x0, const Vec3& x1, double t0, double t1) {
  std::vector<double> cuts = knots_inside(o, t0, t1);
  cuts.insert(cuts.begin(), t0);
  cuts.push_back(t1);
  const double span = t1 - t0;
  auto body_at = [&](double t) { return span > 0.0 ? Vec3(x0 + (t - t0) / span * (x1 - x0)) : x1; };
  Approach best{(x0 - o.position(t0)).norm(), t0};
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = cuts[k], b = cuts[k + 1];
    double u = 0.0;
    const double d = closest_approach(body_at(a), body_at(b), o.position(a), o.position(b), &u);
    if (d < best.distance) best = {d, a + u * (b - a)};
  }
  return best;
}

}  // namespace herd::control
