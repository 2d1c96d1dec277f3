// Map files by kind: which reader a path needs, and reading any of them as a grid.
#pragma once

#include <string>

#include "herd/maps/grid.h"

namespace herd::maps {

enum class MapFormat { kRosYaml, kOctomap, kPrimitives };

//! The format named by the file extension (.yaml/.yml, .bt/.ot, .json). Throws MapError for others.
MapFormat map_format(const std::string& path);

//! Reads a map file as a grid, or the part of it `region` selects; primitives scenes are rasterised at their
//! `resolution`. OctoMaps are cropped while they are read (the whole box is never made dense). Throws MapError.
Grid read_grid(const std::string& path, const MapRegion& region = {});

}  // namespace herd::maps
