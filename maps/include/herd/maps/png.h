// PNG images through libpng: every colour type and bit depth, checked (CRCs, zlib stream, size caps).
#pragma once

#include <string>

#include "herd/maps/image.h"

namespace herd::maps {

//! Largest number of pixels a PNG may declare (the PGM limit; refused before any allocation).
constexpr long long kMaxPngPixels = kMaxPgmPixels;

//! True if the bytes start with PNG's 8-byte signature.
bool is_png(const std::string& bytes);

//! Decodes PNG bytes: grey 1/2/4/8/16-bit, grey + alpha, RGB, RGBA (8/16-bit), palette (expanded; tRNS becomes an
//! alpha channel). Low bit depths are scaled to 8 bits. `name` is used in messages. Throws MapError.
RasterImage decode_png(const std::string& bytes, const std::string& name);

//! How encode_png stores an image.
enum class PngLayout { kDirect, kPalette };

//! PNG bytes of an image (8- or 16-bit by maxval 255 / 65535); kPalette needs 8-bit RGB(A) with at most 256
//! colours. Throws MapError if the image cannot be stored so.
std::string encode_png(const RasterImage& image, PngLayout layout = PngLayout::kDirect);

}  // namespace herd::maps
