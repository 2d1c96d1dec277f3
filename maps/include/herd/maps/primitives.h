// Hand-written scenes of simple solids (the primitives JSON format, docs/maps.md).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <memory>
#include <string>
#include <vector>

#include "herd/maps/grid.h"
#include "herd/maps/world.h"

namespace herd::maps {

//! Axis-aligned box (a rectangle in 2-D, z ignored).
struct Box {
  Eigen::Vector3d min{Eigen::Vector3d::Zero()};  //!< lower corner [m]
  Eigen::Vector3d max{Eigen::Vector3d::Zero()};  //!< upper corner [m]
};

//! Sphere (a circle in 2-D, z ignored).
struct Sphere {
  Eigen::Vector3d center{Eigen::Vector3d::Zero()};  //!< centre [m]
  double radius{1.0};                               //!< [m]
};

//! Cylinder with a vertical axis (3-D only).
struct Cylinder {
  Eigen::Vector3d center{Eigen::Vector3d::Zero()};  //!< centre of the axis [m]
  double radius{1.0};                               //!< [m]
  double height{1.0};                               //!< length along z [m]
};

//! A scene: bounds (outside is obstacle), solids, and the cell edge used when it is rasterised.
struct Scene {
  int dimension{2};                //!< 2 or 3
  double resolution{0.1};          //!< raster cell edge [m] (conversion to grids and .bt)
  Bounds bounds;                   //!< free space lies inside [m]
  std::vector<Box> boxes;          //!< "rectangles" in 2-D, "boxes" in 3-D
  std::vector<Sphere> spheres;     //!< "circles" in 2-D, "spheres" in 3-D
  std::vector<Cylinder> cylinders; //!< "cylinders" (3-D)
};

//! Reads a scene from JSON, rejecting unknown keys; `name` is used in messages. Throws MapError.
Scene parse_scene(const nlohmann::json& j, const std::string& name);
//! Reads a primitives .json file. Throws MapError.
Scene read_scene(const std::string& path);
//! The JSON of a scene (parse_scene reads it back).
nlohmann::json scene_to_json(const Scene& scene);

//! Signed distance [m] from p to the union of the solids and the outside of the bounds (exact outside the solids;
//! inside overlapping solids it is the depth in the deepest one).
double signed_distance(const Scene& scene, const Eigen::Vector3d& p);

//! Occupancy grid of the scene: a cell is occupied when its centre lies inside a solid. Every cell is known.
Grid rasterize(const Scene& scene, double resolution = 0.0);

//! The exact world of a scene: analytic distance for clearance(), FCL shapes for the exact queries.
std::unique_ptr<World> make_scene_world(Scene scene);

}  // namespace herd::maps
