#include "herd/control/flocking.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace herd::control::flocking {
namespace {
constexpr int kLeafSize = 8;   // sheep per leaf: below this a node is summed pair by pair
constexpr int kMaxDepth = 48;  // coincident sheep stop the subdivision here
}  // namespace

double monopole_error_bound(double theta) {
  return theta * theta * (3.0 - 2.0 * theta) / ((1.0 - theta) * (1.0 - theta));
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
                          double min_distance) {
  sheep_ = &sheep;
  dim_ = dim;
  tolerance_ = tolerance;
  far_ = std::max(cutoff, min_distance);
  min_distance_ = min_distance;
  for (std::size_t k = 0; k < angles_.size(); ++k) angles_[k] = opening_angle(tolerance / ((k + 1.0) / 32.0));
  const int n = static_cast<int>(sheep.size());
  order_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) order_[static_cast<std::size_t>(k)] = k;
  scratch_.resize(order_.size());
  nodes_.clear();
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
  // Opening radius: b/R at most the angle whose bound, scaled by q = B_2/(N b^2) <= 1, meets the tolerance
  // (q rounded up to a multiple of 1/32: the table's angle is never larger than the exact one).
  const double q = b2 > 0.0 ? sum / (node->count * b2) : 0.0;
  const double theta = q > 0.0 ? angles_[static_cast<std::size_t>(std::min(31.0, std::ceil(q * 32.0) - 1.0))] : 0.9;
  const double r_open = std::max(node->b / theta, far_ + node->b);
  node->open2 = r_open * r_open;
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

// Visits the tree for sheep i: far(node, e, R) for groups used whole, near(k) for sheep summed one by one.
template <class Far, class Near>
void RepulsionTree::walk(std::size_t i, Far far, Near near) const {
  if (nodes_.empty()) return;
  const Vec3& x = (*sheep_)[i];
  std::array<int, 8 * kMaxDepth + 8> stack;
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = 0;
  while (top > 0) {
    const Node& nd = nodes_[static_cast<std::size_t>(stack[static_cast<std::size_t>(--top)])];
    const Vec3 e = x - nd.centroid;
    const double R2 = e.squaredNorm();
    if (R2 >= nd.open2) {
      far(nd, e, std::sqrt(R2));
    } else if (nd.children == 0) {
      for (int k = nd.begin; k < nd.end; ++k) near(static_cast<std::size_t>(order_[static_cast<std::size_t>(k)]));
    } else {
      for (int c = nd.children - 1; c >= 0; --c) stack[static_cast<std::size_t>(top++)] = nd.first_child + c;
    }
  }
}

Vec3 RepulsionTree::repulsion(std::size_t i) const {
  Vec3 sum = Vec3::Zero();
  const Vec3& x = (*sheep_)[i];
  walk(
      i, [&](const Node& nd, const Vec3& e, double R) { sum += nd.count * e / (R * R * R); },
      [&](std::size_t k) {
        if (k == i) return;
        const Vec3 e = x - (*sheep_)[k];
        const double d = std::max(e.norm(), min_distance_);
        sum += e / (d * d * d);
      });
  return sum;
}

double RepulsionTree::error_bound(std::size_t i) const {
  double bound = 0.0;
  walk(
      i,
      [&](const Node& nd, const Vec3&, double R) {
        if (nd.b > 0.0) bound += nd.b2sum / (nd.b * nd.b) * monopole_error_bound(nd.b / R) / (R * R);
      },
      [](std::size_t) {});
  return bound;
}

}  // namespace herd::control::flocking
