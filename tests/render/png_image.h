// An RGBA raster decoded with libpng, for the picture tests (SVG rasterised by rsvg-convert, page screenshots,
// video frames): the colour at a pixel.
#pragma once

#include <png.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace herd::test {

struct Image {
  int width{0}, height{0};
  std::vector<unsigned char> rgba;
  //! The RGB colour of the pixel holding (x, y) [px]; {-1, -1, -1} outside the image.
  std::array<int, 3> at(double x, double y) const {
    const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
    if (i < 0 || j < 0 || i >= width || j >= height) return {-1, -1, -1};
    const unsigned char* p = &rgba[4 * (static_cast<std::size_t>(j) * width + i)];
    return {p[0], p[1], p[2]};
  }
};

//! The PNG file at `path`; an empty image (width 0) when it cannot be read.
inline Image read_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  Image out;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return out;
  img.format = PNG_FORMAT_RGBA;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) out = Image{};
  return out;
}

}  // namespace herd::test
