// OctoMap files (.bt binary, .ot full) of OcTree, ColorOcTree and OcTreeStamped, validated and read by herd's own
// walk over the node stream, as dense 3-D grids (all of the tree's box, or a part of it).
#pragma once

#include <string>

#include "herd/maps/grid.h"

namespace herd::maps {

//! Largest dense voxel grid an OctoMap may expand to (refused before allocating).
constexpr long long kMaxVoxels = 1LL << 25;

//! What a tree holds, found by walking it without making any grid (`herd map info`).
struct OctomapInfo {
  std::string tree_type;        //!< header id: OcTree, ColorOcTree or OcTreeStamped
  bool binary{true};            //!< .bt (occupancy bits) rather than .ot (full node data)
  double resolution{0.0};       //!< voxel edge [m]
  long long nodes{0};           //!< nodes of the tree (the header's size)
  long long leaves{0};          //!< nodes without children
  double occupied_voxels{0.0};  //!< finest-level voxels inside occupied leaves
  double free_voxels{0.0};      //!< finest-level voxels inside free leaves
  long long size[3]{0, 0, 0};   //!< voxels along x, y, z of the leaves' bounding box
  Bounds bounds;                //!< the leaves' bounding box [m]
};

//! Parses .bt or .ot bytes (told apart by the first header line); `name` is used in messages. Throws MapError.
//! Voxels the tree does not contain are kUnknown; the grid spans the bounding box of the tree's leaves, or the part
//! of it `region` selects (world.h); more than kMaxVoxels is refused before allocating. Colours and time stamps of
//! ColorOcTree / OcTreeStamped are ignored.
Grid decode_octomap(const std::string& bytes, const std::string& name, const MapRegion& region = {});

//! Reads an OctoMap file. Throws MapError.
Grid read_octomap(const std::string& path, const MapRegion& region = {});

//! Checks a tree and describes it without making a grid (memory: the file). Throws MapError.
OctomapInfo octomap_info(const std::string& bytes, const std::string& name);
OctomapInfo read_octomap_info(const std::string& path);

//! A .bt file of a 3-D grid (occupied and free voxels; unknown ones left out). OctoMap's voxel lattice is
//! anchored at 0, so the grid's origin is rounded to the nearest multiple of its resolution.
std::string encode_octomap_bt(const Grid& grid3d);

}  // namespace herd::maps
