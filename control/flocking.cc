#include "herd/control/flocking.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "control/internal/lanes.h"

namespace herd::control::flocking {
namespace {
constexpr int kLeafSize = 16;  // sheep per leaf: below this a node is summed pair by pair
constexpr int kMaxDepth = 48;  // coincident sheep stop the subdivision here
constexpr int kPartDepth = 2;  // the build's parts: the subtrees at this depth, built on the threads
constexpr std::size_t kMaxParts = std::size_t{1} << (3 * kPartDepth);  // 8^kPartDepth (3-D)
// Sheep per target cell (2-D, 3-D): the largest nodes of at most this many share a walk.
constexpr double kCellSize2 = 256, kCellSize3 = 512;
// tau_l / tau of the budgeted walk (docs/large-herds.md): a group may err by more than tau times its own 1/d^2 sum
// at its opening radius and the sheep still meet tau A_i, as the exact near pairs carry a large part of A_i and each
// group's bound is taken at its own R (below its opening angle).
constexpr double kLoose2 = 2.0, kLoose3 = 2.0;
// The l = 2 coefficient rho of a planar group's monopole error, (3/4 B_2 + 9/2 delta)/B_2: 3/4 for an isotropic group
// (delta = 0), 3 (the Legendre bound) for sheep on a line; the angle tables round it up to sixteenths of the range.
constexpr double kRhoMin = 0.75, kRhoMax = 3.0;
}  // namespace

double monopole_error_bound(double theta) {
  return theta * theta * (3.0 - 2.0 * theta) / ((1.0 - theta) * (1.0 - theta));
}

double local_error_bound(double theta) {
  return theta * theta * theta * (4.0 - 3.0 * theta) / ((1.0 - theta) * (1.0 - theta));
}

double planar_quadrupole_bound(double b2sum, double dxx, double sxy) {
  return 0.75 * b2sum + 2.25 * std::sqrt(dxx * dxx + 4.0 * sxy * sxy);
}

double spatial_quadrupole_bound(const std::array<double, 6>& Q) {
  const double f2 = Q[0] * Q[0] + Q[3] * Q[3] + Q[5] * Q[5] + 2.0 * (Q[1] * Q[1] + Q[2] * Q[2] + Q[4] * Q[4]);
  return std::sqrt(1.5 * f2);
}

double opening_angle(double tolerance, double q, double rho) {
  double lo = 0.0, hi = 0.9;  // the condition holds at lo throughout (capped at 0.9)
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (q * (rho * mid * mid + local_error_bound(mid)) * (1.0 + q * mid * mid) <= tolerance ? lo : hi) = mid;
  }
  return lo;
}

double equilibrium_spacing(const HerdParams& hp) {
  if (!(hp.flock_attraction > 0.0) || !(hp.flock_repulsion > 0.0)) return 1.0;
  return std::cbrt(hp.flock_repulsion / hp.flock_attraction);
}

double cutoff(const HerdParams& hp) {
  return hp.flock_cutoff >= 0.0 ? hp.flock_cutoff : equilibrium_spacing(hp);
}

Vec3 exact_repulsion(const std::vector<Vec3>& sheep, std::size_t i, double min_distance) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < sheep.size(); ++k) {
    if (k == i) continue;
    const Vec3 e = sheep[i] - sheep[k];
    const double d = std::max(e.norm(), min_distance);
    sum += e / (d * d * d);
  }
  return sum;
}

double repulsion_scale(const std::vector<Vec3>& sheep, std::size_t i, double min_distance) {
  double a = 0.0;
  for (std::size_t k = 0; k < sheep.size(); ++k) {
    if (k == i) continue;
    const double d = std::max((sheep[i] - sheep[k]).norm(), min_distance);
    a += 1.0 / (d * d);
  }
  return a;
}

bool simd_available(Simd simd) {
  switch (simd) {
    case Simd::kBest:
    case Simd::kPortable:
      return true;
#ifdef HERD_LANES_X86
    case Simd::kSse2:
      return __builtin_cpu_supports("sse2");
    case Simd::kAvx:
      return __builtin_cpu_supports("avx");
    case Simd::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#endif
    default:
      return false;
  }
}

Simd simd_best() {
  static const Simd best = [] {  // the CPU does not change: asked once
    for (Simd s : {Simd::kAvx512, Simd::kAvx, Simd::kSse2})
      if (simd_available(s)) return s;
    return Simd::kPortable;
  }();
  return best;
}

namespace {
// The set `simd` asks for when this CPU has it, else the widest it has (never kBest).
Simd runnable(Simd simd) { return simd != Simd::kBest && simd_available(simd) ? simd : simd_best(); }

// Items [0, count) taken from both ends, in one word: the next from the front (low half), the end of those left
// (high half; counts below 2^32). The caller takes from the front and worker 1 from the back, so each tends to take
// the items it took the step before, whose data is still in its core's cache; more workers take from the front.
std::uint64_t ends_of(std::size_t count) { return static_cast<std::uint64_t>(count) << 32; }

// The next item below `limit` from the front or the back of *ends into k; false when none is left below it.
bool take_end(std::atomic<std::uint64_t>* ends, bool back, std::size_t limit, std::size_t* k) {
  std::uint64_t e = ends->load(std::memory_order_relaxed);
  for (;;) {
    const std::size_t lo = e & 0xffffffffu, hi = std::min<std::size_t>(e >> 32, limit);
    if (lo >= hi) return false;
    *k = back ? hi - 1 : lo;
    const std::uint64_t next = back ? (static_cast<std::uint64_t>(*k) << 32) | lo : e + 1;
    if (ends->compare_exchange_weak(e, next, std::memory_order_relaxed)) return true;
  }
}

// f(k) for every k < count, each thread of the pool taking one k at a time from an end (take_end) until none is
// left (no pool or one thread: in order here). Each k is computed by the same code whichever thread takes it, so the
// values do not depend on the thread count or the schedule. On threads, each thread first calls `first()` (a
// preparation that computes nothing).
template <class F, class First>
void each_taken(ThreadPool* pool, int threads, std::size_t count, F f, First first) {
  if (pool == nullptr || threads <= 1) {
    for (std::size_t k = 0; k < count; ++k) f(k);
    return;
  }
  std::atomic<std::uint64_t> ends{ends_of(count)};
  parallel_for(*pool, static_cast<std::size_t>(threads), threads, [&](std::size_t chunk, std::size_t) {
    first();
    for (std::size_t k; take_end(&ends, chunk == 1, count, &k);) f(k);
  });
}
template <class F>
void each_taken(ThreadPool* pool, int threads, std::size_t count, F f) {
  each_taken(pool, threads, count, f, [] {});
}
}  // namespace

const char* simd_name(Simd simd) {
  switch (simd) {
    case Simd::kPortable:
      return "portable";
    case Simd::kSse2:
      return "sse2";
    case Simd::kAvx:
      return "avx";
    case Simd::kAvx512:
      return "avx512";
    default:
      return "best";
  }
}

void RepulsionTree::build(const std::vector<Vec3>& sheep, int dim, double tolerance, double cutoff,
                          double min_distance, ThreadPool* pool, int threads,
                          const std::function<void()>& beside) {
  sheep_ = &sheep;
  dim_ = dim;
  tolerance_ = tolerance;
  far_ = std::max(cutoff, min_distance);
  min_distance_ = min_distance;
  loose_ = (dim == 2 ? kLoose2 : kLoose3) * tolerance;
  simd_used_ = runnable(simd_);
  if (tolerance != table_tolerance_ || dim != table_dim_) {  // the angle tables depend on tau and the dimension only
    table_tolerance_ = tolerance;
    table_dim_ = dim;
    const std::size_t rows = dim == 3 ? 1 : angles_.size();  // 3-D walks add the quadrupole: rho = 0, one row
    for (std::size_t j = 0; j < rows; ++j)
      for (std::size_t k = 0; k < angles_[j].size(); ++k) {
        const double q = (k + 1.0) / 32.0, rho = dim == 3 ? 0.0 : kRhoMin + (kRhoMax - kRhoMin) * (j + 1.0) / 16.0;
        angles_[j][k] = opening_angle(tolerance, q, rho);
        loose_angles_[j][k] = opening_angle(loose_, q, rho);
      }
  }
  const int n = static_cast<int>(sheep.size());
  order_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) order_[static_cast<std::size_t>(k)] = k;
  scratch_.resize(order_.size());
  nodes_.clear();
  cells_.clear();
  field_.resize(order_.size());  // every sheep is in one cell, whose evaluation writes it
  bound_.resize(order_.size());
  if (n == 0) {
    if (beside) beside();
    return;
  }
  Vec3 lo = sheep[0], hi = sheep[0], sum = Vec3::Zero();
  for (const Vec3& s : sheep) {
    lo = lo.cwiseMin(s);
    hi = hi.cwiseMax(s);
    sum += s;
  }
  const double half = 0.5 * (hi - lo).maxCoeff() * (1.0 + 1e-9) + 1e-12;
  codes_.resize(order_.size());
  ranks_.resize(order_.size());
  xs_.resize(order_.size());  // written leaf by leaf, in tree order, by finish()
  ys_.resize(order_.size());
  zs_.resize(order_.size());
  nodes_.push_back(Node::over(0, n));
  if (pool != nullptr && threads > 1) {  // the top split on this thread, `beside` on a worker, then the parts
    if (parts_.size() < kMaxParts) parts_.resize(kMaxParts);  // not grown while the threads read it
    Handout handout;  // the subtrees at kPartDepth, built in parallel (the same tree)
    parallel_for(*pool, static_cast<std::size_t>(threads), threads, [&](std::size_t chunk, std::size_t) {
      if (chunk == 0) {
        struct Done {  // set however the split ends, so that no thread waits for more parts
          Handout& h;
          ~Done() { h.done.store(true, std::memory_order_release); }
        } done{handout};
        split(nodes_, quads_, 0, 0.5 * (lo + hi), half, 0, sum, &handout);
      } else if (chunk == 1 && beside) {
        beside();
      }
      build_handed(handout, chunk == 1);
    });
    if (handout.count > 0) place_parts(handout.count, pool, threads);
  } else {
    if (beside) beside();
    split(nodes_, quads_, 0, 0.5 * (lo + hi), half, 0, sum, nullptr);
  }
  std::vector<int> stack{0};  // the cells: the largest nodes of at most kCellSize2 or kCellSize3 sheep, in tree order
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    const Node& nd = nodes_[static_cast<std::size_t>(id)];
    if (nd.count <= (dim == 3 ? kCellSize3 : kCellSize2) || nd.children == 0) {
      cells_.push_back(id);
    } else {
      for (int c = nd.children - 1; c >= 0; --c) stack.push_back(nd.first_child + c);
    }
  }
  each_taken(
      pool, threads, cells_.size(), [&](std::size_t c) { evaluate(nodes_[static_cast<std::size_t>(cells_[c])]); },
      [&] { warm(); });
}

// Reads the tree once in address order, so that a thread's walks find in its cache what the other threads built:
// streamed lines arrive at the memory's rate, those a walk asks for one by one at its latency.
void RepulsionTree::warm() const {
  double sum = 0.0;
  for (const Node& nd : nodes_) sum += nd.count;
  for (std::size_t k = 0; k < xs_.size(); k += 8) sum += xs_[k] + ys_[k] + (dim_ == 3 ? zs_[k] : 0.0);
  volatile double sink = sum;  // the reads are the point: kept
  (void)sink;
}

// Count, centroid and radius b of a node from its sheep, whose sum is `sum` [m]; when `coded`, also each sheep's
// quadrant/octant about `centre` (codes_), its place among that child's sheep (ranks_) and the sheep in each
// (counts[c] += ...): the split's first pass; else (a leaf) its sheep's positions in tree order (xs_, ys_, zs_).
// kDim is dim_ (the quadrupole: 3-D only).
template <int kDim>
void RepulsionTree::finish(Node* node, std::array<double, 6>* quad, const Vec3& sum, const Vec3& centre, bool coded,
                           int* counts) {
  node->count = node->end - node->begin;
  node->centroid = sum / node->count;
  const Vec3 mean = node->centroid;  // in registers for the loop
  double b2 = 0.0, b2sum = 0.0, dxx = 0.0, sxy = 0.0;
  std::array<double, 6> Q{};  // in registers for the loop
  for (int k = node->begin; k < node->end; ++k) {
    const Vec3& s = (*sheep_)[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])];
    if (coded) {
      int c = (s.x() >= centre.x() ? 1 : 0) | (s.y() >= centre.y() ? 2 : 0);
      if (kDim == 3) c |= s.z() >= centre.z() ? 4 : 0;
      codes_[static_cast<std::size_t>(k)] = static_cast<unsigned char>(c);
      ranks_[static_cast<std::size_t>(k)] = counts[c]++;
    } else {  // a leaf: its sheep's positions in tree order (the leaves cover the tree once)
      xs_[static_cast<std::size_t>(k)] = s.x();
      ys_[static_cast<std::size_t>(k)] = s.y();
      zs_[static_cast<std::size_t>(k)] = s.z();
    }
    const Vec3 u = s - mean;
    const double u2 = u.squaredNorm();
    b2 = std::max(b2, u2);
    b2sum += u2;
    dxx += u.x() * u.x() - u.y() * u.y();
    sxy += u.x() * u.y();
    if (kDim != 3) continue;
    Q[0] += 3.0 * u.x() * u.x() - u2;
    Q[1] += 3.0 * u.x() * u.y();
    Q[2] += 3.0 * u.x() * u.z();
    Q[3] += 3.0 * u.y() * u.y() - u2;
    Q[4] += 3.0 * u.y() * u.z();
    Q[5] += 3.0 * u.z() * u.z() - u2;
  }
  *quad = Q;
  bounds(node, *quad, b2, b2sum, dxx, sxy);
}

// A node's radius, l = 2 coefficient rho, opening radii and error terms from its squared radius b2 [m^2], B_2
// [m^2] and the planar moments dxx, sxy (or its quadrupole in 3-D).
void RepulsionTree::bounds(Node* node, const std::array<double, 6>& quad, double b2, double sum, double dxx,
                           double sxy) const {
  node->b = std::sqrt(b2);
  node->b2sum = sum;
  node->q = node->b > 0.0 ? sum / (node->count * node->b * node->b) : 0.0;
  // The monopole's error at R >= b/theta from c is at most N q (rho theta^2 + h(theta))/R^2: the l = 2 term
  // rho B_2/R^4 (planar_quadrupole_bound in 2-D, spatial_quadrupole_bound in 3-D; rho <= 3), the rest
  // sum_{l>=3} (l+1) |u|^l/R^(l+2) <= N q h(theta)/R^2. The 3-D walk adds the quadrupole (its rho is 0).
  if (!(sum > 0.0)) {
    node->rho = kRhoMax;
  } else if (dim_ == 3) {
    node->rho = std::min(kRhoMax, spatial_quadrupole_bound(quad) / sum);
  } else {
    node->rho = std::min(kRhoMax, std::max(kRhoMin, planar_quadrupole_bound(sum, dxx, sxy) / sum));
  }
  const double rho = dim_ == 3 ? 0.0 : node->rho;
  // Opening radii: b/R at most the angle whose bound, scaled by q = B_2/(N b^2) <= 1, meets the tolerance
  // (q and rho rounded up, to a multiple of 1/32 and to a sixteenth of [3/4, 3]: the table's angle is never larger
  // than the exact one); the loose one for the budgeted walk, the strict one for its fallback. A group used at
  // R >= r_open, theta = b/R <= theta_o = b/r_open, errs by at most rho B_2/R^4 + (B_2/b^2) h(theta)/R^2
  // <= err2/R^4 + err3/R^5, as h(theta)/theta^3 = (4 - 3 theta)/(1 - theta)^2 grows with theta.
  const double q = b2 > 0.0 ? sum / (node->count * b2) : 0.0;
  const auto slot = static_cast<std::size_t>(q > 0.0 ? std::min(31.0, std::ceil(q * 32.0) - 1.0) : 0.0);
  const auto row = static_cast<std::size_t>(
      dim_ == 3 ? 0.0 : std::min(15.0, std::max(0.0, std::ceil((rho - kRhoMin) / (kRhoMax - kRhoMin) * 16.0) - 1.0)));
  auto radius = [&](const Table& angles) {
    return std::max(q > 0.0 ? node->b / angles[row][slot] : 0.0, far_ + node->b);
  };
  const double strict = radius(angles_), loose = radius(loose_angles_);
  node->open2_strict = strict * strict;
  node->open2 = loose * loose;
  node->open = loose;
  auto tail = [&](double open) {
    const double t = node->b / open;
    return sum * node->b * (4.0 - 3.0 * t) / ((1.0 - t) * (1.0 - t));
  };
  node->err2 = rho * sum;
  node->err3 = tail(loose);
  node->err3_strict = tail(strict);
}

// Splits node `id` of `nodes` (box centre, half-width; `sum`: its sheep's sum [m]) into its non-empty
// quadrants/octants, stably, and recurses (with `handout`, nodes at depth kPartDepth are left to it as parts_):
// finish() with the sheep's codes, ranks and counts, then the scatter (each sheep to its child's start plus its
// rank: no store waits on the one before) and each child's sum in its own order (so the child's centroid is the one
// a pass over it would give).
int RepulsionTree::split(Nodes& nodes, Quads& quads, int id, const Vec3& centre, double half, int depth,
                         const Vec3& sum, Handout* handout) {
  if (handout != nullptr && depth == kPartDepth) {  // left to the threads, with the other subtrees at this depth
    Part& part = parts_[handout->count++];
    part.node = id;
    part.begin = nodes[static_cast<std::size_t>(id)].begin;
    part.end = nodes[static_cast<std::size_t>(id)].end;
    part.centre = centre;
    part.half = half;
    part.depth = depth;
    part.sum = sum;
    handout->ready.store(handout->count, std::memory_order_release);  // the threads may build it now
    return id;
  }
  quads.resize(nodes.size());
  const int begin = nodes[static_cast<std::size_t>(id)].begin, end = nodes[static_cast<std::size_t>(id)].end;
  const bool leaf = end - begin <= kLeafSize || depth >= kMaxDepth;
  std::array<int, 9> start{};  // start[c]: child c's first position, relative to begin
  Node* node = &nodes[static_cast<std::size_t>(id)];
  if (dim_ == 3) {
    finish<3>(node, &quads[static_cast<std::size_t>(id)], sum, centre, !leaf, start.data() + 1);
  } else {
    finish<2>(node, &quads[static_cast<std::size_t>(id)], sum, centre, !leaf, start.data() + 1);
  }
  if (leaf) return id;
  const int kids = 1 << dim_;
  for (int c = 0; c < kids; ++c) start[static_cast<std::size_t>(c + 1)] += start[static_cast<std::size_t>(c)];
  std::array<Vec3, 8> sums;  // each child's sum, in its own order (the scatter keeps it) [m]
  for (int k = begin; k < end; ++k) {
    const auto c = static_cast<std::size_t>(codes_[static_cast<std::size_t>(k)]);
    const auto to = static_cast<std::size_t>(begin + start[c] + ranks_[static_cast<std::size_t>(k)]);  // no chain by c
    scratch_[to] = order_[static_cast<std::size_t>(k)];
  }
  for (int c = 0; c < kids; ++c) {  // each child's sum in its order, in a register (not through memory by c)
    Vec3 acc = Vec3::Zero();
    for (int k = begin + start[static_cast<std::size_t>(c)]; k < begin + start[static_cast<std::size_t>(c + 1)]; ++k)
      acc += (*sheep_)[static_cast<std::size_t>(scratch_[static_cast<std::size_t>(k)])];
    sums[static_cast<std::size_t>(c)] = acc;
  }
  std::copy(scratch_.begin() + begin, scratch_.begin() + end, order_.begin() + begin);
  const int first = static_cast<int>(nodes.size());
  for (int c = 0; c < kids; ++c) {
    if (start[static_cast<std::size_t>(c + 1)] == start[static_cast<std::size_t>(c)]) continue;
    const auto c0 = static_cast<std::size_t>(c);
    nodes.push_back(Node::over(begin + start[c0], begin + start[c0 + 1]));
  }
  nodes[static_cast<std::size_t>(id)].first_child = first;
  nodes[static_cast<std::size_t>(id)].children = static_cast<int>(nodes.size()) - first;
  int slot = first;
  for (int c = 0; c < kids; ++c) {
    if (start[static_cast<std::size_t>(c + 1)] == start[static_cast<std::size_t>(c)]) continue;
    Vec3 mid = centre;
    for (int a = 0; a < dim_; ++a) mid[a] += ((c >> a) & 1 ? 0.5 : -0.5) * half;
    split(nodes, quads, slot++, mid, 0.5 * half, depth + 1, sums[static_cast<std::size_t>(c)], handout);
  }
  return id;
}

// Builds the parts handed out, one at a time from the front as the split leaves them, or from the back (`back`)
// once it is done (take_end), until none is left; waits, polling, while there is none to take. Each part's subtree
// is built in its own nodes (part.nodes[0] is the part's node) by the same code whichever thread takes it.
void RepulsionTree::build_handed(Handout& handout, bool back) {
  for (int polls = 0;; ++polls) {
    const bool done = handout.done.load(std::memory_order_acquire);
    std::size_t k;
    if ((!back || done) && take_end(&handout.ends, back, handout.ready.load(std::memory_order_acquire), &k)) {
      Part& part = parts_[k];
      part.nodes.assign(1, Node::over(part.begin, part.end));
      part.quads.clear();
      split(part.nodes, part.quads, 0, part.centre, part.half, part.depth, part.sum, nullptr);
      continue;
    }
    if (done) return;
    spin_pause(polls);
  }
}

// Places the built parts in nodes_ in part order (a part's node m > 0 at nodes_[offset + m]), on the threads. With
// build_handed, the tree does not depend on the thread count.
void RepulsionTree::place_parts(std::size_t parts, ThreadPool* pool, int threads) {
  std::size_t total = nodes_.size();
  for (std::size_t k = 0; k < parts; ++k) {
    parts_[k].offset = static_cast<int>(total) - 1;
    total += parts_[k].nodes.size() - 1;
  }
  nodes_.resize(total);
  quads_.resize(total);
  each_taken(pool, threads, parts, [&](std::size_t k) {
    const Part& part = parts_[k];
    auto place = [&](std::size_t to, std::size_t m) {
      Node nd = part.nodes[m];
      if (nd.children > 0) nd.first_child += part.offset;
      nodes_[to] = nd;
      quads_[to] = part.quads[m];
    };
    place(static_cast<std::size_t>(part.node), 0);
    for (std::size_t m = 1; m < part.nodes.size(); ++m) place(static_cast<std::size_t>(part.offset) + m, m);
  });
}

// The local expansion of the far field about a cell's centroid: F(w) = f + J w + (1/2) H[w, w] [1/m^2].
struct RepulsionTree::Local {
  Vec3 f{Vec3::Zero()};
  double J[3][3]{};
  double H[3][3][3]{};
  // Adds N K(r + w), K(e) = e/|e|^3, to second order in w; r = z - c, R = |r|; dim: 2 or 3 (the loops' bound, known
  // when compiled).
  template <int dim>
  void add(double N, const Vec3& r, double R) {
    const double i2 = 1.0 / (R * R), i3 = N * i2 / R, i5 = 3.0 * i3 * i2, i7 = 5.0 * i5 * i2;
    f += i3 * r;
    for (int a = 0; a < dim; ++a)
      for (int b = 0; b < dim; ++b) {
        J[a][b] += (a == b ? i3 : 0.0) - i5 * r[a] * r[b];
        for (int c = 0; c < dim; ++c)
          H[a][b][c] += i7 * r[a] * r[b] * r[c] -
                        i5 * ((a == b ? r[c] : 0.0) + (a == c ? r[b] : 0.0) + (b == c ? r[a] : 0.0));
      }
  }
  template <int dim>
  Vec3 at(const Vec3& w) const {
    Vec3 out = f;
    for (int a = 0; a < dim; ++a)
      for (int b = 0; b < dim; ++b) {
        double hw = 0.0;
        for (int c = 0; c < dim; ++c) hw += H[a][b][c] * w[c];
        out[a] += (J[a][b] + 0.5 * hw) * w[b];
      }
    return out;
  }
};

// The per-sheep walks, once per lane set (control/internal/walk.h).
#define HERD_WALK_SET kPortable
#define HERD_WALK_NS portable
#define HERD_WALK_TARGET 
#include "control/internal/walk.h"
#undef HERD_WALK_SET
#undef HERD_WALK_NS
#undef HERD_WALK_TARGET
#ifdef HERD_LANES_X86
#define HERD_WALK_SET kSse2
#define HERD_WALK_NS sse2
#define HERD_WALK_TARGET 
#include "control/internal/walk.h"
#undef HERD_WALK_SET
#undef HERD_WALK_NS
#undef HERD_WALK_TARGET
#define HERD_WALK_SET kAvx
#define HERD_WALK_NS avx
#define HERD_WALK_TARGET HERD_LANES_AVX_TARGET
#include "control/internal/walk.h"
#undef HERD_WALK_SET
#undef HERD_WALK_NS
#undef HERD_WALK_TARGET
#define HERD_WALK_SET kAvx512
#define HERD_WALK_NS avx512
#define HERD_WALK_TARGET HERD_LANES_AVX512_TARGET
#include "control/internal/walk.h"
#undef HERD_WALK_SET
#undef HERD_WALK_NS
#undef HERD_WALK_TARGET
#endif

// Calls f(Walk<set>()) for `simd`, one runnable() returned.
template <class F>
void RepulsionTree::with_walk(Simd simd, F f) {
  switch (simd) {
#ifdef HERD_LANES_X86
    case Simd::kAvx512:
      return f(Walk<Simd::kAvx512>());
    case Simd::kAvx:
      return f(Walk<Simd::kAvx>());
    case Simd::kSse2:
      return f(Walk<Simd::kSse2>());
#endif
    default:
      return f(Walk<Simd::kPortable>());
  }
}

void herder_repulsion(const std::vector<Vec3>& sheep, const int* index, std::size_t count,
                      const std::vector<Vec3>& herders, double gain, double min_distance, Vec3* out, Simd simd) {
  RepulsionTree::with_walk(runnable(simd), [&](auto walk) {
    decltype(walk)::herders(sheep, index, count, herders, gain, min_distance, out);
  });
}

void within_reach(const Vec3* s0, const Vec3* s1, std::size_t count, const std::vector<Vec3>& h0,
                  const std::vector<Vec3>& h1, double reach, char* out, Simd simd) {
  RepulsionTree::with_walk(runnable(simd), [&](auto walk) {
    decltype(walk)::template reach<false>(s0, s1, count, h0, h1, reach, out);
  });
}

void any_within_reach(const Vec3* s0, const Vec3* s1, std::size_t count, const std::vector<Vec3>& h0,
                      const std::vector<Vec3>& h1, double reach, char* out, Simd simd) {
  RepulsionTree::with_walk(runnable(simd), [&](auto walk) {
    decltype(walk)::template reach<true>(s0, s1, count, h0, h1, reach, out);
  });
}

// A cell with the loose tolerance: its shared walk, then, a batch of sheep at a time in the build's instruction set,
// each sheep's near pairs and undecided walks. A sheep whose bound E exceeds tau A_lo (A_lo <= A_i) is summed again
// by the strict walk from the root.
void RepulsionTree::evaluate(const Node& cell) {
  if (dim_ == 3) {
    evaluate_in<3>(cell);
  } else {
    evaluate_in<2>(cell);
  }
}

// evaluate() in kDim dimensions (2-D skips the z terms, which are zero there).
template <int kDim>
void RepulsionTree::evaluate_in(const Node& cell) {
  Local local;
  double cell_bound = 0.0, cell_scale = 0.0;
  std::vector<int> near, undecided;
  auto use = [&](const Node& nd, const Vec3& r, double R, double err) {
    local.add<kDim>(nd.count, r, R);
    cell_bound += err;
    cell_scale += nd.count / ((R + cell.b) * (R + cell.b) + nd.b2sum / nd.count);  // AM-HM, |x - c| <= R + a
  };
  auto opened = [&](int id) { near.push_back(id); };
  auto left = [&](int id) { undecided.push_back(id); };
  with_walk(simd_used_, [&](auto walk) {
    decltype(walk)::cells(*this, cell, use, opened, left);
    decltype(walk)::template sheep<kDim>(this, cell, local, near, undecided, cell_bound, cell_scale);
  });
}

}  // namespace herd::control::flocking
