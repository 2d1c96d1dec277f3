// Internal to herd::planning (not installed): the clearance of a World sampled on a regular grid, and the two
// searches over it that do not need OMPL: the bottleneck (maximin) route and a grid A* fallback.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <cstdint>
#include <optional>
#include <vector>

#include "maps/big_buffer.h"
#include "herd/maps/world.h"

namespace herd::planning::internal {

//! Clearance at the centres of a regular grid over the world's bounds, sampled lazily and cached.
//! Not thread-safe (the cache is mutable); one instance per query.
class ClearanceGrid {
 public:
  //! `cell` [m] is the edge of a grid cell; the grid covers world.bounds().
  ClearanceGrid(const maps::World& world, double cell);

  const maps::World& world() const { return world_; }
  int dimension() const { return dim_; }
  double cell() const { return cell_; }
  std::size_t size() const { return size_; }
  //! Cells along axis a (1 along z in 2-D).
  int count(int a) const { return n_[a]; }
  //! Index of cell (i, j, k). Cells are stored tile by tile (32 x 32 in 2-D, 8^3 in 3-D), so that a search
  //! that reaches a band of cells touches few memory pages of its per-cell arrays.
  std::uint32_t index(int i, int j, int k) const {
    const std::uint32_t tile = static_cast<std::uint32_t>((i >> bits_) + nt_[0] * ((j >> bits_) + nt_[1] * (k >> zbits_)));
    const std::uint32_t local = static_cast<std::uint32_t>((i & mask_) | (j & mask_) << bits_ | (k & zmask_) << (2 * bits_));
    return tile << tile_bits_ | local;
  }
  //! The (i, j, k) of an index.
  void coords(std::uint32_t index, int c[3]) const {
    const std::uint32_t tile = index >> tile_bits_, local = index & ((1u << tile_bits_) - 1u);
    const int ti = static_cast<int>(tile % static_cast<std::uint32_t>(nt_[0]));
    const int tj = static_cast<int>((tile / static_cast<std::uint32_t>(nt_[0])) % static_cast<std::uint32_t>(nt_[1]));
    const int tk = static_cast<int>(tile / (static_cast<std::uint32_t>(nt_[0]) * static_cast<std::uint32_t>(nt_[1])));
    c[0] = (ti << bits_) | static_cast<int>(local & static_cast<std::uint32_t>(mask_));
    c[1] = (tj << bits_) | static_cast<int>((local >> bits_) & static_cast<std::uint32_t>(mask_));
    c[2] = (tk << zbits_) | static_cast<int>((local >> (2 * bits_)) & static_cast<std::uint32_t>(zmask_));
  }
  //! Index of the cell containing p, or nullopt outside the grid.
  std::optional<std::uint32_t> index_of(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center(std::uint32_t index) const;
  //! Clearance [m] at the cell centre (world.clearance, cached).
  double clearance(std::uint32_t index) const;
  //! Calls f(neighbour_index, step_length) for the 8 (2-D) or 26 (3-D) neighbours inside the grid.
  template <typename F>
  void for_each_neighbour(std::uint32_t index, F&& f) const;
  //! Calls f(neighbour_index) for the 4 (2-D) or 6 (3-D) face neighbours inside the grid.
  template <typename F>
  void for_each_face_neighbour(std::uint32_t index, F&& f) const;

 private:
  const maps::World& world_;
  int dim_;
  int n_[3];
  int nt_[3];                 // tiles per axis
  int bits_, zbits_;          // log2 of the tile edge (along x and y; along z)
  int mask_, zmask_;
  int tile_bits_;             // log2 of the cells per tile
  double cell_;
  Eigen::Vector3d origin_;  // lower corner of cell 0
  std::size_t size_{0};
  // Allocated zeroed on the first clearance() (a straight route needs none); pages the searches never reach are
  // never touched. All-zero bits mean "not sampled yet" (a sampled 0 is stored as -0.0f).
  mutable maps::BigBuffer<float> cache_;
};

//! A cell that an endpoint (start or goal) may join directly: one of the cells within two cells of it (the 5 x 5
//! or 5 x 5 x 5 block around its own cell), with `value` the smallest clearance sampled along the segment from the
//! endpoint to the cell centre (both ends included, every cell / 4).
struct EndpointLink {
  std::uint32_t cell{0};
  float value{0.0f};  //!< [m]
};
//! The links of p with positive value. The shortest-route search joins p to the links whose value is at least
//! its radius (and whose cell is open); the widest route starts and ends with them. Both use this one function,
//! so that they agree on which radii connect start and goal.
std::vector<EndpointLink> endpoint_links(const ClearanceGrid& grid, const Eigen::Vector3d& p);

//! The widest route between two points: the largest r such that a chain of face-adjacent cells (4-connected in
//! 2-D, 6 in 3-D: the connectivity of the shortest-route search, whose diagonal and knight moves need the cells
//! they cross) with clearance >= r joins a link of the start to a link of the goal, the links counting with
//! their value. Two searches, one from each end, run in turns and the first to finish answers, so the cost is
//! about twice the smaller side of the bottleneck. Values are ordered in steps of cell / 256 (the value reported
//! is the exact minimum along the chain found, at most that much below the true widest one).
struct Bottleneck {
  double value{0.0};                        //!< maximin clearance [m]; 0 or less if not connected at all
  Eigen::Vector3d where{Eigen::Vector3d::Zero()};  //!< point where the value is attained [m]
  bool connected{false};                    //!< a chain of cells with positive clearance joins start and goal
};
Bottleneck widest_route(const ClearanceGrid& grid, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                        double start_clearance, double goal_clearance);

//! Shortest chain of cell centres (A*, Euclidean steps) from the start's cell to the goal's cell through cells
//! with clearance >= min_clearance, framed by the exact start and goal. nullopt if none.
std::optional<std::vector<Eigen::Vector3d>> grid_route(const ClearanceGrid& grid, const Eigen::Vector3d& start,
                                                       const Eigen::Vector3d& goal, double min_clearance);

template <typename F>
void ClearanceGrid::for_each_neighbour(std::uint32_t index, F&& f) const {
  int c[3];
  coords(index, c);
  const int kz = dim_ == 3 ? 1 : 0;
  for (int dk = -kz; dk <= kz; ++dk) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0 && dk == 0) continue;
        const int a = c[0] + di, b = c[1] + dj, e = c[2] + dk;
        if (a < 0 || b < 0 || e < 0 || a >= n_[0] || b >= n_[1] || e >= n_[2]) continue;
        const double step = cell_ * std::sqrt(static_cast<double>(di * di + dj * dj + dk * dk));
        f(this->index(a, b, e), step);
      }
    }
  }
}

template <typename F>
void ClearanceGrid::for_each_face_neighbour(std::uint32_t index, F&& f) const {
  int c[3];
  coords(index, c);
  for (int a = 0; a < dim_; ++a) {
    for (int d = -1; d <= 1; d += 2) {
      int e[3] = {c[0], c[1], c[2]};
      e[a] += d;
      if (e[a] < 0 || e[a] >= n_[a]) continue;
      f(this->index(e[0], e[1], e[2]));
    }
  }
}

}  // namespace herd::planning::internal
