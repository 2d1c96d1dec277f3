// The far field's lane sets (control/internal/lanes.h): the portable lanes and every x86 set this CPU has give the
// same bits, so a sheep's repulsion does not depend on the instruction set (docs/large-herds.md).
#include <gtest/gtest.h>

#include <cstring>
#include <utility>
#include <vector>

#include "control/internal/lanes.h"
#include "herd/control/flocking.h"
#include "herd/control/random.h"

namespace ops {
#define HERD_OPS_TARGET
namespace portable {
#define HERD_OPS_NS portable
#include "lanes_ops.h"
#undef HERD_OPS_NS
}  // namespace portable
#ifdef HERD_LANES_X86
namespace sse2 {
#define HERD_OPS_NS sse2
#include "lanes_ops.h"
#undef HERD_OPS_NS
}  // namespace sse2
#undef HERD_OPS_TARGET
namespace avx {
#define HERD_OPS_NS avx
#define HERD_OPS_TARGET HERD_LANES_AVX_TARGET
#include "lanes_ops.h"
#undef HERD_OPS_NS
#undef HERD_OPS_TARGET
}  // namespace avx
namespace avx512 {
#define HERD_OPS_NS avx512
#define HERD_OPS_TARGET HERD_LANES_AVX512_TARGET
#include "lanes_ops.h"
#undef HERD_OPS_NS
#undef HERD_OPS_TARGET
}  // namespace avx512
#endif
}  // namespace ops

namespace herd::control {
namespace {

using flocking::Simd;
using Ops = void (*)(const double*, const double*, double*, int*);

TEST(Lanes, EverySetGivesThePortableBits) {
  std::vector<std::pair<Simd, Ops>> sets;
#ifdef HERD_LANES_X86
  sets = {{Simd::kSse2, ops::sse2::lanes_ops}, {Simd::kAvx, ops::avx::lanes_ops},
          {Simd::kAvx512, ops::avx512::lanes_ops}};
#endif
  int tested = 0;
  for (const auto& [simd, run] : sets) {
    if (!flocking::simd_available(simd)) continue;
    ++tested;
    Rng rng(26);
    int mixed = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      double x[8], y[8];
      for (int l = 0; l < 8; ++l) {
        x[l] = rng.uniform(-2.0, 2.0);
        y[l] = trial % 7 == 0 && l % 3 == 1 ? x[l] : rng.uniform(-2.0, 2.0);  // ties in the comparisons too
      }
      double simd_out[16], portable[16];
      int simd_bits[2], portable_bits[2];
      run(x, y, simd_out, simd_bits);
      ops::portable::lanes_ops(x, y, portable, portable_bits);
      ASSERT_EQ(std::memcmp(simd_out, portable, sizeof portable), 0) << flocking::simd_name(simd) << " trial " << trial;
      ASSERT_EQ(simd_bits[0], portable_bits[0]) << flocking::simd_name(simd);
      ASSERT_EQ(simd_bits[1], portable_bits[1]) << flocking::simd_name(simd);
      mixed += portable_bits[0] != 0 && portable_bits[0] != 255;
    }
    EXPECT_GT(mixed, 100);  // the masks were mixed, not all or none
  }
  if (tested == 0) GTEST_SKIP() << "no x86 lane set here: only the portable lanes";
}

TEST(Lanes, BestIsAvailableAndNamed) {
  const Simd best = flocking::simd_best();
  EXPECT_NE(best, Simd::kBest);
  EXPECT_TRUE(flocking::simd_available(best));
  for (Simd s : {Simd::kAvx512, Simd::kAvx, Simd::kSse2})
    if (flocking::simd_available(s)) {
      EXPECT_EQ(best, s) << "the widest set available";
      break;
    }
  EXPECT_STREQ(flocking::simd_name(Simd::kAvx512), "avx512");
}

}  // namespace
}  // namespace herd::control
