// Exact (FCL) geometry of an occupancy grid, built lazily per tile: the ground truth behind
// GridWorld::clearance_exact/collides_exact without inserting every cell into an octree. Internal (not installed).
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "maps/distance_field.h"
#include "maps/exact_geometry.h"
#include "herd/maps/grid.h"

namespace herd::maps {

//! The blocked cells of a grid as solid axis-aligned boxes (2-D: squares as boxes straddling z = 0), plus the
//! space outside the bounds. The grid is cut into tiles (32 x 32 cells in 2-D, 16^3 in 3-D); a tile's boxes are
//! made on the first query that reaches it, by merging runs of cells into rectangles (boxes in 3-D), so a query
//! costs only the tiles around it and a map costs only the tiles its queries touch. Collision and distance are
//! decided by FCL (sphere vs box) after an axis-aligned bounding-box broad phase; distance queries only search
//! within the distance field's upper bound |field(p)| + resolution * sqrt(dimension) of p (the field is exact at
//! cell centres and the true distance is 1-Lipschitz). Thread-safe for concurrent queries.
class GridExact {
 public:
  //! `blocked[i]` says whether cell i of `grid` is an obstacle; both and `field` must outlive this object.
  GridExact(const Grid& grid, const std::vector<bool>& blocked, const DistanceField& field);
  ~GridExact();
  GridExact(const GridExact&) = delete;
  GridExact& operator=(const GridExact&) = delete;

  //! Signed exact distance [m]: to the nearest blocked cell or the bounds' outside when p is in a free cell,
  //! minus the distance to the nearest free cell when p is in a blocked cell or outside the grid.
  double clearance(const Eigen::Vector3d& p) const;
  //! True if the disc/ball of `radius` at p touches a blocked cell or the outside (radius <= 0: p is inside or
  //! on one).
  bool collides(const Eigen::Vector3d& p, double radius) const;
  //! Tiles whose boxes have been made so far (blocked and free sets counted separately).
  std::size_t tiles_built() const { return built_.load(std::memory_order_relaxed); }

 private:
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  struct Tiles;

  bool blocked_at(const Eigen::Vector3d& p) const;
  //! Boxes of tile t for the blocked (solid = true) or the free cells, made on first use.
  const std::vector<Box>& boxes(std::size_t tile, bool solid) const;
  void make_boxes(std::size_t tile, bool solid, std::vector<Box>& out) const;
  //! Distance from p to the nearest box of the given set within `reach` [m] of p (FCL); +inf if none.
  double nearest(const Eigen::Vector3d& p, bool solid, double reach) const;
  //! Tile index range [lo, hi] (inclusive, per axis) covering the cube of half-edge `reach` around p.
  bool tile_range(const Eigen::Vector3d& p, double reach, int lo[3], int hi[3]) const;

  const Grid& grid_;
  const std::vector<bool>& blocked_;
  const DistanceField& field_;
  int tile_;      // cells per tile edge
  int nt_[3];     // tiles per axis
  double slack_;  // resolution * sqrt(dimension): bound on |true distance - field| away from centres
  ExactGeometry outside_;  // slabs enclosing the bounds (FCL boxes)
  std::unique_ptr<Tiles> tiles_;
  mutable std::atomic<std::size_t> built_{0};
};

}  // namespace herd::maps
