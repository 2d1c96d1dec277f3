// The public entry points of herd::render: a result picture, a batch picture, a file of either.
#include "herd/render/render.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "herd/core/error.h"
#include "herd/mission/io.h"
#include "render/batch_data.h"
#include "render/charts.h"
#include "render/map_layers.h"
#include "render/panels.h"
#include "render/run_view.h"
#include "render/svg_writer.h"

namespace herd::render {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;

// ---------------------------------------------------------------------------------------------------------------
// Result pictures

namespace {

//! Canvas of a result picture: panels at the top left, the legend to their right, the time chart below.
struct ResultLayout {
  double left{80.0}, top{84.0};
  std::vector<PanelTransform> panels;
  double legend_x{0.0};
  double chart_top{0.0}, chart_w{0.0}, chart_h{210.0};
  double width{0.0}, height{0.0};
};

ResultLayout layout_result(const RunView& r, const Extent& ext, std::size_t legend_rows, std::size_t warnings) {
  ResultLayout L;
  if (r.dim == 3) L.top = 100.0;
  const double legend_w = 240.0;
  L.panels = layout_panels(r.dim, ext, L.left, L.top);
  double panels_right = 0.0, panels_bottom = 0.0;
  for (const auto& T : L.panels) {
    panels_right = std::max(panels_right, T.left + T.width());
    panels_bottom = std::max(panels_bottom, T.top + T.height());
  }
  L.legend_x = panels_right + 30.0;
  const double legend_h = 26.0 + 18.0 * static_cast<double>(legend_rows) + 14.0 * (1.0 + static_cast<double>(warnings));
  L.chart_top = std::max(panels_bottom, L.top + legend_h) + 80.0;
  const double chart_w = std::max(560.0, panels_right - L.left);
  L.width = std::max({L.legend_x + legend_w + 20.0, L.left + chart_w + 30.0, 1040.0});
  L.height = !r.t.empty() ? L.chart_top + L.chart_h + 56.0
                          : std::max({panels_bottom + 64.0, L.top + legend_h + 20.0, L.top + 420.0});
  L.chart_w = L.width - L.left - 40.0;
  return L;
}

std::string opt_str(const std::optional<double>& v, int prec, const std::string& unit) {
  return v ? fixed(*v, prec) + unit : "-";
}

//! "simulation: status, time to goal, final goal distance, collisions, min clearance (reason)".
std::string simulation_line(const RunView& r) {
  std::string line = "simulation: ";
  if (!r.has_sim) return line + "none";
  line += r.sim_status.empty() ? "?" : r.sim_status;
  line += ", time to goal " + opt_str(r.time_to_goal, 2, " s") + ", final goal distance " +
          opt_str(r.final_goal_distance, 3, " m");
  if (r.collisions_herd || r.collisions_herders)
    line += ", collisions herd " + opt_str(r.collisions_herd, 0, "") + " / herders " +
            opt_str(r.collisions_herders, 0, "");
  if (r.clear_herd || r.clear_herders)
    line += ", min clearance herd " + opt_str(r.clear_herd, 3, " m") + " / herders " +
            opt_str(r.clear_herders, 3, " m");
  if (!r.sim_reason.empty()) line += " (" + r.sim_reason + ")";
  return line;
}

//! "plan: status, length, footprint radius, min clearance (message or reason); map: ...".
std::string plan_line(const RunView& r, const MapData& map) {
  std::string line = "plan: " + (r.plan_status.empty() ? std::string("-") : r.plan_status);
  if (r.plan_length) line += ", length " + fixed(*r.plan_length, 2) + " m";
  if (r.footprint) line += ", footprint radius " + fixed(*r.footprint, 2) + " m";
  if (r.plan_clearance) line += ", min clearance " + fixed(*r.plan_clearance, 3) + " m";
  if (!r.plan_message.empty()) line += " (" + shorten(r.plan_message, 110) + ")";
  else if (!r.plan_reason.empty()) line += " (" + r.plan_reason + ")";
  const std::string map_name = shorten_front(map.loaded ? map.path : r.map_file, 60);
  line += "; map: " + (map.loaded ? map_name
                       : r.map_file.empty() ? std::string("none (free space)")
                                            : map_name + " (not drawn)");
  return line;
}

// The herd's size; a large herd whose trajectory holds a subset says how many are drawn.
std::string herd_count(const RunView& r) {
  const std::size_t drawn = r.herd.empty() ? r.herd0.size() : r.herd[0].size();
  const std::size_t all = std::max(drawn, r.herd0.size());
  return std::to_string(all) + (drawn < all ? " (" + std::to_string(drawn) + " drawn)" : "");
}

void draw_result_header(Svg& svg, const RunView& r, const MapData& map, const ResultLayout& L,
                        const std::string& title) {
  svg.raw(svg_header(L.width, L.height, "herd render: " + title));
  svg.text(L.left, 26,
           title + " (" + std::to_string(r.dim) + "-D, " +
               herd_count(r) + " sheep, " +
               std::to_string(r.herders.empty() ? r.herders0.size() : r.herders[0].size()) + " herders)",
           "font-size=\"16\" font-weight=\"bold\"");
  svg.text(L.left, 46, shorten(simulation_line(r), 170), "font-size=\"12\"");
  svg.text(L.left, 63, shorten(plan_line(r, map), 170), "font-size=\"12\"");
}

//! The legend, then notes below it: how many samples were drawn, the warnings.
void draw_result_legend(Svg& svg, const ResultLayout& L, const std::vector<LegendEntry>& legend, std::size_t samples,
                        std::size_t drawn, const std::vector<std::string>& warnings) {
  double ly = L.top + draw_legend(svg, L.legend_x, L.top, "Legend", legend) + 16;
  if (drawn < samples) {
    svg.text(L.legend_x, ly, std::to_string(samples) + " samples drawn as " + std::to_string(drawn),
             "font-size=\"10\" fill=\"#555555\"");
    ly += 14;
  }
  for (const auto& w : warnings) {
    svg.text(L.legend_x, ly, "warning: " + shorten(w, 60), "font-size=\"10\" fill=\"#b00000\"");
    ly += 14;
  }
}

}  // namespace

RenderedSvg render_result_svg(const mission::Result& result, const std::string& source, const RenderOptions& opt) {
  const RunView r = make_run_view(result);
  RenderedSvg out;
  MapData map;
  map = load_map(r, source, opt, run_slabs(r, opt), [&](const std::string& w) { out.warnings.push_back(w); });
  const std::vector<LegendEntry> legend = run_legend(r, map);
  const ResultLayout L = layout_result(r, panel_extent(r, map, opt), legend.size(), out.warnings.size());

  PanelContent C;
  C.run = &r;
  C.map = &map;
  C.idx = downsample(r.t.size(), opt.max_points);
  C.mark_idx = time_marks(r.t);

  Svg svg;
  draw_result_header(svg, r, map, L, shorten(r.name.empty() ? fs::path(source).filename().string() : r.name, 80));
  for (std::size_t i = 0; i < L.panels.size(); ++i) {
    C.layer = map.loaded && i < map.layers.size() ? &map.layers[i] : nullptr;
    draw_panel(svg, L.panels[i], C, static_cast<int>(i));
  }
  draw_result_legend(svg, L, legend, r.t.size(), C.idx.size(), out.warnings);
  if (!r.t.empty()) draw_run_chart(svg, {L.left, L.chart_top, L.chart_w, L.chart_h}, r, map, C.idx, opt);
  svg.raw("</svg>\n");
  out.svg = svg.str();
  out.width = L.width;
  out.height = L.height;
  out.panels = L.panels;
  return out;
}

RenderedSvg render_result_svg(const mission::Result& result, const RenderOptions& options) {
  return render_result_svg(result, "", options);
}

// ---------------------------------------------------------------------------------------------------------------
// Batch pictures

RenderedSvg render_batch_svg(const std::vector<json>& lines, const std::string& source, const RenderOptions& opt) {
  const BatchData b = read_batch(lines, source);
  const BatchLayout L = batch_layout(b);
  Svg svg;
  const std::string title = fs::path(source).filename().string();
  svg.raw(svg_header(L.width, L.height, "herd render: " + title));
  std::size_t total_ok = 0;
  for (const auto& g : b.groups) total_ok += g.ok;
  std::string swept;
  for (const auto& k : b.keys) swept += (swept.empty() ? "" : ", ") + k;
  svg.text(L.left, 26, "batch " + title, "font-size=\"16\" font-weight=\"bold\"");
  svg.text(L.left, 46,
           std::to_string(b.trials.size()) + " trials, " + std::to_string(total_ok) + " reached the goal; " +
               std::to_string(b.groups.size()) + " parameter setting" + (b.groups.size() == 1 ? "" : "s") +
               (b.keys.empty() ? "" : " (swept: " + swept + ")"),
           "font-size=\"12\"");
  svg.text(L.left, 63, "success = status reached_goal; bars: Wilson 95 % confidence interval", "font-size=\"12\"");
  draw_success_chart(svg, L, b);
  if (b.any_curves) draw_curves_chart(svg, L, b, opt);
  draw_batch_table(svg, L, b);
  svg.raw("</svg>\n");
  RenderedSvg out;
  out.svg = svg.str();
  out.width = L.width;
  out.height = L.height;
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Files

namespace {

RenderedSvg render_batch_text(const std::string& text, const std::string& path, const RenderOptions& opt) {
  std::size_t partial = 0;
  RenderedSvg out = render_batch_svg(detail::parse_lines(text, path, &partial), path, opt);
  if (partial > 0)
    out.warnings.push_back("line " + std::to_string(partial) + " is cut short (interrupted batch?); skipped");
  return out;
}

//! Several objects, one per line: a batch with another extension.
bool looks_like_lines(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto nl = text.find('\n', first == std::string::npos ? 0 : first);
  return first != std::string::npos && text[first] == '{' && nl != std::string::npos &&
         text.find_first_not_of(" \t\r\n", nl) != std::string::npos;
}

}  // namespace

RenderedSvg render_file_svg(const std::string& path, const RenderOptions& opt) {
  const std::string text = mission::read_text_file(path, "a result JSON or batch JSONL");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".jsonl" || ext == ".ndjson") return render_batch_text(text, path, opt);
  json j;
  try {
    if (mission::json_depth(text) <= mission::kMaxJsonDepth) j = json::parse(text);
    else j = mission::parse_json_text(text, path);  // throws, naming the depth
  } catch (const json::exception& e) {
    if (looks_like_lines(text)) return render_batch_text(text, path, opt);
    throw InputError(path, "", std::string("malformed JSON (") + e.what() + ")");
  }
  const bool batch_header = j.is_object() && j.contains("schema") && j["schema"].is_string() &&
                            j["schema"].get<std::string>().rfind("herd.batch/", 0) == 0;
  if (j.is_object() && (j.contains("trial") || batch_header)) return render_batch_svg({j}, path, opt);
  if (j.is_object() && j.value("schema", "") == "herd.compare/1") return render_compare_svg(j, path);
  return render_result_svg(mission::result_from_json(j, path), path, opt);
}

}  // namespace herd::render
