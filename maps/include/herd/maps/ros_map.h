// ROS map_server occupancy maps: a YAML description plus a PGM, PNG, BMP, GIF, TGA or JPEG image.
#pragma once

#include <Eigen/Core>

#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/image.h"
#include "herd/maps/pgm.h"

namespace herd::maps {

//! How pixel values become occupancy (map_server's `mode`).
enum class RosMapMode { kTrinary, kScale, kRaw };

//! The keys of a map_server YAML file.
struct RosMapMeta {
  std::string image;                                //!< image path as written (relative to the YAML)
  double resolution{0.05};                          //!< cell edge [m]
  Eigen::Vector3d origin{Eigen::Vector3d::Zero()};  //!< [x m, y m, yaw rad] of the lower-left pixel
  bool negate{false};                               //!< white = occupied when true
  double occupied_thresh{0.65};                     //!< occupancy above this is occupied [0..1]
  double free_thresh{0.196};                        //!< occupancy below this is free [0..1]
  RosMapMode mode{RosMapMode::kTrinary};            //!< pixel interpretation
};

//! Parses and validates the YAML text; `name` is used in messages. Throws MapError.
RosMapMeta parse_ros_map_yaml(const std::string& text, const std::string& name);

//! Applies map_server's rules (nav2's reading, docs/maps.md) to any image: channels averaged (grey as R = G = B),
//! alpha averaged in as opacity in trinary mode, non-opaque pixels unknown in scale mode, alpha ignored in raw mode.
//! Row 0 of the image becomes the top row (largest y) of the grid.
Grid grid_from_raster(const RasterImage& image, const RosMapMeta& meta);

//! Applies map_server's rules to a PGM image: row 0 of the image becomes the top row (largest y) of the grid.
Grid grid_from_image(const PgmImage& image, const RosMapMeta& meta);

//! Reads a map_server YAML file and the image it names (PGM, PNG, BMP, GIF, TGA or JPEG). Throws MapError.
Grid read_ros_map(const std::string& yaml_path);

//! The 8-bit trinary image of a 2-D grid: occupied 0, free 254, unknown 205 (map_saver's values).
PgmImage image_from_grid(const Grid& grid);

//! YAML text for a grid saved as `image_name` with image_from_grid.
std::string encode_ros_map_yaml(const Grid& grid, const std::string& image_name);

}  // namespace herd::maps
