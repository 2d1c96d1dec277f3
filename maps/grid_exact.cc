#include "maps/grid_exact.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace herd::maps {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kProbe = 1e-7;  // radius of the sphere that probes point distances [m]

struct Rect {
  int i0, i1, j0, j1;  // cells [i0, i1) x [j0, j1)
  bool operator<(const Rect& o) const {
    return std::tie(j0, i0, i1, j1) < std::tie(o.j0, o.i0, o.i1, o.j1);
  }
  bool same_span(const Rect& o) const { return i0 == o.i0 && i1 == o.i1 && j0 == o.j0 && j1 == o.j1; }
};

// Squared distance from p to the box [lo, hi] (0 inside).
double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double e = std::max({lo[a] - p[a], 0.0, p[a] - hi[a]});
    d2 += e * e;
  }
  return d2;
}

fcl::Transform3d at(const Eigen::Vector3d& t) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = t;
  return tf;
}

}  // namespace

struct GridExact::Tiles {
  std::unique_ptr<std::once_flag[]> once;  // two per tile: blocked, free
  std::vector<std::vector<Box>> boxes;
};

GridExact::GridExact(const Grid& grid, const std::vector<bool>& blocked, const DistanceField& field)
    : grid_(grid), blocked_(blocked), field_(field), tiles_(std::make_unique<Tiles>()) {
  if (grid.nx > 65535 || grid.ny > 65535 || grid.nz > 65535)
    throw MapError("exact geometry", "grids wider than 65535 cells along an axis are not supported");
  tile_ = grid.dimension == 3 ? 16 : 32;
  nt_[0] = (grid.nx + tile_ - 1) / tile_;
  nt_[1] = (grid.ny + tile_ - 1) / tile_;
  nt_[2] = grid.dimension == 3 ? (grid.nz + tile_ - 1) / tile_ : 1;
  const std::size_t n = 2 * static_cast<std::size_t>(nt_[0]) * nt_[1] * nt_[2];
  tiles_->once = std::make_unique<std::once_flag[]>(n);
  tiles_->boxes.resize(n);
  slack_ = grid.resolution * std::sqrt(static_cast<double>(grid.dimension));
  const Bounds b = grid.bounds();
  outside_.add_outside_of(b.min, b.max, grid.dimension);
}

GridExact::~GridExact() = default;

bool GridExact::blocked_at(const Eigen::Vector3d& p) const {
  const Eigen::Vector3i c = grid_.cell_of(p);
  return !grid_.inside(c.x(), c.y(), c.z()) || blocked_[grid_.index(c.x(), c.y(), c.z())];
}

const std::vector<GridExact::Box>& GridExact::boxes(std::size_t tile, bool solid) const {
  const std::size_t slot = 2 * tile + (solid ? 0 : 1);
  std::call_once(tiles_->once[slot], [&] {
    make_boxes(tile, solid, tiles_->boxes[slot]);
    built_.fetch_add(1, std::memory_order_relaxed);
  });
  return tiles_->boxes[slot];
}

// Runs of equal cells along x, merged with identical runs of the next rows into rectangles, and (3-D) identical
// rectangles of the next layers into boxes.
void GridExact::make_boxes(std::size_t tile, bool solid, std::vector<Box>& out) const {
  const int ti = static_cast<int>(tile % nt_[0]);
  const int tj = static_cast<int>((tile / nt_[0]) % nt_[1]);
  const int tk = static_cast<int>(tile / (static_cast<std::size_t>(nt_[0]) * nt_[1]));
  const int i_lo = ti * tile_, i_hi = std::min(grid_.nx, i_lo + tile_);
  const int j_lo = tj * tile_, j_hi = std::min(grid_.ny, j_lo + tile_);
  const int k_lo = grid_.dimension == 3 ? tk * tile_ : 0;
  const int k_hi = grid_.dimension == 3 ? std::min(grid_.nz, k_lo + tile_) : 1;
  const double res = grid_.resolution;
  auto emit = [&](const Rect& r, int k0, int k1) {
    Box b;
    b.lo = grid_.origin + res * Eigen::Vector3d(r.i0, r.j0, k0);
    b.hi = grid_.origin + res * Eigen::Vector3d(r.i1, r.j1, k1);
    if (grid_.dimension == 2) {
      b.lo.z() = -0.5 * res;
      b.hi.z() = 0.5 * res;
    }
    out.push_back(b);
  };
  std::vector<Rect> open, next, layer, prev_layer, next_layer;
  std::vector<int> layer_k0, prev_k0, next_k0;  // first layer of each open 3-D box
  for (int k = k_lo; k < k_hi; ++k) {
    // Rectangles of this layer.
    layer.clear();
    open.clear();
    for (int j = j_lo; j < j_hi; ++j) {
      next.clear();
      std::size_t o = 0;
      int i = i_lo;
      while (i < i_hi) {
        while (i < i_hi && blocked_[grid_.index(i, j, k)] != solid) ++i;
        if (i >= i_hi) break;
        const int i0 = i;
        while (i < i_hi && blocked_[grid_.index(i, j, k)] == solid) ++i;
        const int i1 = i;
        while (o < open.size() && open[o].i0 < i0) layer.push_back(open[o++]);
        if (o < open.size() && open[o].i0 == i0 && open[o].i1 == i1) {
          Rect r = open[o++];
          r.j1 = j + 1;
          next.push_back(r);
        } else {
          next.push_back({i0, i1, j, j + 1});
        }
      }
      while (o < open.size()) layer.push_back(open[o++]);
      std::swap(open, next);
    }
    layer.insert(layer.end(), open.begin(), open.end());
    if (grid_.dimension == 2) {
      for (const Rect& r : layer) emit(r, 0, 1);
      continue;
    }
    // Continue the boxes of the previous layer whose rectangle repeats; close the others.
    std::sort(layer.begin(), layer.end());
    next_layer.clear();
    next_k0.clear();
    std::size_t p = 0;
    for (const Rect& r : layer) {
      while (p < prev_layer.size() && prev_layer[p] < r) {
        emit(prev_layer[p], prev_k0[p], k);
        ++p;
      }
      if (p < prev_layer.size() && prev_layer[p].same_span(r)) {
        next_k0.push_back(prev_k0[p]);
        ++p;
      } else {
        next_k0.push_back(k);
      }
      next_layer.push_back(r);
    }
    for (; p < prev_layer.size(); ++p) emit(prev_layer[p], prev_k0[p], k);
    std::swap(prev_layer, next_layer);
    std::swap(prev_k0, next_k0);
  }
  for (std::size_t p = 0; p < prev_layer.size(); ++p) emit(prev_layer[p], prev_k0[p], k_hi);
}

bool GridExact::tile_range(const Eigen::Vector3d& p, double reach, int lo[3], int hi[3]) const {
  const int dims = grid_.dimension;
  for (int a = 0; a < 3; ++a) {
    if (a >= dims) {
      lo[a] = hi[a] = 0;
      continue;
    }
    const int n = a == 0 ? grid_.nx : a == 1 ? grid_.ny : grid_.nz;
    const double c0 = std::floor((p[a] - reach - grid_.origin[a]) / grid_.resolution);
    const double c1 = std::floor((p[a] + reach - grid_.origin[a]) / grid_.resolution);
    if (c1 < 0.0 || c0 > n - 1) return false;
    lo[a] = static_cast<int>(std::max(0.0, c0)) / tile_;
    hi[a] = static_cast<int>(std::min(static_cast<double>(n - 1), c1)) / tile_;
  }
  return true;
}

bool GridExact::collides(const Eigen::Vector3d& p, double radius) const {
  if (!(radius > 0.0)) return blocked_at(p) || outside_.collides(p, 0.0) || nearest(p, true, 2.0 * kProbe) <= kProbe;
  if (outside_.collides(p, radius)) return true;
  int lo[3], hi[3];
  if (!tile_range(p, radius, lo, hi)) return false;
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius);
  const Eigen::Vector3d qlo = p - r, qhi = p + r;
  const fcl::Sphered sphere(radius);
  const fcl::Transform3d tf_sphere = at(p);
  for (int tk = lo[2]; tk <= hi[2]; ++tk)
    for (int tj = lo[1]; tj <= hi[1]; ++tj)
      for (int ti = lo[0]; ti <= hi[0]; ++ti) {
        const std::size_t t = ti + static_cast<std::size_t>(nt_[0]) * (tj + static_cast<std::size_t>(nt_[1]) * tk);
        for (const Box& b : boxes(t, true)) {
          // Broad phase: the sphere's bounding box against the box; narrow phase: FCL sphere vs box.
          if ((qhi.array() < b.lo.array()).any() || (qlo.array() > b.hi.array()).any()) continue;
          const fcl::Boxd box(b.hi - b.lo);
          fcl::CollisionRequestd req;
          fcl::CollisionResultd res;
          if (fcl::collide(&sphere, tf_sphere, &box, at(0.5 * (b.lo + b.hi)), req, res) > 0) return true;
        }
      }
  return false;
}

double GridExact::nearest(const Eigen::Vector3d& p, bool solid, double reach) const {
  int lo[3], hi[3];
  if (!tile_range(p, reach, lo, hi)) return kInf;
  // Tiles nearest first, so that the search stops at the first tile farther than the best box so far.
  std::vector<std::pair<double, std::size_t>> order;
  const double res = grid_.resolution;
  for (int tk = lo[2]; tk <= hi[2]; ++tk)
    for (int tj = lo[1]; tj <= hi[1]; ++tj)
      for (int ti = lo[0]; ti <= hi[0]; ++ti) {
        Eigen::Vector3d a = grid_.origin + res * tile_ * Eigen::Vector3d(ti, tj, tk);
        Eigen::Vector3d b = a + Eigen::Vector3d::Constant(res * tile_);
        if (grid_.dimension == 2) {
          a.z() = -0.5 * res;
          b.z() = 0.5 * res;
        }
        const double d = std::sqrt(box_distance2(p, a, b));
        if (d <= reach)
          order.emplace_back(d, ti + static_cast<std::size_t>(nt_[0]) * (tj + static_cast<std::size_t>(nt_[1]) * tk));
      }
  std::sort(order.begin(), order.end());
  double best = kInf;
  const fcl::Sphered probe(kProbe);
  const fcl::Transform3d tf_probe = at(p);
  for (const auto& [tile_distance, t] : order) {
    if (tile_distance >= best) break;
    for (const Box& b : boxes(t, solid)) {
      const double d = std::sqrt(box_distance2(p, b.lo, b.hi));
      if (d >= best) continue;
      if (d <= kProbe) return 0.0;  // on (or in) the box
      const fcl::Boxd box(b.hi - b.lo);
      fcl::DistanceRequestd req;
      fcl::DistanceResultd res_d;
      const double e = fcl::distance(&probe, tf_probe, &box, at(0.5 * (b.lo + b.hi)), req, res_d);
      best = std::min(best, e >= 0.0 ? e + kProbe : 0.0);
    }
  }
  return best;
}

double GridExact::clearance(const Eigen::Vector3d& p) const {
  const double reach = std::abs(field_.at(p)) + 1.01 * slack_ + 1e-4;
  if (!blocked_at(p)) {
    const double outside = outside_.distance(p);
    return std::min(outside, nearest(p, true, std::min(reach, outside)));
  }
  const double d = nearest(p, false, reach);
  return std::isfinite(d) ? -d : -std::numeric_limits<double>::max();
}

}  // namespace herd::maps
