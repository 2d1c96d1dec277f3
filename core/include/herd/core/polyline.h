// The length of a polyline: the one definition for planning's routes and control's route following.
#pragma once

#include <cstddef>

namespace herd {

//! Sum of the segment lengths of `pts` (any container of points with operator- and norm(), e.g. Eigen vectors),
//! first segment first; 0 for fewer than two points [m].
template <typename Points>
double polyline_length(const Points& pts) {
  double length = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) length += (pts[i] - pts[i - 1]).norm();
  return length;
}

}  // namespace herd
