#include "herd/maps/octomap_file.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

#include "herd/maps/file_bytes.h"

namespace herd::maps {
namespace {

constexpr int kTreeDepth = 16;
constexpr const char* kBinaryMagic = "# Octomap OcTree binary file";
constexpr const char* kFullMagic = "# Octomap OcTree file";

struct Header {
  bool binary{true};
  std::string id;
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
      if (!(ls >> h.res) || !std::isfinite(h.res) || h.res <= 0.0)
        fail(name, "header: 'res' must be a number > 0: '" + line + "'");
    } else {
      fail(name, "header: unknown line '" + line.substr(0, 60) + "'");
    }
  }
  if (h.id.empty()) fail(name, "header: missing 'id'");
  if (h.id != "OcTree") fail(name, "header: tree type '" + h.id + "' is not supported (only OcTree)");
  if (h.size < 0) fail(name, "header: missing 'size'");
  if (h.res <= 0.0) fail(name, "header: missing 'res'");
  h.data_offset = pos;
  return h;
}

// Walks the node stream without building anything; returns the number of nodes, checks structure and bounds.
class StreamCheck {
 public:
  StreamCheck(const std::string& bytes, std::size_t pos, const std::string& name) : b_(bytes), pos_(pos), name_(name) {}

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
    if (pos_ + sizeof(value) > b_.size())
      fail(name_, "data truncated at byte " + std::to_string(pos_) + " (the tree is incomplete)");
    std::memcpy(&value, b_.data() + pos_, sizeof(value));
    pos_ += sizeof(value);
    if (!std::isfinite(value))
      fail(name_, "data inconsistent at byte " + std::to_string(pos_ - sizeof(value)) + ": non-finite log-odds");
    const unsigned char children = byte();
    if (children != 0 && depth >= kTreeDepth)
      fail(name_, "data inconsistent at byte " + std::to_string(pos_ - 1) + ": children below the deepest level");
    for (int i = 0; i < 8; ++i)
      if (children & (1u << i)) full_node(depth + 1);
  }

  const std::string& b_;
  std::size_t pos_;
  const std::string& name_;
  long long nodes_{0};
};

// The leaves of a binary (.bt) node stream, already checked by StreamCheck: each node is two bytes of 2-bit
// child codes (1 free leaf, 2 occupied leaf, 3 inner node; OctoMap's readBinaryNode), then its inner children in
// order. Child i of a node covering keys [lo, lo + 2 half) per axis covers lo + half along the axes whose bit
// (x: 1, y: 2, z: 4) is set in i. Reads no OctoMap tree (no allocation per node).
struct Leaf {
  std::uint32_t key[3];
  int span;
  bool occupied;
};

void binary_leaves(const std::string& b, std::size_t& pos, int depth, const std::uint32_t lo[3],
                   std::vector<Leaf>& out) {
  const unsigned char c0 = static_cast<unsigned char>(b[pos]), c1 = static_cast<unsigned char>(b[pos + 1]);
  pos += 2;
  const int half = 1 << (kTreeDepth - depth - 1);
  std::uint32_t child[8][3];
  unsigned codes[8];
  for (int i = 0; i < 8; ++i) {
    codes[i] = ((i < 4 ? c0 : c1) >> (2 * (i % 4))) & 3u;
    for (int a = 0; a < 3; ++a) child[i][a] = lo[a] + ((i >> a) & 1 ? static_cast<std::uint32_t>(half) : 0u);
    if (codes[i] == 1 || codes[i] == 2) out.push_back({{child[i][0], child[i][1], child[i][2]}, half, codes[i] == 2});
  }
  for (int i = 0; i < 8; ++i)
    if (codes[i] == 3) binary_leaves(b, pos, depth + 1, child[i], out);
}

}  // namespace

Grid decode_octomap(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) fail(name, "file is empty");
  const Header h = parse_header(bytes, name);
  if (h.size == 0) fail(name, "tree is empty (size 0): no voxel to build a map from");
  StreamCheck check(bytes, h.data_offset, name);
  const long long nodes = h.binary ? check.binary_tree() : check.full_tree();
  if (check.pos() != bytes.size())
    fail(name, "data has " + std::to_string(bytes.size() - check.pos()) + " unexpected bytes after the tree (at byte " +
                   std::to_string(check.pos()) + ")");
  if (nodes != h.size)
    fail(name, "header declares " + std::to_string(h.size) + " nodes but the data holds " + std::to_string(nodes));

  // Leaves as (min key, span, occupied): straight from the stream for .bt, through OctoMap for .ot.
  std::vector<Leaf> leaves;
  double res = h.res;
  if (h.binary) {
    std::size_t pos = h.data_offset;
    const std::uint32_t root[3] = {0, 0, 0};
    binary_leaves(bytes, pos, 0, root, leaves);
  } else {
    octomap::OcTree tree(h.res);
    std::istringstream in(bytes.substr(h.data_offset));
    tree.readData(in);
    if (!in || static_cast<long long>(tree.size()) != h.size) fail(name, "data could not be read back consistently");
    res = tree.getResolution();
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      const octomap::OcTreeKey key = it.getIndexKey();
      leaves.push_back({{key[0], key[1], key[2]}, 1 << (kTreeDepth - static_cast<int>(it.getDepth())),
                        tree.isNodeOccupied(*it)});
    }
  }

  // Bounding box of the leaves, in keys (voxel indices of the finest level).
  long long kmin[3] = {1 << 20, 1 << 20, 1 << 20}, kmax[3] = {-1, -1, -1};
  for (const Leaf& l : leaves)
    for (int a = 0; a < 3; ++a) {
      kmin[a] = std::min<long long>(kmin[a], l.key[a]);
      kmax[a] = std::max<long long>(kmax[a], static_cast<long long>(l.key[a]) + l.span);
    }
  if (kmax[0] < 0) fail(name, "tree has no leaves");
  const long long nx = kmax[0] - kmin[0], ny = kmax[1] - kmin[1], nz = kmax[2] - kmin[2];
  if (nx * ny > kMaxVoxels || nx * ny * nz > kMaxVoxels)
    fail(name, "tree spans " + std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(nz) +
                   " voxels, more than the limit of " + std::to_string(kMaxVoxels));
  const Eigen::Vector3d origin = res * Eigen::Vector3d(static_cast<double>(kmin[0] - 32768),
                                                       static_cast<double>(kmin[1] - 32768),
                                                       static_cast<double>(kmin[2] - 32768));
  Grid g = Grid::filled(3, static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz), res, origin,
                        Cell::kUnknown);
  for (const Leaf& l : leaves) {
    const Cell c = l.occupied ? Cell::kOccupied : Cell::kFree;
    const int i0 = static_cast<int>(l.key[0] - kmin[0]), j0 = static_cast<int>(l.key[1] - kmin[1]),
              k0 = static_cast<int>(l.key[2] - kmin[2]);
    for (int k = k0; k < k0 + l.span; ++k)
      for (int j = j0; j < j0 + l.span; ++j) {
        const std::size_t row = g.index(i0, j, k);
        std::fill(g.cells.begin() + row, g.cells.begin() + row + l.span, c);
      }
  }
  return g;
}

Grid read_octomap(const std::string& path) { return decode_octomap(read_file_bytes(path), path); }

std::string encode_octomap_bt(const Grid& grid) {
  if (grid.dimension != 3) throw MapError("writing .bt: the grid is 2-D; extrude it to a height first");
  octomap::OcTree tree(grid.resolution);
  const double res = grid.resolution;
  const Eigen::Vector3d base = (grid.origin / res).array().round().matrix();
  if ((base.array().abs() + Eigen::Array3d(grid.nx, grid.ny, grid.nz)).maxCoeff() >= 32767)
    throw MapError("writing .bt: the grid does not fit OctoMap's key range of 32767 voxels either side of 0");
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
