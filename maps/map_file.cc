#include "herd/maps/map_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "herd/maps/image.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/pgm.h"
#include "herd/maps/primitives.h"
#include "herd/maps/ros_map.h"

namespace herd::maps {

namespace {

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

MapFormat map_format(const std::string& path) {
  const std::string ext = extension(path);
  if (ext == ".yaml" || ext == ".yml") return MapFormat::kRosYaml;
  if (ext == ".bt" || ext == ".ot") return MapFormat::kOctomap;
  if (ext == ".json") return MapFormat::kPrimitives;
  throw MapError(path, "unknown map format '" + ext +
                 "' (expected .yaml/.yml map_server, .bt/.ot OctoMap or .json primitives)");
}

Grid read_grid(const std::string& path, const MapRegion& region) {
  if (map_format(path) == MapFormat::kOctomap) return read_octomap(path, region);
  Grid g = map_format(path) == MapFormat::kRosYaml ? read_ros_map(path) : rasterize(read_scene(path));
  if (!region.bounds) return g;  // 2-D grids and rasters fit their limits whole: `interest` never crops them
  try {
    return crop(g, *region.bounds);
  } catch (const MapError& e) {
    throw MapError(path, e.what());
  }
}

std::vector<MapFileBytes> encode_grid(const Grid& grid, const std::string& path, std::string* note) {
  if (note) note->clear();
  const std::string ext = extension(path);
  if (ext == ".yaml" || ext == ".yml") {
    if (grid.dimension != 2)
      throw MapError(path, "a 3-D map cannot be written as a 2-D grid (write .bt, or convert with --z)");
    const std::filesystem::path image = std::filesystem::path(path).replace_extension(".pgm");
    return {{image.string(), encode_pgm(image_from_grid(grid))},
            {path, encode_ros_map_yaml(grid, image.filename().string())}};
  }
  if (ext == ".bt") {
    if (grid.dimension != 3)
      throw MapError(path, "a 2-D map cannot be written as .bt (write .yaml, or convert with --height)");
    const Eigen::Vector3d snapped = (grid.origin / grid.resolution).array().round().matrix() * grid.resolution;
    if (note && (snapped - grid.origin).norm() > 1e-9 * grid.resolution) {
      std::ostringstream os;
      os << "origin moved by (" << snapped.x() - grid.origin.x() << ", " << snapped.y() - grid.origin.y() << ", "
         << snapped.z() - grid.origin.z() << ") m onto OctoMap's voxel lattice";
      *note = os.str();
    }
    return {{path, encode_octomap_bt(grid)}};
  }
  throw MapError(path, "unsupported output format '" + ext + "' (expected .yaml, .bt or .json)");
}

}  // namespace herd::maps
