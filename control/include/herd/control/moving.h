// Moving obstacles (scenario key moving_obstacles, docs/scenario.md): discs (2-D) or balls (3-D) moving linearly
// between timed points, held at the first point before its time and at the last after it (or looping a closed
// path). Geometry only: where an obstacle is, and the closest approach of a linearly moving body over a step.
#pragma once

#include <vector>

#include "herd/control/vec.h"

namespace herd::control {

//! One moving obstacle: a disc/ball of `radius` on a timed polyline.
struct MovingObstacle {
  double radius{0.0};      //!< [m]
  std::vector<double> t;   //!< knot times, strictly increasing [s]
  std::vector<Vec3> p;     //!< knot positions [m]
  bool loop{false};        //!< after the last knot start again at the first (closed path: p.back() == p.front())

  //! Centre at `time` [m].
  Vec3 position(double time) const;
  //! Largest speed over the path [m/s].
  double max_speed() const;
};

//! Closest approach of a body and an obstacle over a step.
struct Approach {
  double distance{0.0};  //!< smallest centre distance [m]
  double time{0.0};      //!< when it is reached [s]
};

//! Smallest distance between two points moving linearly from (a0, b0) to (a1, b1) over one interval, and the
//! interval fraction u in [0, 1] where it is reached (closed form) [m].
double closest_approach(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1, double* u = nullptr);

//! Closest approach of a body moving linearly from x0 (time t0) to x1 (time t1) and the obstacle over [t0, t1]:
//! the step is split at the obstacle's knots inside it, each piece in closed form.
Approach closest_approach(const MovingObstacle& obstacle, const Vec3& x0, const Vec3& x1, double t0, double t1);

}  // namespace herd::control
