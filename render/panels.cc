// The map panels of a result picture.
#include "render/panels.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace herd::render::detail {
namespace col = render_colors;
using Pts = std::vector<std::array<double, 2>>;

// ---------------------------------------------------------------------------------------------------------------
// Legend

double draw_legend(Svg& svg, double x, double y, const std::string& title, const std::vector<LegendEntry>& entries) {
  const double row = 18.0, w = 230.0;
  const double h = 26.0 + row * static_cast<double>(entries.size());
  svg.rect(x, y, w, h, "fill=\"#ffffff\" stroke=\"#999999\" stroke-width=\"1\"");
  svg.text(x + 10, y + 17, title, "font-size=\"12\" font-weight=\"bold\"");
  double yy = y + 26.0 + row / 2;
  for (const auto& e : entries) {
    const double sx = x + 12, sw = 26;
    switch (e.kind) {
      case LegendEntry::kLine: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 2)); break;
      case LegendEntry::kDashed: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 1.5, "stroke-dasharray=\"4 3\"")); break;
      case LegendEntry::kBand: svg.line(sx, yy, sx + sw, yy, stroke(e.color, 10, "stroke-opacity=\"0.35\"")); break;
      case LegendEntry::kDot: svg.circle(sx + sw / 2, yy, 4, fill(e.color, stroke(col::kInk, 0.8))); break;
      case LegendEntry::kRing:
        svg.circle(sx + sw / 2, yy, 5, std::string("fill=\"none\" ") + stroke(e.color, 1.5));
        break;
      case LegendEntry::kBox:
        svg.rect(sx + 4, yy - 6, sw - 8, 12, fill(e.color, "stroke=\"#999999\" stroke-width=\"0.5\""));
        break;
      case LegendEntry::kCross:
        svg.line(sx + sw / 2 - 5, yy - 5, sx + sw / 2 + 5, yy + 5, stroke(e.color, 2.5));
        svg.line(sx + sw / 2 - 5, yy + 5, sx + sw / 2 + 5, yy - 5, stroke(e.color, 2.5));
        break;
      case LegendEntry::kDiamond:
        svg.raw("<path d=\"M" + num(sx + sw / 2) + " " + num(yy - 6) + "l6 6l-6 6l-6 -6z\" " +
                fill(col::kBackground, stroke(e.color, 2)) + "/>\n");
        break;
      case LegendEntry::kSquare:
        svg.rect(sx + sw / 2 - 4, yy - 4, 8, 8, std::string("fill=\"none\" ") + stroke(e.color, 1.5));
        break;
    }
    svg.text(sx + sw + 8, yy + 4, e.label, "font-size=\"11\"");
    yy += row;
  }
  return h;
}

namespace {

void add_map_legend(const RunView& r, const MapData& map, std::vector<LegendEntry>* legend) {
  if (!map.loaded) return;
  std::size_t occupied = 0, unknown = 0;
  for (const auto& L : map.layers) {
    occupied += L.occupied;
    unknown += L.unknown;
  }
  if (occupied > 0)
    legend->push_back({LegendEntry::kBox, col::kOccupied, r.dim == 3 ? "occupied (projected)" : "occupied"});
  if (unknown > 0) legend->push_back({LegendEntry::kBox, col::kUnknown, "unknown"});
  legend->push_back({LegendEntry::kBox, col::kOutside, "outside the map"});
}

void add_route_legend(const RunView& r, std::vector<LegendEntry>* legend) {
  if (!r.route.empty()) {
    if (r.plan_status == "skipped" && r.route.size() == 1)
      legend->push_back({LegendEntry::kDashed, col::kRoute, "straight to the goal (no route)"});
    else
      legend->push_back({LegendEntry::kLine, col::kRoute, "route and waypoints"});
    if (!r.final_route.empty()) legend->push_back({LegendEntry::kDashed, col::kRoute, "route after replanning"});
    if (!r.replans.empty()) legend->push_back({LegendEntry::kDiamond, col::kRoute, "replanned here"});
    if (r.footprint)
      legend->push_back(
          {LegendEntry::kBand, col::kCorridor, "corridor (footprint " + fixed(*r.footprint, 2) + " m)"});
  }
  if (r.bottleneck) legend->push_back({LegendEntry::kCross, col::kRoute, "bottleneck of the failed plan"});
}

void add_trajectory_legend(const RunView& r, std::vector<LegendEntry>* legend) {
  if (r.t.empty()) return;
  legend->push_back({LegendEntry::kLine, col::kHerd, "herd centre path"});
  if (r.herd[0].size() > 1 && r.herd[0].size() <= 50)
    legend->push_back({LegendEntry::kLine, col::kSheepPath, "each sheep's path"});
  if (!r.herders.empty()) legend->push_back({LegendEntry::kLine, col::kHerders, "herder paths"});
  if (!r.offset_point.empty()) legend->push_back({LegendEntry::kDashed, col::kOffset, "offset point path"});
  legend->push_back({LegendEntry::kDot, col::kInk,
                     "time marks (every " + num(nice_step(r.t.back() - r.t.front(), 6.0), 2) + " s)"});
  legend->push_back({LegendEntry::kDot, col::kHerd, "final herd"});
  if (!r.herders.empty()) legend->push_back({LegendEntry::kDot, col::kHerders, "final herders"});
  if (!r.moving.empty()) legend->push_back({LegendEntry::kDot, col::kMoving, "moving obstacles (path, last sample)"});
}

}  // namespace

std::vector<LegendEntry> run_legend(const RunView& r, const MapData& map) {
  std::vector<LegendEntry> legend;
  add_map_legend(r, map, &legend);
  add_route_legend(r, &legend);
  legend.push_back({LegendEntry::kDot, col::kGoal, "goal (tolerance " + num(r.tolerance, 3) + " m)"});
  if (r.offset > 0.0)
    legend.push_back({LegendEntry::kDashed, col::kGoal, "goal + offset " + num(r.offset, 3) + " m"});
  legend.push_back({LegendEntry::kSquare, col::kHerd, "herd start"});
  if (!r.herders0.empty()) legend.push_back({LegendEntry::kRing, col::kHerders, "herder start"});
  add_trajectory_legend(r, &legend);
  return legend;
}

// ---------------------------------------------------------------------------------------------------------------
// Layout

Extent panel_extent(const RunView& r, const MapData& map, const RenderOptions& opt) {
  Extent ext;
  add_run_points(r, &ext);
  ext.add(r.goal, std::max(r.offset, r.tolerance));
  for (const auto& p : r.offset_point) ext.add(p);
  if (map.loaded && !opt.crop_to_run) {
    ext.add(map.bmin);
    ext.add(map.bmax);
  }
  if (!ext.valid()) ext.add({0.0, 0.0, 0.0}, 1.0);
  if (r.dim == 2) {
    ext.lo[2] = 0.0;
    ext.hi[2] = 0.0;
  }
  double span = 0.0;
  for (int k = 0; k < r.dim; ++k) span = std::max(span, ext.hi[k] - ext.lo[k]);
  const double pad = std::max(0.5, 0.04 * span);
  for (int k = 0; k < r.dim; ++k) {
    // A run inside the map is framed by the map with a thin margin; otherwise with a wider one.
    const bool inside_map = map.loaded && !opt.crop_to_run && ext.lo[k] >= map.bmin[k] - 1e-9 &&
                            ext.hi[k] <= map.bmax[k] + 1e-9;
    const double pk = inside_map ? std::max(0.02 * span, 0.1) : pad;
    ext.lo[k] -= pk;
    ext.hi[k] += pk;
  }
  return ext;
}

std::vector<PanelTransform> layout_panels(int dim, const Extent& ext, double left, double top) {
  const double gap = 84.0;
  const double wx = ext.hi[0] - ext.lo[0], wy = ext.hi[1] - ext.lo[1], wz = ext.hi[2] - ext.lo[2];
  auto make = [&](const std::string& name, int au, int av, double l, double t, double scale) {
    PanelTransform T;
    T.name = name;
    T.axis_u = au;
    T.axis_v = av;
    T.u_min = ext.lo[au];
    T.u_max = ext.hi[au];
    T.v_min = ext.lo[av];
    T.v_max = ext.hi[av];
    T.left = l;
    T.top = t;
    T.scale = scale;
    return T;
  };
  std::vector<PanelTransform> panels;
  if (dim == 2) {
    panels.push_back(make("map", 0, 1, left, top, std::min(760.0 / wx, 700.0 / wy)));
    return panels;
  }
  const double stacked = std::min(760.0 / wx, (760.0 - gap) / (wy + wz));
  const double side_by_side = std::min((900.0 - gap) / (2.0 * wx), 640.0 / std::max(wy, wz));
  if (stacked >= side_by_side) {
    panels.push_back(make("top", 0, 1, left, top, stacked));
    panels.push_back(make("side", 0, 2, left, top + wy * stacked + gap, stacked));
  } else {
    panels.push_back(make("top", 0, 1, left, top, side_by_side));
    panels.push_back(make("side", 0, 2, left + wx * side_by_side + gap + 10, top, side_by_side));
  }
  return panels;
}

// ---------------------------------------------------------------------------------------------------------------
// One panel, bottom to top (docs/render.md "Result pictures")

namespace {

void draw_axes(Svg& svg, const PanelTransform& T, const std::string& u_label, const std::string& v_label) {
  svg.rect(T.left, T.top, T.width(), T.height(), std::string("fill=\"none\" ") + stroke(col::kInk, 1));
  const double range = std::max(T.u_max - T.u_min, T.v_max - T.v_min);
  const double step = nice_step(range, std::max(T.width(), T.height()) / 90.0);
  const int dec = decimals_for(step);
  for (double u : ticks(T.u_min, T.u_max, step)) {
    const auto p = T.to_pixel(u, T.v_min);
    svg.line(p[0], p[1], p[0], p[1] + 5, stroke(col::kInk, 1));
    svg.text(p[0], p[1] + 17, fixed(std::abs(u) < step * 1e-6 ? 0.0 : u, dec),
             "text-anchor=\"middle\" font-size=\"11\"");
  }
  for (double v : ticks(T.v_min, T.v_max, step)) {
    const auto p = T.to_pixel(T.u_min, v);
    svg.line(p[0] - 5, p[1], p[0], p[1], stroke(col::kInk, 1));
    svg.text(p[0] - 7, p[1] + 4, fixed(std::abs(v) < step * 1e-6 ? 0.0 : v, dec),
             "text-anchor=\"end\" font-size=\"11\"");
  }
  svg.text(T.left + T.width() / 2, T.top + T.height() + 34, u_label, "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = T.top + T.height() / 2;
  svg.text(T.left - 44, yc, v_label,
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(T.left - 44) + " " + num(yc) +
               ")\"");
}

void draw_scale_bar(Svg& svg, const PanelTransform& T) {
  const double target = (T.u_max - T.u_min) / 5.0;
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = p10;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p10 <= target) len = m * p10;
  const double px = len * T.scale;
  // Below the panel, right-aligned, clear of the map and of the axis title.
  const double x0 = T.left + T.width() - px, y0 = T.top + T.height() + 38;
  svg.rect(x0, y0 - 3, px, 5, fill(col::kInk));
  svg.line(x0, y0 - 7, x0, y0 + 2, stroke(col::kInk, 1));
  svg.line(x0 + px, y0 - 7, x0 + px, y0 + 2, stroke(col::kInk, 1));
  svg.text(x0 - 6, y0 + 3, num(len, 3) + " m", "text-anchor=\"end\" font-size=\"11\"");
}

//! The clip path and the panel's group, which states the world-to-pixel transform.
void begin_panel(Svg& svg, const PanelTransform& T, int panel_no) {
  const std::string clip = "clip-panel-" + std::to_string(panel_no);
  svg.raw("<clipPath id=\"" + clip + "\"><rect x=\"" + num(T.left) + "\" y=\"" + num(T.top) + "\" width=\"" +
          num(T.width()) + "\" height=\"" + num(T.height()) + "\"/></clipPath>\n");
  svg.raw("<g id=\"panel-" + T.name + "\" data-axes=\"" + axis_name(T.axis_u) + axis_name(T.axis_v) +
          "\" data-world-to-pixel=\"px = " + num(T.left, 3) + " + (" + axis_name(T.axis_u) + " - " + num(T.u_min, 6) +
          ") * " + num(T.scale, 6) + "; py = " + num(T.top, 3) + " + (" + num(T.v_max, 6) + " - " +
          axis_name(T.axis_v) + ") * " + num(T.scale, 6) + "\" clip-path=\"url(#" + clip + ")\">\n");
}

//! Outside of bounds, free area, unknown and occupied cells.
void draw_map_cells(Svg& svg, const PanelTransform& T, const PanelContent& C) {
  if (C.map && C.map->loaded) {
    svg.rect(T.left, T.top, T.width(), T.height(), fill(col::kOutside));
    const auto a = T.to_pixel(C.map->bmin[T.axis_u], C.map->bmax[T.axis_v]);
    const auto b = T.to_pixel(C.map->bmax[T.axis_u], C.map->bmin[T.axis_v]);
    svg.rect(a[0], a[1], b[0] - a[0], b[1] - a[1], fill(col::kBackground));
  }
  if (!C.layer) return;
  const Layer& L = *C.layer;
  const double s = L.res * T.scale;
  const double tx = T.left + (L.origin_u - T.u_min) * T.scale;
  const double ty = T.top + (T.v_max - L.origin_v) * T.scale;
  const std::string m = "matrix(" + num(s, 6) + " 0 0 " + num(-s, 6) + " " + num(tx, 3) + " " + num(ty, 3) + ")";
  if (L.unknown > 0)
    svg.raw("<path id=\"map-unknown-" + T.name + "\" transform=\"" + m + "\" " + fill(col::kUnknown) + " d=\"" +
            layer_path(L, 2) + "\"/>\n");
  if (L.occupied > 0)
    svg.raw("<path id=\"map-occupied-" + T.name + "\" transform=\"" + m + "\" " + fill(col::kOccupied) + " d=\"" +
            layer_path(L, 1) + "\"/>\n");
}

//! The route's footprint corridor and, after replanning, the corridor of the route followed in the end (from
//! where the last successful replan began).
void draw_corridors(Svg& svg, const PanelTransform& T, const RunView& r, const Pts& route) {
  const std::string band = "stroke-opacity=\"0.35\" stroke-linecap=\"round\" stroke-linejoin=\"round\"";
  if (!r.route.empty() && r.footprint && *r.footprint > 0.0) {
    Pts corridor = route;
    if (!r.herd0.empty()) corridor.insert(corridor.begin(), T.project(centroid(r.herd0)));
    if (corridor.size() == 1) corridor.push_back(corridor[0]);
    svg.polyline(corridor, stroke(col::kCorridor, 2.0 * *r.footprint * T.scale, band));
  }
  if (r.final_route.empty()) return;
  std::optional<double> fp = r.footprint;
  Pts corridor;
  for (const auto& e : r.replans)
    if (e.status == "exact") {
      if (e.footprint) fp = e.footprint;
      corridor = {T.project(e.position)};
    }
  for (const auto& w : r.final_route) corridor.push_back(T.project(w));
  if (fp && *fp > 0.0 && corridor.size() >= 2)
    svg.polyline(corridor, stroke(col::kCorridor, 2.0 * *fp * T.scale, band));
}

//! Route line (under the trajectories, so that the herd's path shows where it follows the route), from the herd's
//! start (a skipped plan lists only what follows it); the route after replanning dashed.
void draw_route_lines(Svg& svg, const PanelTransform& T, const RunView& r, const Pts& route) {
  Pts line = route;
  if (!r.herd0.empty() && !line.empty()) {
    const auto s0 = T.project(centroid(r.herd0));
    if (std::hypot(s0[0] - line[0][0], s0[1] - line[0][1]) > 0.5) line.insert(line.begin(), s0);
  }
  if (line.size() >= 2)
    svg.polyline(line, stroke(col::kRoute, 2.0, std::string("stroke-linejoin=\"round\"") +
                                                    (r.plan_status == "skipped" && r.route.size() == 1
                                                         ? " stroke-dasharray=\"8 4\" stroke-opacity=\"0.7\""
                                                         : "")));
  Pts fr;
  for (const auto& w : r.final_route) fr.push_back(T.project(w));
  svg.polyline(fr, stroke(col::kRoute, 1.5, "stroke-dasharray=\"3 3\" stroke-linejoin=\"round\""));
}

//! Herder paths, each sheep's path (2 to 50 sheep), the offset point's path (dashed), the herd centre's path.
void draw_trajectories(Svg& svg, const PanelTransform& T, const PanelContent& C) {
  const RunView& r = *C.run;
  const std::size_t m_herders = r.herders.empty() ? 0 : r.herders[0].size();
  for (std::size_t j = 0; j < m_herders; ++j) {
    Pts pts;
    for (auto k : C.idx) pts.push_back(T.project(r.herders[k][j]));
    svg.polyline(pts, stroke(col::kHerders, 1.0, "stroke-opacity=\"0.8\" stroke-linejoin=\"round\""));
  }
  const std::size_t n_sheep = r.herd[0].size();
  if (n_sheep > 1 && n_sheep <= 50) {
    for (std::size_t i = 0; i < n_sheep; ++i) {
      Pts pts;
      for (auto k : C.idx)
        if (i < r.herd[k].size()) pts.push_back(T.project(r.herd[k][i]));
      svg.polyline(pts, stroke(col::kHerd, 0.8, "stroke-opacity=\"0.45\" stroke-linejoin=\"round\""));
    }
  }
  if (!r.offset_point.empty()) {
    Pts pts;
    for (auto k : C.idx) pts.push_back(T.project(r.offset_point[k]));
    svg.polyline(pts, stroke(col::kOffset, 1.2, "stroke-dasharray=\"4 3\" stroke-linejoin=\"round\""));
  }
  Pts pts;
  for (auto k : C.idx) pts.push_back(T.project(centroid(r.herd[k])));
  svg.polyline(pts, stroke(col::kHerd, 2.2, "stroke-linejoin=\"round\" stroke-linecap=\"round\""));
}

//! Moving obstacles: each one's path over the samples (dotted) and its disc at the last sample, with its index.
void draw_moving(Svg& svg, const PanelTransform& T, const PanelContent& C) {
  const RunView& r = *C.run;
  if (r.moving.empty() || C.idx.empty()) return;
  const std::size_t last = r.moving.size() - 1;
  for (std::size_t i = 0; i < r.moving_radius.size() && i < r.moving[last].size(); ++i) {
    Pts pts;
    for (auto k : C.idx) pts.push_back(T.project(r.moving[k][i]));
    svg.polyline(pts, stroke(col::kMoving, 1.2, "stroke-dasharray=\"1 3\" stroke-linecap=\"round\""));
    const auto p = T.project(r.moving[last][i]);
    svg.circle(p[0], p[1], std::max(2.0, r.moving_radius[i] * T.scale),
               fill(col::kMoving, "fill-opacity=\"0.35\" " + stroke(col::kMoving, 1.2)));
    svg.text(p[0] + 4, p[1] - 4, std::to_string(i),
             "font-size=\"9\" stroke=\"#ffffff\" stroke-width=\"2\" paint-order=\"stroke\"");
  }
}

//! On top of the trajectories: waypoints, replanning events, the goal ball (tolerance filled, offset as a dashed
//! ring where the herd centre ends), the bottleneck of a failed plan, the starts.
void draw_markers(Svg& svg, const PanelTransform& T, const RunView& r, const Pts& route) {
  for (const auto& w : route) svg.circle(w[0], w[1], 4.5, fill(col::kRoute));
  for (const auto& e : r.replans) {
    const auto p = T.project(e.position);
    svg.raw("<path d=\"M" + num(p[0]) + " " + num(p[1] - 7) + "l7 7l-7 7l-7 -7z\" " +
            fill(col::kBackground, stroke(col::kRoute, 2)) + "/>\n");
    svg.text(p[0] + 9, p[1] + 4,
             "replan" + (std::isfinite(e.t) ? " " + num(e.t, 1) + " s" : std::string()) +
                 (e.status.empty() ? "" : " (" + e.status + ")"),
             "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
  }
  const auto g = T.project(r.goal);
  if (r.offset > 0.0)
    svg.circle(g[0], g[1], r.offset * T.scale,
               std::string("fill=\"none\" ") + stroke(col::kGoal, 1.5, "stroke-dasharray=\"5 3\""));
  svg.circle(g[0], g[1], std::max(4.0, r.tolerance * T.scale),
             fill(col::kGoal, "fill-opacity=\"0.6\" " + stroke(col::kGoal, 1.5)));
  if (r.bottleneck) {
    const auto b = T.project(*r.bottleneck);
    svg.line(b[0] - 7, b[1] - 7, b[0] + 7, b[1] + 7, stroke(col::kRoute, 3));
    svg.line(b[0] - 7, b[1] + 7, b[0] + 7, b[1] - 7, stroke(col::kRoute, 3));
  }
  const std::size_t stride = (r.herd0.size() + 199) / 200;  // at most 200 start squares, spread over the herd
  for (std::size_t i = 0; i < r.herd0.size(); i += std::max<std::size_t>(1, stride)) {
    const auto p = T.project(r.herd0[i]);
    svg.rect(p[0] - 4.5, p[1] - 4.5, 9, 9, std::string("fill=\"none\" ") + stroke(col::kHerd, 1.8));
  }
  for (const auto& h : r.herders0) {
    const auto p = T.project(h);
    svg.circle(p[0], p[1], 5, std::string("fill=\"none\" ") + stroke(col::kHerders, 1.8));
  }
}

//! Time marks on the herd centre (labelled where there is room) and on the herders.
void draw_time_marks(Svg& svg, const PanelTransform& T, const PanelContent& C) {
  const RunView& r = *C.run;
  Pts labelled;
  for (auto k : C.mark_idx) {
    if (!r.herders.empty())
      for (const auto& h : r.herders[k]) {
        const auto p = T.project(h);
        svg.circle(p[0], p[1], 1.8, fill(col::kInk));
      }
    const auto c = T.project(centroid(r.herd[k]));
    svg.circle(c[0], c[1], 3.0, fill(col::kInk, stroke(col::kBackground, 0.8)));
    // Label a mark only when it is clear of the labels already placed.
    const bool crowded = std::any_of(labelled.begin(), labelled.end(), [&](const std::array<double, 2>& q) {
      return std::abs(q[0] - c[0]) < 30.0 && std::abs(q[1] - c[1]) < 13.0;
    });
    if (crowded) continue;
    labelled.push_back(c);
    svg.text(c[0] + 5, c[1] - 5, num(r.t[k], 1) + " s",
             "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
  }
}

//! The last sample: control ring around the herd centre, spokes to the herders, sheep and herders as discs.
void draw_final_formation(Svg& svg, const PanelTransform& T, const RunView& r) {
  const std::size_t last = r.t.size() - 1;
  const auto cp = T.project(centroid(r.herd[last]));
  if (r.control_radius > 0.0)
    svg.circle(cp[0], cp[1], r.control_radius * T.scale,
               "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"2 2\"");
  if (!r.herders.empty())
    for (const auto& h : r.herders[last]) {
      const auto p = T.project(h);
      svg.line(cp[0], cp[1], p[0], p[1], "stroke=\"#555555\" stroke-width=\"0.8\"");
    }
  for (std::size_t i = 0; i < r.herd[last].size() && i < 500; ++i) {
    const auto p = T.project(r.herd[last][i]);
    svg.circle(p[0], p[1], 4.0, fill(col::kHerd, stroke(col::kInk, 0.8)));
  }
  if (!r.herders.empty())
    for (const auto& h : r.herders[last]) {
      const auto p = T.project(h);
      svg.circle(p[0], p[1], 4.0, fill(col::kHerders, stroke(col::kInk, 0.8)));
    }
}

//! 3-D views are titled with the slab their obstacles come from.
void draw_view_title(Svg& svg, const PanelTransform& T, const PanelContent& C) {
  if (T.name == "map") return;
  std::string title = T.name == "top" ? "top view (x-y)" : "side view (x-z)";
  if (C.map && C.map->loaded) {
    const auto& sl = C.map->slabs[T.name == "top" ? 0 : 1];
    if (std::isfinite(sl[0]) && std::isfinite(sl[1]))
      title += ", obstacles with " + std::string(T.name == "top" ? "z" : "y") + " in [" + fixed(sl[0], 2) + ", " +
               fixed(sl[1], 2) + "] m";
    else
      title += ", all obstacles projected";
  }
  svg.text(T.left, T.top - 8, title, "font-size=\"12\" font-weight=\"bold\"");
}

}  // namespace

void draw_panel(Svg& svg, const PanelTransform& T, const PanelContent& C, int panel_no) {
  const RunView& r = *C.run;
  Pts route;
  for (const auto& w : r.route) route.push_back(T.project(w));
  begin_panel(svg, T, panel_no);
  draw_map_cells(svg, T, C);
  draw_corridors(svg, T, r, route);
  draw_route_lines(svg, T, r, route);
  if (!r.t.empty()) draw_trajectories(svg, T, C);
  draw_markers(svg, T, r, route);
  if (!r.t.empty()) {
    draw_time_marks(svg, T, C);
    draw_final_formation(svg, T, r);
    draw_moving(svg, T, C);
  }
  svg.raw("</g>\n");
  draw_axes(svg, T, axis_name(T.axis_u) + " [m]", axis_name(T.axis_v) + " [m]");
  draw_scale_bar(svg, T);
  draw_view_title(svg, T, C);
}

}  // namespace herd::render::detail
