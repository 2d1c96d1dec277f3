// The map of a result picture: found, loaded, rasterised, projected, written as merged paths.
#include "render/map_layers.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <utility>

#include "herd/core/error.h"

namespace herd::render::detail {
namespace fs = std::filesystem;

std::string resolve_map_path(const RunView& r, const std::string& result_file, std::vector<std::string>* tried) {
  const fs::path f(r.map_file);
  if (f.is_absolute()) return r.map_file;
  // A result without scenario_file names itself as the scenario's file: then the result's folder is searched once.
  const std::string scenario = r.scenario_file == result_file ? std::string() : r.scenario_file;
  std::vector<fs::path> candidates;
  if (!scenario.empty()) candidates.push_back(fs::path(scenario).parent_path() / f);
  if (!scenario.empty() && fs::path(scenario).is_relative())
    candidates.push_back(fs::path(result_file).parent_path() / fs::path(scenario).parent_path() / f);
  if (!result_file.empty()) candidates.push_back(fs::path(result_file).parent_path() / f);
  candidates.push_back(f);
  std::error_code ec;
  for (const auto& c : candidates) {
    const std::string cs = c.lexically_normal().string();
    if (std::find(tried->begin(), tried->end(), cs) != tried->end()) continue;
    tried->push_back(cs);
    if (fs::is_regular_file(c, ec)) return c.string();
  }
  return "";
}

Slabs run_slabs(const RunView& r, const RenderOptions& opt) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Slabs slabs{{{-kInf, kInf}, {-kInf, kInf}}};
  if (r.dim != 3 || opt.full_projection) return slabs;
  Extent e;
  add_run_points(r, &e);
  e.add(r.goal);
  const double pad = std::max({r.footprint.value_or(0.0), r.control_radius + r.herder_body, 0.1});
  slabs[0] = {e.lo[2] - pad, e.hi[2] + pad};
  slabs[1] = {e.lo[1] - pad, e.hi[1] + pad};
  return slabs;
}

namespace {

void project_2d(const maps::Grid& g, Layer* L) {
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const maps::Cell c = g.at(i, j, 0);
      L->cells[static_cast<std::size_t>(i) + static_cast<std::size_t>(L->nu) * j] =
          c == maps::Cell::kOccupied ? 1 : c == maps::Cell::kUnknown ? 2 : 0;
    }
}

//! 3-D: occupied if any voxel along the collapsed axis is occupied; unknown if every one is unknown.
void project_3d(const maps::Grid& g, int axis_u, int axis_v, const std::array<double, 2>& slab, Layer* L) {
  const int n[3] = {g.nx, g.ny, g.nz};
  const int axis_w = 3 - axis_u - axis_v;
  // Layers of the collapsed axis whose centres lie in the slab (at least one).
  const double w0 = g.origin[axis_w], res = g.resolution;
  const double last = static_cast<double>(n[axis_w] - 1);
  const double lo_d = std::ceil((slab[0] - w0) / res - 0.5), hi_d = std::floor((slab[1] - w0) / res - 0.5);
  // Clamped as doubles: an unbounded slab (+-inf) must not reach the integer conversion.
  const int lo = static_cast<int>(std::isnan(lo_d) ? 0.0 : std::clamp(lo_d, 0.0, last));
  const int hi = static_cast<int>(std::isnan(hi_d) ? last : std::clamp(hi_d, static_cast<double>(lo), last));
  const int nw = hi - lo + 1;
  // A slab beside the map projects nothing.
  if (slab[1] < w0 || slab[0] > w0 + res * n[axis_w]) return;
  std::vector<int> unknown_count(L->cells.size(), 0);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const int ijk[3] = {i, j, k};
        if (ijk[axis_w] < lo || ijk[axis_w] > hi) continue;
        const std::size_t idx = static_cast<std::size_t>(ijk[axis_u]) + static_cast<std::size_t>(L->nu) * ijk[axis_v];
        const maps::Cell c = g.at(i, j, k);
        if (c == maps::Cell::kOccupied) L->cells[idx] = 1;
        else if (c == maps::Cell::kUnknown) ++unknown_count[idx];
      }
  for (std::size_t idx = 0; idx < L->cells.size(); ++idx)
    if (L->cells[idx] == 0 && unknown_count[idx] == nw) L->cells[idx] = 2;
}

//! Loads the world; `explicit_map`: errors are bad input (--map), else warnings to `warn` (then null).
std::unique_ptr<maps::World> load_world(const std::string& path, bool explicit_map, const RunView& r,
                                        const maps::WarningSink& warn) {
  maps::LoadOptions lo;
  lo.unknown = r.map_unknown_free ? maps::UnknownPolicy::kFree : maps::UnknownPolicy::kObstacle;
  std::unique_ptr<maps::World> world;
  try {
    world = maps::World::load(path, lo);
  } catch (const std::exception& e) {
    if (explicit_map) throw InputError(path, "", std::string("cannot load map for --map: ") + e.what());
    warn("map " + path + " not loaded (" + e.what() + "); drawn without obstacles");
    return nullptr;
  }
  if (world->dimension() != r.dim) {
    const std::string rule = "map is " + std::to_string(world->dimension()) + "-D but the result is " +
                             std::to_string(r.dim) + "-D";
    if (explicit_map) throw InputError(path, "", rule);
    warn(path + ": " + rule + "; drawn without obstacles");
    return nullptr;
  }
  return world;
}

}  // namespace

Layer project_grid(const maps::Grid& g, int axis_u, int axis_v, const std::array<double, 2>& slab) {
  Layer L;
  L.res = g.resolution;
  const int n[3] = {g.nx, g.ny, g.nz};
  L.nu = n[axis_u];
  L.nv = n[axis_v];
  L.origin_u = g.origin[axis_u];
  L.origin_v = g.origin[axis_v];
  L.cells.assign(static_cast<std::size_t>(L.nu) * static_cast<std::size_t>(L.nv), 0);
  if (g.dimension == 2) project_2d(g, &L);
  else project_3d(g, axis_u, axis_v, slab, &L);
  for (auto c : L.cells) {
    if (c == 1) ++L.occupied;
    if (c == 2) ++L.unknown;
  }
  return L;
}

MapData load_map(const RunView& r, const std::string& result_file, const RenderOptions& opt, const Slabs& slabs,
                 const maps::WarningSink& warn) {
  MapData m;
  std::string path = opt.map_path;
  const bool explicit_map = !path.empty();
  if (!explicit_map) {
    if (r.map_file.empty()) return m;
    std::vector<std::string> tried;
    path = resolve_map_path(r, result_file, &tried);
    if (path.empty()) {
      std::string list;
      for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t;
      warn("map '" + r.map_file + "' not found (tried " + list + "); drawn without obstacles, give --map");
      return m;
    }
  }
  std::unique_ptr<maps::World> world = load_world(path, explicit_map, r, warn);
  if (!world) return m;
  maps::Grid g;
  try {
    g = world->to_grid(0.0);
  } catch (const std::exception& e) {
    if (explicit_map) throw InputError(path, "", std::string("cannot rasterise map for --map: ") + e.what());
    warn("map " + path + " not rasterised (" + e.what() + "); drawn without obstacles");
    return m;
  }
  m.path = path;
  m.dim = world->dimension();
  m.world = std::move(world);
  const maps::Bounds b = g.bounds();
  for (int k = 0; k < 3; ++k) {
    m.bmin[k] = b.min[k];
    m.bmax[k] = b.max[k];
  }
  if (r.dim == 2) {
    m.layers.push_back(project_grid(g, 0, 1, {}));
  } else {
    m.layers.push_back(project_grid(g, 0, 1, slabs[0]));
    m.layers.push_back(project_grid(g, 0, 2, slabs[1]));
    m.slabs = slabs;
  }
  m.loaded = true;
  return m;
}

std::string layer_path(const Layer& L, std::uint8_t state) {
  HERD_DEMAND(L.cells.size() == static_cast<std::size_t>(L.nu) * static_cast<std::size_t>(L.nv));  // rows read whole
  struct Rect {
    int u0, v0, w, h;
  };
  std::vector<Rect> done;
  std::map<std::pair<int, int>, Rect> open;  // runs [a, b) of the previous row, by their ends
  for (int v = 0; v <= L.nv; ++v) {
    std::map<std::pair<int, int>, Rect> next;
    if (v < L.nv) {
      const std::uint8_t* row = &L.cells[static_cast<std::size_t>(L.nu) * v];
      int u = 0;
      while (u < L.nu) {
        if (row[u] != state) {
          ++u;
          continue;
        }
        const int a = u;
        while (u < L.nu && row[u] == state) ++u;
        const auto key = std::make_pair(a, u);
        auto it = open.find(key);
        if (it != open.end()) {
          Rect rc = it->second;
          ++rc.h;
          next.emplace(key, rc);
          open.erase(it);
        } else {
          next.emplace(key, Rect{a, v, u - a, 1});
        }
      }
    }
    for (const auto& kv : open) done.push_back(kv.second);
    open.swap(next);
  }
  std::string d;
  d.reserve(done.size() * 20);
  for (const auto& rc : done) {
    d += "M" + std::to_string(rc.u0) + " " + std::to_string(rc.v0) + "h" + std::to_string(rc.w) + "v" +
         std::to_string(rc.h) + "h-" + std::to_string(rc.w) + "z";
  }
  return d;
}

}  // namespace herd::render::detail
