// Internal: the map panels of a result picture (2-D map, or 3-D top and side views): their layout, what each
// shows (map layers, corridor, route, trajectories, markers, final formation), axes, scale bar and the legend.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "render/map_layers.h"
#include "herd/render/render.h"
#include "render/run_view.h"
#include "render/svg_writer.h"

namespace herd::render::detail {

//! One row of a legend box: a swatch of some kind and its label.
struct LegendEntry {
  enum Kind { kLine, kDashed, kBand, kDot, kRing, kBox, kSquare, kCross, kDiamond } kind;
  RenderColor color;
  std::string label;
};

//! A legend box at (x, y) (230 px wide); returns its height [px].
double draw_legend(Svg& svg, double x, double y, const std::string& title, const std::vector<LegendEntry>& entries);

//! The legend of a result picture: what the map panels show, in drawing order.
std::vector<LegendEntry> run_legend(const RunView& r, const MapData& map);

//! The framed world region of the panels: everything drawn (and the map unless crop_to_run), padded.
Extent panel_extent(const RunView& r, const MapData& map, const RenderOptions& opt);

//! Panels at (left, top): "map" in 2-D; "top" and "side" in 3-D, stacked or side by side, whichever gives the
//! larger scale. The same scale on every axis.
std::vector<PanelTransform> layout_panels(int dim, const Extent& ext, double left, double top);

//! What every panel of one picture draws.
struct PanelContent {
  const RunView* run{nullptr};
  const MapData* map{nullptr};
  const Layer* layer{nullptr};        //!< this panel's map layer (may be null)
  std::vector<std::size_t> idx;       //!< sample indices drawn
  std::vector<std::size_t> mark_idx;  //!< sample indices of the time marks
};

//! One map panel: everything a run shows, projected onto the axes of T, then its axes, scale bar and title.
void draw_panel(Svg& svg, const PanelTransform& T, const PanelContent& C, int panel_no);

}  // namespace herd::render::detail
