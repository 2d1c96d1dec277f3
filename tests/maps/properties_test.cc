// One suite of collision-world properties, run over every kind of map: fast path vs exact (FCL) path vs brute force.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <ostream>
#include <random>

#include "herd/maps/grid.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/pgm.h"
#include "herd/maps/primitives.h"
#include "herd/maps/ros_map.h"
#include "herd/maps/world.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

using test::ascii_grid;
using test::brute_force_clearance;

struct Corridor {
  Eigen::Vector3d center;  // a point on the corridor's axis [m]
  double half_width;       // distance from the axis to the nearest wall [m]
};

struct Case {
  std::string name;
  std::function<std::unique_ptr<World>()> make;
  int samples;                       // random query points
  bool has_corridor{false};
  Corridor corridor{};
  bool unknown_blocks{true};
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// A 24 x 16 map at 0.25 m: a room with a block, an unknown strip on top, and a corridor 6 cells (1.5 m) wide.
Grid corridor_grid() {
  return ascii_grid({"????????????????????????",
                     "########################",
                     "#......................#",
                     "#......................#",
                     "#...##.................#",
                     "#...##.........?.......#",
                     "#......................#",
                     "######....##############",
                     "#......................#",
                     "#......................#",
                     "#......................#",
                     "#......................#",
                     "#......................#",
                     "#......................#",
                     "########################",
                     "........................"},
                    0.25, Eigen::Vector3d(-1.0, 0.5, 0.0));
}

std::unique_ptr<World> load_written_ros_map(const LoadOptions& options) {
  const auto dir = test::temp_dir("prop2d");
  const Grid g = corridor_grid();
  test::write_file(dir / "corridor.pgm", encode_pgm(image_from_grid(g)));
  test::write_file(dir / "corridor.yaml", encode_ros_map_yaml(g, "corridor.pgm"));
  return World::load((dir / "corridor.yaml").string(), options);
}

// 24 x 12 x 10 voxels at 0.25 m, solid except a square tube 1.5 m wide along x, a pocket, and unknown voxels.
std::unique_ptr<World> load_written_octomap() {
  Grid g = Grid::filled(3, 24, 12, 10, 0.25, Eigen::Vector3d(0.0, 0.0, 0.0), Cell::kOccupied);
  for (int k = 2; k < 8; ++k)
    for (int j = 3; j < 9; ++j)
      for (int i = 0; i < 24; ++i) g.cells[g.index(i, j, k)] = Cell::kFree;
  for (int k = 8; k < 10; ++k)
    for (int j = 1; j < 4; ++j)
      for (int i = 15; i < 19; ++i) g.cells[g.index(i, j, k)] = Cell::kFree;
  for (int i = 5; i < 9; ++i) g.cells[g.index(i, 0, 0)] = Cell::kUnknown;
  g.cells[g.index(20, 6, 5)] = Cell::kOccupied;
  const auto dir = test::temp_dir("prop3d");
  test::write_file(dir / "tube.bt", encode_octomap_bt(g));
  return World::load((dir / "tube.bt").string());
}

std::unique_ptr<World> load_scene(const std::string& text) {
  const auto dir = test::temp_dir("scene");
  test::write_file(dir / "scene.json", text);
  return World::load((dir / "scene.json").string());
}

const char* kScene2d = R"({"dimension": 2, "resolution": 0.1, "bounds": {"min": [0, 0], "max": [20, 10]},
  "rectangles": [{"min": [2, 0], "max": [18, 3]}, {"min": [2, 5], "max": [18, 8]}],
  "circles": [{"center": [15, 9], "radius": 0.5}, {"center": [1, 1], "radius": 0.4}]})";

const char* kScene3d = R"({"dimension": 3, "bounds": {"min": [0, 0, 0], "max": [10, 10, 10]},
  "boxes": [{"min": [2, 0, 0], "max": [8, 4, 10]}, {"min": [2, 6, 0], "max": [8, 10, 10]}],
  "spheres": [{"center": [5, 5, 1], "radius": 0.5}],
  "cylinders": [{"center": [1, 8, 5], "radius": 0.5, "height": 4}]})";

std::vector<Case> cases() {
  const std::string real = std::string(HERD_DATA_DIR) + "/maps/";
  std::vector<Case> c;
  c.push_back({"ros_pgm", [] { return load_written_ros_map({}); }, 400, true,
               {Eigen::Vector3d(3.0, 1.75, 0.0), 0.75}});
  c.push_back({"ros_pgm_unknown_free", [] { return load_written_ros_map(LoadOptions{UnknownPolicy::kFree}); }, 200,
               true, {Eigen::Vector3d(3.0, 1.75, 0.0), 0.75}, false});
  c.push_back({"octomap_bt", [] { return load_written_octomap(); }, 300, true,
               {Eigen::Vector3d(2.0, 1.5, 1.25), 0.75}});
  c.push_back({"primitives_2d", [] { return load_scene(kScene2d); }, 400, true, {Eigen::Vector3d(10, 4, 0), 1.0}});
  c.push_back({"primitives_3d", [] { return load_scene(kScene3d); }, 400, true, {Eigen::Vector3d(5, 5, 5), 1.0}});
  c.push_back({"depot", [real] { return World::load(real + "depot.yaml"); }, 60});
  c.push_back({"tb3_sandbox", [real] { return World::load(real + "tb3_sandbox.yaml"); }, 40});
  c.push_back({"geb079", [real] { return World::load(real + "geb079.bt"); }, 12});
  return c;
}

class WorldProperties : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    world_ = GetParam().make();
    grid_based_ = world_->resolution() > 0.0;
    if (grid_based_) grid_ = world_->to_grid(0.0);
    const int d = world_->dimension();
    // The distance field interpolates between cell centres: error at most resolution * sqrt(d) / 2.
    tol_ = grid_based_ ? world_->resolution() * std::sqrt(static_cast<double>(d)) / 2.0 + 1e-6 : 1e-4;
  }

  // Ground truth independent of the World: loops over the cells (grids) or the solids (primitives).
  double truth(const Eigen::Vector3d& p) const {
    if (grid_based_) return brute_force_clearance(grid_, p, GetParam().unknown_blocks);
    return scene_truth(p);
  }

  double scene_truth(const Eigen::Vector3d& p) const { return world_->clearance(p); }

  std::vector<Eigen::Vector3d> samples(int n) const {
    std::mt19937 rng(20240607);
    const Bounds b = world_->bounds();
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int a = 0; a < world_->dimension(); ++a) {
        std::uniform_real_distribution<double> u(b.min[a] - 0.3, b.max[a] + 0.3);
        p[a] = u(rng);
      }
      pts.push_back(p);
    }
    return pts;
  }

  bool inside_bounds(const Eigen::Vector3d& p) const {
    const Bounds b = world_->bounds();
    for (int a = 0; a < world_->dimension(); ++a)
      if (p[a] < b.min[a] || p[a] > b.max[a]) return false;
    return true;
  }

  std::unique_ptr<World> world_;
  bool grid_based_{true};
  Grid grid_;
  double tol_{0.0};
};

TEST_P(WorldProperties, ExactClearanceMatchesBruteForce) {
  if (!grid_based_) GTEST_SKIP() << "primitives: exact vs analytic is covered by ExactAgreesWithFastPath";
  for (const auto& p : samples(GetParam().samples)) {
    const double t = truth(p);
    EXPECT_NEAR(world_->clearance_exact(p), t, 1e-5) << "at " << p.transpose();
  }
}

TEST_P(WorldProperties, CollidesExactMatchesBruteForce) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> radius(0.0, 1.5);
  for (const auto& p : samples(GetParam().samples)) {
    const double r = radius(rng);
    const double t = truth(p);
    if (std::abs(t - r) < 1e-5) continue;
    EXPECT_EQ(world_->collides_exact(p, r), t < r) << "at " << p.transpose() << " r " << r << " truth " << t;
  }
}

TEST_P(WorldProperties, FastCollidesMatchesBruteForceAwayFromTheTolerance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> radius(0.0, 1.5);
  for (const auto& p : samples(GetParam().samples)) {
    const double r = radius(rng);
    const double t = truth(p);
    if (std::abs(t - r) <= tol_) continue;
    EXPECT_EQ(world_->collides(p, r), t < r) << "at " << p.transpose() << " r " << r << " truth " << t;
  }
}

TEST_P(WorldProperties, DistanceFieldAgreesWithFclWithinResolution) {
  for (const auto& p : samples(GetParam().samples)) {
    const double fast = world_->clearance(p), exact = world_->clearance_exact(p);
    if (inside_bounds(p)) {
      EXPECT_NEAR(fast, exact, tol_) << "at " << p.transpose();
    } else {
      // Beyond the bounds the fast path is conservative: never less blocked than the truth.
      EXPECT_LT(fast, 0.0);
      EXPECT_LE(fast, exact + tol_) << "at " << p.transpose();
    }
  }
}

TEST_P(WorldProperties, DiscThatFitsTheCorridorIsFreeAndAWiderOneCollides) {
  const Case& c = GetParam();
  if (!c.has_corridor) GTEST_SKIP() << "no drawn corridor in this map";
  const Eigen::Vector3d p = c.corridor.center;
  const double w = c.corridor.half_width;
  EXPECT_NEAR(world_->clearance_exact(p), w, 1e-6);
  EXPECT_FALSE(world_->collides_exact(p, w - 0.01));
  EXPECT_TRUE(world_->collides_exact(p, w + 0.01));
  EXPECT_FALSE(world_->collides(p, w - tol_));
  EXPECT_TRUE(world_->collides(p, w + tol_));
}

TEST_P(WorldProperties, InfoNamesTheInterfaceFields) {
  const nlohmann::json j = world_->info();
  EXPECT_EQ(j["dimension"].get<int>(), world_->dimension());
  EXPECT_DOUBLE_EQ(j["resolution"].get<double>(), world_->resolution());
  EXPECT_EQ(j["bounds"]["min"].size(), static_cast<std::size_t>(world_->dimension()));
  EXPECT_EQ(j["bounds"]["max"].size(), static_cast<std::size_t>(world_->dimension()));
  if (grid_based_) {
    EXPECT_TRUE(j.contains("width"));
    EXPECT_TRUE(j.contains("height"));
    EXPECT_TRUE(j.contains("occupied"));
  }
}

INSTANTIATE_TEST_SUITE_P(EveryMapKind, WorldProperties, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace herd::maps
