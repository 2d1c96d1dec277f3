// Internal to herd::planning (not installed): the clearance of a World sampled on a regular grid, and the two
// searches over it that do not need OMPL: the bottleneck (maximin) route and a grid A* fallback.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "herd/maps/world.h"

namespace herd::planning::internal {

//! Clearance at the centres of a regular grid over the world's bounds, sampled lazily and cached.
//! Not thread-safe (the cache is mutable); one instance per query.
class ClearanceGrid {
 public:
  //! `cell` [m] is the edge of a grid cell; the grid covers world.bounds().
  ClearanceGrid(const maps::World& world, double cell);

  int dimension() const { return dim_; }
  double cell() const { return cell_; }
  std::size_t size() const { return cache_.size(); }
  //! Index of the cell containing p, or nullopt outside the grid.
  std::optional<std::uint32_t> index_of(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center(std::uint32_t index) const;
  //! Clearance [m] at the cell centre (world.clearance, cached).
  double clearance(std::uint32_t index) const;
  //! Calls f(neighbour_index, step_length) for the 8 (2-D) or 26 (3-D) neighbours inside the grid.
  template <typename F>
  void for_each_neighbour(std::uint32_t index, F&& f) const;

 private:
  const maps::World& world_;
  int dim_;
  int n_[3];
  double cell_;
  Eigen::Vector3d origin_;  // lower corner of cell 0
  mutable std::vector<float> cache_;
};

//! The widest route between two points: the largest r such that a chain of 8/26-connected cells with clearance
//! >= r joins the start's cell to the goal's cell, capped by the clearance at start and goal themselves.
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
  const int i = static_cast<int>(index % static_cast<std::uint32_t>(n_[0]));
  const int j = static_cast<int>((index / static_cast<std::uint32_t>(n_[0])) % static_cast<std::uint32_t>(n_[1]));
  const int k = static_cast<int>(index / (static_cast<std::uint32_t>(n_[0]) * static_cast<std::uint32_t>(n_[1])));
  const int kz = dim_ == 3 ? 1 : 0;
  for (int dk = -kz; dk <= kz; ++dk) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0 && dk == 0) continue;
        const int a = i + di, b = j + dj, c = k + dk;
        if (a < 0 || b < 0 || c < 0 || a >= n_[0] || b >= n_[1] || c >= n_[2]) continue;
        const double step = cell_ * std::sqrt(static_cast<double>(di * di + dj * dj + dk * dk));
        f(static_cast<std::uint32_t>(a + n_[0] * (b + n_[1] * c)), step);
      }
    }
  }
}

}  // namespace herd::planning::internal
