// PGM (netpbm greyscale) images: binary P5 and ASCII P2, 8- and 16-bit, comment lines in the header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace herd::maps {

//! A greyscale image as stored: row 0 is the top row.
struct PgmImage {
  int width{0};                   //!< pixels per row
  int height{0};                  //!< rows
  int maxval{255};                //!< largest pixel value (1..65535)
  std::vector<std::uint16_t> px;  //!< width * height values, row-major from the top-left pixel
};

//! Largest number of pixels a PGM may declare (refused before any allocation).
constexpr long long kMaxPgmPixels = 1LL << 28;

//! Parses PGM bytes; `name` is used in error messages. Throws MapError.
PgmImage decode_pgm(const std::string& bytes, const std::string& name);

//! Binary P5, 8-bit if maxval < 256.
std::string encode_pgm(const PgmImage& image);

}  // namespace herd::maps
