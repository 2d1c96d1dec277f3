// File formats: PGM variants, map_server rules, OctoMap round trips, primitives JSON, extrude and slice.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "herd/maps/grid.h"
#include "herd/maps/map_file.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/pgm.h"
#include "herd/maps/primitives.h"
#include "herd/maps/ros_map.h"
#include "herd/maps/world.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

const std::string kCorpus = std::string(HERD_CORPUS_DIR) + "/";

TEST(Pgm, BinaryAsciiSixteenBitAndCommentsDecodeAlike) {
  const PgmImage a = decode_pgm(std::string("P5\n# c1\n3 # c2\n2\n255\n\x00\x80\xff\x01\x02\x03", 27), "a");
  const PgmImage b = decode_pgm("P2\n# comment\n3 2\n# another\n255\n0 128 255\n1 2 3\n", "b");
  const PgmImage c = decode_pgm(
      std::string("P5\n3 2\n65535\n\x00\x00\x80\x80\xff\xff\x01\x01\x02\x02\x03\x03", 25), "c");
  ASSERT_EQ(a.width, 3);
  ASSERT_EQ(a.height, 2);
  EXPECT_EQ(a.px, b.px);
  EXPECT_EQ(c.maxval, 65535);
  EXPECT_EQ(c.px[1], 0x8080);
  EXPECT_EQ(c.px[2], 0xffff);
  EXPECT_EQ(decode_pgm(encode_pgm(c), "c2").px, c.px);
  EXPECT_EQ(decode_pgm(encode_pgm(a), "a2").px, a.px);
}

TEST(RosMap, RowZeroIsTheTopAndOriginIsTheLowerLeftPixel) {
  // good.pgm is 4 x 2: top row all free (254), bottom row "254 0 0 254" at resolution 0.5, origin (1, 2).
  const auto world = World::load(kCorpus + "good.yaml");
  const Grid g = world->to_grid(0.0);
  EXPECT_EQ(g.at(1, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(2, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(1, 1), Cell::kFree);
  EXPECT_EQ(g.at(0, 0), Cell::kFree);
  EXPECT_LT(world->clearance(Eigen::Vector3d(1.0 + 0.75, 2.0 + 0.25, 0.0)), 0.0);
  EXPECT_GT(world->clearance(Eigen::Vector3d(1.0 + 0.75, 2.0 + 0.75, 0.0)), 0.0);
  EXPECT_DOUBLE_EQ(world->bounds().min.x(), 1.0);
  EXPECT_DOUBLE_EQ(world->bounds().max.y(), 3.0);
}

TEST(RosMap, ThresholdsNegateAndModes) {
  PgmImage img;
  img.width = 5;
  img.height = 1;
  img.maxval = 255;
  img.px = {0, 100, 205, 254, 255};
  RosMapMeta m;
  m.occupied_thresh = 0.65;
  m.free_thresh = 0.196;
  Grid g = grid_from_image(img, m);
  // occupancy = 1 - value / 255: 1.0 occ, 0.61 unknown, 0.196 unknown, 0.004 free, 0 free.
  EXPECT_EQ(g.at(0, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(1, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(2, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(3, 0), Cell::kFree);
  EXPECT_EQ(g.at(4, 0), Cell::kFree);
  m.negate = true;
  g = grid_from_image(img, m);
  EXPECT_EQ(g.at(0, 0), Cell::kFree);
  EXPECT_EQ(g.at(4, 0), Cell::kOccupied);
  m.mode = RosMapMode::kScale;
  EXPECT_EQ(grid_from_image(img, m).cells, g.cells);
  m.mode = RosMapMode::kRaw;
  m.negate = false;
  img.px = {0, 100, 50, 10, 255};
  g = grid_from_image(img, m);
  EXPECT_EQ(g.at(0, 0), Cell::kFree);
  EXPECT_EQ(g.at(1, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(2, 0), Cell::kUnknown);
  EXPECT_EQ(g.at(3, 0), Cell::kFree);
  EXPECT_EQ(g.at(4, 0), Cell::kUnknown);
}

TEST(RosMap, YamlAcceptsBooleansAndDefaults) {
  const RosMapMeta m = parse_ros_map_yaml(
      "image: x.pgm\nresolution: 0.1\norigin: [-1, -2, 0.0]\nnegate: true\noccupied_thresh: 0.7\nfree_thresh: 0.2\n",
      "x.yaml");
  EXPECT_TRUE(m.negate);
  EXPECT_EQ(m.mode, RosMapMode::kTrinary);
  EXPECT_DOUBLE_EQ(m.origin.y(), -2.0);
}

TEST(RosMap, WriteAndReadBack) {
  const Grid g = test::ascii_grid({"#..?", "..##", "?..."}, 0.2, Eigen::Vector3d(-3.0, 4.0, 0.0));
  const auto dir = test::temp_dir("roundtrip");
  test::write_file(dir / "m.pgm", encode_pgm(image_from_grid(g)));
  test::write_file(dir / "m.yaml", encode_ros_map_yaml(g, "m.pgm"));
  const Grid h = read_grid((dir / "m.yaml").string());
  EXPECT_EQ(h.cells, g.cells);
  EXPECT_NEAR(h.origin.x(), -3.0, 1e-12);
  EXPECT_NEAR(h.resolution, 0.2, 1e-12);
}

TEST(Octomap, GridRoundTripThroughBt) {
  Grid g = Grid::filled(3, 7, 5, 3, 0.1, Eigen::Vector3d(-0.3, 0.2, 0.0), Cell::kUnknown);
  for (std::size_t i = 0; i < g.size(); ++i) g.cells[i] = i % 3 == 0 ? Cell::kOccupied : i % 3 == 1 ? Cell::kFree : g.cells[i];
  g.cells[0] = g.cells[g.size() - 1] = Cell::kFree;  // the leaves' bounding box is then the whole grid
  const Grid h = decode_octomap(encode_octomap_bt(g), "mem.bt");
  ASSERT_EQ(h.nx, g.nx);
  ASSERT_EQ(h.ny, g.ny);
  ASSERT_EQ(h.nz, g.nz);
  EXPECT_EQ(h.cells, g.cells);
  EXPECT_NEAR((h.origin - g.origin).norm(), 0.0, 1e-6);
}

TEST(Grid, ExtrudeAndSlice) {
  const Grid g = test::ascii_grid({"#.", ".?"}, 0.5, Eigen::Vector3d(1.0, 1.0, 0.0));
  const Grid e = extrude(g, 1.2);
  EXPECT_EQ(e.dimension, 3);
  EXPECT_EQ(e.nz, 3);
  EXPECT_EQ(e.at(0, 1, 2), Cell::kOccupied);
  const Grid s = slice(e, 0.7);
  EXPECT_EQ(s.dimension, 2);
  EXPECT_EQ(s.cells, g.cells);
  EXPECT_THROW(slice(e, 5.0), MapError);
  EXPECT_THROW(extrude(g, -1.0), MapError);
}

TEST(Primitives, JsonRoundTripAndRaster) {
  const nlohmann::json j = nlohmann::json::parse(R"({"dimension": 3, "resolution": 0.5,
    "bounds": {"min": [0, 0, 0], "max": [4, 4, 4]},
    "boxes": [{"min": [0, 0, 0], "max": [1, 1, 1]}],
    "spheres": [{"center": [3, 3, 3], "radius": 0.6}],
    "cylinders": [{"center": [3.25, 1.25, 2], "radius": 0.3, "height": 4}]})");
  const Scene s = parse_scene(j, "s.json");
  const Scene t = parse_scene(scene_to_json(s), "t.json");
  EXPECT_EQ(scene_to_json(t), scene_to_json(s));
  const Grid g = rasterize(s);
  EXPECT_EQ(g.nx, 8);
  EXPECT_EQ(g.at(0, 0, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(6, 6, 6), Cell::kOccupied);
  EXPECT_EQ(g.at(6, 2, 0), Cell::kOccupied);
  EXPECT_EQ(g.at(4, 4, 4), Cell::kFree);
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(2, 2, 2)), std::sqrt(3.0) - 0.6, 1e-12);
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(3, 3, 3)), -0.6, 1e-12);
  EXPECT_NEAR(signed_distance(s, Eigen::Vector3d(2, 2, 3.9)), 0.1, 1e-12);
}

TEST(Primitives, TwoDimensionalKeysOnly) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"dimension": 2, "bounds": {"min": [0, 0], "max": [4, 4]}, "boxes": []})");
  EXPECT_THROW(parse_scene(j, "s.json"), MapError);
  const nlohmann::json k = nlohmann::json::parse(
      R"({"dimension": 2, "bounds": {"min": [0, 0], "max": [4, 4]}, "circles": [{"center": [1, 1, 1], "radius": 1}]})");
  EXPECT_THROW(parse_scene(k, "s.json"), MapError);
}

}  // namespace
}  // namespace herd::maps
