// Internal: an RGB raster drawn directly (video frames), PNG encoding (map images of the viewer) and base64.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "render/map_layers.h"
#include "herd/render/palette.h"

namespace herd::render::detail {

//! An RGB image, row 0 at the top, with anti-aliasing-free primitives (pixel tests read exact colours).
struct Raster {
  int width{0}, height{0};
  std::vector<std::uint8_t> rgb;  //!< 3 bytes per pixel, rows top to bottom

  Raster(int w, int h, const RenderColor& c);
  //! Blends colour c over pixel (x, y) with opacity a (outside: ignored).
  void blend(int x, int y, const RenderColor& c, double a = 1.0);
  //! Filled disc of radius r [px] centred at (x, y).
  void disc(double x, double y, double r, const RenderColor& c, double a = 1.0);
  //! Segment of width w [px] (a capsule), blended once per pixel.
  void segment(double x0, double y0, double x1, double y1, double w, const RenderColor& c, double a = 1.0);
  //! Axis-aligned filled rectangle.
  void rect(int x, int y, int w, int h, const RenderColor& c);
};

//! A layer's cells as a palette PNG (free white, occupied dark, unknown grey), top row = highest v; blocks of
//! `block` x `block` cells become one pixel (occupied if any cell is, else free if any is, else unknown).
std::string layer_png(const Layer& L, int block);
//! RGB raster as a PNG (zlib).
std::string raster_png(const Raster& r);
//! RFC 4648 base64.
std::string base64(const std::string& bytes);

}  // namespace herd::render::detail
