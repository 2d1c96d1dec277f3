// Large herds, heavy (CTest label heavy): every sheep's tree repulsion against the exact pairwise sum and the
// documented bound on herds of 20,000 (uniform, clustered, outliers 100 m out) in 2-D and 3-D.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "large_herd_cases.h"

namespace herd::control {
namespace {

TEST(LargeHerdHeavy, TwentyThousandSheepWithinTheBoundUniformClusteredAndOutliers) {
  const std::size_t n = 20000;
  for (int dim : {2, 3}) {
    const double radius = 0.15 * std::pow(static_cast<double>(n), 1.0 / dim);  // ~equilibrium density [m]
    const std::vector<std::vector<Vec3>> herds{random_herd(n, dim, radius, 0, 61), random_herd(n, dim, radius, 5, 62),
                                               herd_with_outliers(n, dim, radius, 100.0, 63)};
    for (std::size_t h = 0; h < herds.size(); ++h) {
      const ErrorStats st = check_tree(herds[h], dim, 0.25);
      std::printf("dim %d herd %s n %zu: worst |err|/(tau A) %.2e, worst |err|/|F| %.2e, worst |err|/bound %.2e\n",
                  dim, h == 0 ? "uniform" : h == 1 ? "clusters" : "outliers", n, st.worst_ratio, st.worst_relative,
                  st.worst_of_bound);
      EXPECT_GT(st.worst_ratio, 0.0);  // the far field was used (an exact sum would give 0)
    }
  }
}

}  // namespace
}  // namespace herd::control
