#include "herd/maps/octomap_file.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

#include "maps/file_bytes.h"

namespace herd::maps {
namespace {

constexpr int kTreeDepth = 16;
constexpr const char* kBinaryMagic = "# Octomap OcTree binary file";
constexpr const char* kFullMagic = "# Octomap OcTree file";

struct Header {
  bool binary{true};
  std::string id;
  int extra{0};  // bytes of per-node data after the log-odds in .ot (ColorOcTree's colour: 3)
  long long size{-1};
  double res{0.0};
  std::size_t data_offset{0};
};

[[noreturn]] void fail(const std::string& name, const std::string& why) {
  throw MapError(name, "OctoMap " + why);
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
  return s;
}

Header parse_header(const std::string& bytes, const std::string& name) {
  Header h;
  std::size_t pos = 0;
  auto next_line = [&](std::string& line) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end - pos > 4096) return false;
    line = trim(bytes.substr(pos, end - pos));
    pos = end + 1;
    return true;
  };
  std::string line;
  if (!next_line(line)) fail(name, "header: no first line (not an OctoMap file)");
  if (line == kBinaryMagic) {
    h.binary = true;
  } else if (line == kFullMagic) {
    h.binary = false;
  } else {
    fail(name, "header: first line must be '" + std::string(kBinaryMagic) + "' (.bt) or '" + kFullMagic + "' (.ot)");
  }
  for (int count = 0;; ++count) {
    if (count > 1000 || !next_line(line)) fail(name, "header: truncated before the 'data' line");
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "data") break;
    if (key == "id") {
      ls >> h.id;
    } else if (key == "size") {
      if (!(ls >> h.size) || h.size < 0) fail(name, "header: 'size' must be a non-negative integer: '" + line + "'");
    } else if (key == "res") {
      if (!(ls >> h.res) || !(h.res >= kMinMapResolution && h.res <= kMaxMapResolution))
        fail(name, "header: 'res' must be a number in [1e-06, 1000] m: '" + line + "'");
    } else {
      fail(name, "header: unknown line '" + line.substr(0, 60) + "'");
    }
  }
  if (h.id.empty()) fail(name, "header: missing 'id'");
  // OctoMap's occupancy trees: .bt holds occupancy only for all; a ColorOcTree's .ot adds each node's colour
  // (OcTreeStamped writes no time stamps: its .ot is an OcTree's).
  if (h.id == "ColorOcTree") {
    h.extra = 3;
  } else if (h.id != "OcTree" && h.id != "OcTreeStamped") {
    fail(name, "header: tree type '" + h.id + "' is not supported (OcTree, ColorOcTree, OcTreeStamped are)");
  }
  if (h.size < 0) fail(name, "header: missing 'size'");
  if (h.res <= 0.0) fail(name, "header: missing 'res'");
  h.data_offset = pos;
  return h;
}

// Walks the node stream without building anything; returns the number of nodes, checks structure and bounds.
class StreamCheck {
 public:
  StreamCheck(const std::string& bytes, std::size_t pos, int extra, const std::string& name)
      : b_(bytes), pos_(pos), extra_(static_cast<std::size_t>(extra)), name_(name) {}

  long long binary_tree() {
    binary_node(0);
    return nodes_ + 1;
  }
  long long full_tree() {
    full_node(0);
    return nodes_;
  }
  std::size_t pos() const { return pos_; }

 private:
  unsigned char byte() {
    if (pos_ >= b_.size()) fail(name_, "data truncated at byte " + std::to_string(pos_) + " (the tree is incomplete)");
    return static_cast<unsigned char>(b_[pos_++]);
  }

  // The node itself was counted by its parent (the root by binary_tree).
  void binary_node(int depth) {
    const unsigned char lo = byte();
    const unsigned char hi = byte();
    int n_inner = 0;
    for (int i = 0; i < 8; ++i) {
      const unsigned bits = ((i < 4 ? lo : hi) >> (2 * (i % 4))) & 3u;
      if (bits == 0) continue;
      ++nodes_;
      if (bits == 3) {
        if (depth + 1 >= kTreeDepth)
          fail(name_, "data inconsistent at byte " + std::to_string(pos_ - 2) + ": inner node below the deepest level");
        ++n_inner;
      }
    }
    if (lo == 0 && hi == 0)
      fail(name_, "data inconsistent at byte " + std::to_string(pos_ - 2) + ": inner node without children");
    for (int k = 0; k < n_inner; ++k) binary_node(depth + 1);
  }

  void full_node(int depth) {
    ++nodes_;
    float value;
    if (pos_ + sizeof(value) + extra_ > b_.size())
      fail(name_, "data truncated at byte " + std::to_string(pos_) + " (the tree is incomplete)");
    std::memcpy(&value, b_.data() + pos_, sizeof(value));
    if (!std::isfinite(value))
      fail(name_, "data inconsistent at byte " + std::to_string(pos_) + ": non-finite log-odds");
    pos_ += sizeof(value) + extra_;
    const unsigned char children = byte();
    if (children != 0 && depth >= kTreeDepth)
      fail(name_, "data inconsistent at byte " + std::to_string(pos_ - 1) + ": children below the deepest level");
    for (int i = 0; i < 8; ++i)
      if (children & (1u << i)) full_node(depth + 1);
  }

  const std::string& b_;
  std::size_t pos_;
  std::size_t extra_;
  const std::string& name_;
  long long nodes_{0};
};

// A leaf of the tree: its lowest key (voxel index of the finest level, per axis), its edge in voxels, its state.
struct Leaf {
  std::uint32_t key[3];
  std::uint32_t span;
  bool occupied;
};

// Lowest keys of the eight children of a node at `depth` whose lowest key is `lo`: child i adds half the node's
// edge along the axes whose bit (x: 1, y: 2, z: 4) is set in i (OctoMap's computeChildKey).
void child_keys(const std::uint32_t lo[3], int depth, std::uint32_t child[8][3]) {
  const std::uint32_t half = 1u << (kTreeDepth - depth - 1);
  for (int i = 0; i < 8; ++i)
    for (int a = 0; a < 3; ++a) child[i][a] = lo[a] + ((i >> a) & 1 ? half : 0u);
}

// The leaves of a binary (.bt) node stream already checked by StreamCheck: each node is two bytes of 2-bit child
// codes (1 free leaf, 2 occupied leaf, 3 inner node; OctoMap's readBinaryNode), then its inner children in order.
template <typename Visit>
void binary_leaves(const std::string& b, std::size_t& pos, int depth, const std::uint32_t lo[3], Visit& visit) {
  const unsigned char c0 = static_cast<unsigned char>(b[pos]), c1 = static_cast<unsigned char>(b[pos + 1]);
  pos += 2;
  std::uint32_t child[8][3];
  child_keys(lo, depth, child);
  unsigned codes[8];
  for (int i = 0; i < 8; ++i) {
    codes[i] = ((i < 4 ? c0 : c1) >> (2 * (i % 4))) & 3u;
    if (codes[i] == 1 || codes[i] == 2)
      visit(Leaf{{child[i][0], child[i][1], child[i][2]}, 1u << (kTreeDepth - depth - 1), codes[i] == 2});
  }
  for (int i = 0; i < 8; ++i)
    if (codes[i] == 3) binary_leaves(b, pos, depth + 1, child[i], visit);
}

// The leaves of a full (.ot) node stream already checked by StreamCheck: each node is its float log-odds, `extra`
// bytes of colour (ignored), a byte of child flags, then its children in order. A node without
// children is a leaf, occupied when its log-odds is >= 0 (OctoMap's default threshold, probability 0.5).
template <typename Visit>
void full_leaves(const std::string& b, std::size_t& pos, int extra, int depth, const std::uint32_t lo[3],
                 Visit& visit) {
  float value;
  std::memcpy(&value, b.data() + pos, sizeof(value));
  pos += sizeof(value) + static_cast<std::size_t>(extra);
  const unsigned children = static_cast<unsigned char>(b[pos++]);
  if (children == 0) {
    visit(Leaf{{lo[0], lo[1], lo[2]}, 1u << (kTreeDepth - depth), value >= 0.0f});
    return;
  }
  std::uint32_t child[8][3];
  child_keys(lo, depth, child);
  for (int i = 0; i < 8; ++i)
    if (children & (1u << i)) full_leaves(b, pos, extra, depth + 1, child[i], visit);
}

// A checked tree: its header and where its nodes start.
struct Tree {
  Header h;
  long long nodes{0};
};

Tree check_tree(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) fail(name, "file is empty");
  Tree t;
  t.h = parse_header(bytes, name);
  if (t.h.size == 0) fail(name, "tree is empty (size 0): no voxel to build a map from");
  StreamCheck check(bytes, t.h.data_offset, t.h.extra, name);
  t.nodes = t.h.binary ? check.binary_tree() : check.full_tree();
  if (check.pos() != bytes.size())
    fail(name, "data has " + std::to_string(bytes.size() - check.pos()) + " unexpected bytes after the tree (at byte " +
                   std::to_string(check.pos()) + ")");
  if (t.nodes != t.h.size)
    fail(name, "header declares " + std::to_string(t.h.size) + " nodes but the data holds " + std::to_string(t.nodes));
  return t;
}

template <typename Visit>
void for_each_leaf(const std::string& bytes, const Tree& t, Visit visit) {
  std::size_t pos = t.h.data_offset;
  const std::uint32_t root[3] = {0, 0, 0};
  if (t.h.binary) {
    binary_leaves(bytes, pos, 0, root, visit);
  } else {
    full_leaves(bytes, pos, t.h.extra, 0, root, visit);
  }
}

// A box of keys [lo, hi) per axis.
struct KeyBox {
  long long lo[3]{1LL << 20, 1LL << 20, 1LL << 20};
  long long hi[3]{-1, -1, -1};
  bool empty() const { return hi[0] <= lo[0] || hi[1] <= lo[1] || hi[2] <= lo[2]; }
  long long n(int a) const { return std::max(0LL, hi[a] - lo[a]); }
  double voxels() const { return static_cast<double>(n(0)) * n(1) * n(2); }
};

KeyBox leaf_box(const std::string& bytes, const Tree& t) {
  KeyBox box;
  for_each_leaf(bytes, t, [&box](const Leaf& l) {
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min<long long>(box.lo[a], l.key[a]);
      box.hi[a] = std::max<long long>(box.hi[a], static_cast<long long>(l.key[a]) + l.span);
    }
  });
  return box;
}

// The keys of the voxels that overlap a region [m] (OctoMap's key of coordinate x is floor(x / res) + 2^15).
KeyBox keys_of(const Bounds& b, double res) {
  KeyBox k;
  for (int a = 0; a < 3; ++a) {
    k.lo[a] = static_cast<long long>(std::floor(b.min[a] / res + 1e-9)) + 32768;
    k.hi[a] = static_cast<long long>(std::ceil(b.max[a] / res - 1e-9)) + 32768;
  }
  return k;
}

KeyBox intersect(const KeyBox& a, const KeyBox& b) {
  KeyBox k;
  for (int i = 0; i < 3; ++i) {
    k.lo[i] = std::max(a.lo[i], b.lo[i]);
    k.hi[i] = std::min(a.hi[i], b.hi[i]);
  }
  return k;
}

Bounds bounds_of(const KeyBox& k, double res) {
  Bounds b;
  for (int a = 0; a < 3; ++a) {
    b.min[a] = res * static_cast<double>(k.lo[a] - 32768);
    b.max[a] = res * static_cast<double>(k.hi[a] - 32768);
  }
  return b;
}

std::string show_bounds(const Bounds& b) {
  std::ostringstream s;
  s << "[" << b.min.x() << ", " << b.min.y() << ", " << b.min.z() << "] .. [" << b.max.x() << ", " << b.max.y()
    << ", " << b.max.z() << "] m";
  return s.str();
}

// The part of the leaves' box to make dense: all of it, the region's `bounds`, or its `interest` when all of it
// exceeds kMaxVoxels.
KeyBox choose_box(const KeyBox& all, const MapRegion& region, double res, const std::string& name) {
  KeyBox box = all;
  const char* what = nullptr;
  if (region.bounds) {
    box = intersect(all, keys_of(*region.bounds, res));
    what = "the bounds asked for";
  } else if (region.interest && all.voxels() > static_cast<double>(kMaxVoxels)) {
    box = intersect(all, keys_of(*region.interest, res));
    what = "the region of interest";
  }
  if (what && box.empty())
    fail(name, std::string("crop: ") + what + " " + show_bounds(region.bounds ? *region.bounds : *region.interest) +
                   " do not overlap the map's " + show_bounds(bounds_of(all, res)));
  if (box.voxels() > static_cast<double>(kMaxVoxels))
    fail(name, std::string(what ? "the crop to " + std::string(what) + " " : "tree ") + "spans " +
                   std::to_string(box.n(0)) + " x " + std::to_string(box.n(1)) + " x " + std::to_string(box.n(2)) +
                   " voxels, more than the limit of " + std::to_string(kMaxVoxels) +
                   " (load a part: scenario map.bounds, or herd map convert --bounds)");
  return box;
}

}  // namespace

Grid decode_octomap(const std::string& bytes, const std::string& name, const MapRegion& region) {
  const Tree t = check_tree(bytes, name);
  const double res = t.h.res;
  const KeyBox all = leaf_box(bytes, t);
  if (all.empty()) fail(name, "tree has no leaves");
  const KeyBox box = choose_box(all, region, res, name);
  Grid g = Grid::filled(3, static_cast<int>(box.n(0)), static_cast<int>(box.n(1)), static_cast<int>(box.n(2)), res,
                        bounds_of(box, res).min, Cell::kUnknown);
  // Each leaf fills its voxels inside the box (no list of leaves is kept: memory is the file and the grid).
  for_each_leaf(bytes, t, [&](const Leaf& l) {
    long long lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<long long>(l.key[a], box.lo[a]) - box.lo[a];
      hi[a] = std::min<long long>(static_cast<long long>(l.key[a]) + l.span, box.hi[a]) - box.lo[a];
      if (hi[a] <= lo[a]) return;
    }
    const Cell c = l.occupied ? Cell::kOccupied : Cell::kFree;
    for (long long k = lo[2]; k < hi[2]; ++k)
      for (long long j = lo[1]; j < hi[1]; ++j) {
        const std::size_t row = g.index(static_cast<int>(lo[0]), static_cast<int>(j), static_cast<int>(k));
        std::fill(g.cells.begin() + static_cast<std::ptrdiff_t>(row),
                  g.cells.begin() + static_cast<std::ptrdiff_t>(row + (hi[0] - lo[0])), c);
      }
  });
  return g;
}

OctomapInfo octomap_info(const std::string& bytes, const std::string& name) {
  const Tree t = check_tree(bytes, name);
  OctomapInfo info;
  info.tree_type = t.h.id;
  info.binary = t.h.binary;
  info.resolution = t.h.res;
  info.nodes = t.nodes;
  KeyBox box;
  for_each_leaf(bytes, t, [&](const Leaf& l) {
    ++info.leaves;
    const double v = static_cast<double>(l.span) * l.span * l.span;
    (l.occupied ? info.occupied_voxels : info.free_voxels) += v;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::min<long long>(box.lo[a], l.key[a]);
      box.hi[a] = std::max<long long>(box.hi[a], static_cast<long long>(l.key[a]) + l.span);
    }
  });
  if (box.empty()) fail(name, "tree has no leaves");
  for (int a = 0; a < 3; ++a) info.size[a] = box.n(a);
  info.bounds = bounds_of(box, t.h.res);
  return info;
}

OctomapInfo read_octomap_info(const std::string& path) { return octomap_info(read_file_bytes(path), path); }

Grid read_octomap(const std::string& path, const MapRegion& region) {
  return decode_octomap(read_file_bytes(path), path, region);
}

std::string encode_octomap_bt(const Grid& grid) {
  if (grid.dimension != 3) throw MapError("writing .bt", "the grid is 2-D; extrude it to a height first");
  octomap::OcTree tree(grid.resolution);
  const double res = grid.resolution;
  const Eigen::Vector3d base = (grid.origin / res).array().round().matrix();
  if ((base.array().abs() + Eigen::Array3d(grid.nx, grid.ny, grid.nz)).maxCoeff() >= 32767)
    throw MapError("writing .bt", "the grid does not fit OctoMap's key range of 32767 voxels either side of 0");
  const float occ = tree.getClampingThresMaxLog(), free = tree.getClampingThresMinLog();
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        const Cell c = grid.at(i, j, k);
        if (c == Cell::kUnknown) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(32768 + base.x() + i),
                                     static_cast<octomap::key_type>(32768 + base.y() + j),
                                     static_cast<octomap::key_type>(32768 + base.z() + k));
        tree.setNodeValue(key, c == Cell::kOccupied ? occ : free, true);
      }
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
  // OctoMap's own writeBinary() prints to stderr; the header is written here, the nodes by OctoMap.
  std::ostringstream out;
  out.precision(17);
  out << kBinaryMagic << "\n# written by herd\nid OcTree\nsize " << tree.size() << "\nres " << res << "\ndata\n";
  tree.writeBinaryData(out);
  return out.str();
}

}  // namespace herd::maps
