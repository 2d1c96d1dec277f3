// Signed Euclidean distance field over a grid, for clearance queries at memory speed.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

#include "maps/big_buffer.h"
#include "herd/maps/grid.h"

namespace herd::maps {

//! Signed distance [m] from each cell centre to the nearest obstacle cell, treating cells as solid squares/cubes
//! and everything outside the grid as obstacle; negative inside obstacles (distance to the nearest free cell).
//! Exact at cell centres (separable exact EDT, Felzenszwalb & Huttenlocher 2012, with the square-cell metric);
//! between centres it interpolates (bi/trilinear), which errs by at most resolution * sqrt(dimension) / 2.
//! The depth inside obstacles is exact too, but computed only when first asked for: at construction only the
//! obstacle cells next to free space get theirs (half a cell, or half a face/space diagonal), which is all that
//! queries in free space interpolate; the first query that needs a deeper one runs the inside transform
//! (thread-safe, once).
class DistanceField {
 public:
  //! `obstacle[i]` says whether cell i of `grid` blocks (after the unknown policy).
  DistanceField(const Grid& grid, const std::vector<bool>& obstacle);

  //! Interpolated signed distance at p [m]; beyond the grid it falls off with the distance to the grid.
  double at(const Eigen::Vector3d& p) const;
  //! Exact signed distance at the centre of cell (i, j, k) [m].
  double at_cell(int i, int j, int k = 0) const;

 private:
  int dim_;
  int px_, py_, pz_;  // padded sizes (one ring of obstacle cells around the grid)
  double res_;
  double inv_res_;
  Eigen::Vector3d lo_;  // centre of padded cell (0, 0, 0)
  Eigen::Vector3d box_min_, box_max_;
  BigBuffer<std::uint8_t> blocked_;  // padded obstacle mask
  BigBuffer<float> d_;               // NaN at obstacle cells deeper than the ring next to free space
  mutable std::once_flag inside_once_;
  mutable BigBuffer<float> full_;    // d_ with every depth, made on first need
  mutable std::atomic<const float*> values_{nullptr};  // full_ once made (queries then read only it)
  const float* make_inside() const;
  double interpolate(const float* d, const Eigen::Vector3d& q) const;
};

//! One pass of the separable transform along a line of n values (stride apart): out[x] = min_q f[q] + c(x - q) with
//! c(k) = (2|k| - 1)^2 for k != 0 and c(0) = 0, the squared distance in half-cells from a cell centre to a cell k
//! away. f may hold +infinity (no site). v and z are scratch buffers. Exposed for tests.
void lower_envelope_1d(const double* f, int n, std::ptrdiff_t stride, double* out, std::vector<int>& v,
                       std::vector<int>& z);

}  // namespace herd::maps
