// OctoMap's occupancy tree types (OcTree, ColorOcTree, OcTreeStamped) in .bt and .ot: the same occupancy; crops.
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/OcTreeStamped.h>

#include <random>
#include <sstream>
#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

constexpr double kRes = 0.1;

// The same random scene in any occupancy tree: a 24 x 20 x 12 voxel box of free, occupied and never-seen voxels
// (fixed seed), occupied ones in blobs so that pruning merges some; colours / stamps random per voxel.
template <typename Tree>
void fill(Tree& tree, unsigned seed) {
  std::mt19937 rng(seed), paint(seed + 1);  // paint: colours and stamps, apart so the scene is the same in every tree
  std::uniform_int_distribution<int> state(0, 9), byte(0, 255);
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i) {
        const int s = state(rng);
        const bool wall = (i / 4 + j / 4 + k / 4) % 3 == 0;
        if (!wall && s < 2) continue;  // unknown
        const octomap::point3d p((i - 7 + 0.5) * kRes, (j - 5 + 0.5) * kRes, (k + 0.5) * kRes);
        auto* node = tree.updateNode(p, wall || s > 8);
        if constexpr (std::is_same_v<Tree, octomap::ColorOcTree>)
          node->setColor(static_cast<std::uint8_t>(byte(paint)), static_cast<std::uint8_t>(byte(paint)), 7);
        if constexpr (std::is_same_v<Tree, octomap::OcTreeStamped>) node->setTimestamp(static_cast<unsigned>(byte(paint)));
      }
  tree.updateInnerOccupancy();
}

template <typename Tree>
std::string bt(Tree& tree) {
  std::ostringstream s;
  tree.writeBinary(s);
  return s.str();
}

template <typename Tree>
std::string ot(const Tree& tree) {
  std::ostringstream s;
  tree.write(s);
  return s.str();
}

// The grid of a tree as OctoMap itself iterates it (independent of herd's stream walk), on the given box.
template <typename Tree>
Grid grid_via_octomap(const Tree& tree, const Grid& like) {
  Grid g = Grid::filled(3, like.nx, like.ny, like.nz, like.resolution, like.origin, Cell::kUnknown);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double h = it.getSize() / 2;
    for (double z = it.getZ() - h + kRes / 2; z < it.getZ() + h; z += kRes)
      for (double y = it.getY() - h + kRes / 2; y < it.getY() + h; y += kRes)
        for (double x = it.getX() - h + kRes / 2; x < it.getX() + h; x += kRes) {
          const Eigen::Vector3i c = g.cell_of(Eigen::Vector3d(x, y, z));
          if (g.inside(c.x(), c.y(), c.z()))
            g.cells[g.index(c.x(), c.y(), c.z())] = tree.isNodeOccupied(*it) ? Cell::kOccupied : Cell::kFree;
        }
  }
  return g;
}

TEST(OctomapTypes, ColorAndStampedTreesGiveTheOccupancyOfTheSameOcTree) {
  octomap::OcTree plain(kRes);
  octomap::ColorOcTree colour(kRes);
  octomap::OcTreeStamped stamped(kRes);
  fill(plain, 5);
  fill(colour, 5);
  fill(stamped, 5);
  const Grid reference = decode_octomap(bt(plain), "plain.bt");
  EXPECT_EQ(reference.nx, 24);
  EXPECT_EQ(reference.nz, 12);
  const CellCounts n = reference.counts();
  ASSERT_GT(n.occupied, 500u);
  ASSERT_GT(n.free, 500u);
  ASSERT_GT(n.unknown, 100u);
  EXPECT_EQ(grid_via_octomap(plain, reference).cells, reference.cells) << "herd's walk = OctoMap's iteration";
  const std::string files[][2] = {{"plain.ot", ot(plain)},     {"colour.bt", bt(colour)},  {"colour.ot", ot(colour)},
                                  {"stamped.bt", bt(stamped)}, {"stamped.ot", ot(stamped)}};
  for (const auto& f : files) {
    const Grid g = decode_octomap(f[1], f[0]);
    EXPECT_EQ(g.cells, reference.cells) << f[0];
    EXPECT_EQ(g.origin, reference.origin) << f[0];
    EXPECT_EQ(octomap_info(f[1], f[0]).occupied_voxels, static_cast<double>(n.occupied)) << f[0];
  }
  EXPECT_NE(files[2][1].find("id ColorOcTree"), std::string::npos);
  EXPECT_GT(files[2][1].size(), files[0][1].size()) << "the .ot carries the colours";
}

TEST(OctomapTypes, TruncatedOrMislabelledColourTreesAreRefused) {
  octomap::ColorOcTree colour(kRes);
  fill(colour, 9);
  for (const std::string& bytes : {bt(colour), ot(colour)}) {
    const std::size_t start = bytes.find("\ndata\n") + 6;
    for (std::size_t cut : {start + 1, start + 9, (start + bytes.size()) / 2, bytes.size() - 1})
      EXPECT_THROW(decode_octomap(bytes.substr(0, cut), "cut.ot"), MapError) << cut;
  }
  // A ColorOcTree header on an OcTree's .ot stream: the colour bytes are missing, the walk runs out.
  octomap::OcTree plain(kRes);
  fill(plain, 9);
  std::string lie = ot(plain);
  lie.replace(lie.find("id OcTree"), 9, "id ColorOcTree");
  EXPECT_THROW(decode_octomap(lie, "lie.ot"), MapError);
  std::string counting = bt(plain);
  counting.replace(counting.find("id OcTree"), 9, "id CountingOcTree");
  try {
    decode_octomap(counting, "counting.bt");
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("tree type 'CountingOcTree' is not supported"), std::string::npos);
  }
}

TEST(OctomapCrop, ACropIsTheSameVoxelsAsThatPartOfTheWholeGrid) {
  octomap::OcTree plain(kRes);
  fill(plain, 11);
  const std::string bytes = bt(plain);
  const Grid whole = decode_octomap(bytes, "whole.bt");
  MapRegion region;
  region.bounds = Bounds{Eigen::Vector3d(-0.25, -0.05, 0.3), Eigen::Vector3d(0.75, 1.0, 0.81)};
  const Grid part = decode_octomap(bytes, "part.bt", region);
  EXPECT_EQ(part.cells, crop(whole, *region.bounds).cells);
  EXPECT_EQ(part.nx, 11);  // x keys -3 .. 7 (the box's edges round outwards to whole voxels)
  EXPECT_EQ(part.ny, 11);
  EXPECT_EQ(part.nz, 6);
  EXPECT_NEAR(part.origin.x(), -0.3, 1e-12);
  // interest crops only maps above the dense limit: this one loads whole.
  MapRegion interest;
  interest.interest = region.bounds;
  EXPECT_EQ(decode_octomap(bytes, "whole.bt", interest).cells, whole.cells);
  region.bounds = Bounds{Eigen::Vector3d(50, 50, 50), Eigen::Vector3d(60, 60, 60)};
  EXPECT_THROW(decode_octomap(bytes, "far.bt", region), MapError);
}

TEST(OctomapInfoWalk, CountsWithoutMakingAGrid) {
  octomap::OcTree plain(kRes);
  fill(plain, 13);
  const std::string bytes = bt(plain);
  const Grid g = decode_octomap(bytes, "g.bt");
  const OctomapInfo info = octomap_info(bytes, "g.bt");
  EXPECT_EQ(info.tree_type, "OcTree");
  EXPECT_EQ(info.nodes, static_cast<long long>(plain.size()));
  EXPECT_EQ(info.leaves, static_cast<long long>(plain.getNumLeafNodes()));
  EXPECT_EQ(info.size[0], g.nx);
  EXPECT_EQ(info.size[2], g.nz);
  EXPECT_EQ(info.free_voxels, static_cast<double>(g.counts().free));
  EXPECT_NEAR((info.bounds.min - g.bounds().min).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace herd::maps
