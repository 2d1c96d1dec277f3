// herd::render: pictures for review. A typed mission result, or the lines of a batch, as one self-contained SVG
// (docs/render.md: layout, colours, projections, where the map comes from).
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "herd/mission/result.h"
#include "herd/render/palette.h"

namespace herd::render {

//! World-to-pixel transform of one map panel. SVG user units are pixels (the root's width/height are in px, so
//! rsvg-convert at its default 96 dpi maps one unit to one raster pixel). World axis `axis_u` runs right,
//! `axis_v` runs up.
struct PanelTransform {
  std::string name;               //!< "map" (2-D), "top" (x-y) or "side" (x-z)
  int axis_u{0};                  //!< world axis shown horizontally (0 = x)
  int axis_v{1};                  //!< world axis shown vertically (1 = y, 2 = z)
  double u_min{0.0}, u_max{1.0};  //!< world range shown horizontally [m]
  double v_min{0.0}, v_max{1.0};  //!< world range shown vertically [m]
  double left{0.0}, top{0.0};     //!< panel's top-left corner [px]
  double scale{1.0};              //!< [px/m], equal on both axes

  double width() const { return (u_max - u_min) * scale; }   //!< [px]
  double height() const { return (v_max - v_min) * scale; }  //!< [px]
  //! Pixel position {x, y} of world point (u, v) [m].
  std::array<double, 2> to_pixel(double u, double v) const {
    return {left + (u - u_min) * scale, top + (v_max - v) * scale};
  }
  //! Pixel position of a world point [x, y] or [x, y, z] projected onto this panel.
  std::array<double, 2> project(const std::array<double, 3>& p) const { return to_pixel(p[axis_u], p[axis_v]); }
};

//! Options of `herd render`.
struct RenderOptions {
  std::string map_path;                //!< map file overriding the scenario's map.file ("" = from the result)
  std::size_t max_points{1200};        //!< bound on the points of any drawn trajectory or curve
  std::size_t max_curves{200};         //!< bound on the ||p||(t) curves of a batch picture
  bool map_clearance{true};            //!< compute clearance over time from the map when the result has none
  bool crop_to_run{false};             //!< frame the route and trajectories only, not the whole map
  bool full_projection{false};         //!< 3-D: project every voxel, not only the slab the run occupies
};

//! A rendered picture and what tests need to find things in its raster.
struct RenderedSvg {
  std::string svg;                      //!< the document
  double width{0.0}, height{0.0};       //!< canvas size [px]
  std::vector<PanelTransform> panels;   //!< map panels (none for batches)
  std::vector<std::string> warnings;    //!< e.g. a map that could not be found
};

//! Renders a `herd compare` table (schema herd.compare/1): success under both rules with Wilson intervals per cell.
//! Throws InputError naming `source` and the key.
RenderedSvg render_compare_svg(const nlohmann::json& table, const std::string& source);

//! Renders a mission result. `source` is the result's file ("" if none): it names the picture when the scenario
//! has no name and is one of the folders the map is searched in (after the scenario's folder, before the working
//! folder). Throws InputError for an unloadable --map; a map that cannot be found or loaded is a warning.
RenderedSvg render_result_svg(const mission::Result& result, const std::string& source,
                              const RenderOptions& options = {});
//! The same without a result file: the map is searched next to the scenario file and in the working folder.
RenderedSvg render_result_svg(const mission::Result& result, const RenderOptions& options = {});

//! Renders batch lines (one JSON object per trial, herd.batch/1 header lines skipped). Throws InputError naming
//! `source`, the line and the key.
RenderedSvg render_batch_svg(const std::vector<nlohmann::json>& lines, const std::string& source,
                             const RenderOptions& options = {});

//! Reads RESULT.json (with mission::result_from_json) or RESULTS.jsonl (told apart by extension, else by content)
//! and renders it. Throws InputError naming the file (and the key) for unreadable or malformed input.
RenderedSvg render_file_svg(const std::string& path, const RenderOptions& options = {});

}  // namespace herd::render
