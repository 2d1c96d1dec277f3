// RGB rasters, PNG encoding with zlib, base64.
#include "render/raster.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "herd/core/error.h"

namespace herd::render::detail {

Raster::Raster(int w, int h, const RenderColor& c) : width(w), height(h), rgb(3u * w * h) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = c.r;
    rgb[i + 1] = c.g;
    rgb[i + 2] = c.b;
  }
}

void Raster::blend(int x, int y, const RenderColor& c, double a) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
  const std::array<std::uint8_t, 3> v{c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::lround(p[k] + a * (v[k] - p[k])));
}

void Raster::disc(double x, double y, double r, const RenderColor& c, double a) {
  for (int j = static_cast<int>(std::floor(y - r)); j <= static_cast<int>(std::ceil(y + r)); ++j)
    for (int i = static_cast<int>(std::floor(x - r)); i <= static_cast<int>(std::ceil(x + r)); ++i) {
      const double dx = i + 0.5 - x, dy = j + 0.5 - y;
      if (dx * dx + dy * dy <= r * r) blend(i, j, c, a);
    }
}

void Raster::segment(double x0, double y0, double x1, double y1, double w, const RenderColor& c, double a) {
  const double h = 0.5 * w, dx = x1 - x0, dy = y1 - y0, l2 = dx * dx + dy * dy;
  const int i0 = static_cast<int>(std::floor(std::min(x0, x1) - h)), i1 = static_cast<int>(std::ceil(std::max(x0, x1) + h));
  const int j0 = static_cast<int>(std::floor(std::min(y0, y1) - h)), j1 = static_cast<int>(std::ceil(std::max(y0, y1) + h));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double px = i + 0.5 - x0, py = j + 0.5 - y0;
      const double s = l2 > 0 ? std::clamp((px * dx + py * dy) / l2, 0.0, 1.0) : 0.0;
      const double ex = px - s * dx, ey = py - s * dy;
      if (ex * ex + ey * ey <= h * h) blend(i, j, c, a);
    }
}

void Raster::rect(int x, int y, int w, int h, const RenderColor& c) {
  for (int j = y; j < y + h; ++j)
    for (int i = x; i < x + w; ++i) blend(i, j, c);
}

namespace {

void put32(std::string* s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s->push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}

void chunk(std::string* png, const char* type, const std::string& data) {
  put32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  png->append(body);
  put32(png, static_cast<std::uint32_t>(
                 crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

//! PNG of `rows` (each prefixed by filter byte 0): colour type 2 (RGB) or 3 (palette).
std::string png(int w, int h, int color_type, const std::string& rows, const std::string& palette) {
  uLongf n = compressBound(static_cast<uLong>(rows.size()));
  std::string z(n, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(&z[0]), &n, reinterpret_cast<const Bytef*>(rows.data()),
                           static_cast<uLong>(rows.size()), 9);
  if (rc == Z_MEM_ERROR) throw EnvironmentError("", "out of memory (zlib compress2)");
  HERD_DEMAND(rc == Z_OK);  // the buffer has compressBound's size
  z.resize(n);
  std::string out("\x89PNG\r\n\x1a\n", 8), ihdr;
  put32(&ihdr, static_cast<std::uint32_t>(w));
  put32(&ihdr, static_cast<std::uint32_t>(h));
  ihdr += std::string{8, static_cast<char>(color_type), 0, 0, 0};
  chunk(&out, "IHDR", ihdr);
  if (!palette.empty()) chunk(&out, "PLTE", palette);
  chunk(&out, "IDAT", z);
  chunk(&out, "IEND", "");
  return out;
}

}  // namespace

std::string layer_png(const Layer& L, int block) {
  block = std::max(block, 1);
  const int w = std::max(1, (L.nu + block - 1) / block), h = std::max(1, (L.nv + block - 1) / block);
  std::string rows;
  rows.reserve(static_cast<std::size_t>(w + 1) * h);
  for (int row = 0; row < h; ++row) {
    const int bv = h - 1 - row;  // block row, 0 at the bottom
    rows.push_back('\0');
    for (int bu = 0; bu < w; ++bu) {
      bool occ = false, free = false;
      for (int v = bv * block; v < std::min(L.nv, (bv + 1) * block); ++v)
        for (int u = bu * block; u < std::min(L.nu, (bu + 1) * block); ++u) {
          const std::uint8_t c = L.cells[static_cast<std::size_t>(u) + static_cast<std::size_t>(L.nu) * v];
          occ = occ || c == 1;
          free = free || c == 0;
        }
      rows.push_back(static_cast<char>(occ ? 1 : free ? 0 : 2));
    }
  }
  namespace col = render_colors;
  const std::string palette{static_cast<char>(col::kBackground.r), static_cast<char>(col::kBackground.g),
                            static_cast<char>(col::kBackground.b), static_cast<char>(col::kOccupied.r),
                            static_cast<char>(col::kOccupied.g),   static_cast<char>(col::kOccupied.b),
                            static_cast<char>(col::kUnknown.r),    static_cast<char>(col::kUnknown.g),
                            static_cast<char>(col::kUnknown.b)};
  return png(w, h, 3, rows, palette);
}

std::string raster_png(const Raster& r) {
  std::string rows;
  rows.reserve(static_cast<std::size_t>(3 * r.width + 1) * r.height);
  for (int j = 0; j < r.height; ++j) {
    rows.push_back('\0');
    rows.append(reinterpret_cast<const char*>(&r.rgb[3 * static_cast<std::size_t>(j) * r.width]), 3u * r.width);
  }
  return png(r.width, r.height, 2, rows, "");
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto b = [&](std::size_t j) { return j < bytes.size() ? static_cast<unsigned char>(bytes[j]) : 0u; };
    const unsigned v = (b(i) << 16) | (b(i + 1) << 8) | b(i + 2);
    out.push_back(k[(v >> 18) & 63]);
    out.push_back(k[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? k[v & 63] : '=');
  }
  return out;
}

}  // namespace herd::render::detail
