// Internal to herd::maps (not installed): the checked header of a PGM, for readers that convert the raster
// straight into cells without a PgmImage.
#pragma once

#include <cstddef>
#include <string>

namespace herd::maps {

struct PgmHeader {
  int width{0}, height{0}, maxval{255};
  bool binary{true};
  std::size_t data{0};  //!< offset of the raster (binary: the whole raster is there, checked)
};

//! Parses and checks the header like decode_pgm (same MapError messages). Throws MapError.
PgmHeader parse_pgm_header(const std::string& bytes, const std::string& name);

//! The MapError of decode_pgm for pixel i with value v > maxval.
[[noreturn]] void pgm_pixel_over_maxval(const std::string& name, std::size_t i, long long v, int maxval);

}  // namespace herd::maps
