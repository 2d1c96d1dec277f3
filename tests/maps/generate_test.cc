// Generators: deterministic, start and goal free, the promised gaps and doors; the shipped maps load.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "herd/maps/generate.h"
#include "herd/maps/grid_world.h"
#include "herd/maps/primitives.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

TEST(Generate, EveryKindKeepsStartAndGoalFreeAndIsDeterministic) {
  for (const std::string& kind : generator_kinds()) {
    GenerateParams p;
    p.kind = kind;
    p.seed = 3;
    if (kind.find("3d") != std::string::npos) p.size = Eigen::Vector3d(30, 30, 20);
    if (kind == "floors3d") p.keep_out = 2.0;
    const Generated a = generate(p), b = generate(p);
    EXPECT_EQ(scene_to_json(a.scene), scene_to_json(b.scene)) << kind;
    const auto world = make_scene_world(a.scene);
    const double need = kind == "maze" ? 0.5 * p.gap - 1e-9 : p.keep_out;
    EXPECT_FALSE(world->collides_exact(a.start, need)) << kind << " start " << a.start.transpose();
    EXPECT_FALSE(world->collides_exact(a.goal, need)) << kind << " goal " << a.goal.transpose();
    EXPECT_FALSE(a.scene.boxes.empty() && a.scene.spheres.empty() && a.scene.cylinders.empty()) << kind;
    p.seed = 4;
    if (kind == "pillars" || kind == "room" || kind == "maze" || kind == "columns3d") {
      EXPECT_NE(scene_to_json(generate(p).scene), scene_to_json(a.scene)) << kind;
    }
  }
}

TEST(Generate, RoomKeepsCorridorsWide) {
  GenerateParams p;
  p.kind = "room";
  p.gap = 6.0;
  const Generated g = generate(p);
  EXPECT_GE(g.scene.boxes.size(), 3u);
  for (std::size_t i = 0; i < g.scene.boxes.size(); ++i)
    for (std::size_t j = i + 1; j < g.scene.boxes.size(); ++j) {
      const Box& a = g.scene.boxes[i];
      const Box& b = g.scene.boxes[j];
      const double dx = std::max(a.min.x() - b.max.x(), b.min.x() - a.max.x());
      const double dy = std::max(a.min.y() - b.max.y(), b.min.y() - a.max.y());
      EXPECT_GE(std::max(dx, dy), 6.0);
    }
}

TEST(Generate, GateHasOneDoorOfTheGivenWidth) {
  GenerateParams p;
  p.kind = "gate";
  p.door = 4.0;
  const Generated g = generate(p);
  const auto world = make_scene_world(g.scene);
  const Eigen::Vector3d door(0.5 * p.size.x(), 0.5 * p.size.y(), 0.0);
  EXPECT_FALSE(world->collides_exact(door, 1.99));
  EXPECT_TRUE(world->collides_exact(door, 2.01));
  EXPECT_TRUE(world->collides_exact(door + Eigen::Vector3d(0, 5, 0), 0.1));
}

TEST(Generate, UnknownKindIsAnError) {
  GenerateParams p;
  p.kind = "volcano";
  EXPECT_THROW(generate(p), MapError);
}

TEST(ShippedMaps, EveryFileInDataMapsLoads) {
  const std::filesystem::path dir = std::filesystem::path(HERD_DATA_DIR) / "maps";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no data/maps";
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".yaml" && ext != ".bt" && ext != ".ot" && ext != ".json") continue;
    // campus3d.bt is above the dense limit on purpose (tests/maps/large_octomap_test.cc): a region of it loads.
    const bool campus = entry.path().filename() == "campus3d.bt";
    LoadOptions options;
    if (campus) options.region.interest = Bounds{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(40, 40, 20)};
    const auto world = World::load(entry.path().string(), options);
    EXPECT_GT(world->info()["dimension"].get<int>(), 1) << entry.path();
    EXPECT_LT(std::filesystem::file_size(entry.path()), campus ? 2000000u : 1000000u) << entry.path();
    ++loaded;
  }
  EXPECT_GT(loaded, 0);
}

// The start and goal docs/maps.md lists for each shipped map are free for a ring of radius 2 m.
TEST(ShippedMaps, DocumentedStartAndGoalAreFree) {
  struct Entry {
    const char* file;
    Eigen::Vector3d start, goal;
  };
  const Entry entries[] = {
      {"room.yaml", {4.0, 15.0, 0.0}, {36.0, 15.0, 0.0}},     {"gate.yaml", {4.0, 15.0, 0.0}, {36.0, 15.0, 0.0}},
      {"forest.yaml", {3.5, 15.0, 0.0}, {36.5, 15.0, 0.0}},   {"maze.yaml", {3.5, 16.5, 0.0}, {36.0, 16.5, 0.0}},
      {"block3d.bt", {5.0, 15.0, 10.0}, {25.0, 15.0, 10.0}},  {"columns3d.bt", {3.5, 15.0, 10.0}, {26.5, 15.0, 10.0}},
      {"floors3d.bt", {15.0, 15.0, 3.3}, {15.0, 15.0, 16.7}},     {"gate-wide.yaml", {4.0, 30.0, 0.0}, {86.0, 30.0, 0.0}},
  };
  for (const Entry& e : entries) {
    const auto world = World::load(std::string(HERD_DATA_DIR) + "/maps/" + e.file);
    for (const Eigen::Vector3d& p : {e.start, e.goal}) {
      EXPECT_GE(world->clearance(p), 2.0) << e.file << " at " << p.transpose();
      EXPECT_FALSE(world->collides_exact(p, 2.0)) << e.file << " at " << p.transpose();
    }
    EXPECT_TRUE(world->collides_exact(e.start, (e.goal - e.start).norm())) << e.file;
  }
}

}  // namespace
}  // namespace herd::maps
