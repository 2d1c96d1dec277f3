// The picture of a `herd compare` table: one row per cell, the success rate under both rules as bars with their
// Wilson 95 % intervals, and the median time to goal.
#include <algorithm>

#include "herd/core/error.h"
#include "herd/mission/records.h"
#include "herd/render/render.h"
#include "render/svg_writer.h"

namespace herd::render {
namespace {
using detail::fill;
using detail::fixed;
using detail::stroke;
using detail::xml_escape;
using nlohmann::json;

constexpr double kLeft = 300.0, kBarWidth = 400.0, kRow = 34.0, kTop = 70.0;

// A success rate of row `i` as {rate, lo, hi}, checked.
std::array<double, 3> rate_of(const mission::SuccessRate& s, const char* key, std::size_t i, const std::string& source) {
  const std::string path = "rows[" + std::to_string(i) + "]." + key;
  if (s.wilson95.size() != 2) throw InputError(source, path, "expected {\"rate\": r, \"wilson95\": [lo, hi]}");
  const double r = s.rate, lo = s.wilson95[0], hi = s.wilson95[1];
  if (!(r >= 0.0 && r <= 1.0 && lo <= r + 1e-9 && r <= hi + 1e-9 && lo >= 0.0 && hi <= 1.0))
    throw InputError(source, path, "rates and interval ends must satisfy 0 <= lo <= rate <= hi <= 1");
  return {r, lo, hi};
}

void bar(detail::Svg& svg, double y, const std::array<double, 3>& r, const RenderColor& c) {
  svg.rect(kLeft, y, kBarWidth * r[0], 10.0, fill(c));
  svg.line(kLeft + kBarWidth * r[1], y + 5.0, kLeft + kBarWidth * r[2], y + 5.0, stroke(render_colors::kInk, 1.0));
  for (double e : {r[1], r[2]})
    svg.line(kLeft + kBarWidth * e, y + 1.0, kLeft + kBarWidth * e, y + 9.0, stroke(render_colors::kInk, 1.0));
}

}  // namespace

RenderedSvg render_compare_svg(const json& table, const std::string& source) {
  if (!table.is_object() || table.value("schema", "") != "herd.compare/1")
    throw InputError(source, "schema", "expected \"herd.compare/1\"");
  if (!table.contains("rows") || !table["rows"].is_array()) throw InputError(source, "rows", "expected an array");
  const json& rows = table["rows"];
  RenderedSvg pic;
  pic.width = kLeft + kBarWidth + 160.0;
  pic.height = kTop + kRow * static_cast<double>(rows.size()) + 40.0;
  detail::Svg svg;
  svg.text(20, 30, "herd compare: " + xml_escape(table.value("experiment", source)), "font-size=\"16\" font-weight=\"bold\"");
  svg.rect(kLeft, 42, 10, 10, fill(render_colors::kSuccess));
  svg.text(kLeft + 14, 51, "success, centre rule", "font-size=\"11\"");
  svg.rect(kLeft + 150, 42, 10, 10, fill(render_colors::kHerders));
  svg.text(kLeft + 164, 51, "success, all-sheep rule (bars: Wilson 95 %)", "font-size=\"11\"");
  for (double x : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    svg.line(kLeft + kBarWidth * x, kTop - 6, kLeft + kBarWidth * x, pic.height - 34, stroke(render_colors::kGrid, 1.0));
    svg.text(kLeft + kBarWidth * x - 10, pic.height - 20, fixed(100.0 * x, 0) + "%", "font-size=\"11\"");
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double y = kTop + kRow * static_cast<double>(i);
    const mission::CompareCell c = mission::compare_cell_from_json(rows[i], source, "rows[" + std::to_string(i) + "].");
    const std::string label = c.scenario + " / " + c.strategy + " / " + c.herd_model;
    svg.text(20, y + 16, xml_escape(detail::shorten(label, 44)), "font-size=\"12\"");
    bar(svg, y, rate_of(c.success_center, "success_center", i, source), render_colors::kSuccess);
    bar(svg, y + 13, rate_of(c.success_all, "success_all", i, source), render_colors::kHerders);
    const std::optional<double>& t = c.time_to_goal_median;
    svg.text(kLeft + kBarWidth + 12, y + 16, t ? "ttg " + fixed(*t, 1) + " s" : "ttg -", "font-size=\"11\"");
  }
  pic.svg = detail::svg_header(pic.width, pic.height, "herd compare") + svg.str() + "</svg>\n";
  return pic;
}

}  // namespace herd::render
