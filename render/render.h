// Pictures for review (`herd render`): a result JSON or a batch JSONL as one self-contained SVG (docs/render.md).
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace herd::app {

//! One fixed colour of the pictures; tests compare rasterised pixels against r, g, b.
struct RenderColor {
  const char* hex;  //!< SVG colour, "#rrggbb"
  unsigned char r, g, b;
};

//! The palette of every picture (docs/render.md). Changing one breaks the pixel tests on purpose.
namespace render_colors {
inline constexpr RenderColor kBackground{"#ffffff", 255, 255, 255};   //!< canvas and free space
inline constexpr RenderColor kOutside{"#f0f0f0", 240, 240, 240};      //!< panel area outside the map's bounds
inline constexpr RenderColor kOccupied{"#3c3c3c", 60, 60, 60};        //!< occupied cells / projected voxels
inline constexpr RenderColor kUnknown{"#c8c8c8", 200, 200, 200};      //!< unknown (never observed) cells
inline constexpr RenderColor kRoute{"#d62728", 214, 39, 40};          //!< planned route and waypoints
inline constexpr RenderColor kCorridor{"#ff9896", 255, 152, 150};     //!< footprint corridor (drawn at 35 % opacity)
inline constexpr RenderColor kHerd{"#1f77b4", 31, 119, 180};          //!< herd (sheep) trajectories and bodies
inline constexpr RenderColor kHerders{"#2ca02c", 44, 160, 44};        //!< herder trajectories and bodies
inline constexpr RenderColor kOffset{"#9467bd", 148, 103, 189};       //!< offset point and ||p||
inline constexpr RenderColor kGoal{"#ff7f0e", 255, 127, 14};          //!< goal ball
inline constexpr RenderColor kInk{"#000000", 0, 0, 0};                //!< text, axes, time marks, error bars
inline constexpr RenderColor kGrid{"#dddddd", 221, 221, 221};         //!< chart grid lines
inline constexpr RenderColor kSuccess{"#1f77b4", 31, 119, 180};       //!< batch success-rate markers
}  // namespace render_colors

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
  std::string map_path;                //!< map file overriding the result's map.file ("" = from the result)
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

//! Renders a result JSON (herd.result/1). `source` names the file in messages and anchors relative map paths.
//! Throws InputError naming `source` and the key for missing or malformed fields, or an unloadable --map.
RenderedSvg render_result_svg(const nlohmann::json& result, const std::string& source,
                              const RenderOptions& options = {});

//! Renders batch lines (one JSON object per trial). Throws InputError naming `source`, the line and the key.
RenderedSvg render_batch_svg(const std::vector<nlohmann::json>& lines, const std::string& source,
                             const RenderOptions& options = {});

//! Reads RESULT.json or RESULTS.jsonl (told apart by extension, else by content) and renders it.
RenderedSvg render_file_svg(const std::string& path, const RenderOptions& options = {});

}  // namespace herd::app
