// Central differences of a scalar field: the one definition for control's wall response (ObstacleField::gradient)
// and planning's routes moved out of the bends (internal::widen).
#pragma once

namespace herd {

//! d with d[a] = field(p + h e_a) - field(p - h e_a) for the first `dimension` axes and 0 beyond; unscaled (d / 2h
//! is the gradient) [the field's unit]. P: a fixed-size vector with Zero() and operator[] (e.g. Eigen::Vector3d).
template <typename P, typename Field>
P central_differences(const Field& field, int dimension, const P& p, double h) {
  P d = P::Zero();
  for (int a = 0; a < dimension; ++a) {
    P e = P::Zero();
    e[a] = h;
    d[a] = field(p + e) - field(p - e);
  }
  return d;
}

}  // namespace herd
