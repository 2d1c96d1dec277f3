// Herds for the far-field tests (docs/large-herds.md): random herds and the check of every sheep's tree
// repulsion against the exact pairwise sum and the documented bound.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "herd/control/flocking.h"
#include "herd/control/random.h"

namespace herd::control {

inline constexpr double kMinDistance = 1e-3;

// n sheep uniform in a disc/ball of `radius` around the origin, or in `clusters` Gaussian blobs (sigma radius/10).
inline std::vector<Vec3> random_herd(std::size_t n, int dim, double radius, int clusters, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> centres;
  for (int c = 0; c < clusters; ++c) {
    Vec3 p = Vec3::Zero();
    for (int a = 0; a < dim; ++a) p[a] = rng.uniform(-radius, radius);
    centres.push_back(p);
  }
  std::vector<Vec3> out;
  while (out.size() < n) {
    Vec3 p = Vec3::Zero();
    if (clusters > 0) {
      const Vec3& c = centres[out.size() % centres.size()];
      for (int a = 0; a < dim; ++a) p[a] = c[a] + 0.1 * radius * rng.gaussian();
    } else {
      for (int a = 0; a < dim; ++a) p[a] = rng.uniform(-radius, radius);
      if (p.norm() > radius) continue;
    }
    out.push_back(p);
  }
  return out;
}

struct ErrorStats {
  double worst_ratio{0.0};   // max_i |fast - exact| / (tau A_i)
  double worst_relative{0.0};  // max_i |fast - exact| / |exact|
  double worst_of_bound{0.0};  // max_i |fast - exact| / error_bound(i) (sheep with a bound > 0)
};

// Every sheep (edge sheep included): |tree - exact| <= the tree's own bound <= tau A_i.
inline ErrorStats check_tree(const std::vector<Vec3>& sheep, int dim, double tau) {
  HerdParams hp;
  hp.flock_tolerance = tau;
  flocking::RepulsionTree tree;
  tree.build(sheep, dim, tau, flocking::cutoff(hp), kMinDistance);
  ErrorStats st;
  for (std::size_t i = 0; i < sheep.size(); ++i) {
    const Vec3 exact = flocking::exact_repulsion(sheep, i, kMinDistance);
    const double err = (tree.repulsion(i) - exact).norm();
    const double scale = flocking::repulsion_scale(sheep, i, kMinDistance);
    EXPECT_LE(err, tree.error_bound(i) * (1.0 + 1e-9) + 1e-12 * scale) << "sheep " << i;
    EXPECT_LE(tree.error_bound(i), tau * scale * (1.0 + 1e-9)) << "sheep " << i;
    st.worst_ratio = std::max(st.worst_ratio, err / (tau * scale));
    if (tree.error_bound(i) > 0.0) st.worst_of_bound = std::max(st.worst_of_bound, err / tree.error_bound(i));
    st.worst_relative = std::max(st.worst_relative, err / std::max(exact.norm(), 1e-300));
  }
  return st;
}

// The herd of random_herd with every 50th sheep thrown `distance` m out along a random direction (outliers, as a
// lattice start kicks out edge sheep).
inline std::vector<Vec3> herd_with_outliers(std::size_t n, int dim, double radius, double distance, std::uint64_t seed) {
  std::vector<Vec3> herd = random_herd(n, dim, radius, 0, seed);
  Rng rng(seed + 1);
  for (std::size_t i = 0; i < n; i += 50) {
    Vec3 u = Vec3::Zero();
    for (int a = 0; a < dim; ++a) u[a] = rng.gaussian();
    herd[i] += distance * u.normalized();
  }
  return herd;
}

}  // namespace herd::control
