// The page's data: a run view decimated and rounded into compact JSON; the map as images and voxels.
#include "render/view_data.h"

#include <algorithm>
#include <cmath>

#include "herd/render/palette.h"
#include "render/panels.h"
#include "render/raster.h"

namespace herd::render::detail {
using nlohmann::json;

namespace {

double r3(double v) { return std::round(v * 1000.0) / 1000.0; }  // millimetres
double r2(double v) { return std::round(v * 100.0) / 100.0; }    // centimetres

json point(const P& p, int dim) {
  json a = json::array();
  for (int k = 0; k < dim; ++k) a.push_back(r3(p[k]));
  return a;
}

json points(const std::vector<P>& ps, int dim) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(point(p, dim));
  return a;
}

//! Per kept frame, the agents' coordinates flattened.
json frames_of(const std::vector<std::vector<P>>& f, const std::vector<std::size_t>& idx, int dim) {
  json a = json::array();
  if (f.empty()) return a;
  for (auto k : idx) {
    json row = json::array();
    for (const auto& p : f[k])
      for (int c = 0; c < dim; ++c) row.push_back(r3(p[c]));
    a.push_back(std::move(row));
  }
  return a;
}

//! Body clearance of each agent at each kept frame [m] (map distance minus the body radius).
json clearance_of(const std::vector<std::vector<P>>& f, const std::vector<std::size_t>& idx, const maps::World& w,
                  double body) {
  json a = json::array();
  if (f.empty()) return a;
  for (auto k : idx) {
    json row = json::array();
    for (const auto& p : f[k]) row.push_back(r2(w.clearance({p[0], p[1], p[2]}) - body));
    a.push_back(std::move(row));
  }
  return a;
}

json colors() {
  namespace c = render_colors;
  return {{"background", c::kBackground.hex}, {"outside", c::kOutside.hex}, {"route", c::kRoute.hex},
          {"corridor", c::kCorridor.hex},     {"herd", c::kHerd.hex},       {"herders", c::kHerders.hex},
          {"offset", c::kOffset.hex},         {"goal", c::kGoal.hex},       {"ink", c::kInk.hex},
          {"grid", c::kGrid.hex},             {"sheepPath", c::kSheepPath.hex}};
}

json series_entry(const std::string& name, const std::vector<double>& v, const std::vector<std::size_t>& idx,
                  const RenderColor& c) {
  json s = {{"name", name}, {"color", c.hex}, {"v", json::array()}};
  for (auto k : idx) s["v"].push_back(std::isfinite(v[k]) ? json(r3(v[k])) : json(nullptr));
  return s;
}

json series_of(const RunView& r, const std::vector<std::size_t>& idx) {
  namespace c = render_colors;
  json s = json::array();
  if (r.offset_distance.size() == r.t.size()) s.push_back(series_entry("||p|| (offset point to goal)", r.offset_distance, idx, c::kOffset));
  for (const auto& [name, v] : r.clearance)
    s.push_back(series_entry(name, v, idx, name.rfind("herder", 0) == 0 ? c::kHerders : c::kHerd));
  if (r.route_deviation.size() == r.t.size()) s.push_back(series_entry("route deviation", r.route_deviation, idx, c::kRoute));
  return s;
}

//! Agents whose body touches an obstacle at the last sample of a run that ended in a collision.
json collisions_of(const RunView& r, const MapData& map) {
  json a = json::array();
  if (r.sim_status != "collision" || r.t.empty()) return a;
  const std::size_t k = r.t.size() - 1;
  auto mark = [&](const std::vector<std::vector<P>>& f, double body, const char* who) {
    if (f.empty()) return;
    for (const auto& p : f[k])
      if (!map.world || map.world->clearance({p[0], p[1], p[2]}) < body)
        a.push_back({{"t", r.t[k]}, {"p", point(p, r.dim)}, {"who", who}});
  };
  mark(r.herd, r.herd_body, "sheep");
  mark(r.herders, r.herder_body, "herder");
  return a;
}

//! Occupied voxels with a free face, inside the framed extent, thinned by a stride until at most max_voxels.
json voxels_of(const maps::Grid& g, const Extent& ext, std::size_t max_voxels) {
  auto occ = [&](int i, int j, int k) { return g.inside(i, j, k) && g.at(i, j, k) == maps::Cell::kOccupied; };
  std::vector<int> ijk;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (!occ(i, j, k)) continue;
        const double c[3] = {g.origin.x() + (i + 0.5) * g.resolution, g.origin.y() + (j + 0.5) * g.resolution,
                             g.origin.z() + (k + 0.5) * g.resolution};
        bool in = true;
        for (int a = 0; a < 3; ++a) in = in && c[a] >= ext.lo[a] && c[a] <= ext.hi[a];
        if (!in || (occ(i - 1, j, k) && occ(i + 1, j, k) && occ(i, j - 1, k) && occ(i, j + 1, k) &&
                    occ(i, j, k - 1) && occ(i, j, k + 1)))
          continue;
        ijk.insert(ijk.end(), {i, j, k});
      }
  int stride = 1;
  while (ijk.size() / 3 / (static_cast<std::size_t>(stride) * stride) > max_voxels) ++stride;
  json out = {{"res", g.resolution}, {"stride", stride},
              {"origin", {g.origin.x(), g.origin.y(), g.origin.z()}}, {"ijk", json::array()}};
  for (std::size_t n = 0; n + 2 < ijk.size(); n += 3) {
    // A voxel on the stride's lattice in two of its three axes: surfaces stay drawn at every stride.
    const int on = (ijk[n] % stride == 0) + (ijk[n + 1] % stride == 0) + (ijk[n + 2] % stride == 0);
    if (stride == 1 || on >= 2)
      for (int a = 0; a < 3; ++a) out["ijk"].push_back(ijk[n + a]);
  }
  return out;
}

json map_views(const RunView& r, const MapData& map, const ViewOptions& opt, std::vector<ViewImage>* images) {
  json views = json::array();
  const char* names[2] = {r.dim == 2 ? "map" : "top", "side"};
  const int axes[2][2] = {{0, 1}, {0, 2}};
  const std::size_t n = r.dim == 2 ? 1 : 2;
  for (std::size_t i = 0; i < n; ++i) {
    json v = {{"name", names[i]}, {"axes", {axes[i][0], axes[i][1]}}};
    if (map.loaded && i < map.layers.size()) {
      const Layer& L = map.layers[i];
      const std::size_t side = static_cast<std::size_t>(std::max(L.nu, L.nv));
      const int block = static_cast<int>((side + opt.max_image_side - 1) / std::max<std::size_t>(opt.max_image_side, 1));
      images->push_back({names[i], "data:image/png;base64," + base64(layer_png(L, block))});
      v.update({{"u0", L.origin_u}, {"v0", L.origin_v}, {"res", L.res * block},
                {"nu", (L.nu + block - 1) / block}, {"nv", (L.nv + block - 1) / block}});
    }
    views.push_back(std::move(v));
  }
  return views;
}

}  // namespace

std::vector<std::size_t> view_frames(const RunView& r, const ViewOptions& opt) {
  std::size_t agents = 1;
  if (!r.herd.empty()) agents += r.herd[0].size();
  if (!r.herders.empty()) agents += r.herders[0].size();
  const std::size_t per_frame = agents * static_cast<std::size_t>(r.dim);
  const std::size_t limit = std::max<std::size_t>(2, std::min(opt.max_frames, opt.max_numbers / per_frame));
  return downsample(r.t.size(), limit);
}

json view_data(const RunView& r, const MapData& map, const ViewOptions& opt, std::vector<ViewImage>* images) {
  RenderOptions ro;
  ro.map_path = opt.map_path;
  const Extent ext = panel_extent(r, map, ro);
  const std::vector<std::size_t> idx = view_frames(r, opt);
  json d;
  d["name"] = r.name;
  d["dim"] = r.dim;
  d["colors"] = colors();
  d["extent"] = {{"lo", {ext.lo[0], ext.lo[1], ext.lo[2]}}, {"hi", {ext.hi[0], ext.hi[1], ext.hi[2]}}};
  d["goal"] = point(r.goal, 3);
  d["tolerance"] = r.tolerance;
  d["body"] = {{"herd", r.herd_body}, {"herders", r.herder_body}};
  d["route"] = points(r.route, 3);
  d["final_route"] = points(r.final_route, 3);
  d["corridor"] = r.footprint.value_or(0.0);
  d["t"] = json::array();
  for (auto k : idx) d["t"].push_back(r3(r.t[k]));
  d["samples"] = r.t.size();
  d["herd"] = frames_of(r.herd, idx, r.dim);
  d["herders"] = frames_of(r.herders, idx, r.dim);
  if (r.t.empty()) {  // no closed loop (a plan, a blocked start): the starting positions, still
    d["t"] = {0.0};
    d["herd"] = frames_of({r.herd0}, {0}, r.dim);
    d["herders"] = frames_of({r.herders0}, {0}, r.dim);
  }
  if (!r.moving.empty() && r.moving.size() == r.t.size()) {  // moving obstacles: only when the run had some
    d["moving"] = frames_of(r.moving, idx, r.dim);
    d["body"]["moving"] = r.moving_radius;
    d["colors"]["moving"] = render_colors::kMoving.hex;
  }
  d["offset"] = json::array();
  if (r.offset_point.size() == r.t.size())
    for (auto k : idx) d["offset"].push_back(point(r.offset_point[k], r.dim));
  d["clearance"] = {{"herd", json::array()}, {"herders", json::array()}};
  if (map.world) {
    d["clearance"]["herd"] = clearance_of(r.herd, idx, *map.world, r.herd_body);
    d["clearance"]["herders"] = clearance_of(r.herders, idx, *map.world, r.herder_body);
  }
  d["series"] = series_of(r, idx);
  d["replans"] = json::array();
  for (const auto& e : r.replans) d["replans"].push_back({{"t", e.t}, {"p", point(e.position, 3)}, {"status", e.status}});
  d["collisions"] = collisions_of(r, map);
  d["views"] = map_views(r, map, opt, images);
  d["voxels"] = nullptr;
  if (r.dim == 3 && map.world) d["voxels"] = voxels_of(map.world->to_grid(0.0), ext, opt.max_voxels);
  return d;
}

}  // namespace herd::render::detail
