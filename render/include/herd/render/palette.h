// The fixed colours of every picture (docs/render.md). The tests compare rasterised pixels against them, so
// changing one breaks those tests on purpose.
#pragma once

namespace herd::render {

//! One fixed colour of the pictures; tests compare rasterised pixels against r, g, b.
struct RenderColor {
  const char* hex;  //!< SVG colour, "#rrggbb"
  unsigned char r, g, b;
};

//! The palette of every picture.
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
inline constexpr RenderColor kMoving{"#8c564b", 140, 86, 75};        //!< moving obstacles (paths and discs)
inline constexpr RenderColor kSheepPath{"#8fbbda", 143, 187, 218};    //!< legend swatch of each sheep's path

//! Colours of several series and curves, in order (batches: one per setting).
inline constexpr RenderColor kSeries[10] = {
    {"#1f77b4", 31, 119, 180}, {"#ff7f0e", 255, 127, 14}, {"#2ca02c", 44, 160, 44},  {"#d62728", 214, 39, 40},
    {"#9467bd", 148, 103, 189}, {"#8c564b", 140, 86, 75}, {"#e377c2", 227, 119, 194}, {"#7f7f7f", 127, 127, 127},
    {"#bcbd22", 188, 189, 34},  {"#17becf", 23, 190, 207}};
}  // namespace render_colors

}  // namespace herd::render
