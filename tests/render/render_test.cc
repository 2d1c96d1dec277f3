// `herd render`: well-formed, rasterisable SVG; things drawn where they are (pixel checks through the exposed
// world-to-pixel transform); bounded size on a large map; bad input named by key (exit 2).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "herd/core/error.h"
#include "herd/mission/result.h"
#include "herd/mission/run.h"
#include "herd/mission/scenario.h"
#include "herd/render/render.h"
#include "tests/render/png_image.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using herd::render::PanelTransform;
using herd::render::RenderColor;
using herd::render::RenderedSvg;
using herd::render::RenderOptions;
namespace col = herd::render::render_colors;

//! The library's picture of a result JSON, read as herd render reads it.
RenderedSvg render_json(const json& result, const std::string& source, const RenderOptions& options = {}) {
  return herd::render::render_result_svg(herd::mission::result_from_json(result, source), source, options);
}

//! Each test works in its own temporary folder, removed when the test passes (kept for inspection when it fails).
class RenderSvg : public ::testing::Test {
 protected:
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_, ec);
  }
  std::string test_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d = fs::temp_directory_path() /
                       ("herd_render_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::create_directories(d);
    dir_ = d.string();
    return dir_;
  }

 private:
  std::string dir_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& content) { std::ofstream(path, std::ios::binary) << content; }
std::string write_svg(const std::string& path, const std::string& svg) {
  write(path, svg);
  return path;
}

struct Proc {
  int code{-1};
  std::string err;
};

//! Runs a shell command; the code is the exit status, or 128 + signal.
Proc sh(const std::string& cmd, const std::string& dir) {
  const std::string err = dir + "/stderr.txt";
  const int status = std::system((cmd + " 2>'" + err + "' </dev/null").c_str());
  Proc r;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.code = 128 + WTERMSIG(status);
  r.err = slurp(err);
  return r;
}

Proc herd(const std::string& args, const std::string& dir) { return sh(std::string("'") + HERD_EXE + "' " + args + " >/dev/null", dir); }

using herd::test::Image;
using herd::test::read_png;

::testing::AssertionResult is_color(const Image& im, std::array<double, 2> px, const RenderColor& c, int tol = 6) {
  const auto v = im.at(px[0], px[1]);
  if (std::abs(v[0] - c.r) <= tol && std::abs(v[1] - c.g) <= tol && std::abs(v[2] - c.b) <= tol)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "pixel (" << px[0] << ", " << px[1] << ") is rgb(" << v[0] << ", " << v[1]
                                       << ", " << v[2] << "), expected " << c.hex;
}

//! xmllint must accept the file and rsvg-convert must turn it into a PNG of the SVG's size.
void check_svg_file(const std::string& svg, const std::string& png, const std::string& dir) {
  const Proc x = sh(std::string("'") + HERD_XMLLINT + "' --noout '" + svg + "'", dir);
  EXPECT_EQ(x.code, 0) << x.err;
  const Proc r = sh(std::string("'") + HERD_RSVG_CONVERT + "' -o '" + png + "' '" + svg + "'", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// A 10 m x 5 m map (0.25 m cells): a 2.5 m square obstacle with its centre at (7.5, 2.5), an unknown patch over
// x in [0, 1), y in [4, 5), free elsewhere. Written as ASCII rows, top row first (PGM order).
std::string write_test_map(const std::string& dir) {
  const int w = 40, h = 20;
  std::string pgm = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int row = 0; row < h; ++row) {
    const int j = h - 1 - row;  // cell row, 0 at the bottom
    for (int i = 0; i < w; ++i) {
      unsigned char v = 254;                              // free
      if (i >= 25 && i < 35 && j >= 5 && j < 15) v = 0;   // occupied: x in [6.25, 8.75), y in [1.25, 3.75)
      if (i < 4 && j >= 16) v = 128;                      // unknown: x in [0, 1), y in [4, 5)
      pgm.push_back(static_cast<char>(v));
    }
  }
  write(dir + "/box.pgm", pgm);
  write(dir + "/box.yaml",
        "image: box.pgm\nresolution: 0.25\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.25\nmode: trinary\n");
  return dir + "/box.yaml";
}

//! A hand-written 2-D result: route (1,1) (3,1.5) (5,4) (9,4.5), a short trajectory near the start. Its scenario
//! is a valid one (parse_scenario reads it back): two herders in 2-D, with their positions.
json test_result(const std::string& scenario_file, const std::string& map_file) {
  json r;
  r["schema"] = "herd.result/1";
  r["scenario_file"] = scenario_file;
  r["scenario"] = {{"name", "render-fixture"},
                   {"dimension", 2},
                   {"goal", {{"position", {9.0, 4.5}}, {"tolerance", 0.1}}},
                   {"herd", {{"positions", {{1.0, 1.0}}}, {"body_radius", 0.0}}},
                   {"herders", {{"count", 2}, {"positions", {{0.5, 0.5}, {1.5, 0.5}}}, {"body_radius", 0.1}}},
                   {"controller", {{"radius", 0.5}, {"offset", 0.3}}},
                   {"map", {{"file", map_file}, {"unknown", "obstacle"}}}};
  r["plan"] = {{"status", "exact"},       {"footprint_radius", 0.5}, {"length", 10.3}, {"min_clearance", 0.6},
               {"waypoints", {{1.0, 1.0}, {3.0, 1.5}, {5.0, 4.0}, {9.0, 4.5}}}};
  json t = json::array(), herd = json::array(), herders = json::array(), op = json::array(), od = json::array();
  for (int k = 0; k <= 20; ++k) {
    const double s = 0.05 * k;
    t.push_back(0.1 * k);
    herd.push_back({{1.0 + s, 1.0 + 0.2 * s}});
    herders.push_back({{0.6 + s, 0.6 + 0.2 * s}, {1.4 + s, 0.6 + 0.2 * s}});
    op.push_back({1.3 + s, 1.1 + 0.2 * s});
    od.push_back(8.0 - s);
  }
  r["simulation"] = {{"status", "timeout"},
                     {"time_to_goal", nullptr},
                     {"final_goal_distance", 7.5},
                     {"collisions", {{"herd", 0}, {"herders", 0}}},
                     {"min_clearance", {{"herd", 0.8}, {"herders", 0.4}}},
                     {"trajectory",
                      {{"sample_interval", 0.1},
                       {"t", t},
                       {"herd", herd},
                       {"herders", herders},
                       {"offset_point", op},
                       {"offset_distance", od}}}};
  r["warnings"] = json::array();
  return r;
}

const PanelTransform& panel(const RenderedSvg& pic, const std::string& name) {
  for (const auto& p : pic.panels)
    if (p.name == name) return p;
  throw std::runtime_error("no panel " + name);
}

TEST_F(RenderSvg, MapRouteAndObstacleAreDrawnWhereTheyAre) {
  const std::string dir = test_dir();
  write_test_map(dir);
  write(dir + "/scenario.json", "{}");
  // map.file relative to the scenario's folder, as the result records it.
  const json result = test_result(dir + "/scenario.json", "box.yaml");
  write(dir + "/r.json", result.dump());
  const Proc run = herd("render '" + dir + "/r.json' -o '" + dir + "/r.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  check_svg_file(dir + "/r.svg", dir + "/r.png", dir);
  const Image im = read_png(dir + "/r.png");
  ASSERT_GT(im.width, 0);

  // The same picture through the library gives the transform of its map panel.
  const auto pic = render_json(result, dir + "/r.json");
  EXPECT_EQ(pic.svg, slurp(dir + "/r.svg"));
  EXPECT_EQ(im.width, static_cast<int>(std::lround(pic.width)));
  EXPECT_EQ(im.height, static_cast<int>(std::lround(pic.height)));
  const PanelTransform& T = panel(pic, "map");
  EXPECT_TRUE(is_color(im, T.to_pixel(5.0, 4.0), col::kRoute));      // a waypoint
  EXPECT_TRUE(is_color(im, T.to_pixel(3.0, 1.5), col::kRoute));      // another
  EXPECT_TRUE(is_color(im, T.to_pixel(7.5, 2.5), col::kOccupied));   // inside the obstacle
  EXPECT_TRUE(is_color(im, T.to_pixel(6.5, 1.5), col::kOccupied));   // near its corner
  EXPECT_TRUE(is_color(im, T.to_pixel(0.5, 4.6), col::kUnknown));    // unknown patch
  EXPECT_TRUE(is_color(im, T.to_pixel(9.5, 0.5), col::kBackground)); // free, nothing drawn
  EXPECT_TRUE(is_color(im, T.to_pixel(9.0, 4.5), col::kGoal, 60));   // goal ball over the route's end
  EXPECT_TRUE(is_color(im, T.to_pixel(1.0, 1.0), col::kRoute));      // the first waypoint, on the herd start
}

TEST_F(RenderSvg, MapOptionOverridesAndMissingMapOnlyWarns) {
  const std::string dir = test_dir();
  const std::string map = write_test_map(dir);
  json result = test_result("/nonexistent/scenario.json", "no/such/map.yaml");
  write(dir + "/r.json", result.dump());
  // Missing map: a picture without obstacles and a warning naming the map.
  Proc run = herd("render '" + dir + "/r.json' -o '" + dir + "/plain.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("no/such/map.yaml"), std::string::npos) << run.err;
  check_svg_file(dir + "/plain.svg", dir + "/plain.png", dir);
  {
    RenderOptions o;
    const auto pic = render_json(result, dir + "/r.json", o);
    const Image im = read_png(dir + "/plain.png");
    EXPECT_TRUE(is_color(im, panel(pic, "map").to_pixel(7.5, 2.5), col::kBackground));
  }
  // --map draws the given file.
  run = herd("render '" + dir + "/r.json' --map '" + map + "' -o '" + dir + "/m.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  check_svg_file(dir + "/m.svg", dir + "/m.png", dir);
  RenderOptions o;
  o.map_path = map;
  const auto pic = render_json(result, dir + "/r.json", o);
  const Image im = read_png(dir + "/m.png");
  EXPECT_TRUE(is_color(im, panel(pic, "map").to_pixel(7.5, 2.5), col::kOccupied));
  // An unloadable --map is bad input.
  run = herd("render '" + dir + "/r.json' --map '" + dir + "/absent.yaml' -o '" + dir + "/x.svg'", dir);
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_NE(run.err.find("absent.yaml"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir + "/x.svg"));
}

TEST_F(RenderSvg, ThreeDimensionalResultHasTopAndSideViews) {
  const std::string dir = test_dir();
  json r;
  r["schema"] = "herd.result/1";
  // 3-D needs at least four herders.
  r["scenario"] = {{"dimension", 3},
                   {"goal", {{"position", {8.0, 0.0, 2.0}}, {"tolerance", 0.1}}},
                   {"herd", {{"positions", {{0.0, 0.0, 0.0}}}}},
                   {"herders", {{"count", 4}, {"positions", {{-1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, {0.0, -1.0, 0.0},
                                                             {0.0, 1.0, 0.0}}}}},
                   {"controller", {{"radius", 1.0}, {"offset", 1.0}}}};
  r["plan"] = {{"status", "skipped"}, {"waypoints", {{4.0, 3.0, -2.0}, {8.0, 0.0, 2.0}}}};
  json t = json::array(), herd_tr = json::array(), herders = json::array();
  for (int k = 0; k < 5000; ++k) {  // long: drawn downsampled
    const double s = k / 5000.0, x = -1.0 * s, y = -2.0 * s, z = 1.0 * s;
    t.push_back(0.1 * k);
    herd_tr.push_back({{x, y, z}});
    herders.push_back({{x - 1.0, y, z}, {x + 1.0, y, z}, {x, y - 1.0, z}, {x, y + 1.0, z}});
  }
  r["simulation"] = {{"status", "reached_goal"},
                     {"trajectory", {{"t", t}, {"herd", herd_tr}, {"herders", herders}}}};
  write(dir + "/r3.json", r.dump());
  const Proc run = herd("render '" + dir + "/r3.json' -o '" + dir + "/r3.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  check_svg_file(dir + "/r3.svg", dir + "/r3.png", dir);
  const auto pic = render_json(r, dir + "/r3.json");
  ASSERT_EQ(pic.panels.size(), 2u);
  const Image im = read_png(dir + "/r3.png");
  const PanelTransform& top = panel(pic, "top");
  const PanelTransform& side = panel(pic, "side");
  EXPECT_EQ(top.axis_v, 1);
  EXPECT_EQ(side.axis_v, 2);
  EXPECT_TRUE(is_color(im, top.project({4.0, 3.0, -2.0}), col::kRoute));
  EXPECT_TRUE(is_color(im, side.project({4.0, 3.0, -2.0}), col::kRoute));
  // 5000 samples of 5 bodies are drawn with a bounded number of points.
  EXPECT_LT(pic.svg.size(), 400000u);
}

TEST_F(RenderSvg, ThreeDimensionalObstaclesAreProjectedFromTheSlabTheRunUses) {
  const std::string dir = test_dir();
  // A 20 x 10 x 6 m room: floor, ceiling, and a block in the middle; the run flies at z = 3 around the block.
  write(dir + "/room3d.json", R"({"dimension": 3, "resolution": 0.25,
    "bounds": {"min": [0, 0, 0], "max": [20, 10, 6]},
    "boxes": [{"min": [0, 0, 0], "max": [20, 10, 0.5]}, {"min": [0, 0, 5.5], "max": [20, 10, 6]},
              {"min": [8, 3, 1], "max": [12, 7, 5]}]})");
  json r;
  r["schema"] = "herd.result/1";
  r["scenario"] = {{"dimension", 3},
                   {"goal", {{"position", {18.0, 5.0, 3.0}}, {"tolerance", 0.1}}},
                   {"herd", {{"positions", {{2.0, 5.0, 3.0}}}}},
                   {"herders", {{"count", 4}, {"positions", {{1.6, 5.0, 3.0}, {2.4, 5.0, 3.0}, {2.0, 4.6, 3.0},
                                                             {2.0, 5.4, 3.0}}}}},
                   {"controller", {{"radius", 0.4}, {"offset", 0.3}}},
                   {"map", {{"file", "room3d.json"}}}};
  r["scenario_file"] = dir + "/scenario.json";
  r["plan"] = {{"status", "exact"},
               {"footprint_radius", 0.5},
               {"waypoints", {{2.0, 5.0, 3.0}, {6.0, 8.5, 3.0}, {14.0, 8.5, 3.0}, {18.0, 5.0, 3.0}}}};
  write(dir + "/r.json", r.dump());
  for (const bool full : {false, true}) {
    const std::string svg = dir + (full ? "/full.svg" : "/slab.svg"), png = dir + (full ? "/full.png" : "/slab.png");
    const Proc run = herd("render '" + dir + "/r.json'" + (full ? " --full-projection" : "") + " -o '" + svg + "'", dir);
    ASSERT_EQ(run.code, 0) << run.err;
    check_svg_file(svg, png, dir);
    RenderOptions o;
    o.full_projection = full;
    const auto pic = render_json(r, dir + "/r.json", o);
    const Image im = read_png(png);
    const PanelTransform& top = panel(pic, "top");
    const PanelTransform& side = panel(pic, "side");
    EXPECT_TRUE(is_color(im, top.project({10.0, 5.0, 3.0}), col::kOccupied)) << full;   // the block from above
    EXPECT_TRUE(is_color(im, side.project({10.0, 5.0, 1.8}), col::kOccupied)) << full;  // and from the side
    EXPECT_TRUE(is_color(im, side.project({4.0, 5.0, 0.25}), col::kOccupied)) << full;  // the floor, from the side
    EXPECT_TRUE(is_color(im, side.project({4.0, 5.0, 2.0}), col::kBackground)) << full; // free between
    EXPECT_TRUE(is_color(im, top.project({14.0, 8.5, 3.0}), col::kRoute)) << full;      // a waypoint
    EXPECT_TRUE(is_color(im, side.project({14.0, 8.5, 3.0}), col::kRoute)) << full;
    // From above, the floor hides everything when every voxel is projected, and nothing when only the slab is.
    EXPECT_TRUE(is_color(im, top.project({4.0, 2.0, 3.0}), full ? col::kOccupied : col::kBackground)) << full;
  }
}

TEST_F(RenderSvg, WarehouseMapStaysSmall) {
  const std::string dir = test_dir();
  const std::string map = std::string(HERD_DATA_DIR) + "/maps/warehouse.yaml";
  ASSERT_TRUE(fs::exists(map)) << map;
  json result = test_result(dir + "/scenario.json", map);  // absolute map path
  result["scenario"]["goal"]["position"] = {3.0, 2.5};
  result["scenario"]["herd"]["positions"] = {{-5.5, -18.0}};
  result["scenario"]["herders"] = {
      {"count", 4}, {"positions", {{-6.1, -18.0}, {-4.9, -18.0}, {-5.5, -18.6}, {-5.5, -17.4}}}, {"body_radius", 0.1}};
  result["plan"]["waypoints"] = {{-5.5, -18.0}, {-5.0, -5.0}, {-4.0, 0.0}, {3.0, 2.5}};
  // A long trajectory along the aisle: 20000 samples of 1 sheep and 4 herders.
  json t = json::array(), herd_tr = json::array(), herders = json::array();
  for (int k = 0; k < 20000; ++k) {
    const double s = k / 20000.0, x = -5.5 + 0.5 * s, y = -18.0 + 8.0 * s;
    t.push_back(0.1 * k);
    herd_tr.push_back({{x, y}});
    herders.push_back({{x - 0.6, y}, {x + 0.6, y}, {x, y - 0.6}, {x, y + 0.6}});
  }
  result["simulation"]["trajectory"] = {{"t", t}, {"herd", herd_tr}, {"herders", herders}};
  write(dir + "/wh.json", result.dump());
  const Proc run = herd("render '" + dir + "/wh.json' -o '" + dir + "/wh.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  const auto size = fs::file_size(dir + "/wh.svg");
  EXPECT_LT(size, 3u * 1024u * 1024u);
  RecordProperty("warehouse_svg_bytes", std::to_string(size));
  check_svg_file(dir + "/wh.svg", dir + "/wh.png", dir);
  const auto pic = render_json(result, dir + "/wh.json");
  const Image im = read_png(dir + "/wh.png");
  EXPECT_TRUE(is_color(im, panel(pic, "map").to_pixel(-5.0, -5.0), col::kRoute));
  // The picture is bounded by the map, not by the 0.03 m cells: fewer elements than cells by far.
  EXPECT_EQ(pic.svg.find("<image"), std::string::npos);
}

TEST_F(RenderSvg, BadResultsGiveExitTwoNamingTheKey) {
  const std::string dir = test_dir();
  const json good = test_result(dir + "/scenario.json", "box.yaml");
  struct Case {
    std::string name;
    json doc;
    std::string key;
  };
  std::vector<Case> cases;
  {
    json j = good;
    j["simulation"]["trajectory"]["herd"][3] = 5;
    cases.push_back({"herd3", j, "'simulation.trajectory.herd[3]': expected an array of positions"});
  }
  {
    json j = good;
    j.erase("schema");
    cases.push_back({"schema", j, "'schema'"});
  }
  {
    json j = good;
    j["scenario"].erase("dimension");
    cases.push_back({"dimension", j, "'scenario.dimension'"});
  }
  {
    json j = good;
    j["scenario"]["goal"]["position"] = {1.0};
    cases.push_back({"goal", j, "'scenario.goal.position'"});
  }
  {
    json j = good;
    j["plan"]["waypoints"][1] = {1.0, "a"};
    cases.push_back({"waypoint", j, "'plan.waypoints[1]'"});
  }
  {
    json j = good;
    j["simulation"]["trajectory"]["offset_distance"].erase(0);
    cases.push_back({"od", j, "'simulation.trajectory.offset_distance'"});
  }
  {
    json j = good;
    j["simulation"]["trajectory"]["t"][2] = "x";
    cases.push_back({"t", j, "'simulation.trajectory.t[2]'"});
  }
  {
    json j = good;
    j["simulation"]["trajectory"]["herders"][4] = {{1.0, 2.0}};
    cases.push_back({"herders", j, "'simulation.trajectory.herders[4]'"});
  }
  {
    json j = good;
    j["plan"]["footprint_radius"] = "wide";
    cases.push_back({"footprint", j, "'plan.footprint_radius'"});
  }
  {
    json j = good;
    j["simulation"]["status"] = "flying";
    cases.push_back({"status", j, "'simulation.status'"});
  }
  {
    json j = good;
    j["scenario"]["herders"]["count"] = 1;  // the scenario's own rules hold inside a result
    cases.push_back({"herders_count", j, "'scenario.herders."});
  }
  {
    json j = good;
    j["simulation"]["replans"] = {{{"t", 1.0}, {"status", "exact"}}};
    cases.push_back({"replan", j, "'simulation.replans[0].position': is required"});
  }
  for (const auto& c : cases) {
    const std::string in = dir + "/" + c.name + ".json", out = dir + "/" + c.name + ".svg";
    write(in, c.doc.dump());
    const Proc run = herd("render '" + in + "' -o '" + out + "'", dir);
    EXPECT_EQ(run.code, 2) << c.name << ": " << run.err;
    EXPECT_NE(run.err.find(in + ": key " + c.key), std::string::npos) << c.name << ": " << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // Not JSON at all, and a missing file.
  write(dir + "/junk.json", "{\"schema\": ");
  Proc run = herd("render '" + dir + "/junk.json' -o '" + dir + "/junk.svg'", dir);
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_NE(run.err.find("junk.json"), std::string::npos);
  run = herd("render '" + dir + "/none.json' -o '" + dir + "/none.svg'", dir);
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_NE(run.err.find("none.json"), std::string::npos);
}

TEST_F(RenderSvg, BatchSuccessRateAndCurves) {
  const std::string dir = test_dir();
  std::string lines = "{\"schema\": \"herd.batch/1\", \"fingerprint\": \"fnv1a64:0\", \"scenario_file\": \"s.json\", "
                      "\"scenario\": {}, \"sweep_keys\": [\"herd.noise.motion\"]}\n";
  for (int level = 0; level < 3; ++level)
    for (int trial = 0; trial < 10; ++trial) {
      json l = {{"trial", trial},
                {"seed", 100 + trial},
                {"parameters", {{"herd.noise.motion", 0.5 * level}}},
                {"status", trial < 10 - 3 * level ? "reached_goal" : "timeout"},
                {"time_to_goal", 40.0 + trial}};
      if (trial < 3) {
        json t = json::array(), od = json::array();
        for (int k = 0; k < 100; ++k) {
          t.push_back(0.5 * k);
          od.push_back(5.0 * std::exp(-0.05 * k) + 0.2 * level);
        }
        l["trajectory"] = {{"t", t}, {"offset_distance", od}};
      }
      lines += l.dump() + "\n";
    }
  write(dir + "/b.jsonl", lines);
  Proc run = herd("render '" + dir + "/b.jsonl' -o '" + dir + "/b.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  check_svg_file(dir + "/b.svg", dir + "/b.png", dir);
  const std::string svg = slurp(dir + "/b.svg");
  EXPECT_NE(svg.find("10/10"), std::string::npos);
  EXPECT_NE(svg.find("4/10"), std::string::npos);
  // Detected by content under another name, with two swept keys.
  std::string two;
  for (int trial = 0; trial < 4; ++trial)
    two += json({{"trial", trial}, {"parameters", {{"herders.count", 3 + trial % 2}, {"controller.radius", 1.0}}},
                 {"status", trial % 3 ? "reached_goal" : "collision"}})
               .dump() +
           "\n";
  write(dir + "/two.json", two);
  run = herd("render '" + dir + "/two.json' -o '" + dir + "/two.svg'", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  check_svg_file(dir + "/two.svg", dir + "/two.png", dir);
  // A batch line without a status is bad input naming the line and the key.
  write(dir + "/bad.jsonl", "{\"trial\": 0, \"status\": \"reached_goal\"}\n{\"trial\": 1}\n");
  run = herd("render '" + dir + "/bad.jsonl' -o '" + dir + "/bad.svg'", dir);
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("bad.jsonl:2: key 'status': is required"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir + "/bad.svg"));
}

TEST_F(RenderSvg, RunsOfTheShippedScenariosRender) {
  const std::string dir = test_dir();
  for (const char* name : {"fig5", "fig7"}) {
    const std::string res = dir + "/" + name + ".json", svg = dir + "/" + name + ".svg";
    Proc run = herd(std::string("simulate '") + HERD_DATA_DIR + "/scenarios/" + name + ".json' -o '" + res + "'", dir);
    ASSERT_LE(run.code, 1) << run.err;
    run = herd("render '" + res + "' -o '" + svg + "'", dir);
    ASSERT_EQ(run.code, 0) << run.err;
    check_svg_file(svg, dir + "/" + name + ".png", dir);
  }
}

TEST_F(RenderSvg, PlannedRunOnAShippedMapDrawsItsMap) {
  const std::string dir = test_dir();
  const std::string res = dir + "/depot.json", svg = dir + "/depot.svg";
  // scenario_file is recorded as given (absolute here), so the map is found from any working folder.
  Proc run = herd(std::string("run '") + HERD_DATA_DIR + "/scenarios/depot-crossing.json' -o '" + res + "'", dir);
  if (run.code == 2 && run.err.find("run") != std::string::npos && !fs::exists(res))
    GTEST_SKIP() << "herd run is not built: " << run.err;
  ASSERT_LE(run.code, 1) << run.err;
  run = sh("cd / && '" + std::string(HERD_EXE) + "' render '" + res + "' -o '" + svg + "' >/dev/null", dir);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  check_svg_file(svg, dir + "/depot.png", dir);
  const std::string text = slurp(svg);
  EXPECT_NE(text.find("id=\"map-occupied-map\""), std::string::npos);
  const json r = json::parse(slurp(res));
  // The typed result reads back what herd run wrote, key for key.
  EXPECT_EQ(herd::mission::to_json(herd::mission::result_from_json(r, res)), r);
  const auto pic = render_json(r, res);
  const Image im = read_png(dir + "/depot.png");
  // The first waypoint is the herd's start: a route-coloured disc inside the hollow start square.
  ASSERT_TRUE(r["plan"].contains("waypoints") && !r["plan"]["waypoints"].empty()) << r["plan"].dump();
  const auto& w0 = r["plan"]["waypoints"][0];
  EXPECT_TRUE(is_color(im, panel(pic, "map").to_pixel(w0[0].get<double>(), w0[1].get<double>()), col::kRoute));
}

TEST_F(RenderSvg, MapNextToTheResultWithoutScenarioFile) {
  const std::string dir = test_dir();
  write_test_map(dir);
  json result = test_result("", "box.yaml");
  result.erase("scenario_file");  // map.file is then looked up in the result's folder
  write(dir + "/r.json", result.dump());
  const auto pic = herd::render::render_file_svg(dir + "/r.json");
  EXPECT_TRUE(pic.warnings.empty()) << pic.warnings.front();
  EXPECT_NE(pic.svg.find("id=\"map-occupied-map\""), std::string::npos);
}

TEST_F(RenderSvg, TypedResultOfARunGivesTheSamePictureAsItsJson) {
  const std::string dir = test_dir();
  const std::string scenario = std::string(HERD_DATA_DIR) + "/scenarios/fig5.json";
  herd::mission::RunOptions ro;
  ro.plan = false;  // as herd simulate
  const herd::mission::Result typed = herd::mission::run_mission(herd::mission::load_scenario(scenario), nullptr, ro);
  ASSERT_TRUE(typed.simulation.has_value());
  const RenderedSvg direct = herd::render::render_result_svg(typed, dir + "/fig5.json");
  // Through the JSON of the result (rounded to 1e-6) the picture is the same up to that rounding: same canvas,
  // same panels, same elements.
  const RenderedSvg via_json = render_json(herd::mission::to_json(typed), dir + "/fig5.json");
  EXPECT_NEAR(direct.width, via_json.width, 1e-3);
  EXPECT_NEAR(direct.height, via_json.height, 1e-3);
  ASSERT_EQ(direct.panels.size(), 1u);
  ASSERT_EQ(via_json.panels.size(), 1u);
  EXPECT_NEAR(direct.panels[0].scale, via_json.panels[0].scale, 1e-6 * direct.panels[0].scale);
  EXPECT_NEAR(direct.panels[0].u_min, via_json.panels[0].u_min, 1e-5);
  auto count = [](const std::string& svg, const std::string& what) {
    std::size_t n = 0;
    for (auto p = svg.find(what); p != std::string::npos; p = svg.find(what, p + 1)) ++n;
    return n;
  };
  for (const char* element : {"<path", "<circle", "<text", "<line", "<rect"})
    EXPECT_EQ(count(direct.svg, element), count(via_json.svg, element)) << element;
  check_svg_file(write_svg(dir + "/fig5.svg", direct.svg), dir + "/fig5.png", dir);
}

//! A typed result with every section and optional key set.
herd::mission::Result full_result() {
  namespace m = herd::mission;
  using herd::control::Vec3;
  m::Result r;
  r.scenario = m::parse_scenario(test_result("/data/scenario.json", "box.yaml")["scenario"], "/data/scenario.json");
  r.plan.status = m::PlanStatus::kExact;
  r.plan.message = "route found";
  r.plan.algorithm = "RRTConnect";
  r.plan.planning_time = 0.25;
  r.plan.footprint_radius = 0.5;
  r.plan.start_clearance = 1.25;
  r.plan.goal_clearance = 2.5;
  r.plan.length = 10.3;
  r.plan.min_clearance = 0.6;
  r.plan.waypoints = {Vec3(1, 1, 0), Vec3(3, 1.5, 0), Vec3(9, 4.5, 0)};
  r.plan.max_feasible_footprint = 0.75;
  r.plan.bottleneck = Vec3(5, 4, 0);
  m::SimulationReport s;
  herd::control::Outcome& o = s.outcome;
  o.status = herd::control::RunStatus::kTimeout;
  o.reason = "time out";
  o.time = 2.0;
  o.steps = 200;
  o.time_to_goal = 1.5;
  o.final_goal_distance = 7.5;
  o.final_offset_distance = 7.25;
  o.min_offset_distance = 7.0;
  o.max_spread = 0.125;
  o.min_herder_separation = 0.8;
  o.herder_distance = {1.5, 1.75};
  for (int k = 0; k < 3; ++k) {
    o.trajectory.t.push_back(0.1 * k);
    o.trajectory.herd.push_back({Vec3(1 + 0.1 * k, 1, 0)});
    o.trajectory.herders.push_back({Vec3(0.5, 0.5 + k, 0), Vec3(1.5, 0.5, 0)});
    o.trajectory.offset_point.push_back(Vec3(1.3, 1.1, 0));
    o.trajectory.offset_distance.push_back(8.0 - k);
    o.trajectory.spread.push_back(0.0);
    o.trajectory.target.push_back(static_cast<std::size_t>(k));
    s.series.herd_clearance.push_back(0.5 + k);
    s.series.herder_clearance.push_back(0.25 + k);
    s.series.route_deviation.push_back(0.125 * k);
  }
  s.monitored = true;
  s.collisions = {1, 2, 0.375, -0.125};
  s.route_deviation = {0.5, 0.25, 0.75};
  m::ReplanEvent exact;
  exact.t = 1.0;
  exact.position = Vec3(2, 1, 0);
  exact.deviation = 0.8;
  exact.status = "exact";
  exact.footprint_radius = 0.45;
  exact.length = 8.5;
  m::ReplanEvent failed = exact;
  failed.status = "failed";
  failed.footprint_radius.reset();
  failed.length.reset();
  failed.reason = "too close";
  s.replans = {exact, failed};
  m::ApproachEvent a;
  a.herder = 1;
  a.t = 0.5;
  a.status = "exact";
  a.length = 2.0;
  s.approach = {a};
  s.route = {Vec3(2, 1, 0), Vec3(9, 4.5, 0)};
  r.simulation = s;
  r.failure = {m::Stage::kSimulation, "timeout", "the herd did not reach the goal"};
  r.timing = m::Timing{0.5, 0.25, 1.0};
  return r;
}

TEST(RenderResultRead, ReadsBackEveryKeyToJsonWrites) {
  namespace m = herd::mission;
  const m::Result r = full_result();
  const json j = m::to_json(r);
  const m::Result back = m::result_from_json(j, "mem.json");
  EXPECT_EQ(m::to_json(back), j);
  ASSERT_TRUE(back.simulation.has_value());
  const m::SimulationReport& s = *back.simulation;
  EXPECT_TRUE(s.monitored);
  EXPECT_TRUE(s.started);
  EXPECT_EQ(s.replans.size(), 2u);
  EXPECT_EQ(s.replans[1].reason, "too close");
  EXPECT_FALSE(s.replans[1].footprint_radius.has_value());
  EXPECT_EQ(s.approach.at(0).herder, 1);
  EXPECT_EQ(s.series.route_deviation, r.simulation->series.route_deviation);
  EXPECT_EQ(s.outcome.trajectory.target, r.simulation->outcome.trajectory.target);
  EXPECT_EQ(back.failure.stage, m::Stage::kSimulation);
  ASSERT_TRUE(back.timing.has_value());
  EXPECT_EQ(back.timing->simulate, 1.0);
  EXPECT_EQ(back.plan.bottleneck, r.plan.bottleneck);
  EXPECT_EQ(back.scenario.file, "/data/scenario.json");  // from scenario_file
}

TEST(RenderResultRead, MissingOptionalKeysAreDefaults) {
  namespace m = herd::mission;
  json j = m::to_json(full_result());
  j.erase("failure");
  j.erase("timing");
  j.erase("plan");
  for (const char* k : {"route_deviation", "replans", "approach", "route", "collisions", "min_clearance", "steps"})
    j["simulation"].erase(k);
  for (const char* k : {"herders", "offset_point", "spread", "target", "herd_clearance", "route_deviation"})
    j["simulation"]["trajectory"].erase(k);
  const m::Result back = m::result_from_json(j, "mem.json");
  EXPECT_EQ(back.plan.status, m::PlanStatus::kSkipped);
  EXPECT_TRUE(back.plan.waypoints.empty());
  ASSERT_TRUE(back.simulation.has_value());
  EXPECT_FALSE(back.simulation->monitored);
  EXPECT_EQ(back.simulation->collisions.herd_collisions, 0);
  EXPECT_TRUE(back.simulation->outcome.trajectory.herders.empty());
  EXPECT_EQ(back.simulation->series.herder_clearance.size(), 3u);
  EXPECT_EQ(back.failure.stage, m::Stage::kNone);
  EXPECT_FALSE(back.timing.has_value());
  // What was read writes again without the absent per-sample arrays (no herders, no targets), reads back the same
  // and draws (a fuzzer found to_json indexing the missing herders).
  const json again = m::to_json(back);
  EXPECT_FALSE(again["simulation"]["trajectory"].contains("herders"));
  for (const char* k : {"target", "offset_point", "spread", "herd_clearance", "route_deviation"})
    EXPECT_FALSE(again["simulation"]["trajectory"].contains(k)) << k;
  EXPECT_EQ(again["simulation"]["trajectory"]["herd"], j["simulation"]["trajectory"]["herd"]);
  EXPECT_EQ(m::to_json(m::result_from_json(again, "mem.json")), again);
  herd::render::RenderOptions opt;
  opt.map_clearance = false;
  EXPECT_NE(herd::render::render_result_svg(back, opt).svg.find("<svg"), std::string::npos);
  // A start check that failed leaves only status and reason.
  json start = m::to_json(full_result());
  start["simulation"] = {{"status", "collision"}, {"reason", "sheep 0 starts inside an obstacle"}};
  EXPECT_FALSE(m::result_from_json(start, "mem.json").simulation->started);
}

TEST(RenderResultRead, ErrorsNameTheResultFileAndTheKey) {
  namespace m = herd::mission;
  json j = m::to_json(full_result());
  j["scenario"]["goal"]["tolerance"] = -1.0;
  try {
    m::result_from_json(j, "res.json");
    FAIL() << "accepted a negative goal tolerance";
  } catch (const herd::InputError& e) {
    EXPECT_EQ(e.file(), "res.json");
    EXPECT_EQ(e.key(), "scenario.goal.tolerance");
  }
  j = m::to_json(full_result());
  j["simulation"]["trajectory"]["route_deviation"] = {0.0};
  try {
    m::result_from_json(j, "res.json");
    FAIL() << "accepted a short series";
  } catch (const herd::InputError& e) {
    EXPECT_EQ(e.key(), "simulation.trajectory.route_deviation");
    EXPECT_NE(e.rule().find("one per sample"), std::string::npos) << e.rule();
  }
}

TEST(RenderCompare, BarsAreAsLongAsTheSuccessRatesAndBadTablesNameTheKey) {
  auto row = [](const char* strategy, double c, double a) {
    auto rate = [](double r) {
      return json{{"successes", static_cast<unsigned>(4 * r)}, {"rate", r}, {"wilson95", {std::max(0.0, r - 0.1), std::min(1.0, r + 0.1)}}};
    };
    return json{{"scenario", "s"}, {"strategy", strategy}, {"herd_model", "potential"}, {"trials", 4},
                {"status", {{"reached_goal", 4}}}, {"success_center", rate(c)}, {"success_all", rate(a)},
                {"time_to_goal_median", 12.5}};
  };
  const json table = {{"schema", "herd.compare/1"}, {"experiment", "t"},
                      {"rows", {row("point_offset", 0.75, 0.25), row("strombom", 0.5, 0.0)}}};
  const RenderedSvg pic = herd::render::render_compare_svg(table, "t.json");
  // The bar widths in pixels are rate x 400 (the chart's full width), one per row and rule, in order.
  std::vector<double> widths;
  for (std::size_t p = pic.svg.find("<rect"); p != std::string::npos; p = pic.svg.find("<rect", p + 1)) {
    const std::size_t w = pic.svg.find("width=\"", p) + 7;
    widths.push_back(std::stod(pic.svg.substr(w, pic.svg.find('"', w) - w)));
  }
  // Canvas, two legend swatches, then 4 bars.
  ASSERT_EQ(widths.size(), 7u) << pic.svg;
  EXPECT_DOUBLE_EQ(widths[3], 300.0);
  EXPECT_DOUBLE_EQ(widths[4], 100.0);
  EXPECT_DOUBLE_EQ(widths[5], 200.0);
  EXPECT_DOUBLE_EQ(widths[6], 0.0);
  EXPECT_NE(pic.svg.find("ttg 12.5 s"), std::string::npos);
  json bad = table;
  bad["rows"][1]["success_all"]["rate"] = 1.5;
  try {
    herd::render::render_compare_svg(bad, "t.json");
    ADD_FAILURE() << "expected an InputError";
  } catch (const herd::InputError& e) {
    EXPECT_EQ(e.key(), "rows[1].success_all");
  }
}

}  // namespace
