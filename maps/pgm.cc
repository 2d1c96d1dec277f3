#include "herd/maps/pgm.h"

#include <cctype>

#include "maps/pgm_header.h"
#include "herd/maps/world.h"

namespace herd::maps {
namespace {

class HeaderReader {
 public:
  HeaderReader(const std::string& bytes, const std::string& name) : s_(bytes), name_(name) {}

  // Skips whitespace and '#' comments (to the end of their line).
  void skip_space() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n' && s_[pos_] != '\r') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  long long number(const char* what) {
    skip_space();
    if (pos_ >= s_.size()) fail(std::string("truncated header: missing ") + what);
    if (!std::isdigit(static_cast<unsigned char>(s_[pos_])))
      fail(std::string("bad header: ") + what + " is not a decimal number at byte " + std::to_string(pos_));
    long long v = 0;
    while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
      v = v * 10 + (s_[pos_] - '0');
      if (v > (1LL << 40)) fail(std::string("bad header: ") + what + " is absurdly large");
      ++pos_;
    }
    return v;
  }

  [[noreturn]] void fail(const std::string& why) const { throw MapError(name_, "PGM " + why); }

  std::size_t pos_{0};
  const std::string& s_;
  const std::string& name_;
};

}  // namespace

PgmHeader parse_pgm_header(const std::string& bytes, const std::string& name) {
  HeaderReader r(bytes, name);
  if (bytes.empty()) r.fail("file is empty");
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2'))
    r.fail("bad magic number: expected 'P5' (binary) or 'P2' (ASCII)");
  const bool binary = bytes[1] == '5';
  r.pos_ = 2;
  const long long w = r.number("width");
  const long long h = r.number("height");
  const long long maxval = r.number("maxval");
  if (w <= 0 || h <= 0) r.fail("width and height must be > 0, got " + std::to_string(w) + " x " + std::to_string(h));
  if (w > kMaxPgmPixels / h)  // w * h > kMaxPgmPixels, without overflowing (each is < 2^41)
    r.fail("image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels exceeds the limit of " +
           std::to_string(kMaxPgmPixels) + " pixels");
  if (maxval < 1 || maxval > 65535) r.fail("maxval must be in [1, 65535], got " + std::to_string(maxval));
  PgmHeader hd;
  hd.width = static_cast<int>(w);
  hd.height = static_cast<int>(h);
  hd.maxval = static_cast<int>(maxval);
  hd.binary = binary;
  const std::size_t n = static_cast<std::size_t>(w * h);
  if (binary) {
    // Exactly one whitespace byte separates maxval from the raster.
    if (r.pos_ >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[r.pos_])))
      r.fail("truncated header: no whitespace after maxval");
    ++r.pos_;
    const std::size_t bpp = maxval < 256 ? 1 : 2;
    const std::size_t need = n * bpp;
    const std::size_t have = bytes.size() - r.pos_;
    if (have < need)
      r.fail("truncated pixel data: expected " + std::to_string(need) + " bytes, found " + std::to_string(have));
  }
  hd.data = r.pos_;
  return hd;
}

[[noreturn]] void pgm_pixel_over_maxval(const std::string& name, std::size_t i, long long v, int maxval) {
  throw MapError(name, "PGM pixel " + std::to_string(i) + " has value " + std::to_string(v) + " > maxval " +
                           std::to_string(maxval));
}

PgmImage decode_pgm(const std::string& bytes, const std::string& name) {
  const PgmHeader hd = parse_pgm_header(bytes, name);
  HeaderReader r(bytes, name);
  r.pos_ = hd.data;
  const bool binary = hd.binary;
  const long long w = hd.width, h = hd.height, maxval = hd.maxval;
  PgmImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  const std::size_t n = static_cast<std::size_t>(w * h);
  if (binary) {
    const std::size_t bpp = maxval < 256 ? 1 : 2;
    img.px.resize(n);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + r.pos_);
    for (std::size_t i = 0; i < n; ++i)
      img.px[i] = bpp == 1 ? p[i] : static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);
  } else {
    // Every ASCII value takes at least two bytes; refuse early when the file cannot hold them.
    if ((bytes.size() - r.pos_) / 2 + 1 < n) r.fail("truncated pixel data: the file is too short for the raster");
    img.px.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const long long v = r.number("pixel value");
      if (v > maxval)
        r.fail("pixel " + std::to_string(i) + " has value " + std::to_string(v) + " > maxval " +
               std::to_string(maxval));
      img.px[i] = static_cast<std::uint16_t>(v);
    }
  }
  for (std::size_t i = 0; binary && i < n; ++i)
    if (img.px[i] > maxval)
      r.fail("pixel " + std::to_string(i) + " has value " + std::to_string(img.px[i]) + " > maxval " +
             std::to_string(maxval));
  return img;
}

std::string encode_pgm(const PgmImage& image) {
  std::string out = "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n" +
                    std::to_string(image.maxval) + "\n";
  const bool wide = image.maxval > 255;
  out.reserve(out.size() + image.px.size() * (wide ? 2 : 1));
  for (std::uint16_t v : image.px) {
    if (wide) out.push_back(static_cast<char>(v >> 8));
    out.push_back(static_cast<char>(v & 0xff));
  }
  return out;
}

}  // namespace herd::maps
