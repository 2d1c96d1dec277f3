#include "planning/internal/route.h"
#include "herd/planning/planner.h"

#include "herd/core/differences.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace herd::planning::internal {

RouteCheck verify_route(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline, double footprint,
                        double step, double band, std::size_t max_exact) {
  RouteCheck out;
  if (polyline.empty()) return out;
  out.min_fast = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> tight;  // candidates for the exact checks
  auto sample = [&](const Eigen::Vector3d& p, bool vertex) {
    const double c = world.clearance(p);
    ++out.samples;
    if (c < out.min_fast) {
      out.min_fast = c;
      out.worst = p;
    }
    if (vertex || c < footprint + band) tight.push_back(p);
  };
  sample(polyline.front(), true);
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const Eigen::Vector3d a = polyline[i - 1], b = polyline[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= n; ++k) sample(a + (b - a) * (static_cast<double>(k) / n), k == n);
  }
  out.min_clearance = out.min_fast;
  out.clear = out.min_fast >= footprint;
  if (!out.clear || max_exact == 0) return out;
  const std::size_t stride = (tight.size() + max_exact - 1) / max_exact;
  for (std::size_t i = 0; i < tight.size(); i += std::max<std::size_t>(1, stride)) {
    ++out.exact_checks;
    if (world.collides_exact(tight[i], footprint)) {
      out.clear = false;
      return out;
    }
  }
  out.min_clearance = std::min(out.min_fast, world.clearance_exact(out.worst));
  out.clear = out.min_clearance >= footprint;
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

namespace {
// p walked up the clearance field in steps of `step` [m] until it keeps `preferred` [m] or no step gains (a ridge).
Eigen::Vector3d climb(const maps::World& world, Eigen::Vector3d p, double preferred, double step) {
  const auto field = [&world](const Eigen::Vector3d& q) { return world.clearance(q); };
  double c = world.clearance(p);
  for (int it = 0; it < 4096 && c < preferred; ++it) {
    const Eigen::Vector3d g = central_differences(field, world.dimension(), p, step) / (2.0 * step);  // [1/1]
    if (!(g.norm() > 1e-9)) break;
    const Eigen::Vector3d q = p + step * g.normalized();
    const double cq = world.clearance(q);
    if (!(cq > c)) break;
    p = q;
    c = cq;
  }
  return p;
}
}  // namespace

std::vector<Eigen::Vector3d> widen(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline,
                                   double preferred, double spacing, double step) {
  std::vector<Eigen::Vector3d> pts = emit_waypoints(polyline, spacing);
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) pts[i] = climb(world, pts[i], preferred, step);
  std::vector<Eigen::Vector3d> out{pts.front()};  // each point kept goes on along the last segment and to the end
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const Eigen::Vector3d d = pts[i] - out.back();
    const bool back = out.size() >= 2 && d.dot(out.back() - out[out.size() - 2]) <= 0.0;
    if (d.norm() >= 0.25 * spacing && !back && d.dot(pts.back() - out.back()) > 0.0) out.push_back(pts[i]);
  }
  out.push_back(pts.back());
  return out;
}

}  // namespace herd::planning::internal
