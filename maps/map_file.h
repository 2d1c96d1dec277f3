// Map files by kind: which reader a path needs, and reading any of them as a grid.
#pragma once

#include <string>

#include "herd/maps/grid.h"

namespace herd::maps {

enum class MapFormat { kRosYaml, kOctomap, kPrimitives };

//! The format named by the file extension (.yaml/.yml, .bt/.ot, .json). Throws MapError for others.
MapFormat map_format(const std::string& path);

//! Reads a map file as a grid; primitives scenes are rasterised at their `resolution`. Throws MapError.
Grid read_grid(const std::string& path);

}  // namespace herd::maps
