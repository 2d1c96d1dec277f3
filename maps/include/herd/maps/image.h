// A decoded raster image of the formats map_server reads (PGM, PNG, BMP, GIF, TGA, JPEG): channels as stored.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "herd/maps/pgm.h"

namespace herd::maps {

//! Pixels row-major from the top-left one; palettes are expanded (to RGB, or RGBA when the palette has alpha).
struct RasterImage {
  int width{0};                   //!< pixels per row
  int height{0};                  //!< rows
  int channels{1};                //!< 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA
  int maxval{255};                //!< largest sample value (255 for 8-bit, 65535 for 16-bit, PGM's maxval)
  std::vector<std::uint16_t> px;  //!< width * height * channels samples, channels of a pixel adjacent
  bool has_alpha() const { return channels == 2 || channels == 4; }  //!< last channel is alpha (maxval opaque)
};

//! The single-channel RasterImage of a PGM image.
RasterImage raster_from_pgm(PgmImage image);

//! Decodes PGM (P5/P2), PNG, BMP, GIF (first frame), TGA (by its .tga extension) or JPEG (grey or RGB) bytes, told
//! apart by their signature (a .png, .pgm, .jpg or .jpeg name gets that format's own messages); `name` is used in
//! messages. Throws MapError, naming the format when it is one herd does not read (TIFF, WebP, PBM, PPM).
RasterImage decode_image(const std::string& bytes, const std::string& name);

}  // namespace herd::maps
