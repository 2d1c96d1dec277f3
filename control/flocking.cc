#include "herd/control/flocking.h"

#include <algorithm>
#include <array>
#include <cmath>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace herd::control::flocking {
namespace {
constexpr int kLeafSize = 8;   // sheep per leaf: below this a node is summed pair by pair
constexpr int kMaxDepth = 48;  // coincident sheep stop the subdivision here
constexpr double kCellSize = 128;  // sheep per target cell: the largest nodes of at most this many share a walk
// tau_l / tau of the budgeted walk (docs/large-herds.md): where the exact near pairs carry a large part of A_i
// (2-D) a group may err by more than tau times its own 1/d^2 sum and the sheep still meet tau A_i.
constexpr double kLoose2 = 3.0, kLoose3 = 1.5;
}  // namespace

double monopole_error_bound(double theta) {
  return theta * theta * (3.0 - 2.0 * theta) / ((1.0 - theta) * (1.0 - theta));
}

double local_error_bound(double theta) {
  return theta * theta * theta * (4.0 - 3.0 * theta) / ((1.0 - theta) * (1.0 - theta));
}

double opening_angle(double tolerance) {
  double lo = 0.0, hi = 0.9;  // g(0.9) (1.9)^2 >> 1 >= tau
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (monopole_error_bound(mid) * (1.0 + mid) * (1.0 + mid) <= tolerance ? lo : hi) = mid;
  }
  return lo;
}

double equilibrium_spacing(const HerdParams& hp) {
  if (!(hp.flock_attraction > 0.0) || !(hp.flock_repulsion > 0.0)) return 1.0;
  return std::cbrt(hp.flock_repulsion / hp.flock_attraction);
}

double cutoff(const HerdParams& hp) {
  return hp.flock_cutoff >= 0.0 ? hp.flock_cutoff : equilibrium_spacing(hp) / std::sqrt(hp.flock_tolerance);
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

void RepulsionTree::build(const std::vector<Vec3>& sheep, int dim, double tolerance, double cutoff,
                          double min_distance, ThreadPool* pool, int threads) {
  sheep_ = &sheep;
  dim_ = dim;
  tolerance_ = tolerance;
  far_ = std::max(cutoff, min_distance);
  min_distance_ = min_distance;
  loose_ = (dim == 2 ? kLoose2 : kLoose3) * tolerance;
  for (std::size_t k = 0; k < angles_.size(); ++k) {
    angles_[k] = opening_angle(tolerance / ((k + 1.0) / 32.0));
    loose_angles_[k] = opening_angle(loose_ / ((k + 1.0) / 32.0));
  }
  const int n = static_cast<int>(sheep.size());
  order_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) order_[static_cast<std::size_t>(k)] = k;
  scratch_.resize(order_.size());
  nodes_.clear();
  cells_.clear();
  field_.assign(order_.size(), Vec3::Zero());
  bound_.assign(order_.size(), 0.0);
  if (n == 0) return;
  Vec3 lo = sheep[0], hi = sheep[0];
  for (const Vec3& s : sheep) {
    lo = lo.cwiseMin(s);
    hi = hi.cwiseMax(s);
  }
  const double half = 0.5 * (hi - lo).maxCoeff() * (1.0 + 1e-9) + 1e-12;
  nodes_.push_back(Node{});
  nodes_[0].begin = 0;
  nodes_[0].end = n;
  split(0, 0.5 * (lo + hi), half, 0);
  xs_.resize(order_.size());
  ys_.resize(order_.size());
  zs_.resize(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const Vec3& s = sheep[static_cast<std::size_t>(order_[k])];
    xs_[k] = s.x();
    ys_[k] = s.y();
    zs_[k] = s.z();
  }
  std::vector<int> stack{0};  // the cells: the largest nodes of at most kCellSize sheep, in tree order
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    const Node& nd = nodes_[static_cast<std::size_t>(id)];
    if (nd.count <= kCellSize || nd.children == 0) {
      cells_.push_back(id);
    } else {
      for (int c = nd.children - 1; c >= 0; --c) stack.push_back(nd.first_child + c);
    }
  }
  auto work = [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) evaluate(nodes_[static_cast<std::size_t>(cells_[c])]);
  };
  if (pool != nullptr && threads > 1) {
    parallel_for(*pool, cells_.size(), threads, work);
  } else {
    work(0, cells_.size());
  }
}

// Centroid, count and radius b of a node from its sheep.
void RepulsionTree::finish(Node* node) const {
  Vec3 c = Vec3::Zero();
  for (int k = node->begin; k < node->end; ++k) c += (*sheep_)[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])];
  node->count = node->end - node->begin;
  node->centroid = c / node->count;
  double b2 = 0.0, sum = 0.0;
  for (int k = node->begin; k < node->end; ++k) {
    const double u2 = ((*sheep_)[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] - node->centroid).squaredNorm();
    b2 = std::max(b2, u2);
    sum += u2;
  }
  node->b = std::sqrt(b2);
  node->b2sum = sum;
  // Opening radii: b/R at most the angle whose bound, scaled by q = B_2/(N b^2) <= 1, meets the tolerance
  // (q rounded up to a multiple of 1/32: the table's angle is never larger than the exact one); the loose one
  // for the budgeted walk, the strict one for its fallback. err: N q g(b/r_open), the error times R^2 of a group
  // used at R >= r_open; own: N/(1 + b/r_open)^2 <= R^2 times its sum of 1/d^2.
  const double q = b2 > 0.0 ? sum / (node->count * b2) : 0.0;
  const auto slot = static_cast<std::size_t>(q > 0.0 ? std::min(31.0, std::ceil(q * 32.0) - 1.0) : 0.0);
  auto radius = [&](const std::array<double, 32>& angles) {
    return std::max(q > 0.0 ? node->b / angles[slot] : 0.0, far_ + node->b);
  };
  const double strict = radius(angles_), loose = radius(loose_angles_);
  node->open2_strict = strict * strict;
  node->open2 = loose * loose;
  node->open = loose;
  node->err_strict = node->count * q * monopole_error_bound(node->b / strict);
  node->err = node->count * q * monopole_error_bound(node->b / loose);
  node->own = node->count / ((1.0 + node->b / loose) * (1.0 + node->b / loose));
}

// Splits node `id` (box centre, half-width) into its non-empty quadrants/octants, stably, and recurses.
int RepulsionTree::split(int id, const Vec3& centre, double half, int depth) {
  finish(&nodes_[static_cast<std::size_t>(id)]);
  const int begin = nodes_[static_cast<std::size_t>(id)].begin, end = nodes_[static_cast<std::size_t>(id)].end;
  if (end - begin <= kLeafSize || depth >= kMaxDepth) return id;
  const int kids = 1 << dim_;
  std::array<int, 9> start{};
  auto code = [&](int k) {
    const Vec3& s = (*sheep_)[static_cast<std::size_t>(k)];
    int c = 0;
    for (int a = 0; a < dim_; ++a) c |= (s[a] >= centre[a] ? 1 : 0) << a;
    return c;
  };
  for (int k = begin; k < end; ++k) ++start[static_cast<std::size_t>(code(order_[static_cast<std::size_t>(k)]) + 1)];
  for (int c = 0; c < kids; ++c) start[static_cast<std::size_t>(c + 1)] += start[static_cast<std::size_t>(c)];
  std::array<int, 9> fill = start;
  for (int k = begin; k < end; ++k) {
    const int s = order_[static_cast<std::size_t>(k)];
    scratch_[static_cast<std::size_t>(begin + fill[static_cast<std::size_t>(code(s))]++)] = s;
  }
  std::copy(scratch_.begin() + begin, scratch_.begin() + end, order_.begin() + begin);
  const int first = static_cast<int>(nodes_.size());
  for (int c = 0; c < kids; ++c) {
    if (start[static_cast<std::size_t>(c + 1)] == start[static_cast<std::size_t>(c)]) continue;
    Node child;
    child.begin = begin + start[static_cast<std::size_t>(c)];
    child.end = begin + start[static_cast<std::size_t>(c + 1)];
    nodes_.push_back(child);
  }
  nodes_[static_cast<std::size_t>(id)].first_child = first;
  nodes_[static_cast<std::size_t>(id)].children = static_cast<int>(nodes_.size()) - first;
  int slot = first;
  for (int c = 0; c < kids; ++c) {
    if (start[static_cast<std::size_t>(c + 1)] == start[static_cast<std::size_t>(c)]) continue;
    Vec3 mid = centre;
    for (int a = 0; a < dim_; ++a) mid[a] += ((c >> a) & 1 ? 0.5 : -0.5) * half;
    split(slot++, mid, 0.5 * half, depth + 1);
  }
  return id;
}

// Whether `group` at R = |z - c| from the cell's centroid z is used whole for the cell: no pair closer than
// max(r_c, d_min), and its monopole error (at R - a or more from c) plus the truncation of its field's second-order
// expansion about z, times (R + a + b)^2, at most tau_l. *error: N (q g(b/(R-a))/(R-a)^2 + h(a/R)/R^2) [1/m^2].
bool RepulsionTree::cell_accepts(const Node& cell, const Node& group, double R, double* error) const {
  const double a = cell.b, b = group.b;
  if (R - a - b < far_) return false;
  const double Rn = R - a, beta = b / Rn, alpha = a / R, span = (R + a + b) * (R + a + b);
  const double q = b > 0.0 ? group.b2sum / (group.count * b * b) : 0.0;
  const double rel = q * monopole_error_bound(beta) / (Rn * Rn) + local_error_bound(alpha) / (R * R);
  if (rel * span > loose_) return false;
  *error = group.count * rel;
  return true;
}

// The local expansion of the far field about a cell's centroid: F(w) = f + J w + (1/2) H[w, w] [1/m^2].
struct RepulsionTree::Local {
  Vec3 f{Vec3::Zero()};
  double J[3][3]{};
  double H[3][3][3]{};
  // Adds N K(r + w), K(e) = e/|e|^3, to second order in w; r = z - c, R = |r|.
  void add(double N, const Vec3& r, double R, int dim) {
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
  Vec3 at(const Vec3& w, int dim) const {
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

// The shared walk of a cell: use(node, r, R, error) for groups every sheep of it takes through the local
// expansion, near(node) for leaves every sheep must open (summed pair by pair), undecided(node) for the rest
// (walked by each sheep with the per-sheep rule).
template <class Use, class Near, class Undecided>
void RepulsionTree::cell_walk(const Node& cell, Use use, Near near, Undecided undecided) const {
  std::array<int, 8 * kMaxDepth + 8> stack;
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = 0;
  while (top > 0) {
    const int id = stack[static_cast<std::size_t>(--top)];
    const Node& nd = nodes_[static_cast<std::size_t>(id)];
    const Vec3 r = cell.centroid - nd.centroid;
    const double R = r.norm();
    double err = 0.0;
    if (cell_accepts(cell, nd, R, &err)) {
      use(nd, r, R, err);
    } else if (R + cell.b < nd.open) {  // every sheep of the cell opens it
      if (nd.children == 0) {
        near(id);
      } else {
        for (int c = nd.children - 1; c >= 0; --c) stack[static_cast<std::size_t>(top++)] = nd.first_child + c;
      }
    } else {
      undecided(id);
    }
  }
}

// One sheep's sums: the repulsion [1/m^2], the error bound E of the groups used [1/m^2] and a lower bound A_lo on
// its A_i [1/m^2] (exact pairs' 1/d^2, each group's N/(R + b)^2 or less).
struct RepulsionTree::Sums {
  Vec3 field{Vec3::Zero()};
  double bound{0.0}, scale{0.0};
};

// The per-sheep walk from node `start` for the sheep at tree position pos, with the loose opening radius or the
// strict one: a node at R is used whole for R^2 >= open2, a leaf is summed pair by pair.
template <bool kStrict>
void RepulsionTree::sheep_walk(int start, std::size_t pos, Sums* sums) const {
  const Vec3 x(xs_[pos], ys_[pos], zs_[pos]);
  std::array<int, 8 * kMaxDepth + 8> stack;
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = start;
  while (top > 0) {
    const Node& nd = nodes_[static_cast<std::size_t>(stack[static_cast<std::size_t>(--top)])];
    const Vec3 e = x - nd.centroid;
    const double R2 = e.squaredNorm();
    if (R2 >= (kStrict ? nd.open2_strict : nd.open2)) {
      const double R = std::sqrt(R2), inv3 = 1.0 / (R * R2), inv2 = inv3 * R;
      sums->field += nd.count * inv3 * e;
      sums->bound += (kStrict ? nd.err_strict : nd.err) * inv2;
      sums->scale += nd.own * inv2;
    } else if (nd.children == 0) {
      pairs(pos, nd.begin, nd.end, sums);
    } else {
      for (int c = nd.children - 1; c >= 0; --c) stack[static_cast<std::size_t>(top++)] = nd.first_child + c;
    }
  }
}

// A cell with the loose tolerance: its shared walk, then each sheep's near pairs and undecided walks. A sheep whose
// bound E exceeds tau A_lo (A_lo <= A_i) is summed again by the strict per-sheep walk from the root.
void RepulsionTree::evaluate(const Node& cell) {
  Local local;
  double cell_bound = 0.0, cell_scale = 0.0;
  std::vector<int> near, undecided;
  cell_walk(
      cell,
      [&](const Node& nd, const Vec3& r, double R, double err) {
        local.add(nd.count, r, R, dim_);
        cell_bound += err;
        cell_scale += nd.count / ((R + cell.b + nd.b) * (R + cell.b + nd.b));
      },
      [&](int id) { near.push_back(id); }, [&](int id) { undecided.push_back(id); });
  for (int p = cell.begin; p < cell.end; ++p) {
    const auto pos = static_cast<std::size_t>(p);
    const auto i = static_cast<std::size_t>(order_[pos]);
    Sums sums;
    sums.field = local.at((*sheep_)[i] - cell.centroid, dim_);
    sums.bound = cell_bound;
    sums.scale = cell_scale;
    for (int id : near) pairs(pos, nodes_[static_cast<std::size_t>(id)].begin, nodes_[static_cast<std::size_t>(id)].end, &sums);
    for (int id : undecided) sheep_walk<false>(id, pos, &sums);
    if (sums.bound > tolerance_ * sums.scale) {
      sums = Sums{};
      sheep_walk<true>(0, pos, &sums);
    }
    field_[i] = sums.field;
    bound_[i] = sums.bound;
  }
}

// The pairs of the sheep at tree position pos with those at [begin, end), itself skipped, clamped at d_min; two
// pairs at a time with SSE2 (lane sums added last: the same order whatever the thread).
void RepulsionTree::pairs(std::size_t pos, int begin, int end, Sums* sums) const {
  const double x = xs_[pos], y = ys_[pos], z = zs_[pos], dmin = min_distance_;
  double sx = 0.0, sy = 0.0, sz = 0.0, sa = 0.0;
  const auto p = static_cast<int>(pos);
  auto one = [&](int k) {
    const auto u = static_cast<std::size_t>(k);
    const double ex = x - xs_[u], ey = y - ys_[u], ez = z - zs_[u];
    const double d = std::max(std::sqrt(ex * ex + ey * ey + ez * ez), dmin);
    const double inv = 1.0 / (d * d * d);
    sx += ex * inv;
    sy += ey * inv;
    sz += ez * inv;
    sa += inv * d;
  };
#ifdef __SSE2__
  const __m128d X = _mm_set1_pd(x), Y = _mm_set1_pd(y), Z = _mm_set1_pd(z), D = _mm_set1_pd(dmin),
                one_pd = _mm_set1_pd(1.0);
  __m128d SX = _mm_setzero_pd(), SY = SX, SZ = SX, SA = SX;
  auto run = [&](int from, int to) {
    int k = from;
    for (; k + 1 < to; k += 2) {
      const auto u = static_cast<std::size_t>(k);
      const __m128d ex = _mm_sub_pd(X, _mm_loadu_pd(&xs_[u])), ey = _mm_sub_pd(Y, _mm_loadu_pd(&ys_[u])),
                    ez = _mm_sub_pd(Z, _mm_loadu_pd(&zs_[u]));
      const __m128d d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ex, ex), _mm_mul_pd(ey, ey)), _mm_mul_pd(ez, ez));
      const __m128d d = _mm_max_pd(_mm_sqrt_pd(d2), D);
      const __m128d inv = _mm_div_pd(one_pd, _mm_mul_pd(_mm_mul_pd(d, d), d));
      SX = _mm_add_pd(SX, _mm_mul_pd(ex, inv));
      SY = _mm_add_pd(SY, _mm_mul_pd(ey, inv));
      SZ = _mm_add_pd(SZ, _mm_mul_pd(ez, inv));
      SA = _mm_add_pd(SA, _mm_mul_pd(inv, d));
    }
    if (k < to) one(k);
  };
#else
  auto run = [&](int from, int to) {
    for (int k = from; k < to; ++k) one(k);
  };
#endif
  run(begin, std::min(p, end));
  run(std::max(p + 1, begin), end);
#ifdef __SSE2__
  alignas(16) double lane[2];
  auto add = [&](__m128d v, double* s) {
    _mm_store_pd(lane, v);
    *s += lane[0] + lane[1];
  };
  add(SX, &sx);
  add(SY, &sy);
  add(SZ, &sz);
  add(SA, &sa);
#endif
  sums->field += Vec3(sx, sy, sz);
  sums->scale += sa;
}

}  // namespace herd::control::flocking
