// Map files by kind: which reader a path needs, reading any of them as a grid, and a grid as map files.
#pragma once

#include <string>
#include <vector>

#include "herd/maps/grid.h"

namespace herd::maps {

enum class MapFormat { kRosYaml, kOctomap, kPrimitives };

//! The format named by the file extension (.yaml/.yml, .bt/.ot, .json). Throws MapError for others.
MapFormat map_format(const std::string& path);

//! Reads a map file as a grid, or the part of it `region` selects; primitives scenes are rasterised at their
//! `resolution`. OctoMaps are cropped while they are read (the whole box is never made dense). Throws MapError.
Grid read_grid(const std::string& path, const MapRegion& region = {});

//! One file of an encoded map: where it goes and its bytes.
struct MapFileBytes {
  std::string path;
  std::string bytes;
};

//! `grid` as the files of the format `path`'s extension names: map_server YAML and its PGM beside it (2-D,
//! .yaml/.yml; the PGM first) or OctoMap .bt (3-D). A .bt's origin moves onto OctoMap's voxel lattice: then
//! *note (when given) says by how much, else it is left empty. Throws MapError naming the path and the rule.
std::vector<MapFileBytes> encode_grid(const Grid& grid, const std::string& path, std::string* note = nullptr);

}  // namespace herd::maps
