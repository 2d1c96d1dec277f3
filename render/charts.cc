// Charts: generic line chart, the time series of a result, the batch charts.
#include "render/charts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "herd/mission/statistics.h"
#include "render/panels.h"

namespace herd::render::detail {
namespace col = render_colors;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------------------------
// Generic line chart

namespace {

//! Data range of a chart: x over the finite points, y from min(0, data) to max(data, hlines) plus 5 %.
struct ChartRange {
  double x0, x1, y0, y1;
  double px(const ChartBox& B, double x) const { return B.left + (x - x0) / (x1 - x0) * B.width; }
  double py(const ChartBox& B, double y) const { return B.top + B.height - (y - y0) / (y1 - y0) * B.height; }
};

ChartRange chart_range(const std::vector<Series>& series, const std::vector<HLine>& hlines) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double x0 = kInf, x1 = -kInf, y0 = 0.0, y1 = -kInf;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  for (const auto& h : hlines) y1 = std::max(y1, h.y);
  if (!(x0 < x1)) {
    x0 = 0.0;
    x1 = std::isfinite(x1) && x1 > 0 ? x1 : 1.0;
  }
  if (!(y1 > y0)) y1 = y0 + 1.0;
  y1 += 0.05 * (y1 - y0);
  return {x0, x1, y0, y1};
}

void draw_grid(Svg& svg, const ChartBox& B, const ChartRange& R) {
  const double xs = nice_step(R.x1 - R.x0, B.width / 80.0), ys = nice_step(R.y1 - R.y0, B.height / 40.0);
  for (double x : ticks(R.x0, R.x1, xs)) {
    svg.line(R.px(B, x), B.top, R.px(B, x), B.top + B.height, stroke(col::kGrid, 1));
    svg.text(R.px(B, x), B.top + B.height + 16, fixed(x, decimals_for(xs)), "text-anchor=\"middle\" font-size=\"11\"");
  }
  for (double y : ticks(R.y0, R.y1, ys)) {
    svg.line(B.left, R.py(B, y), B.left + B.width, R.py(B, y), stroke(col::kGrid, 1));
    svg.text(B.left - 6, R.py(B, y) + 4, fixed(std::abs(y) < ys * 1e-6 ? 0.0 : y, decimals_for(ys)),
             "text-anchor=\"end\" font-size=\"11\"");
  }
  if (R.y0 < 0.0) svg.line(B.left, R.py(B, 0.0), B.left + B.width, R.py(B, 0.0), stroke(col::kInk, 1));
}

//! Reference lines and curves, clipped to the plot area.
void draw_curves(Svg& svg, const ChartBox& B, const ChartRange& R, const std::vector<Series>& series,
                 const std::vector<HLine>& hlines) {
  const std::string id = "clip-chart-" + num(B.left) + "-" + num(B.top);
  svg.raw("<clipPath id=\"" + id + "\"><rect x=\"" + num(B.left) + "\" y=\"" + num(B.top) + "\" width=\"" +
          num(B.width) + "\" height=\"" + num(B.height) + "\"/></clipPath>\n");
  svg.raw("<g clip-path=\"url(#" + id + ")\">\n");
  for (const auto& h : hlines)
    svg.line(B.left, R.py(B, h.y), B.left + B.width, R.py(B, h.y), stroke(h.color, 1.2, "stroke-dasharray=\"6 4\""));
  for (const auto& s : series) {
    const std::string attrs = stroke(s.color, s.width,
                                     (s.dash.empty() ? std::string() : "stroke-dasharray=\"" + s.dash + "\" ") +
                                         "stroke-linejoin=\"round\"" +
                                         (s.opacity < 1.0 ? " stroke-opacity=\"" + num(s.opacity, 2) + "\"" : ""));
    std::vector<std::array<double, 2>> pts;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        svg.polyline(pts, attrs);
        pts.clear();
        continue;
      }
      pts.push_back({R.px(B, s.x[i]), R.py(B, s.y[i])});
    }
    svg.polyline(pts, attrs);
  }
  svg.raw("</g>\n");
}

void draw_chart_legend(Svg& svg, const ChartBox& B, const std::vector<Series>& series,
                       const std::vector<HLine>& hlines) {
  double yy = B.top + 14;
  const double lx = B.left + B.width - 226;
  std::size_t shown = 0;
  for (const auto& s : series)
    if (!s.label.empty()) ++shown;
  for (const auto& h : hlines)
    if (!h.label.empty()) ++shown;
  if (shown == 0) return;
  svg.rect(lx - 8, B.top + 4, 232, 8 + 16.0 * static_cast<double>(shown),
           "fill=\"#ffffff\" fill-opacity=\"0.9\" stroke=\"#999999\" stroke-width=\"0.5\"");
  for (const auto& s : series) {
    if (s.label.empty()) continue;
    svg.line(lx, yy - 4, lx + 22, yy - 4,
             stroke(s.color, 2, s.dash.empty() ? "" : "stroke-dasharray=\"" + s.dash + "\""));
    svg.text(lx + 28, yy, s.label, "font-size=\"11\"");
    yy += 16;
  }
  for (const auto& h : hlines) {
    if (h.label.empty()) continue;
    svg.line(lx, yy - 4, lx + 22, yy - 4, stroke(h.color, 1.2, "stroke-dasharray=\"6 4\""));
    svg.text(lx + 28, yy, h.label, "font-size=\"11\"");
    yy += 16;
  }
}

}  // namespace

void draw_chart(Svg& svg, const ChartBox& B, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::vector<Series>& series, bool legend,
                const std::vector<HLine>& hlines) {
  const ChartRange R = chart_range(series, hlines);
  svg.text(B.left, B.top - 8, title, "font-size=\"13\" font-weight=\"bold\"");
  svg.rect(B.left, B.top, B.width, B.height, "fill=\"#ffffff\" stroke=\"none\"");
  draw_grid(svg, B, R);
  draw_curves(svg, B, R, series, hlines);
  svg.rect(B.left, B.top, B.width, B.height, std::string("fill=\"none\" ") + stroke(col::kInk, 1));
  svg.text(B.left + B.width / 2, B.top + B.height + 32, x_label, "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = B.top + B.height / 2;
  svg.text(B.left - 46, yc, y_label,
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(B.left - 46) + " " + num(yc) +
               ")\"");
  if (legend) draw_chart_legend(svg, B, series, hlines);
}

// ---------------------------------------------------------------------------------------------------------------
// Time series of a result

namespace {

//! Clearance of the herd and of the herders (nearest body, minus its radius) from the map, at the drawn samples.
void add_map_clearance(const RunView& r, const MapData& map, const std::vector<std::size_t>& idx,
                       const std::vector<double>& tt, std::vector<Series>* series) {
  Series sh{"herd clearance (from map)", col::kHerd, "", tt, {}};
  Series sd{"herder clearance (from map)", col::kHerders, "", tt, {}};
  for (auto k : idx) {
    double mh = std::numeric_limits<double>::infinity(), md = mh;
    for (const auto& p : r.herd[k]) mh = std::min(mh, map.world->clearance({p[0], p[1], p[2]}) - r.herd_body);
    if (!r.herders.empty())
      for (const auto& p : r.herders[k]) md = std::min(md, map.world->clearance({p[0], p[1], p[2]}) - r.herder_body);
    sh.y.push_back(std::isfinite(mh) ? mh : kNaN);
    sd.y.push_back(std::isfinite(md) ? md : kNaN);
  }
  series->push_back(std::move(sh));
  if (!r.herders.empty()) series->push_back(std::move(sd));
}

}  // namespace

void draw_run_chart(Svg& svg, const ChartBox& B, const RunView& r, const MapData& map,
                    const std::vector<std::size_t>& idx, const RenderOptions& opt) {
  std::vector<Series> series;
  std::vector<double> tt;
  for (auto k : idx) tt.push_back(r.t[k]);
  if (!r.offset_distance.empty()) {
    Series s{"||p|| (offset_distance)", col::kOffset, "", tt, {}};
    for (auto k : idx) s.y.push_back(r.offset_distance[k]);
    series.push_back(std::move(s));
  }
  const RenderColor clr_colors[] = {col::kHerd, col::kHerders, col::kRoute, col::kOccupied};
  std::size_t ci = 0;
  for (const auto& [label, vals] : r.clearance) {
    Series s{label, clr_colors[ci++ % 4], "", tt, {}};
    for (auto k : idx) s.y.push_back(vals[k]);
    series.push_back(std::move(s));
  }
  if (r.clearance.empty() && map.loaded && opt.map_clearance) add_map_clearance(r, map, idx, tt, &series);
  const bool with_clearance = std::any_of(series.begin(), series.end(), [](const Series& x) {
    return x.label.find("clearance") != std::string::npos;
  });
  std::string title = std::string(r.offset_distance.empty() ? "" : "||p||, ") + (with_clearance ? "clearance, " : "") +
                      (r.route_deviation.empty() ? "" : "distance from the route, ");
  title = title.empty() ? "over time" : title.substr(0, title.size() - 2) + " over time";
  if (!r.route_deviation.empty()) {
    Series s{"distance from the route", col::kRoute, "5 3", tt, {}};
    s.width = 1.2;
    for (auto k : idx) s.y.push_back(r.route_deviation[k]);
    series.push_back(std::move(s));
  }
  std::vector<HLine> hl;
  if (r.tolerance > 0.0) hl.push_back({r.tolerance, "goal tolerance", col::kGoal});
  if (!r.route_deviation.empty() && r.corridor_tolerance && *r.corridor_tolerance > 0.0)
    hl.push_back({*r.corridor_tolerance, "corridor tolerance", col::kRoute});
  draw_chart(svg, B, title, "time t [s]", "distance [m]", series, true, hl);
}

// ---------------------------------------------------------------------------------------------------------------
// Batch charts

BatchLayout batch_layout(const BatchData& b) {
  BatchLayout L;
  const double table_rows = static_cast<double>(std::min<std::size_t>(b.groups.size(), 24));
  L.curves_top = L.top + L.ch + 90.0;
  L.table_top = b.any_curves ? L.curves_top + L.ch + 70.0 : L.top + L.ch + 70.0;
  L.width = L.left + L.cw + 300.0;
  L.height = L.table_top + 40.0 + 16.0 * table_rows + 30.0;
  return L;
}

namespace {

RenderColor series_color(const BatchData& b, std::size_t si) {
  return b.series_labels.size() == 1 ? col::kSuccess : col::kSeries[si % 10];
}

//! Pixel mapping of the success chart: x of a group (series dodged sideways), y of a rate.
struct SuccessAxes {
  const BatchLayout& L;
  const BatchData& b;
  double x0{0.0}, x1{1.0};

  SuccessAxes(const BatchLayout& layout, const BatchData& batch) : L(layout), b(batch) {
    if (!b.numeric) return;
    x0 = b.xvals.front().get<double>();
    x1 = b.xvals.back().get<double>();
    const double padx = 0.06 * (x1 - x0);
    x0 -= padx;
    x1 += padx;
  }
  double gx(std::size_t g) const {
    const nlohmann::json v = b.param(g, b.xkey);
    const double ns = static_cast<double>(b.series_labels.size());
    // Series side by side, so that their bars do not hide each other.
    const double dodge = (static_cast<double>(b.series_index(g)) - (ns - 1.0) / 2.0) * std::min(10.0, 60.0 / ns);
    if (b.numeric) return L.left + (v.get<double>() - x0) / (x1 - x0) * L.cw + dodge;
    const auto i = static_cast<double>(std::find(b.xvals.begin(), b.xvals.end(), v) - b.xvals.begin());
    return L.left + (i + 0.5) / static_cast<double>(b.xvals.size()) * L.cw + dodge;
  }
  double gy(double rate) const { return L.top + L.ch - rate * L.ch; }
};

void draw_success_axes(Svg& svg, const SuccessAxes& A) {
  const BatchLayout& L = A.L;
  const BatchData& b = A.b;
  svg.text(L.left, L.top - 8, "Success rate", "font-size=\"13\" font-weight=\"bold\"");
  for (int pct = 0; pct <= 100; pct += 20) {
    svg.line(L.left, A.gy(pct / 100.0), L.left + L.cw, A.gy(pct / 100.0), stroke(col::kGrid, 1));
    svg.text(L.left - 6, A.gy(pct / 100.0) + 4, std::to_string(pct), "text-anchor=\"end\" font-size=\"11\"");
  }
  const double bottom = L.top + L.ch;
  if (b.numeric) {
    const double xs = nice_step(A.x1 - A.x0, L.cw / 90.0);
    for (double x : ticks(A.x0, A.x1, xs)) {
      const double px = L.left + (x - A.x0) / (A.x1 - A.x0) * L.cw;
      svg.line(px, bottom, px, bottom + 5, stroke(col::kInk, 1));
      svg.text(px, bottom + 18, fixed(std::abs(x) < xs * 1e-6 ? 0.0 : x, decimals_for(xs)),
               "text-anchor=\"middle\" font-size=\"11\"");
    }
  } else {
    const bool rotate = b.xvals.size() > 6;
    for (std::size_t i = 0; i < b.xvals.size(); ++i) {
      const double px = L.left + (static_cast<double>(i) + 0.5) / static_cast<double>(b.xvals.size()) * L.cw;
      const std::string label = b.xkey.empty() ? std::string("all trials") : shorten(value_text(b.xvals[i]), 24);
      if (rotate)
        svg.text(px, bottom + 14, label,
                 "text-anchor=\"end\" font-size=\"10\" transform=\"rotate(-30 " + num(px) + " " + num(bottom + 14) +
                     ")\"");
      else
        svg.text(px, bottom + 18, label, "text-anchor=\"middle\" font-size=\"11\"");
    }
  }
  if (!b.xkey.empty())
    svg.text(L.left + L.cw / 2, bottom + (!b.numeric && b.xvals.size() > 6 ? 60 : 36), b.xkey,
             "text-anchor=\"middle\" font-size=\"12\"");
  const double yc = L.top + L.ch / 2;
  svg.text(L.left - 50, yc, "success rate [%]",
           "text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(L.left - 50) + " " + num(yc) +
               ")\"");
}

//! Lines joining each series, then per setting the interval bar and the rate marker (labelled k/n for one series).
void draw_success_marks(Svg& svg, const SuccessAxes& A) {
  const BatchData& b = A.b;
  for (std::size_t si = 0; si < b.series_labels.size(); ++si) {
    std::vector<std::array<double, 2>> pts;
    for (auto g : b.order)
      if (b.series_index(g) == si)
        pts.push_back({A.gx(g), A.gy(static_cast<double>(b.groups[g].ok) / static_cast<double>(b.groups[g].n))});
    svg.polyline(pts, stroke(series_color(b, si), 1.5, "stroke-opacity=\"0.6\""));
  }
  for (std::size_t g = 0; g < b.groups.size(); ++g) {
    const mission::Interval wi = mission::wilson_interval(b.groups[g].ok, b.groups[g].n);
    const double px = A.gx(g);
    const double rate = static_cast<double>(b.groups[g].ok) / static_cast<double>(b.groups[g].n);
    svg.line(px, A.gy(wi.lo), px, A.gy(wi.hi), stroke(col::kInk, 1.5));
    svg.line(px - 4, A.gy(wi.lo), px + 4, A.gy(wi.lo), stroke(col::kInk, 1.5));
    svg.line(px - 4, A.gy(wi.hi), px + 4, A.gy(wi.hi), stroke(col::kInk, 1.5));
    svg.circle(px, A.gy(rate), 5, fill(series_color(b, b.series_index(g)), stroke(col::kInk, 0.8)));
    if (b.series_labels.size() == 1)
      svg.text(px + 7, rate > 0.9 ? A.gy(rate) + 16 : A.gy(rate) - 6,
               std::to_string(b.groups[g].ok) + "/" + std::to_string(b.groups[g].n),
               "font-size=\"10\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"");
  }
}

}  // namespace

void draw_success_chart(Svg& svg, const BatchLayout& L, const BatchData& b) {
  const SuccessAxes A(L, b);
  draw_success_axes(svg, A);
  draw_success_marks(svg, A);
  if (b.series_labels.size() > 1) {
    std::vector<LegendEntry> legend;
    for (std::size_t si = 0; si < b.series_labels.size() && si < 16; ++si)
      legend.push_back({LegendEntry::kDot, series_color(b, si), shorten(b.series_labels[si], 30)});
    draw_legend(svg, L.left + L.cw + 30, L.top, "Series", legend);
  }
  svg.rect(L.left, L.top, L.cw, L.ch, std::string("fill=\"none\" ") + stroke(col::kInk, 1));
}

void draw_curves_chart(Svg& svg, const BatchLayout& L, const BatchData& b, const RenderOptions& opt) {
  std::vector<Series> series;
  std::vector<std::size_t> per_group(b.groups.size(), 0);
  std::size_t drawn = 0, with_curves = 0;
  for (const auto& tr : b.trials) {
    if (tr.t.empty()) continue;
    ++with_curves;
    const std::size_t g = b.group_index.at(tr.group);
    // Spread the bounded number of curves over the groups.
    const std::size_t cap = std::max<std::size_t>(1, opt.max_curves / b.groups.size());
    if (per_group[g] >= cap || drawn >= opt.max_curves) continue;
    ++per_group[g];
    ++drawn;
    Series s{"", b.groups.size() == 1 ? col::kOffset : col::kSeries[b.rank[g] % 10], "", {}, {}};
    s.width = 1.0;
    s.opacity = 0.5;
    for (auto k : downsample(tr.t.size(), std::min<std::size_t>(opt.max_points, 400))) {
      s.x.push_back(tr.t[k]);
      s.y.push_back(tr.od[k]);
    }
    series.push_back(std::move(s));
  }
  draw_chart(svg, {L.left, L.curves_top, L.cw, L.ch},
             "||p||(t): " + std::to_string(drawn) + " of " + std::to_string(with_curves) + " trials with samples",
             "time t [s]", "||p|| [m]", series, false);
  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < b.order.size() && i < 20; ++i)
    legend.push_back({LegendEntry::kLine, b.groups.size() == 1 ? col::kOffset : col::kSeries[i % 10],
                      shorten(b.groups[b.order[i]].label, 30)});
  draw_legend(svg, L.left + L.cw + 30, L.curves_top, "Curves by setting", legend);
}

void draw_batch_table(Svg& svg, const BatchLayout& L, const BatchData& b) {
  const double left = L.left;
  double ty = L.table_top;
  svg.text(left, ty, "setting", "font-size=\"12\" font-weight=\"bold\"");
  svg.text(left + 330, ty, "trials", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 420, ty, "success", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 560, ty, "95 % interval", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  svg.text(left + 720, ty, "median time to goal", "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  ty += 18;
  for (std::size_t i = 0; i < b.order.size() && i < 24; ++i) {
    const Group& g = b.groups[b.order[i]];
    const mission::Interval wi = mission::wilson_interval(g.ok, g.n);
    std::string med = "-";
    if (!g.ttg.empty()) {
      std::vector<double> ttg = g.ttg;
      std::sort(ttg.begin(), ttg.end());
      const std::size_t h = ttg.size() / 2;
      med = fixed(ttg.size() % 2 ? ttg[h] : 0.5 * (ttg[h - 1] + ttg[h]), 2) + " s";
    }
    svg.text(left, ty, shorten(g.label, 48), "font-size=\"11\"");
    svg.text(left + 330, ty, std::to_string(g.n), "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 420, ty, fixed(100.0 * static_cast<double>(g.ok) / static_cast<double>(g.n), 1) + " %",
             "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 560, ty, "[" + fixed(100.0 * wi.lo, 1) + ", " + fixed(100.0 * wi.hi, 1) + "] %",
             "font-size=\"11\" text-anchor=\"end\"");
    svg.text(left + 720, ty, med, "font-size=\"11\" text-anchor=\"end\"");
    ty += 16;
  }
  if (b.order.size() > 24)
    svg.text(left, ty, "... " + std::to_string(b.order.size() - 24) + " more settings", "font-size=\"11\"");
}

}  // namespace herd::render::detail
