// A World made of exact shapes (discs/balls and boxes inside a box), for planning tests: its clearance is exact,
// so it doubles as the independent check.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "herd/maps/world.h"

namespace herd::planning::testing {

class AnalyticWorld : public maps::World {
 public:
  struct Ball {
    Eigen::Vector3d center;
    double radius;
  };
  struct Box {
    Eigen::Vector3d min, max;
  };

  AnalyticWorld(int dimension, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) : dim_(dimension) {
    bounds_.min = lo;
    bounds_.max = hi;
    if (dim_ == 2) bounds_.min.z() = bounds_.max.z() = 0.0;
  }
  AnalyticWorld& ball(const Eigen::Vector3d& c, double r) {
    balls_.push_back({c, r});
    return *this;
  }
  AnalyticWorld& box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    boxes_.push_back({lo, hi});
    return *this;
  }

  int dimension() const override { return dim_; }
  double resolution() const override { return 0.0; }
  maps::Bounds bounds() const override { return bounds_; }
  double clearance(const Eigen::Vector3d& p) const override {
    // Distance to the outside of the bounds (negative beyond them).
    double d = std::numeric_limits<double>::infinity();
    for (int a = 0; a < dim_; ++a) d = std::min({d, p[a] - bounds_.min[a], bounds_.max[a] - p[a]});
    for (const auto& b : balls_) {
      double r2 = 0.0;
      for (int a = 0; a < dim_; ++a) r2 += (p[a] - b.center[a]) * (p[a] - b.center[a]);
      d = std::min(d, std::sqrt(r2) - b.radius);
    }
    for (const auto& b : boxes_) d = std::min(d, box_distance(b, p));
    return d;
  }
  double clearance_exact(const Eigen::Vector3d& p) const override { return clearance(p); }
  bool collides_exact(const Eigen::Vector3d& p, double radius) const override { return clearance(p) < radius; }
  nlohmann::json info() const override { return {{"dimension", dim_}}; }

 private:
  double box_distance(const Box& b, const Eigen::Vector3d& p) const {
    double outside2 = 0.0, inside = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < dim_; ++a) {
      const double q = std::max(b.min[a] - p[a], p[a] - b.max[a]);
      if (q > 0.0) outside2 += q * q;
      inside = std::max(inside, q);
    }
    return outside2 > 0.0 ? std::sqrt(outside2) : std::min(0.0, inside);
  }
  int dim_;
  maps::Bounds bounds_;
  std::vector<Ball> balls_;
  std::vector<Box> boxes_;
};

//! Smallest clearance_exact over the polyline resampled every `step` [m].
inline double resampled_min_clearance(const maps::World& world, const std::vector<Eigen::Vector3d>& poly,
                                      double step) {
  double m = std::numeric_limits<double>::infinity();
  if (poly.empty()) return m;
  m = world.clearance_exact(poly.front());
  for (std::size_t i = 1; i < poly.size(); ++i) {
    const Eigen::Vector3d a = poly[i - 1], b = poly[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= n; ++k) m = std::min(m, world.clearance_exact(a + (b - a) * (double(k) / n)));
  }
  return m;
}

}  // namespace herd::planning::testing
