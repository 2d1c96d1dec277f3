// Internal to herd::planning (not installed): checking an emitted route against the world, and waypoint emission.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "herd/maps/world.h"

namespace herd::planning::internal {

struct RouteCheck {
  bool clear{false};          //!< every sample keeps `footprint` clear (fast field) and the exact checks agree
  double min_fast{0.0};       //!< smallest fast clearance over the samples [m]
  double min_clearance{0.0};  //!< min(min_fast, exact clearance at the tightest sample) [m]
  Eigen::Vector3d worst{Eigen::Vector3d::Zero()};  //!< sample with the smallest fast clearance [m]
  std::size_t samples{0};       //!< fast samples taken
  std::size_t exact_checks{0};  //!< exact (FCL) collision queries made
};

//! Resamples the polyline every `step` [m] against world.clearance. Every sample whose fast clearance is within
//! `band` [m] of the footprint, and every vertex, is re-checked with world.collides_exact (at most `max_exact`,
//! evenly thinned beyond that), and the tightest sample gets one world.clearance_exact for min_clearance.
//! max_exact = 0 skips the exact checks.
RouteCheck verify_route(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline, double footprint,
                        double step, double band, std::size_t max_exact);

//! The polyline's vertices plus equally spaced points on each segment so that no gap exceeds `spacing` [m].
std::vector<Eigen::Vector3d> emit_waypoints(const std::vector<Eigen::Vector3d>& polyline, double spacing);

//! The polyline resampled every `spacing` [m] with each inner point moved up the clearance field (steps of `step`
//! [m] along its gradient) until it keeps `preferred` [m] or stands on a ridge (the middle of a passage), then the
//! points that would turn the route back on itself dropped: bends move out to where the trailing herd centre can
//! cut them, and narrow passages are crossed along their middle. The caller verifies the result.
std::vector<Eigen::Vector3d> widen(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline,
                                   double preferred, double spacing, double step);

//! Removes consecutive duplicates (closer than `eps` [m]).
std::vector<Eigen::Vector3d> dedupe(const std::vector<Eigen::Vector3d>& polyline, double eps);

}  // namespace herd::planning::internal
