// Internal to herd::planning (not installed): checking an emitted route against the world, and waypoint emission.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "maps/world.h"

namespace herd::planning::internal {

struct RouteCheck {
  bool clear{false};        //!< every sample keeps `footprint` clear (fast field) and every exact spot check agrees
  double min_fast{0.0};     //!< smallest fast clearance over the samples [m]
  double min_exact{0.0};    //!< smallest exact clearance over the spot checks [m]
  double min_clearance{0.0};  //!< min(min_fast, min_exact) [m]
  Eigen::Vector3d worst{Eigen::Vector3d::Zero()};  //!< sample with the smallest clearance [m]
  std::size_t samples{0};   //!< fast samples taken
  std::size_t exact_checks{0};  //!< exact (FCL) queries made
};

//! Resamples the polyline every `step` [m] (plus every vertex) against world.clearance and spot-checks the
//! tightest `max_exact` samples (at least every vertex-adjacent minimum) with world.clearance_exact.
RouteCheck verify_route(const maps::World& world, const std::vector<Eigen::Vector3d>& polyline, double footprint,
                        double step, std::size_t max_exact);

//! The polyline's vertices plus equally spaced points on each segment so that no gap exceeds `spacing` [m].
std::vector<Eigen::Vector3d> emit_waypoints(const std::vector<Eigen::Vector3d>& polyline, double spacing);

//! Removes consecutive duplicates (closer than `eps` [m]).
std::vector<Eigen::Vector3d> dedupe(const std::vector<Eigen::Vector3d>& polyline, double eps);

double polyline_length(const std::vector<Eigen::Vector3d>& polyline);

}  // namespace herd::planning::internal
