// The far field's four lanes (control/internal/lanes.h): the SSE2 build and the portable one give the same bits, so a
// sheep's repulsion does not depend on which the compiler had (docs/large-herds.md).
#include <gtest/gtest.h>

#include <cstring>

#include "control/internal/lanes.h"
#include "herd/control/random.h"

#include "lanes_ops.h"

void plain_lanes_ops(const double* x, const double* y, double* out, int* mask_bits);  // lanes_plain.cc

namespace herd::control {
namespace {

TEST(Lanes, SimdAndPortableLanesGiveTheSameBits) {
#ifndef __SSE2__
  GTEST_SKIP() << "no SSE2: both are the portable lanes";
#endif
  Rng rng(26);
  int agreeing = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double x[4], y[4];
    for (int l = 0; l < 4; ++l) {
      x[l] = rng.uniform(-2.0, 2.0);
      y[l] = trial % 7 == 0 && l == 1 ? x[l] : rng.uniform(-2.0, 2.0);  // ties in the comparisons too
    }
    double simd[8], portable[8];
    int simd_bits[2], portable_bits[2];
    lanes_ops(x, y, simd, simd_bits);
    plain_lanes_ops(x, y, portable, portable_bits);
    ASSERT_EQ(std::memcmp(simd, portable, sizeof simd), 0) << "trial " << trial;
    ASSERT_EQ(simd_bits[0], portable_bits[0]);
    ASSERT_EQ(simd_bits[1], portable_bits[1]);
    agreeing += simd_bits[0] != 0 && simd_bits[0] != 15;
  }
  EXPECT_GT(agreeing, 100);  // the masks were mixed, not all or none
}

}  // namespace
}  // namespace herd::control
