// `herd map info|convert|generate`: inspect map files, convert between formats, write the synthetic maps.
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "apps/common.h"
#include "herd/maps/generate.h"
#include "herd/maps/grid.h"
#include "herd/maps/grid_world.h"
#include "herd/maps/map_file.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/octomap_stand_in.h"
#include "herd/maps/primitives.h"
#include "herd/maps/ros_map.h"
#include "herd/maps/world.h"

namespace herd::app {
namespace {

namespace fs = std::filesystem;
using maps::Grid;

maps::LoadOptions parse_unknown(const std::string& unknown) {
  maps::LoadOptions o;
  if (unknown == "obstacle") {
    o.unknown = maps::UnknownPolicy::kObstacle;
  } else if (unknown == "free") {
    o.unknown = maps::UnknownPolicy::kFree;
  } else {
    throw InputError("herd map", "--unknown", "must be 'obstacle' or 'free', got '" + unknown + "'");
  }
  return o;
}

std::string extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

nlohmann::json point(const Eigen::Vector3d& p, int dim) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < dim; ++i) a.push_back(p[i]);
  return a;
}

// Writes a grid as the map files maps::encode_grid makes for `out` (its note on stderr).
void write_grid(const Grid& grid, const std::string& out) {
  std::string note;
  const std::vector<maps::MapFileBytes> files = maps::encode_grid(grid, out, &note);
  if (!note.empty()) StderrLine() << "herd: note: " << out << ": " << note << "\n";
  for (const maps::MapFileBytes& f : files) write_atomic(f.path, f.bytes);
}

// `herd map info` of an OctoMap: its tree walked, never made dense (any size loads; memory is the file).
nlohmann::json octomap_info_json(const maps::OctomapInfo& o, const maps::LoadOptions& options) {
  const double box = static_cast<double>(o.size[0]) * o.size[1] * o.size[2];
  nlohmann::json j;
  j["kind"] = "octomap";
  j["tree_type"] = o.tree_type;
  j["format"] = o.binary ? "bt" : "ot";
  j["dimension"] = 3;
  j["resolution"] = o.resolution;
  j["bounds"] = {{"min", point(o.bounds.min, 3)}, {"max", point(o.bounds.max, 3)}};
  j["width"] = o.size[0];
  j["height"] = o.size[1];
  j["depth"] = o.size[2];
  j["voxels"] = static_cast<long long>(box);
  j["occupied"] = static_cast<long long>(o.occupied_voxels);
  j["free"] = static_cast<long long>(o.free_voxels);
  j["unknown"] = static_cast<long long>(box - o.occupied_voxels - o.free_voxels);
  j["nodes"] = o.nodes;
  j["leaves"] = o.leaves;
  j["dense_limit"] = maps::kMaxVoxels;
  j["fits_dense"] = box <= static_cast<double>(maps::kMaxVoxels);
  j["unknown_policy"] = options.unknown == maps::UnknownPolicy::kObstacle ? "obstacle" : "free";
  return j;
}

// --bounds X0,Y0[,Z0],X1,Y1[,Z1] as a region [m].
maps::MapRegion parse_bounds(const std::vector<double>& v) {
  maps::MapRegion r;
  if (v.empty()) return r;
  if (v.size() != 4 && v.size() != 6)
    throw InputError("herd map", "--bounds", "expected X0,Y0,X1,Y1 (2-D) or X0,Y0,Z0,X1,Y1,Z1 (3-D) [m], got " +
                     std::to_string(v.size()) + " numbers");
  const int d = static_cast<int>(v.size()) / 2;
  maps::Bounds b;
  for (int a = 0; a < d; ++a) {
    b.min[a] = v[static_cast<std::size_t>(a)];
    b.max[a] = v[static_cast<std::size_t>(a + d)];
    if (!std::isfinite(b.min[a]) || !std::isfinite(b.max[a]) || !(b.max[a] > b.min[a]))
      throw InputError("herd map", "--bounds", "the maximum must exceed the minimum on every axis (finite numbers)");
  }
  if (d == 2) {
    b.min.z() = -1e9;
    b.max.z() = 1e9;
  }
  r.bounds = b;
  return r;
}

void add_info(CLI::App& map, CommandRunner& runner) {
  auto* cmd = map.add_subcommand("info", "Print JSON about a map file (dimension, resolution, bounds, counts)");
  auto path = std::make_shared<std::string>();
  auto unknown = std::make_shared<std::string>("obstacle");
  cmd->add_option("MAP", *path, "map file: .yaml (map_server), .bt/.ot (OctoMap) or .json (primitives)")->required();
  cmd->add_option("--unknown", *unknown, "how unknown cells count: obstacle (default) or free");
  cmd->callback([&runner, path, unknown] {
    runner = [path, unknown] {
      const maps::LoadOptions options = parse_unknown(*unknown);
      nlohmann::json j = maps::map_format(*path) == maps::MapFormat::kOctomap
                             ? octomap_info_json(maps::read_octomap_info(*path), options)
                             : maps::World::load(*path, options)->info();
      j["file"] = *path;
      write_atomic("-", j.dump(2) + "\n");
      return static_cast<int>(kOk);
    };
  });
}

void add_convert(CLI::App& map, CommandRunner& runner) {
  auto* cmd = map.add_subcommand("convert", "Convert a map: grid -> .bt (--height), .bt -> grid (--z), primitives -> either");
  struct Args {
    std::string in, out;
    double height{0.0}, z{std::nan("")}, resolution{0.0};
    std::vector<double> bounds;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("IN", a->in, "input map (.yaml, .bt, .ot, .json)")->required();
  cmd->add_option("OUT", a->out, "output map (.yaml writes a .pgm beside it, .bt)")->required();
  cmd->add_option("--height", a->height, "extrude a 2-D map to this height [m] (for .bt output)");
  cmd->add_option("--z", a->z, "take the layer of a 3-D map at this height [m] (for .yaml output)");
  cmd->add_option("--resolution", a->resolution, "raster cell edge for primitives input [m] (default: the scene's)");
  cmd->add_option("--bounds", a->bounds, "cut out this box: X0,Y0,X1,Y1 or X0,Y0,Z0,X1,Y1,Z1 [m] (OctoMaps: never densifies the rest)")
      ->delimiter(',');
  cmd->callback([&runner, a] {
    runner = [a] {
      const maps::MapRegion region = parse_bounds(a->bounds);
      Grid grid = maps::map_format(a->in) == maps::MapFormat::kPrimitives
                      ? maps::rasterize(maps::read_scene(a->in), a->resolution)
                      : maps::read_grid(a->in, region);
      if (region.bounds && maps::map_format(a->in) == maps::MapFormat::kPrimitives) grid = maps::crop(grid, *region.bounds);
      const std::string ext = extension(a->out);
      if (grid.dimension == 2 && ext == ".bt") {
        if (!(a->height > 0.0)) throw InputError("herd map", "--height", "must be > 0 to extrude a 2-D map into .bt");
        grid = maps::extrude(grid, a->height);
      } else if (grid.dimension == 3 && (ext == ".yaml" || ext == ".yml")) {
        if (std::isnan(a->z)) throw InputError("herd map", "--z", "needed to cut a 2-D layer out of a 3-D map");
        grid = maps::slice(grid, a->z);
      }
      write_grid(grid, a->out);
      nlohmann::json j = maps::make_grid_world(grid)->info();
      j["file"] = a->out;
      write_atomic("-", j.dump(2) + "\n");
      return static_cast<int>(kOk);
    };
  });
}

struct GenerateArgs {
  maps::GenerateParams p;
  std::string out;
  std::vector<double> size;
};

// `herd map generate campus3d`: the large outdoor stand-in, written as .bt without a dense grid.
int write_campus(const GenerateArgs& a) {
  if (extension(a.out) != ".bt") throw InputError("herd map", "-o", "campus3d is written as .bt only, got " + a.out);
  maps::CampusParams c;
  if (a.size.size() == 3) c.size = Eigen::Vector3d(a.size[0], a.size[1], a.size[2]);
  if (!a.size.empty() && a.size.size() != 3) throw InputError("herd map", "--size", "campus3d needs X,Y,Z");
  c.resolution = a.p.resolution;
  if (a.p.count > 0) c.buildings = a.p.count;
  c.seed = a.p.seed;
  const std::string bytes = maps::campus_octomap_bt(c);
  write_atomic(a.out, bytes);
  nlohmann::json j = octomap_info_json(maps::octomap_info(bytes, a.out), {});
  j["file"] = a.out;
  write_atomic("-", j.dump(2) + "\n");
  return static_cast<int>(kOk);
}

void add_generate(CLI::App& map, CommandRunner& runner) {
  auto* cmd = map.add_subcommand("generate",
                                 "Write a synthetic map (pillars, room, maze, gate, block3d, columns3d, floors3d, campus3d)");
  using Args = GenerateArgs;
  auto a = std::make_shared<Args>();
  cmd->add_option("KIND", a->p.kind, "pillars, room, maze, gate (2-D); block3d, columns3d, floors3d, campus3d (3-D)")->required();
  cmd->add_option("-o,--output", a->out, "output: .json (primitives), .yaml (+ .pgm, 2-D) or .bt (3-D)")->required();
  cmd->add_option("--seed", a->p.seed, "random seed");
  cmd->add_option("--size", a->size, "world extent X,Y[,Z] [m] (default 40,30,20)")->delimiter(',');
  cmd->add_option("--resolution", a->p.resolution, "raster cell edge [m] (default 0.1)");
  cmd->add_option("--count", a->p.count, "number of obstacles (default: per kind)");
  cmd->add_option("--radius", a->p.radius, "pillar/column radius [m] (default 0.5)");
  cmd->add_option("--gap", a->p.gap, "least gap between obstacles / corridor width / block side [m] (default 6)");
  cmd->add_option("--door", a->p.door, "door / floor opening width [m] (default 4)");
  cmd->add_option("--wall", a->p.wall, "wall / floor thickness [m] (default 0.5)");
  cmd->add_option("--keep-out", a->p.keep_out, "radius kept free around start and goal [m] (default 3)");
  cmd->callback([&runner, a] {
    runner = [a] {
      if (!a->size.empty()) {
        if (a->size.size() < 2 || a->size.size() > 3) throw InputError("herd map", "--size", "expected X,Y or X,Y,Z");
        for (std::size_t i = 0; i < a->size.size(); ++i) a->p.size[static_cast<int>(i)] = a->size[i];
      }
      if (a->p.kind == "campus3d") return write_campus(*a);
      const maps::Generated g = maps::generate(a->p);
      const std::string ext = extension(a->out);
      if (ext == ".json") {
        write_atomic(a->out, maps::scene_to_json(g.scene).dump(2) + "\n");
      } else {
        write_grid(maps::rasterize(g.scene), a->out);
      }
      const int d = g.scene.dimension;
      nlohmann::json j = maps::make_scene_world(g.scene)->info();
      j["file"] = a->out;
      j["kind"] = a->p.kind;
      j["seed"] = a->p.seed;
      j["start"] = point(g.start, d);
      j["goal"] = point(g.goal, d);
      write_atomic("-", j.dump(2) + "\n");
      return static_cast<int>(kOk);
    };
  });
}

}  // namespace

void add_map_command(CLI::App& app, CommandRunner& runner) {
  auto* map = app.add_subcommand("map", "Map files: info, convert, generate");
  map->require_subcommand(1);
  add_info(*map, runner);
  add_convert(*map, runner);
  add_generate(*map, runner);
}

}  // namespace herd::app
