// Internal: charts against time or a swept parameter. The generic line chart, the time series of a result
// (||p||, clearances, distance from the route), and the batch charts (success rate, ||p||(t) curves, table).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/batch_data.h"
#include "render/map_layers.h"
#include "herd/render/render.h"
#include "render/run_view.h"
#include "render/svg_writer.h"

namespace herd::render::detail {

//! One curve; non-finite y values break it.
struct Series {
  std::string label;  //!< "" = not in the legend
  RenderColor color;
  std::string dash;   //!< "" = solid
  std::vector<double> x, y;
  double width{1.5};
  double opacity{1.0};
};

//! A dashed horizontal reference line.
struct HLine {
  double y;
  std::string label;
  RenderColor color;
};

//! The plot area of a chart [px].
struct ChartBox {
  double left, top, width, height;
};

//! A chart of curves with its own axes and grid; y from min(0, data) to max(data, hlines) plus 5 %.
void draw_chart(Svg& svg, const ChartBox& B, const std::string& title, const std::string& x_label,
                const std::string& y_label, const std::vector<Series>& series, bool legend,
                const std::vector<HLine>& hlines = {});

//! The time panel of a result: ||p||, clearance per sample (from the result, or computed from the map at the
//! drawn samples), distance from the route; dashed goal and corridor tolerances. `idx`: samples drawn.
void draw_run_chart(Svg& svg, const ChartBox& B, const RunView& r, const MapData& map,
                    const std::vector<std::size_t>& idx, const RenderOptions& opt);

//! Layout of a batch picture [px].
struct BatchLayout {
  double left{90.0}, top{104.0}, cw{600.0}, ch{320.0};
  double curves_top{0.0}, table_top{0.0}, width{0.0}, height{0.0};
};
BatchLayout batch_layout(const BatchData& b);

//! Success rate per setting with Wilson 95 % intervals against the first swept key; a legend for several series.
void draw_success_chart(Svg& svg, const BatchLayout& L, const BatchData& b);
//! ||p||(t) curves (at most opt.max_curves, spread over the settings) and their legend by setting.
void draw_curves_chart(Svg& svg, const BatchLayout& L, const BatchData& b, const RenderOptions& opt);
//! One row per setting (at most 24): trials, success rate, interval, median time to goal.
void draw_batch_table(Svg& svg, const BatchLayout& L, const BatchData& b);

}  // namespace herd::render::detail
