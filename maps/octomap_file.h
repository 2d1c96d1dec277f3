// OctoMap files (.bt binary, .ot full), validated before OctoMap reads them, as dense 3-D grids.
#pragma once

#include <string>

#include "herd/maps/grid.h"

namespace herd::maps {

//! Largest dense voxel grid an OctoMap may expand to (refused before allocating).
constexpr long long kMaxVoxels = 1LL << 25;

//! Parses .bt or .ot bytes (told apart by the first header line); `name` is used in messages. Throws MapError.
//! Voxels the tree does not contain are kUnknown; the grid spans the bounding box of the tree's leaves.
Grid decode_octomap(const std::string& bytes, const std::string& name);

//! Reads an OctoMap file. Throws MapError.
Grid read_octomap(const std::string& path);

//! A .bt file of a 3-D grid (occupied and free voxels; unknown ones left out). OctoMap's voxel lattice is
//! anchored at 0, so the grid's origin is rounded to the nearest multiple of its resolution.
std::string encode_octomap_bt(const Grid& grid3d);

}  // namespace herd::maps
