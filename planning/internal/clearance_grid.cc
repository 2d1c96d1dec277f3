#include "herd/planning/internal/clearance_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <queue>
#include <tuple>
#include <utility>

namespace herd::planning::internal {

namespace {
constexpr double kMaxCells = 16.0e6;  // keeps the three per-cell arrays under ~200 MB
}  // namespace

ClearanceGrid::ClearanceGrid(const maps::World& world, double cell) : world_(world), dim_(world.dimension()) {
  const maps::Bounds b = world.bounds();
  const Eigen::Vector3d extent = (b.max - b.min).cwiseMax(0.0);
  double volume = extent.x() * extent.y() * (dim_ == 3 ? extent.z() : 1.0);
  cell = std::max(cell, 1e-6);
  const double min_cell = std::pow(volume / kMaxCells, 1.0 / dim_);
  if (std::isfinite(min_cell)) cell = std::max(cell, min_cell);
  cell_ = cell;
  origin_ = b.min;
  for (int a = 0; a < 3; ++a) {
    const bool used = a < dim_;
    n_[a] = used ? std::max(1, static_cast<int>(std::ceil(extent[a] / cell_ - 1e-9))) : 1;
  }
  if (dim_ == 2) origin_.z() = 0.0;
  bits_ = dim_ == 3 ? 3 : 5;
  zbits_ = dim_ == 3 ? 3 : 0;
  mask_ = (1 << bits_) - 1;
  zmask_ = (1 << zbits_) - 1;
  tile_bits_ = 2 * bits_ + zbits_;
  nt_[0] = (n_[0] + mask_) >> bits_;
  nt_[1] = (n_[1] + mask_) >> bits_;
  nt_[2] = (n_[2] + zmask_) >> zbits_;
  size_ = static_cast<std::size_t>(nt_[0]) * nt_[1] * nt_[2] << tile_bits_;
}

std::optional<std::uint32_t> ClearanceGrid::index_of(const Eigen::Vector3d& p) const {
  int ijk[3] = {0, 0, 0};
  for (int a = 0; a < dim_; ++a) {
    const double u = (p[a] - origin_[a]) / cell_;
    if (!(u >= 0.0) || u > n_[a]) return std::nullopt;
    ijk[a] = std::min(n_[a] - 1, static_cast<int>(u));
  }
  return index(ijk[0], ijk[1], ijk[2]);
}

Eigen::Vector3d ClearanceGrid::center(std::uint32_t index) const {
  int ijk[3];
  coords(index, ijk);
  const Eigen::Vector3d c(ijk[0] + 0.5, ijk[1] + 0.5, ijk[2] + 0.5);
  Eigen::Vector3d p = origin_ + cell_ * c;
  if (dim_ == 2) p.z() = 0.0;
  return p;
}

double ClearanceGrid::clearance(std::uint32_t index) const {
  if (cache_.empty()) cache_.allocate(size_);
  float& c = cache_[index];
  std::uint32_t bits;
  std::memcpy(&bits, &c, sizeof bits);
  if (bits == 0) {
    c = static_cast<float>(world_.clearance(center(index)));
    if (c == 0.0f) c = -0.0f;
  }
  return c;
}

Bottleneck widest_route(const ClearanceGrid& grid, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                        double start_clearance, double goal_clearance) {
  Bottleneck out;
  const auto s = grid.index_of(start), g = grid.index_of(goal);
  if (!s || !g) return out;
  std::vector<float> best(grid.size(), -std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> parent(grid.size(), std::numeric_limits<std::uint32_t>::max());
  // Largest bottleneck first; among equal bottlenecks the cell nearest the goal, so that the chain heads for the
  // goal once past the narrowest passage and the reported bottleneck is that passage, not a detour's.
  const Eigen::Vector3d goal_center = grid.center(*g);
  using Item = std::tuple<float, float, std::uint32_t>;
  std::priority_queue<Item> open;
  auto push = [&](float v, std::uint32_t i) {
    open.push({v, -static_cast<float>((grid.center(i) - goal_center).norm()), i});
  };
  const float v0 = static_cast<float>(std::min(start_clearance, grid.clearance(*s)));
  if (!(v0 > 0.0f)) return out;
  best[*s] = v0;
  parent[*s] = *s;
  push(v0, *s);
  while (!open.empty()) {
    const auto [v, unused, i] = open.top();
    (void)unused;
    open.pop();
    if (v < best[i]) continue;
    if (i == *g) break;
    grid.for_each_neighbour(i, [&, v = v, i = i](std::uint32_t n, double) {
      const float nv = std::min(v, static_cast<float>(grid.clearance(n)));
      if (nv > 0.0f && nv > best[n]) {
        best[n] = nv;
        parent[n] = i;
        push(nv, n);
      }
    });
  }
  if (!(best[*g] > 0.0f)) return out;
  out.connected = true;
  // The tightest point: the smallest of the start, the goal and the cells on the widest chain.
  out.value = start_clearance;
  out.where = start;
  if (goal_clearance < out.value) {
    out.value = goal_clearance;
    out.where = goal;
  }
  for (std::uint32_t i = *g;; i = parent[i]) {
    if (grid.clearance(i) < out.value) {
      out.value = grid.clearance(i);
      out.where = grid.center(i);
    }
    if (i == *s) break;
  }
  return out;
}

std::optional<std::vector<Eigen::Vector3d>> grid_route(const ClearanceGrid& grid, const Eigen::Vector3d& start,
                                                       const Eigen::Vector3d& goal, double min_clearance) {
  const auto s = grid.index_of(start), g = grid.index_of(goal);
  if (!s || !g) return std::nullopt;
  const Eigen::Vector3d goal_center = grid.center(*g);
  std::vector<float> cost(grid.size(), std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> parent(grid.size(), std::numeric_limits<std::uint32_t>::max());
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;  // smallest f = g + h first
  cost[*s] = 0.0f;
  parent[*s] = *s;
  open.push({static_cast<float>((grid.center(*s) - goal_center).norm()), *s});
  bool found = false;
  while (!open.empty()) {
    const float f = open.top().first;
    const std::uint32_t i = open.top().second;  // not a structured binding: C++17 lambdas cannot capture those
    open.pop();
    const float gi = cost[i];
    if (f > gi + static_cast<float>((grid.center(i) - goal_center).norm()) + 1e-4f) continue;  // stale
    if (i == *g) {
      found = true;
      break;
    }
    grid.for_each_neighbour(i, [&](std::uint32_t n, double step) {
      if (n != *g && grid.clearance(n) < min_clearance) return;
      const float ng = gi + static_cast<float>(step);
      if (ng < cost[n]) {
        cost[n] = ng;
        parent[n] = i;
        open.push({ng + static_cast<float>((grid.center(n) - goal_center).norm()), n});
      }
    });
  }
  if (!found) return std::nullopt;
  std::vector<Eigen::Vector3d> route{goal};
  for (std::uint32_t i = *g;; i = parent[i]) {
    route.push_back(grid.center(i));
    if (i == *s) break;
  }
  route.push_back(start);
  std::reverse(route.begin(), route.end());
  return route;
}

}  // namespace herd::planning::internal
