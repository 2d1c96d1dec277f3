// A generated stand-in for a large outdoor OctoMap scan (a campus): ground, buildings and free air in a box of
// 10^8 voxels or more, written as a .bt stream directly (no OctoMap tree, no dense grid: memory is the file).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace herd::maps {

struct CampusParams {
  Eigen::Vector3d size{320.0, 250.0, 20.0};  //!< box extent from the origin (0, 0, 0) [m]
  double resolution{0.2};                    //!< voxel edge [m]
  int buildings{60};                         //!< solid boxes on the ground, 8-40 m wide, 4-18 m tall
  std::uint64_t seed{1};                     //!< placement of the buildings (the generators' Mersenne Twister)
};

//! The .bt bytes: the ground (the lowest voxel layer) and the buildings occupied, the rest of the box free.
//! Throws MapError if the box does not fit OctoMap's key range.
std::string campus_octomap_bt(const CampusParams& params);

}  // namespace herd::maps
