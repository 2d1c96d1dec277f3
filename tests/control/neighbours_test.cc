// The k-d tree neighbour search of Stroembom herds against the brute force: the same neighbour sets (within r,
// k nearest) on random herds in 2-D and 3-D with outliers, R_a bit for bit, the local centre to rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "herd/control/herd_model.h"
#include "herd/control/neighbours.h"
#include "herd/control/random.h"

namespace herd::control {
namespace {

// n agents uniform in a square/cube of half-width `half` [m], the last two thrown 100 m out (outliers).
std::vector<Vec3> random_agents(std::size_t n, int dim, double half, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> out(n, Vec3::Zero());
  for (auto& p : out)
    for (int a = 0; a < dim; ++a) p[a] = rng.uniform(-half, half);
  out[n - 1][0] += 100.0;
  out[n - 2][1] -= 100.0;
  return out;
}

std::vector<std::size_t> brute_within(const std::vector<Vec3>& p, std::size_t i, double r) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (k != i && (p[i] - p[k]).norm() < r) out.push_back(k);
  return out;
}

std::vector<std::size_t> brute_nearest(const std::vector<Vec3>& p, std::size_t i, std::size_t k) {
  std::vector<std::size_t> idx;
  for (std::size_t j = 0; j < p.size(); ++j)
    if (j != i) idx.push_back(j);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return (p[a] - p[i]).squaredNorm() < (p[b] - p[i]).squaredNorm();
  });
  idx.resize(std::min(k, idx.size()));
  std::sort(idx.begin(), idx.end());
  return idx;
}

TEST(NeighbourIndex, SameSetsAsTheBruteForceOnRandomHerdsWithOutliers) {
  for (int dim : {2, 3})
    for (std::size_t n : {std::size_t{3}, std::size_t{300}, std::size_t{1500}}) {
      const auto p = random_agents(n, dim, 0.5 * std::pow(static_cast<double>(n), 1.0 / dim), 5 + n);
      NeighbourIndex index;
      index.build(p, dim);
      NeighbourScratch q;
      const std::vector<std::size_t>& got = q.found;
      std::size_t found = 0;
      for (std::size_t i = 0; i < n; ++i) {
        index.within(i, 2.0, &q);
        ASSERT_EQ(got, brute_within(p, i, 2.0)) << "dim " << dim << " n " << n << " agent " << i;
        found += got.size();
        for (std::size_t k : {std::size_t{1}, std::size_t{7}, n + 5}) {
          index.nearest(i, k, &q);
          ASSERT_EQ(got, brute_nearest(p, i, k)) << "dim " << dim << " n " << n << " agent " << i << " k " << k;
        }
      }
      if (n > 3) {
        EXPECT_GT(found, n);  // the radius query is not vacuous
      }
    }
}

TEST(NeighbourIndex, RepulsionBitForBitAndLocalCentreToRoundingAgainstThePairwiseRules) {
  for (int dim : {2, 3}) {
    const std::size_t n = 1000;
    const auto p = random_agents(n, dim, 0.6 * std::pow(static_cast<double>(n), 1.0 / dim), 17);
    NeighbourIndex index;
    index.build(p, dim);
    Vec3 total = Vec3::Zero();
    for (const Vec3& a : p) total += a;
    NeighbourScratch scratch;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 ra = strombom::agent_repulsion(p, index, i, 2.0, &scratch);
      const Vec3 ref = strombom::agent_repulsion(p, i, 2.0);
      for (int a = 0; a < 3; ++a) ASSERT_EQ(ra[a], ref[a]) << "agent " << i;
      for (int k : {5, 20, static_cast<int>(n)}) {
        const Vec3 c = strombom::local_centre(p, index, total, i, k, &scratch);
        const Vec3 c_ref = strombom::local_centre(p, i, k);
        ASSERT_LE((c - c_ref).norm(), 1e-12 * (1.0 + c_ref.norm())) << "agent " << i << " k " << k;
      }
    }
  }
}

}  // namespace
}  // namespace herd::control
