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

Grid read_grid(const std::string& path) {
  switch (map_format(path)) {
    case MapFormat::kRosYaml:
      return read_ros_map(path);
    case MapFormat::kOctomap:
      return read_octomap(path);
    case MapFormat::kPrimitives:
      break;
  }
  return rasterize(read_scene(path));
}

}  // namespace herd::maps
