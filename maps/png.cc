#include "herd/maps/png.h"

#include <png.h>

#include <csetjmp>
#include <cstring>
#include <map>

#include "herd/maps/world.h"

namespace herd::maps {
namespace {

// What libpng's callbacks share with the code that called it; plain data only, as longjmp skips destructors.
struct PngIo {
  const unsigned char* data{nullptr};
  std::size_t size{0};
  std::size_t pos{0};
  std::string* out{nullptr};  // encoding
  char error[200]{};
  char warning[200]{};  // the last warning: libpng often explains an error in the warning before it
  std::jmp_buf jump;
};

void on_error(png_structp png, png_const_charp msg) {
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::strncpy(io->error, msg, sizeof(io->error) - 1);
  std::longjmp(io->jump, 1);
}

void on_warning(png_structp png, png_const_charp msg) {
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::strncpy(io->warning, msg, sizeof(io->warning) - 1);
}

void read_bytes(png_structp png, png_bytep dst, png_size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  if (n > io->size - io->pos) png_error(png, "truncated file: data ends inside a chunk");
  std::memcpy(dst, io->data + io->pos, n);
  io->pos += n;
}

void write_bytes(png_structp png, png_bytep src, png_size_t n) {
  static_cast<PngIo*>(png_get_io_ptr(png))->out->append(reinterpret_cast<const char*>(src), n);
}

void flush_nothing(png_structp) {}

[[noreturn]] void fail(const std::string& name, const std::string& why) { throw MapError(name, "PNG " + why); }

// Sets libpng's transforms so that rows come out as 8- or 16-bit samples in host order, palette and tRNS expanded.
void set_transforms(png_structp png, png_infop info) {
  png_set_expand(png);  // palette -> RGB, grey < 8 bits -> 8 bits, tRNS -> alpha
  const std::uint16_t one = 1;
  const bool little_endian = *reinterpret_cast<const unsigned char*>(&one) == 1;
  if (png_get_bit_depth(png, info) == 16 && little_endian) png_set_swap(png);  // PNG is big-endian
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
}

// The decoding proper: C++ objects that must survive a longjmp are created by the caller before setjmp.
bool decode_into(PngIo& io, png_structp png, png_infop info, RasterImage& img, std::vector<png_bytep>& rows,
                 std::vector<unsigned char>& narrow, std::string& why) {
  if (setjmp(io.jump)) return false;
  png_set_crc_action(png, PNG_CRC_ERROR_QUIT, PNG_CRC_ERROR_QUIT);
  png_set_benign_errors(png, 0);  // damage libpng could read past (extra data, bad Adler-32) is an error
#ifdef PNG_SKIP_sRGB_CHECK_PROFILE
  png_set_option(png, PNG_SKIP_sRGB_CHECK_PROFILE, PNG_OPTION_ON);  // colour profiles do not matter to a map
#endif
  png_set_user_limits(png, 0x7fffffff, 0x7fffffff);
  png_set_read_fn(png, &io, read_bytes);
  png_read_info(png, info);
  const long long w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (w > kMaxPngPixels / h) {  // libpng refuses width or height 0
    why = "image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels exceeds the limit of " +
          std::to_string(kMaxPngPixels) + " pixels";
    return false;
  }
  // Deflate expands at most 1032:1, so a file too short for its declared raster is refused before allocating.
  const double raw = static_cast<double>(h) * (static_cast<double>(png_get_rowbytes(png, info)) + 1.0);
  if (raw > 1032.0 * static_cast<double>(io.size) + 65536.0) {
    why = "image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels needs " +
          std::to_string(static_cast<long long>(raw)) + " bytes of pixel data, more than a " +
          std::to_string(io.size) + "-byte file can hold (deflate expands at most 1032:1)";
    return false;
  }
  set_transforms(png, info);
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.channels = png_get_channels(png, info);
  img.maxval = png_get_bit_depth(png, info) == 16 ? 65535 : 255;
  const std::size_t row_samples = static_cast<std::size_t>(w) * img.channels;
  const bool wide = img.maxval == 65535;
  img.px.resize(row_samples * static_cast<std::size_t>(h));
  if (!wide) narrow.resize(img.px.size());
  rows.resize(static_cast<std::size_t>(h));
  for (long long r = 0; r < h; ++r)
    rows[static_cast<std::size_t>(r)] = wide ? reinterpret_cast<png_bytep>(img.px.data() + r * row_samples)
                                             : narrow.data() + r * row_samples;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);  // checks the chunks after the pixels, up to IEND
  if (!wide) std::copy(narrow.begin(), narrow.end(), img.px.begin());
  return true;
}

}  // namespace

bool is_png(const std::string& bytes) {
  return bytes.size() >= 8 && png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) == 0;
}

RasterImage decode_png(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) fail(name, "file is empty");
  if (!is_png(bytes)) fail(name, "bad signature: not a PNG file");
  PngIo io;
  io.data = reinterpret_cast<const unsigned char*>(bytes.data());
  io.size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, on_error, on_warning);
  if (png == nullptr) fail(name, "cannot start libpng");
  png_infop info = png_create_info_struct(png);
  RasterImage img;
  std::vector<png_bytep> rows;
  std::vector<unsigned char> narrow;  // 8-bit samples as libpng writes them
  std::string why;
  const bool ok = info != nullptr && decode_into(io, png, info, img, rows, narrow, why);
  png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  if (!ok && why.empty()) {
    why = io.error[0] ? io.error : "cannot decode";
    if (io.warning[0]) why += std::string(": ") + io.warning;
    why += " (at byte " + std::to_string(io.pos) + ")";
  }
  if (!ok) fail(name, why);
  return img;
}

namespace {

// 8-bit RGB(A) pixels as a palette (and tRNS) plus indices; false if there are more than 256 colours.
bool make_palette(const RasterImage& img, std::vector<png_color>& palette, std::vector<png_byte>& alpha,
                  std::vector<png_byte>& index) {
  std::map<std::uint32_t, int> slot;
  const int c = img.channels;
  index.resize(static_cast<std::size_t>(img.width) * img.height);
  for (std::size_t p = 0; p < index.size(); ++p) {
    const std::uint16_t* s = &img.px[p * c];
    const std::uint32_t key = s[0] | s[1] << 8 | s[2] << 16 | static_cast<std::uint32_t>(c == 4 ? s[3] : 255) << 24;
    auto it = slot.find(key);
    if (it == slot.end()) {
      if (slot.size() == 256) return false;
      it = slot.emplace(key, static_cast<int>(slot.size())).first;
      palette.push_back({static_cast<png_byte>(s[0]), static_cast<png_byte>(s[1]), static_cast<png_byte>(s[2])});
      alpha.push_back(static_cast<png_byte>(key >> 24));
    }
    index[p] = static_cast<png_byte>(it->second);
  }
  return true;
}

bool encode_into(PngIo& io, png_structp png, png_infop info, const RasterImage& img, PngLayout layout,
                 std::vector<png_color>& palette, std::vector<png_byte>& alpha, std::vector<png_byte>& bytes) {
  if (setjmp(io.jump)) return false;
  static const int kTypes[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                PNG_COLOR_TYPE_RGB_ALPHA};
  const bool pal = layout == PngLayout::kPalette;
  const int depth = img.maxval > 255 ? 16 : 8;
  png_set_write_fn(png, &io, write_bytes, flush_nothing);
  png_set_IHDR(png, info, img.width, img.height, depth, pal ? PNG_COLOR_TYPE_PALETTE : kTypes[img.channels],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (pal) {
    png_set_PLTE(png, info, palette.data(), static_cast<int>(palette.size()));
    if (img.channels == 4) png_set_tRNS(png, info, alpha.data(), static_cast<int>(alpha.size()), nullptr);
  }
  png_write_info(png, info);
  const std::size_t row = static_cast<std::size_t>(img.width) * (pal ? 1 : img.channels) * (depth / 8);
  for (int r = 0; r < img.height; ++r) png_write_row(png, bytes.data() + r * row);
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

std::string encode_png(const RasterImage& img, PngLayout layout) {
  if (img.channels < 1 || img.channels > 4 || (img.maxval != 255 && img.maxval != 65535) || img.width <= 0 ||
      img.height <= 0 || img.px.size() != static_cast<std::size_t>(img.width) * img.height * img.channels)
    throw MapError("writing PNG", "needs 1-4 channels of 8 or 16 bits (maxval 255 or 65535) and width*height*channels samples");
  std::vector<png_color> palette;
  std::vector<png_byte> alpha, bytes;
  if (layout == PngLayout::kPalette) {
    if (img.channels < 3 || img.maxval != 255 || !make_palette(img, palette, alpha, bytes))
      throw MapError("writing PNG", "a palette needs 8-bit RGB or RGBA pixels of at most 256 colours");
  } else {
    for (std::uint16_t v : img.px) {
      if (img.maxval > 255) bytes.push_back(static_cast<png_byte>(v >> 8));  // PNG is big-endian
      bytes.push_back(static_cast<png_byte>(v & 0xff));
    }
  }
  std::string out;
  PngIo io;
  io.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, on_error, on_warning);
  if (png == nullptr) throw MapError("writing PNG", "cannot start libpng");
  png_infop info = png_create_info_struct(png);
  const bool ok = info != nullptr && encode_into(io, png, info, img, layout, palette, alpha, bytes);
  png_destroy_write_struct(&png, info ? &info : nullptr);
  if (!ok) throw MapError("writing PNG", io.error);
  return out;
}

}  // namespace herd::maps
