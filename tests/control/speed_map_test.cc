// Speed maps (eqs. 9, 22) against their closed forms, the ERRATA figures, and their inverses.
#include <gtest/gtest.h>

#include <cmath>

#include "herd/control/random.h"
#include "herd/control/speed_map.h"

namespace herd::control {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Closed form S_m(X) = sin(mX/(2m-2)) / sin(X/(2m-2)) (ERRATA notation), limit m at X = 0.
double closed_form_S(int m, double x) {
  const double a = x / (2.0 * m - 2.0);
  if (std::abs(std::sin(a)) < 1e-12) return m * std::cos(m * a) / std::cos(a);
  return std::sin(m * a) / std::sin(a);
}

TEST(SpeedMap, TwoDMatchesClosedFormOfEq9) {
  for (int m = 2; m <= 12; ++m) {
    for (double r : {0.5, 1.0, 2.3}) {
      const SpeedMap map(2, m, r, 1.0);
      for (int i = 0; i <= 50; ++i) {
        const double d = 2.0 * kPi * i / 50.0;
        EXPECT_NEAR(map.speed(d), closed_form_S(m, d) / (r * r), 1e-12 * m / (r * r)) << "m=" << m << " d=" << d;
      }
      EXPECT_NEAR(map.max_speed(), m / (r * r), 1e-12);
      // ERRATA row 3: v(2 pi) = -1/r^2 for m >= 3, -2/r^2 for m = 2.
      EXPECT_NEAR(map.min_speed(), (m == 2 ? -2.0 : -1.0) / (r * r), 1e-9);
      EXPECT_NEAR(map.branch_end(), 2.0 * kPi, 1e-12);
    }
  }
}

TEST(SpeedMap, ThreeDMatchesClosedFormOfEq22) {
  for (int m = 4; m <= 12; ++m) {
    const double r = 1.7, beta = kPi;
    const SpeedMap map(3, m, r, 1.0);
    for (int i = 0; i <= 60; ++i) {
      const double a = 3.0 * kPi * i / 60.0;
      const double v22 = (closed_form_S(m, a - beta) + closed_form_S(m, a + beta)) / (2.0 * r * r);
      EXPECT_NEAR(map.speed(a), v22, 1e-11) << "m=" << m << " a=" << a;
    }
    // ERRATA row 11: v(3 pi) = 0 exactly for every m >= 4.
    EXPECT_NEAR(map.speed(3.0 * kPi), 0.0, 1e-12);
  }
  EXPECT_NEAR(SpeedMap(3, 7, 1.0, 1.0).max_speed(), 3.732, 1e-3);
  EXPECT_NEAR(SpeedMap(3, 10, 1.0, 1.0).max_speed(), 5.671, 1e-3);
}

TEST(SpeedMap, FullMonotoneBranchEndsWhereErrataSays) {
  const std::pair<int, double> ends[] = {{4, 6.0}, {5, 4.0}, {6, 3.898}, {7, 3.855}, {10, 3.810}, {12, 3.799}};
  for (auto [m, end_over_pi] : ends) {
    const SpeedMap full(3, m, 1.0, 1.0);
    EXPECT_NEAR(full.branch_end() / kPi, end_over_pi, 1.5e-3) << "m=" << m;
    EXPECT_LT(full.min_speed(), 0.0) << "the full branch realises v* < 0, m=" << m;
    const SpeedMap paper(3, m, 1.0, 1.0, SpeedBranch::kPaper);
    EXPECT_NEAR(paper.branch_end(), 3.0 * kPi, 1e-12);
    EXPECT_NEAR(paper.min_speed(), 0.0, 1e-12);
  }
  EXPECT_NEAR(SpeedMap(3, 7, 1.0, 1.0).min_speed(), -0.375, 2e-3);  // ERRATA row 12
}

TEST(SpeedMap, StrictlyDecreasingOnTheBranch) {
  for (int dim : {2, 3}) {
    for (int m = dim == 2 ? 2 : 4; m <= 12; ++m) {
      const SpeedMap map(dim, m, 1.0, 1.0);
      double prev = map.speed(0.0);
      for (int i = 1; i <= 2000; ++i) {
        const double v = map.speed(map.branch_end() * i / 2000.0);
        EXPECT_LT(v, prev) << "dim=" << dim << " m=" << m << " i=" << i;
        prev = v;
      }
    }
  }
}

TEST(SpeedMap, DerivativeMatchesFiniteDifference) {
  const SpeedMap map(3, 7, 1.3, 0.8);
  for (double a = 0.1; a < map.branch_end(); a += 0.37) {
    const double h = 1e-6;
    EXPECT_NEAR(map.derivative(a), (map.speed(a + h) - map.speed(a - h)) / (2 * h), 1e-7);
  }
}

TEST(SpeedMap, InverseRoundTripsOnBothBranchesAndDimensions) {
  Rng rng(42);
  for (int dim : {2, 3}) {
    for (int m = dim == 2 ? 2 : 4; m <= 12; ++m) {
      for (SpeedBranch b : {SpeedBranch::kFullMonotone, SpeedBranch::kPaper}) {
        const double r = rng.uniform(0.5, 3.0), g = rng.uniform(0.5, 2.0);
        const SpeedMap map(dim, m, r, g, b);
        for (int i = 0; i < 200; ++i) {
          // v -> spread -> v is exact; spread -> v -> spread too, away from the flat top at 0.
          const double v = rng.uniform(map.min_speed(), map.max_speed());
          EXPECT_NEAR(map.speed(map.spread(v)), v, 1e-12 * map.max_speed()) << "dim=" << dim << " m=" << m;
          const double d = rng.uniform(0.05, 1.0) * map.branch_end();
          EXPECT_NEAR(map.spread(map.speed(d)), d, 1e-8) << "dim=" << dim << " m=" << m;
        }
      }
    }
  }
}

TEST(SpeedMap, InverseSaturatesAtBothEnds) {
  const SpeedMap map(2, 4, 1.0, 1.0);
  EXPECT_EQ(map.spread(map.max_speed() * 1.5), 0.0);
  EXPECT_EQ(map.spread(1e9), 0.0);
  EXPECT_EQ(map.spread(map.min_speed() - 0.1), map.branch_end());
  EXPECT_EQ(map.spread(-1e9), map.branch_end());
  EXPECT_EQ(map.spread(std::nan("")), 0.0);
  const SpeedMap paper(3, 7, 1.0, 1.0, SpeedBranch::kPaper);
  EXPECT_NEAR(paper.spread(-0.2), 3.0 * kPi, 1e-12);  // the paper's branch cannot realise v < 0
}

TEST(SpeedMap, RejectsImpossibleConfigurations) {
  EXPECT_THROW(SpeedMap(2, 1, 1.0, 1.0), ConfigError);
  EXPECT_THROW(SpeedMap(3, 2, 1.0, 1.0), ConfigError);
  EXPECT_THROW(SpeedMap(2, 4, 0.0, 1.0), ConfigError);
  EXPECT_THROW(SpeedMap(2, 4, -1.0, 1.0), ConfigError);
  EXPECT_THROW(SpeedMap(2, 4, std::nan(""), 1.0), ConfigError);
  EXPECT_THROW(SpeedMap(2, 4, 1.0, 0.0), ConfigError);
  EXPECT_THROW(SpeedMap(4, 4, 1.0, 1.0), ConfigError);
}

TEST(SpeedMap, MEquals3In3DIsConstantAndRejected) {
  // With Delta_beta = pi the end herders sit on the poles: v == 1/r^2 for all Delta_alpha (ERRATA row 12).
  const double c[3] = {spread_coefficient(1, 3), spread_coefficient(2, 3), spread_coefficient(3, 3)};
  for (double a = 0.0; a < 3 * kPi; a += 0.3) {
    double v = 0.0;
    for (double cj : c) v += std::cos(a * cj) * std::cos(kPi * cj);
    EXPECT_NEAR(v, 1.0, 1e-12);
  }
  try {
    SpeedMap(3, 3, 1.0, 1.0);
    FAIL() << "m = 3 in 3-D must be rejected";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("herders.count"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("constant"), std::string::npos);
  }
}

}  // namespace
}  // namespace herd::control
