// Cropping: a route planned inside map.bounds equals the route planned on the whole map (both fit in memory), and
// `herd map convert --bounds` cuts out the same voxels.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "herd/maps/grid.h"
#include "herd/maps/octomap_file.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

#ifdef HERD_BINARY
int herd(const std::string& args, const std::filesystem::path& out) {
  const std::string cmd = std::string("'") + HERD_BINARY + "' " + args + " >'" + out.string() + "' 2>'" +
                          out.string() + ".err'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string scenario(const std::string& bounds) {
  return R"({"name": "crop", "dimension": 3, "map": {"file": "c.bt")" + bounds + R"(},
    "goal": {"position": [50.0, 36.0, 6.0]}, "herd": {"positions": [[4.0, 10.0, 6.0]]},
    "herders": {"count": 7, "tracking_gain": 20.0, "body_radius": 0.1},
    "controller": {"gain": 0.1, "offset": 0.8, "radius": 1.0},
    "planner": {"algorithm": "RRTConnect", "time_limit": 2.0, "margin": 0.1},
    "simulation": {"dt": 0.01, "seed": 22, "sample_interval": 0.1}})";
}

TEST(Crop, RouteInsideTheCropEqualsTheRouteOnTheWholeMap) {
  // A 60 x 40 x 12 m campus (3.6 x 10^6 voxels, fixed seed) whose buildings block the straight line: the route goes
  // round them to the north, far from the crop's edge at y = 3 m.
  const auto dir = test::temp_dir("crop_route");
  ASSERT_EQ(herd("map generate campus3d -o '" + (dir / "c.bt").string() +
                     "' --size 60,40,12 --resolution 0.2 --seed 3 --count 5",
                 dir / "gen.json"),
            0);
  test::write_file(dir / "whole.json", scenario(""));
  test::write_file(dir / "crop.json", scenario(R"(, "bounds": {"min": [0, 3, 0], "max": [60, 40, 12]})"));
  ASSERT_EQ(herd("plan '" + (dir / "whole.json").string() + "'", dir / "whole.out"), 0);
  ASSERT_EQ(herd("plan '" + (dir / "crop.json").string() + "'", dir / "crop.out"), 0);
  const auto whole = nlohmann::json::parse(test::read_file(dir / "whole.out"))["plan"];
  const auto crop = nlohmann::json::parse(test::read_file(dir / "crop.out"))["plan"];
  ASSERT_EQ(whole["status"], "exact");
  ASSERT_EQ(crop["status"], "exact");
  EXPECT_EQ(crop["waypoints"], whole["waypoints"]);
  EXPECT_GT(whole["length"].get<double>(), 55.0) << "the route goes round the buildings (straight line 51.4 m)";
  for (const auto& w : crop["waypoints"]) EXPECT_GE(w[1].get<double>(), 3.0);
}

TEST(Crop, ConvertBoundsCutsOutTheSameVoxelsAsLoadingThem) {
  const auto dir = test::temp_dir("crop_convert");
  const std::string bt = (dir / "c.bt").string(), cut = (dir / "cut.bt").string();
  ASSERT_EQ(herd("map generate campus3d -o '" + bt + "' --size 30,20,8 --resolution 0.2 --seed 2 --count 3",
                 dir / "gen.json"),
            0);
  ASSERT_EQ(herd("map convert '" + bt + "' '" + cut + "' --bounds 5,4,0,20,16,6", dir / "cut.json"), 0);
  MapRegion r;
  r.bounds = Bounds{Eigen::Vector3d(5, 4, 0), Eigen::Vector3d(20, 16, 6)};
  const Grid loaded = read_octomap(bt, r), written = read_octomap(cut);
  EXPECT_EQ(written.nx, 75);
  EXPECT_EQ(written.cells, loaded.cells);
  EXPECT_EQ(herd("map convert '" + bt + "' '" + cut + "' --bounds 50,50,50,60,60,60", dir / "far.json"), 2);
  const std::string err = test::read_file(dir / "far.json.err");
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_NE(err.find("do not overlap"), std::string::npos) << err;
  EXPECT_EQ(herd("map convert '" + bt + "' '" + cut + "' --bounds 1,2,3", dir / "bad.json"), 2);
}
#endif

}  // namespace
}  // namespace herd::maps
