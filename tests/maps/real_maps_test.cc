// Every real map in data/maps loads with the size its YAML/header states; known cells are where they should be.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

const std::string kMaps = std::string(HERD_DATA_DIR) + "/maps/";

struct Expect {
  std::string file;
  int width, height;
  double resolution;
  double ox, oy;
};

void PrintTo(const Expect& e, std::ostream* os) { *os << e.file; }

class RealMap : public ::testing::TestWithParam<Expect> {};

TEST_P(RealMap, LoadsWithStatedSizeResolutionAndBounds) {
  const Expect& e = GetParam();
  const auto world = World::load(kMaps + e.file);
  EXPECT_EQ(world->dimension(), 2);
  EXPECT_DOUBLE_EQ(world->resolution(), e.resolution);
  const nlohmann::json info = world->info();
  EXPECT_EQ(info["width"].get<int>(), e.width);
  EXPECT_EQ(info["height"].get<int>(), e.height);
  const Bounds b = world->bounds();
  EXPECT_NEAR(b.min.x(), e.ox, 1e-9);
  EXPECT_NEAR(b.min.y(), e.oy, 1e-9);
  EXPECT_NEAR(b.max.x(), e.ox + e.width * e.resolution, 1e-9);
  EXPECT_NEAR(b.max.y(), e.oy + e.height * e.resolution, 1e-9);
  const std::size_t total = info["occupied"].get<std::size_t>() + info["free"].get<std::size_t>() +
                            info["unknown"].get<std::size_t>();
  EXPECT_EQ(total, static_cast<std::size_t>(e.width) * e.height);
  EXPECT_GT(info["occupied"].get<std::size_t>(), 0u);
  EXPECT_GT(info["free"].get<std::size_t>(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Maps, RealMap,
                         ::testing::Values(Expect{"depot.yaml", 604, 307, 0.05, 0.0, 0.0},
                                           Expect{"warehouse.yaml", 1006, 1674, 0.03, -15.1, -25.0},
                                           Expect{"tb3_sandbox.yaml", 384, 384, 0.05, -10.0, -10.0},
                                           Expect{"smoothers_world.yaml", 300, 300, 0.05, 0.0, 0.0}),
                         [](const auto& info) {
                           const std::string& n = info.param.file;
                           return n.substr(0, n.find('.'));
                         });

// Pixel (column, row) of the image, row 0 at the top, to the centre of its cell in world coordinates.
Eigen::Vector3d pixel(const World& w, int column, int row, int height) {
  const Bounds b = w.bounds();
  const double r = w.resolution();
  return {b.min.x() + (column + 0.5) * r, b.min.y() + (height - 1 - row + 0.5) * r, 0.0};
}

struct KnownCells {
  std::string file;
  int height;                     // image rows
  int wall_col, wall_row;         // a pixel inside a black (occupied) 3 x 3 block
  int free_col, free_row;         // a pixel in the middle of a free 21 x 21 block
};

void PrintTo(const KnownCells& k, std::ostream* os) { *os << k.file; }

class RealMapCells : public ::testing::TestWithParam<KnownCells> {};

TEST_P(RealMapCells, KnownWallIsOccupiedAndKnownFloorIsFree) {
  const KnownCells& k = GetParam();
  const auto world = World::load(kMaps + k.file);
  const Eigen::Vector3d wall = pixel(*world, k.wall_col, k.wall_row, k.height);
  const Eigen::Vector3d open = pixel(*world, k.free_col, k.free_row, k.height);
  const Grid grid = world->to_grid(0.0);
  const Eigen::Vector3i wc = grid.cell_of(wall), fc = grid.cell_of(open);
  EXPECT_EQ(grid.at(wc.x(), wc.y()), Cell::kOccupied);
  EXPECT_EQ(grid.at(fc.x(), fc.y()), Cell::kFree);
  EXPECT_LT(world->clearance(wall), 0.0);
  EXPECT_TRUE(world->collides(wall, 0.0));
  EXPECT_TRUE(world->collides_exact(wall, 0.0));
  EXPECT_GE(world->clearance(open), 10 * world->resolution() - world->resolution());
  EXPECT_FALSE(world->collides(open, 5 * world->resolution()));
  EXPECT_FALSE(world->collides_exact(open, 5 * world->resolution()));
}

INSTANTIATE_TEST_SUITE_P(Maps, RealMapCells,
                         ::testing::Values(KnownCells{"depot.yaml", 307, 148, 73, 124, 13},
                                           KnownCells{"warehouse.yaml", 1674, 283, 34, 22, 10}),
                         [](const auto& info) { return info.param.file.substr(0, info.param.file.find('.')); });

TEST(RealMap, Geb079LoadsAsOctomap) {
  const auto world = World::load(kMaps + "geb079.bt");
  EXPECT_EQ(world->dimension(), 3);
  EXPECT_DOUBLE_EQ(world->resolution(), 0.08);
  const nlohmann::json info = world->info();
  const Bounds b = world->bounds();
  const Eigen::Vector3d extent = b.max - b.min;
  // About 39 x 15 x 3 m (data/maps/SOURCES.md); the bounds are the leaves' bounding box on the 0.08 m lattice.
  EXPECT_GT(extent.x(), 30.0);
  EXPECT_LT(extent.x(), 50.0);
  EXPECT_GT(extent.y(), 10.0);
  EXPECT_LT(extent.y(), 25.0);
  EXPECT_GT(extent.z(), 2.0);
  EXPECT_LT(extent.z(), 8.0);
  EXPECT_NEAR(extent.x() / 0.08, info["width"].get<double>(), 1e-6);
  EXPECT_NEAR(extent.y() / 0.08, info["height"].get<double>(), 1e-6);
  EXPECT_NEAR(extent.z() / 0.08, info["depth"].get<double>(), 1e-6);
  EXPECT_GT(info["occupied"].get<std::size_t>(), 0u);
  EXPECT_GT(info["free"].get<std::size_t>(), 0u);
  // A known occupied voxel and a known free voxel (read from the tree with OctoMap's own search).
  EXPECT_LT(world->clearance(Eigen::Vector3d(2.2, -3.16, -0.04)), 0.0);
  EXPECT_TRUE(world->collides_exact(Eigen::Vector3d(2.2, -3.16, -0.04), 0.0));
  const auto open = World::load(kMaps + "geb079.bt", LoadOptions{UnknownPolicy::kFree});
  EXPECT_GT(open->clearance(Eigen::Vector3d(-0.96, -0.32, 0.32)), 0.0);
  EXPECT_FALSE(open->collides_exact(Eigen::Vector3d(-0.96, -0.32, 0.32), 0.0));
}

}  // namespace
}  // namespace herd::maps
