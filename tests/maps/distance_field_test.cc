// The distance field is exact at cell centres (against brute force) and 1-Lipschitz between them.
#include <gtest/gtest.h>

#include <random>

#include "maps/distance_field.h"
#include "herd/maps/grid.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

TEST(LowerEnvelope, MatchesBruteForce) {
  std::mt19937 rng(3);
  std::vector<int> v, z;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 40);
    std::vector<double> f(n), out(n);
    for (double& x : f) x = rng() % 4 == 0 ? std::numeric_limits<double>::infinity() : static_cast<double>(rng() % 50);
    lower_envelope_1d(f.data(), n, 1, out.data(), v, z);
    for (int x = 0; x < n; ++x) {
      double best = std::numeric_limits<double>::infinity();
      for (int q = 0; q < n; ++q) {
        const double a = q == x ? 0.0 : (2.0 * std::abs(x - q) - 1.0) * (2.0 * std::abs(x - q) - 1.0);
        best = std::min(best, f[q] + a);
      }
      EXPECT_EQ(out[x], best) << "trial " << trial << " x " << x;
    }
  }
}

Grid random_grid(int dim, std::mt19937& rng, int n) {
  Grid g = Grid::filled(dim, n, n + 3, dim == 3 ? n - 2 : 1, 0.1, Eigen::Vector3d(-0.4, 0.3, 0.2), Cell::kFree);
  for (auto& c : g.cells) c = rng() % 9 == 0 ? Cell::kOccupied : Cell::kFree;
  return g;
}

TEST(DistanceField, ExactAtCellCentres) {
  std::mt19937 rng(11);
  for (int dim : {2, 3}) {
    const Grid g = random_grid(dim, rng, dim == 2 ? 17 : 9);
    std::vector<bool> mask(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) mask[i] = g.cells[i] == Cell::kOccupied;
    const DistanceField f(g, mask);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const double want = test::brute_force_clearance(g, g.center(i, j, k));
          EXPECT_NEAR(f.at_cell(i, j, k), want, 1e-6) << dim << "-D cell " << i << " " << j << " " << k;
          EXPECT_NEAR(f.at(g.center(i, j, k)), want, 1e-6);
        }
  }
}

TEST(DistanceField, InterpolationIsWithinHalfACellDiagonal) {
  std::mt19937 rng(5);
  for (int dim : {2, 3}) {
    const Grid g = random_grid(dim, rng, dim == 2 ? 15 : 8);
    std::vector<bool> mask(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) mask[i] = g.cells[i] == Cell::kOccupied;
    const DistanceField f(g, mask);
    const Bounds b = g.bounds();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int s = 0; s < 500; ++s) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int a = 0; a < dim; ++a) p[a] = b.min[a] + u(rng) * (b.max[a] - b.min[a]);
      EXPECT_NEAR(f.at(p), test::brute_force_clearance(g, p), 0.1 * std::sqrt(dim) / 2.0 + 1e-6);
    }
  }
}

TEST(DistanceField, AllObstacleAndAllFreeGrids) {
  Grid g = Grid::filled(2, 4, 3, 1, 0.5, Eigen::Vector3d::Zero(), Cell::kOccupied);
  const DistanceField blocked(g, std::vector<bool>(g.size(), true));
  EXPECT_LT(blocked.at(Eigen::Vector3d(1.0, 0.7, 0.0)), 0.0);
  const DistanceField open(g, std::vector<bool>(g.size(), false));
  EXPECT_NEAR(open.at(Eigen::Vector3d(1.0, 0.75, 0.0)), 0.75, 1e-6);
  EXPECT_NEAR(open.at(Eigen::Vector3d(-1.0, 0.75, 0.0)), -1.0, 0.26);
}

}  // namespace
}  // namespace herd::maps
