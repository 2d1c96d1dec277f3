// Certified route following (docs/closed_loop.md, "Tracking guarantee"). The carrot the offset point chases is
// the farthest point ahead on the route for which the nominal closed loop, rolled out from the present state with
// the carrot held fixed, keeps the herd centre at a field clearance >= rho all the way. The rollout is the
// controller itself (eqs. 12 / 18 with the speed map's saturation) on the unicycle (2-D) or the 3-D vehicle the
// herd realises; a carrot is only ever replaced by one whose rollout is certified, and the held one's rollout was,
// so the nominal herd centre never comes closer than rho. What the real herd departs from its nominal path is the
// tracking allowance the footprint rule adds (mission::TrackingBudget).
#pragma once

#include <limits>
#include <vector>

#include "herd/control/controller.h"
#include "herd/control/obstacles.h"
#include "herd/control/vec.h"

namespace herd::control {

//! What the certified carrot checks against (SimulateOptions::corridor). Inactive when field is null.
struct Corridor {
  const ObstacleField* field{nullptr};  //!< the world's signed distance field
  double clearance{0.0};                //!< rho: field clearance the nominal herd centre keeps [m]
  double step{0.025};                   //!< largest distance between checked points of a rollout (half a cell) [m]
  //! Bound on |grad clearance| of the field (1 for an exact distance, sqrt(dim) for the interpolated field).
  double lipschitz{1.0};
  //! Start-up time [s]: the carrot's reach grows from l to L over it, so that the herders move from the ring at
  //! rest to the moving formation at a speed they can track (0 = none).
  double ramp{0.0};
  //! Largest change of the formation spread [rad/s] (infinity: none): r times it is the slots' sliding speed that
  //! the herders' lag budget allows, so that a carrot re-chosen farther on does not make the slots jump.
  double max_spread_rate{std::numeric_limits<double>::infinity()};
  //! Largest turn rate |omega| of the formation [rad/s] (infinity: none), in the rollouts and the run alike: r times
  //! it is the slots' speed from turning, which acceleration-limited herders must match (TrackingBudget::turn_rate).
  double max_turn_rate{std::numeric_limits<double>::infinity()};
  //! Climb-back slope: a rollout that starts below rho must regain clearance at least this fast per metre the
  //! herd centre travels, until rho (0: it need only get no closer) [m/m].
  double climb{0.0};
};

//! Certified-corridor state of one run (part of State).
struct CorridorState {
  double carrot_s{-1.0};            //!< arc length of the carrot along the route; < 0: not yet chosen [m]
  Vec3 carrot{Vec3::Zero()};        //!< the certified carrot [m]
  std::size_t target{0};            //!< waypoint index of the carrot's route segment
  bool blocked{false};              //!< the last choice stopped short of the nominal carrot
  Vec3 checked_at{Vec3::Zero()};    //!< offset point when the carrot was last re-chosen [m]
  std::vector<Vec3> path;           //!< the certified nominal path of the herd centre to the held carrot [m]
  //! The herd centre's departure from its certified nominal: the larger of its distance from `path` and how far
  //! its field clearance is below rho, now [m].
  double deviation{0.0};
  double max_deviation{0.0};        //!< largest `deviation` of the run [m]
  std::size_t holds{0};             //!< carrot updates where no carrot ahead could be certified
  std::size_t checks{0};            //!< rollouts evaluated
};

//! Rolls the nominal closed loop out from (state, herd centre h) toward the fixed `carrot` until the offset point
//! has converged (or 12 / k seconds) and returns true if the herd centre keeps field clearance >=
//! min(corridor.clearance, c0 + corridor.climb d) on the way, c0 its clearance now and d the distance it has
//! travelled (a herd centre that drifted below rho must climb back). The herd centre's samples, at most
//! corridor.step apart, go to `path` (if given).
bool certify_carrot(const Corridor& corridor, const Controller& controller, ControlState state, Vec3 h,
                    const Vec3& carrot, int dim, std::vector<Vec3>* path);

//! The route a mission follows, as a polyline: its waypoints, then its goal unless that repeats the last
//! waypoint (within 1e-9 m) [m]. Into *pts (its storage reused).
void route_points(const std::vector<Vec3>& waypoints, const Vec3& goal, std::vector<Vec3>* pts);
inline std::vector<Vec3> route_points(const std::vector<Vec3>& waypoints, const Vec3& goal) {
  std::vector<Vec3> pts;
  route_points(waypoints, goal, &pts);
  return pts;
}

//! Distance from p to the polyline `pts` [m] (to the point when it has one vertex; +inf when empty).
double polyline_distance(const std::vector<Vec3>& pts, const Vec3& p);

}  // namespace herd::control
