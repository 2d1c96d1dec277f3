#include "planning/internal/clearance_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <queue>
#include <tuple>
#include <unordered_map>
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

std::vector<EndpointLink> endpoint_links(const ClearanceGrid& grid, const Eigen::Vector3d& p) {
  std::vector<EndpointLink> out;
  const auto own = grid.index_of(p);
  if (!own) return out;
  int c[3];
  grid.coords(*own, c);
  const int dim = grid.dimension();
  const int kz = dim == 3 ? 2 : 0;
  const maps::World& world = grid.world();
  const double p_value = world.clearance(p);
  for (int dk = -kz; dk <= kz; ++dk)
    for (int dj = -2; dj <= 2; ++dj)
      for (int di = -2; di <= 2; ++di) {
        const int a = c[0] + di, b = c[1] + dj, e = c[2] + dk;
        if (a < 0 || b < 0 || e < 0 || a >= grid.count(0) || b >= grid.count(1) || e >= grid.count(2)) continue;
        const std::uint32_t i = grid.index(a, b, e);
        double v = std::min(p_value, grid.clearance(i));
        if (!(v > 0.0)) continue;
        const Eigen::Vector3d q = grid.center(i);
        const int n = static_cast<int>(std::ceil((q - p).norm() / (0.25 * grid.cell())));
        for (int k = 1; k < n && v > 0.0; ++k) v = std::min(v, world.clearance(p + (q - p) * (double(k) / n)));
        if (v > 0.0) out.push_back({i, static_cast<float>(v)});
      }
  return out;
}

namespace {

// One side of the widest-route search: a maximin Dijkstra from the links of one endpoint to those of the other.
// Cells come off the queue by value (in steps of cell / 256, largest first: one bucket per step, and values only
// fall along a chain, so the current bucket only moves down), then nearest the target first (a heap inside each
// bucket), so that past the bottleneck the chain heads for the target instead of flooding everything at that value.
class Maximin {
 public:
  Maximin(const ClearanceGrid& grid, const std::vector<EndpointLink>& from, const std::vector<EndpointLink>& to,
          const Eigen::Vector3d& target)
      : grid_(grid), inv_quantum_(256.0 / grid.cell()), best_(grid.size()), parent_(grid.size()),
        flags_(grid.size()) {
    const Eigen::Vector3d t = (target - grid.center(0)) / grid.cell();
    for (int a = 0; a < 3; ++a) target_cells_[a] = static_cast<float>(a < grid.dimension() ? t[a] : 0.0);
    for (const EndpointLink& l : to) {
      to_[l.cell] = l.value;
      flags_[l.cell] |= kToLink;
    }
    for (const EndpointLink& l : from) {
      if (l.value > best_[l.cell]) {
        best_[l.cell] = l.value;
        parent_[l.cell] = l.cell + 1;
        from_[l.cell] = l.value;
        int c[3];
        grid_.coords(l.cell, c);
        push(l.value, l.cell, c);
      }
    }
    exhausted_ = queued_ == 0;
  }
  bool finished() const { return done_ || exhausted_; }
  bool done() const { return done_; }
  // One cell off the queue.
  void step() {
    while (queued_ > 0) {
      while (buckets_[current_].empty()) --current_;
      std::vector<Entry>& b = buckets_[current_];
      std::pop_heap(b.begin(), b.end(), later);
      const std::uint32_t i = b.back().cell;
      b.pop_back();
      --queued_;
      if (i == kTarget) {
        done_ = true;
        return;
      }
      if (flags_[i] & kClosed) continue;
      flags_[i] |= kClosed;
      const float v = best_[i];
      if (flags_[i] & kToLink) {
        const float tv = std::min(v, to_.at(i));
        if (tv > target_value_) {
          target_value_ = tv;
          last_ = i;
          const int none[3] = {0, 0, 0};
          push(tv, kTarget, none);
        }
      }
      int c[3];
      grid_.coords(i, c);
      for (int a = 0; a < grid_.dimension(); ++a) {
        for (int d = -1; d <= 1; d += 2) {
          int e[3] = {c[0], c[1], c[2]};
          e[a] += d;
          if (e[a] < 0 || e[a] >= grid_.count(a)) continue;
          const std::uint32_t n = grid_.index(e[0], e[1], e[2]);
          if (flags_[n] & kClosed) continue;
          const float nv = std::min(v, static_cast<float>(grid_.clearance(n)));
          if (nv > 0.0f && nv > best_[n]) {
            best_[n] = nv;
            parent_[n] = i + 1;
            push(nv, n, e);
          }
        }
      }
      return;
    }
    exhausted_ = true;
  }
  // The chain found, from a link of `from` to a link of `to`, and the value of each end's link.
  std::vector<std::uint32_t> chain(float* from_value, float* to_value) const {
    std::vector<std::uint32_t> c;
    for (std::uint32_t i = last_;; i = parent_[i] - 1) {
      c.push_back(i);
      if (parent_[i] == i + 1) break;
    }
    std::reverse(c.begin(), c.end());
    *from_value = from_.at(c.front());
    *to_value = to_.at(c.back());
    return c;
  }

 private:
  static constexpr std::uint32_t kTarget = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint8_t kClosed = 1, kToLink = 2;
  struct Entry {
    std::uint32_t distance;  // squared distance to the target [quarter cells^2], capped
    std::uint32_t cell;
  };
  static bool later(const Entry& a, const Entry& b) { return a.distance > b.distance; }
  void push(float v, std::uint32_t i, const int c[3]) {
    // (Capped: no clearance in a grid of at most 16 M cells comes near 4096 cells, and the bounds count as walls.)
    const std::size_t q =
        static_cast<std::size_t>(std::clamp(static_cast<double>(v) * inv_quantum_, 0.0, double(1 << 20)));
    if (q >= buckets_.size()) buckets_.resize(q + 1);
    current_ = std::max(current_, q);
    double d2 = 0.0;
    if (i != kTarget)
      for (int a = 0; a < 3; ++a) d2 += (c[a] - target_cells_[a]) * (c[a] - target_cells_[a]);
    const std::uint32_t d = static_cast<std::uint32_t>(std::min(4.0e9, 16.0 * d2));
    buckets_[q].push_back({d, i});
    std::push_heap(buckets_[q].begin(), buckets_[q].end(), later);
    ++queued_;
  }

  const ClearanceGrid& grid_;
  float target_cells_[3];
  double inv_quantum_;
  maps::BigBuffer<float> best_;             // 0: not reached (only positive values are stored)
  maps::BigBuffer<std::uint32_t> parent_;   // parent + 1; a link cell is its own parent
  maps::BigBuffer<std::uint8_t> flags_;     // kClosed, kToLink
  std::unordered_map<std::uint32_t, float> from_, to_;
  std::vector<std::vector<Entry>> buckets_;
  std::size_t current_{0}, queued_{0};
  float target_value_{0.0f};
  std::uint32_t last_{0};
  bool done_{false}, exhausted_{false};
};

}  // namespace

Bottleneck widest_route(const ClearanceGrid& grid, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                        double start_clearance, double goal_clearance) {
  Bottleneck out;
  if (!(start_clearance > 0.0) || !(goal_clearance > 0.0)) return out;
  const std::vector<EndpointLink> s_links = endpoint_links(grid, start), g_links = endpoint_links(grid, goal);
  if (s_links.empty() || g_links.empty()) return out;
  Maximin forward(grid, s_links, g_links, goal), backward(grid, g_links, s_links, start);
  while (!forward.finished() && !backward.finished()) {
    forward.step();
    if (!forward.finished()) backward.step();
  }
  const bool fwd = forward.done();
  if (!fwd && !backward.done()) return out;  // one side ran out of cells: not connected at any radius
  float first = 0.0f, last = 0.0f;
  std::vector<std::uint32_t> chain = fwd ? forward.chain(&first, &last) : backward.chain(&first, &last);
  if (!fwd) {
    std::reverse(chain.begin(), chain.end());
    std::swap(first, last);
  }
  out.connected = true;
  // The tightest point: the smallest of the two links and the cells of the chain.
  out.value = first;
  out.where = start;
  if (last < out.value) {
    out.value = last;
    out.where = goal;
  }
  for (const std::uint32_t i : chain) {
    if (grid.clearance(i) < out.value) {
      out.value = grid.clearance(i);
      out.where = grid.center(i);
    }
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
