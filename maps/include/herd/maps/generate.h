// Generators of the synthetic scenes the project ships (forests, mazes, gates, 3-D columns and floors).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "herd/maps/primitives.h"

namespace herd::maps {

//! Parameters of `herd map generate`; each kind uses the subset it documents (docs/maps.md).
struct GenerateParams {
  std::string kind{"pillars"};                     //!< pillars, room, maze, gate, block3d, columns3d, floors3d
  std::uint64_t seed{1};                           //!< random seed
  Eigen::Vector3d size{40.0, 30.0, 20.0};          //!< world extent [m] (z used in 3-D)
  double resolution{0.1};                          //!< raster cell edge when written as a grid [m]
  int count{-1};                                   //!< number of obstacles (-1: the kind's default)
  double radius{0.5};                              //!< pillar / column radius [m]
  double gap{6.0};                                 //!< least free gap between obstacles (corridor width) [m]
  double door{4.0};                                //!< gate / floor opening width [m]
  double wall{0.5};                                //!< wall / floor thickness [m]
  double keep_out{3.0};                            //!< radius kept free around start and goal [m]
};

//! A generated scene and a start and goal that stay free for a disc/ball of radius keep_out.
struct Generated {
  Scene scene;
  Eigen::Vector3d start{Eigen::Vector3d::Zero()};  //!< [m]
  Eigen::Vector3d goal{Eigen::Vector3d::Zero()};   //!< [m]
};

//! The kinds generate() knows.
std::vector<std::string> generator_kinds();

//! Builds the scene; deterministic for a given seed. Throws MapError for an unknown kind or impossible parameters.
Generated generate(const GenerateParams& params);

}  // namespace herd::maps
