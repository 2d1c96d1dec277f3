// The portable lanes (plain doubles, no SSE2) in a namespace of their own, for lanes_test.cc.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#undef __SSE2__
namespace plain {
#include "control/internal/lanes.h"
#include "lanes_ops.h"
}  // namespace plain

void plain_lanes_ops(const double* x, const double* y, double* out, int* mask_bits) {
  plain::lanes_ops(x, y, out, mask_bits);
}
