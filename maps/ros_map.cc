#include "herd/maps/ros_map.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cctype>
#include <sstream>
#include <vector>

#include "maps/file_bytes.h"
#include "herd/maps/image.h"
#include "maps/pgm_header.h"
#include "maps/warning.h"

namespace herd::maps {
namespace {

std::string show(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class KeyReader {
 public:
  KeyReader(const YAML::Node& root, const std::string& name) : root_(root), name_(name) {}

  [[noreturn]] void fail(const std::string& key, const std::string& rule) const {
    throw MapError(name_, key, rule);
  }

  bool has(const std::string& key) const { return static_cast<bool>(root_[key]); }

  YAML::Node need(const std::string& key) const {
    const YAML::Node n = root_[key];
    if (!n) fail(key, "missing (required)");
    if (n.IsNull()) fail(key, "has no value");
    return n;
  }

  double number(const std::string& key) const { return number_of(need(key), key); }

  double number_of(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got " + n.Scalar());
    return v;
  }

  std::string string(const std::string& key) const {
    const YAML::Node n = need(key);
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.Scalar();
  }

  bool flag(const std::string& key) const {
    const YAML::Node n = need(key);
    if (!n.IsScalar()) fail(key, "must be 0, 1, true or false");
    const std::string& s = n.Scalar();
    if (s == "0" || s == "false" || s == "False" || s == "FALSE") return false;
    if (s == "1" || s == "true" || s == "True" || s == "TRUE") return true;
    fail(key, "must be 0, 1, true or false, got '" + s + "'");
  }

 private:
  const YAML::Node& root_;
  const std::string& name_;
};

const std::vector<std::string> kKnownKeys{"image",           "resolution",  "origin", "negate",
                                          "occupied_thresh", "free_thresh", "mode"};

// Optimal string alignment distance (edits: insert, delete, substitute, swap two neighbours), case-insensitive.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  auto low = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = low(a[i - 1]) == low(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && low(a[i - 1]) == low(b[j - 2]) && low(a[i - 2]) == low(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// True if `key` (lower case) is a known key cut short ("res") or continued within its last word ("free_threshold"),
// but not one followed by a new word ("origin_yaw").
bool cut_or_continued(const std::string& key, const std::string& k) {
  if (key.size() < k.size()) return key.size() >= 3 && k.compare(0, key.size(), key) == 0;
  return key.compare(0, k.size(), k) == 0 && key[k.size()] != '_';
}

// A key map_server does not read: an error when it is a near miss of one it reads (at most 1 edit from a key of
// up to 5 letters, 2 from a longer one, or cut_or_continued; case and '-' for '_' not counted), else one warning
// line and ignored.
void check_key(const std::string& key, const std::string& name) {
  if (std::find(kKnownKeys.begin(), kKnownKeys.end(), key) != kKnownKeys.end()) return;
  std::string folded = key;
  for (char& c : folded) c = c == '-' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string& k : kKnownKeys) {
    const std::size_t limit = k.size() <= 5 ? 1 : 2;
    if (edit_distance(folded, k) <= limit || cut_or_continued(folded, k))
      throw MapError(name, key, "unknown: a misspelling of '" + k + "'? (map_server reads image, resolution, origin, "
                                "negate, occupied_thresh, free_thresh, mode)");
  }
  warn(name + ": key '" + key + "': ignored (map_server does not read it)");
}

}  // namespace

RosMapMeta parse_ros_map_yaml(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw MapError(name, "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw MapError(name, "expected a YAML mapping of map_server keys (image, resolution, ...)");
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw MapError(name, "keys must be plain strings");
    check_key(kv.first.Scalar(), name);
  }
  const KeyReader r(root, name);
  RosMapMeta m;
  m.image = r.string("image");
  if (m.image.empty()) r.fail("image", "must name an image file");
  m.resolution = r.number("resolution");
  if (!(m.resolution >= kMinMapResolution && m.resolution <= kMaxMapResolution))
    r.fail("resolution", "must be in [1e-06, 1000] m, got " + show(m.resolution));
  const YAML::Node origin = r.need("origin");
  if (!origin.IsSequence() || origin.size() != 3) r.fail("origin", "must be a list [x, y, yaw]");
  for (std::size_t i = 0; i < 3; ++i) m.origin[static_cast<int>(i)] = r.number_of(origin[i], "origin");
  if (!(std::abs(m.origin.x()) <= kMaxMapCoordinate && std::abs(m.origin.y()) <= kMaxMapCoordinate))
    r.fail("origin", "x and y must be within +-1e9 m, got " + show(m.origin.x()) + ", " + show(m.origin.y()));
  if (std::abs(m.origin.z()) > 1e-9)
    r.fail("origin", "rotated maps are not supported: yaw must be 0, got " + show(m.origin.z()));
  if (r.has("negate")) m.negate = r.flag("negate");
  m.occupied_thresh = r.number("occupied_thresh");
  m.free_thresh = r.number("free_thresh");
  if (m.occupied_thresh < 0.0 || m.occupied_thresh > 1.0)
    r.fail("occupied_thresh", "must be in [0, 1], got " + show(m.occupied_thresh));
  if (m.free_thresh < 0.0 || m.free_thresh > 1.0)
    r.fail("free_thresh", "must be in [0, 1], got " + show(m.free_thresh));
  if (m.free_thresh > m.occupied_thresh)
    r.fail("free_thresh", "must not exceed occupied_thresh " + show(m.occupied_thresh) + ", got " +
                              show(m.free_thresh));
  if (r.has("mode")) {
    const std::string mode = r.string("mode");
    if (mode == "trinary") {
      m.mode = RosMapMode::kTrinary;
    } else if (mode == "scale") {
      m.mode = RosMapMode::kScale;
    } else if (mode == "raw") {
      m.mode = RosMapMode::kRaw;
    } else {
      r.fail("mode", "must be trinary, scale or raw, got '" + mode + "'");
    }
  }
  return m;
}

namespace {

Cell threshold(double occ, const RosMapMeta& m) {
  return occ > m.occupied_thresh ? Cell::kOccupied : occ < m.free_thresh ? Cell::kFree : Cell::kUnknown;
}

// map_server's cell (nav2's reading) for a pixel whose averaged channels are `mean` [0..maxval].
Cell classify(double mean, int maxval, bool opaque, const RosMapMeta& m) {
  const double shade = mean / maxval;
  if (m.mode == RosMapMode::kRaw) {
    // Raw values are occupancy percentages of the 8-bit scale; anything above 100 (e.g. 255) is unknown.
    const double v = std::round(shade * 255.0);
    return v <= 100.0 ? threshold(v / 100.0, m) : Cell::kUnknown;
  }
  if (m.mode == RosMapMode::kScale && !opaque) return Cell::kUnknown;
  return threshold(m.negate ? shade : 1.0 - shade, m);
}

// The mean of a pixel's channels as nav2 averages them: grey counts as R = G = B; alpha joins in trinary mode only.
double pixel_mean(const std::uint16_t* s, int channels, RosMapMode mode) {
  const bool alpha = channels == 2 || channels == 4;
  const double colour = channels <= 2 ? s[0] : (static_cast<double>(s[0]) + s[1] + s[2]) / 3.0;
  if (!alpha || mode != RosMapMode::kTrinary) return colour;
  return (3.0 * colour + s[channels - 1]) / 4.0;
}

}  // namespace

Grid grid_from_raster(const RasterImage& image, const RosMapMeta& meta) {
  Grid g = Grid::filled(2, image.width, image.height, 1, meta.resolution,
                        Eigen::Vector3d(meta.origin.x(), meta.origin.y(), 0.0), Cell::kUnknown);
  const int c = image.channels;
  for (int row = 0; row < image.height; ++row) {
    const int j = image.height - 1 - row;
    const std::uint16_t* src = &image.px[static_cast<std::size_t>(row) * image.width * c];
    for (int i = 0; i < image.width; ++i, src += c) {
      const bool opaque = !image.has_alpha() || src[c - 1] == image.maxval;
      g.cells[g.index(i, j)] = classify(pixel_mean(src, c, meta.mode), image.maxval, opaque, meta);
    }
  }
  return g;
}

Grid grid_from_image(const PgmImage& image, const RosMapMeta& meta) {
  RasterImage r;
  r.width = image.width;
  r.height = image.height;
  r.maxval = image.maxval;
  r.px = image.px;
  return grid_from_raster(r, meta);
}

Grid read_ros_map(const std::string& yaml_path) {
  const RosMapMeta meta = parse_ros_map_yaml(read_file_bytes(yaml_path), yaml_path);
  std::filesystem::path image(meta.image);
  if (image.is_relative()) image = std::filesystem::path(yaml_path).parent_path() / image;
  std::string bytes;
  try {
    bytes = read_file_bytes(image.string());
  } catch (const MapError& e) {
    throw MapError(yaml_path, "image", e.what());
  }
  try {
    if (!(bytes.size() > 1 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')))
      return grid_from_raster(decode_image(bytes, image.string()), meta);
    const PgmHeader hd = parse_pgm_header(bytes, image.string());
    if (!hd.binary || hd.maxval > 255) return grid_from_image(decode_pgm(bytes, image.string()), meta);
    // Binary 8-bit (the map_saver format): straight from the bytes into cells through a table of the 256 values,
    // without an intermediate image.
    Cell table[256];
    for (int v = 0; v < 256; ++v) {
      PgmImage one;
      one.width = one.height = 1;
      one.maxval = hd.maxval;
      one.px = {static_cast<std::uint16_t>(std::min(v, hd.maxval))};
      table[v] = grid_from_image(one, meta).cells[0];
    }
    Grid g = Grid::filled(2, hd.width, hd.height, 1, meta.resolution,
                          Eigen::Vector3d(meta.origin.x(), meta.origin.y(), 0.0), Cell::kUnknown);
    const auto* px = reinterpret_cast<const unsigned char*>(bytes.data() + hd.data);
    for (int row = 0; row < hd.height; ++row) {
      const unsigned char* src = px + static_cast<std::size_t>(row) * hd.width;
      Cell* dst = &g.cells[g.index(0, hd.height - 1 - row)];
      for (int i = 0; i < hd.width; ++i) {
        if (src[i] > hd.maxval)
          pgm_pixel_over_maxval(image.string(), static_cast<std::size_t>(row) * hd.width + i, src[i], hd.maxval);
        dst[i] = table[src[i]];
      }
    }
    return g;
  } catch (const MapError& e) {
    throw MapError(yaml_path, "image", e.what());
  }
}

PgmImage image_from_grid(const Grid& grid) {
  PgmImage img;
  img.width = grid.nx;
  img.height = grid.ny;
  img.maxval = 255;
  img.px.resize(static_cast<std::size_t>(grid.nx) * grid.ny);
  for (int row = 0; row < grid.ny; ++row) {
    const int j = grid.ny - 1 - row;
    for (int i = 0; i < grid.nx; ++i) {
      const Cell c = grid.at(i, j);
      img.px[static_cast<std::size_t>(row) * grid.nx + i] = c == Cell::kOccupied ? 0 : c == Cell::kFree ? 254 : 205;
    }
  }
  return img;
}

std::string encode_ros_map_yaml(const Grid& grid, const std::string& image_name) {
  std::ostringstream s;
  s.precision(10);
  s << "image: " << image_name << "\n"
    << "mode: trinary\n"
    << "resolution: " << grid.resolution << "\n"
    << "origin: [" << grid.origin.x() << ", " << grid.origin.y() << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: 0.65\n"
    << "free_thresh: 0.196\n";
  return s.str();
}

}  // namespace herd::maps
