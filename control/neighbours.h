// Neighbour queries over a set of points (a k-d tree, nanoflann, kept inside the .cc): every point within a
// radius and the k nearest, each in ascending index order, so that sums over them do not depend on the tree.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "herd/control/formation.h"

namespace herd::control {

class NeighbourIndex {
 public:
  NeighbourIndex();
  ~NeighbourIndex();
  NeighbourIndex(const NeighbourIndex&) = delete;
  NeighbourIndex& operator=(const NeighbourIndex&) = delete;
  //! Indexes `points` (kept by reference: they must outlive the queries and not change) in `dim` = 2 or 3.
  void build(const std::vector<Vec3>& points, int dim);
  //! The points k != i with |p_k - p_i| < r [m], ascending, into `out`. Safe from several threads at once.
  void within(std::size_t i, double r, std::vector<std::size_t>* out) const;
  //! The min(k, n - 1) points k != i nearest p_i, ascending by index, into `out` (ties: any of them).
  void nearest(std::size_t i, std::size_t k, std::vector<std::size_t>* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace herd::control
