#include "planning/internal/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace herd::planning::internal {

RouteCheck verify_route(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline, double footprint,
                        double step, std::size_t max_exact) {
  RouteCheck out;
  if (polyline.empty()) return out;
  out.min_fast = std::numeric_limits<double>::infinity();
  // Candidates for the exact spot checks: every vertex and the tightest sample of each segment.
  std::vector<std::pair<double, Eigen::Vector3d>> spots;
  auto sample = [&](const Eigen::Vector3d& p) {
    const double c = world.clearance(p);
    ++out.samples;
    if (c < out.min_fast) {
      out.min_fast = c;
      out.worst = p;
    }
    return c;
  };
  spots.emplace_back(sample(polyline.front()), polyline.front());
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const Eigen::Vector3d a = polyline[i - 1], b = polyline[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    double seg_min = std::numeric_limits<double>::infinity();
    Eigen::Vector3d seg_worst = b;
    for (int k = 1; k <= n; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / n);
      const double c = sample(p);
      if (c < seg_min) {
        seg_min = c;
        seg_worst = p;
      }
    }
    spots.emplace_back(seg_min, seg_worst);
    spots.emplace_back(world.clearance(b), b);
  }
  std::sort(spots.begin(), spots.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  out.min_exact = std::numeric_limits<double>::infinity();
  bool exact_ok = true;
  for (std::size_t i = 0; i < spots.size() && i < max_exact; ++i) {
    const double e = world.clearance_exact(spots[i].second);
    ++out.exact_checks;
    out.min_exact = std::min(out.min_exact, e);
    if (e < footprint) exact_ok = false;
  }
  out.min_clearance = std::min(out.min_fast, out.min_exact);
  out.clear = out.min_fast >= footprint && exact_ok;
  return out;
}

std::vector<Eigen::Vector3d> emit_waypoints(const std::vector<Eigen::Vector3d>& polyline, double spacing) {
  std::vector<Eigen::Vector3d> out;
  if (polyline.empty()) return out;
  out.push_back(polyline.front());
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const Eigen::Vector3d a = polyline[i - 1], b = polyline[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing - 1e-9)));
    for (int k = 1; k <= n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  out.back() = polyline.back();
  return out;
}

std::vector<Eigen::Vector3d> dedupe(const std::vector<Eigen::Vector3d>& polyline, double eps) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : polyline) {
    if (out.empty() || (p - out.back()).norm() > eps) out.push_back(p);
  }
  if (out.size() == 1 && polyline.size() > 1) out.push_back(polyline.back());
  if (out.size() >= 2 && !polyline.empty()) out.back() = polyline.back();
  return out;
}

double polyline_length(const std::vector<Eigen::Vector3d>& polyline) {
  double l = 0.0;
  for (std::size_t i = 1; i < polyline.size(); ++i) l += (polyline[i] - polyline[i - 1]).norm();
  return l;
}

}  // namespace herd::planning::internal
