// Neighbour queries over a set of points (a k-d tree, nanoflann, kept inside the .cc): every point within a
// radius and the k nearest, each in ascending index order, so that sums over them do not depend on the tree.
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "herd/control/vec.h"

namespace herd::control {

//! The buffers of one querying thread, reused across its queries (no allocation per query).
struct NeighbourScratch {
  std::vector<std::size_t> found;                    //!< the answer of the last query
  std::vector<std::pair<std::size_t, double>> hits;  //!< the tree's raw radius hits (index, squared distance)
  std::vector<double> d2;                            //!< the tree's k-nearest squared distances [m^2]
};

class NeighbourIndex {
 public:
  NeighbourIndex();
  ~NeighbourIndex();
  NeighbourIndex(NeighbourIndex&&) noexcept;
  NeighbourIndex& operator=(NeighbourIndex&&) noexcept;
  NeighbourIndex(const NeighbourIndex&) = delete;
  NeighbourIndex& operator=(const NeighbourIndex&) = delete;
  //! Indexes `points` (kept by reference: they must outlive the queries and not change) in `dim` = 2 or 3.
  void build(const std::vector<Vec3>& points, int dim);
  //! The points k != i with |p_k - p_i| < r [m], ascending, into s->found. Safe from several threads at once,
  //! one scratch each.
  void within(std::size_t i, double r, NeighbourScratch* s) const;
  //! The min(k, n - 1) points k != i nearest p_i, ascending by index, into s->found (ties: any of them).
  void nearest(std::size_t i, std::size_t k, NeighbourScratch* s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace herd::control
