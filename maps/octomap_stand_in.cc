#include "herd/maps/octomap_stand_in.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "herd/maps/world.h"

namespace herd::maps {
namespace {

constexpr int kTreeDepth = 16;
constexpr long long kZeroKey = 32768;  // OctoMap's key of coordinate 0

struct KeyBox {
  long long lo[3], hi[3];  // [lo, hi) per axis
};

bool overlaps(const KeyBox& a, const KeyBox& b) {
  for (int i = 0; i < 3; ++i)
    if (a.hi[i] <= b.lo[i] || b.hi[i] <= a.lo[i]) return false;
  return true;
}

bool contains(const KeyBox& outer, const KeyBox& inner) {
  for (int i = 0; i < 3; ++i)
    if (inner.lo[i] < outer.lo[i] || inner.hi[i] > outer.hi[i]) return false;
  return true;
}

// Writes the .bt node stream of the scene: 2-bit child codes 0 none, 1 free, 2 occupied, 3 inner (then its nodes).
class Writer {
 public:
  Writer(KeyBox box, std::vector<KeyBox> solids) : box_(box), solids_(std::move(solids)) {}

  std::string stream() {
    const KeyBox root{{0, 0, 0}, {1LL << kTreeDepth, 1LL << kTreeDepth, 1LL << kTreeDepth}};
    nodes_ = 1;
    node(root, 0);
    return out_;
  }
  long long nodes() const { return nodes_; }

 private:
  int code(const KeyBox& cube) const {
    if (!overlaps(cube, box_)) return 0;
    if (!contains(box_, cube)) return 3;
    bool touches = false;
    for (const KeyBox& s : solids_) {
      if (contains(s, cube)) return 2;
      touches = touches || overlaps(s, cube);
    }
    return touches ? 3 : 1;
  }

  void node(const KeyBox& cube, int depth) {
    const long long half = 1LL << (kTreeDepth - depth - 1);
    KeyBox child[8];
    int codes[8];
    unsigned bits[2] = {0, 0};
    for (int i = 0; i < 8; ++i) {
      for (int a = 0; a < 3; ++a) {
        child[i].lo[a] = cube.lo[a] + ((i >> a) & 1 ? half : 0);
        child[i].hi[a] = child[i].lo[a] + half;
      }
      codes[i] = code(child[i]);
      nodes_ += codes[i] != 0;
      bits[i / 4] |= static_cast<unsigned>(codes[i]) << (2 * (i % 4));
    }
    out_.push_back(static_cast<char>(bits[0]));
    out_.push_back(static_cast<char>(bits[1]));
    for (int i = 0; i < 8; ++i)
      if (codes[i] == 3) node(child[i], depth + 1);
  }

  KeyBox box_;
  std::vector<KeyBox> solids_;
  std::string out_;
  long long nodes_{0};
};

// The generators' uniform mapping of a 64-bit Mersenne Twister (maps/generate.cc), the same everywhere.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace

std::string campus_octomap_bt(const CampusParams& p) {
  const double r = p.resolution;
  if (!(r > 0.0) || !(p.size.minCoeff() >= 4.0 * r) || (p.size / r).maxCoeff() >= 32767.0 || p.buildings < 0)
    throw MapError("campus3d", "size", "must be >= 4 voxels and < 32767 voxels along each axis, resolution > 0");
  const long long n[3] = {std::lround(p.size.x() / r), std::lround(p.size.y() / r), std::lround(p.size.z() / r)};
  const KeyBox box{{kZeroKey, kZeroKey, kZeroKey}, {kZeroKey + n[0], kZeroKey + n[1], kZeroKey + n[2]}};
  std::vector<KeyBox> solids{{{box.lo[0], box.lo[1], kZeroKey}, {box.hi[0], box.hi[1], kZeroKey + 1}}};  // ground
  Random rng(p.seed);
  for (int b = 0; b < p.buildings; ++b) {
    const double w = rng.uniform(8.0, 40.0), d = rng.uniform(8.0, 40.0), h = rng.uniform(4.0, 18.0);
    const double x = rng.uniform(0.0, std::max(0.0, p.size.x() - w)), y = rng.uniform(0.0, std::max(0.0, p.size.y() - d));
    auto key = [&](double v, int a) { return std::min(box.hi[a], kZeroKey + std::lround(v / r)); };
    solids.push_back({{key(x, 0), key(y, 1), kZeroKey}, {key(x + w, 0), key(y + d, 1), key(std::min(h, p.size.z()), 2)}});
  }
  Writer w(box, solids);
  const std::string data = w.stream();
  std::string out = "# Octomap OcTree binary file\n# herd map generate campus3d (a stand-in for an outdoor scan)\n";
  char res[64];
  std::snprintf(res, sizeof(res), "%.17g", r);
  out += "id OcTree\nsize " + std::to_string(w.nodes()) + "\nres " + res + "\ndata\n";
  return out + data;
}

}  // namespace herd::maps
