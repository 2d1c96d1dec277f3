#include "herd/maps/map_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "herd/maps/octomap_file.h"
#include "herd/maps/primitives.h"
#include "herd/maps/ros_map.h"

namespace herd::maps {

MapFormat map_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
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

}  // namespace herd::maps
