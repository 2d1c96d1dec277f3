// Four lanes of doubles for the far field's walks (control/flocking.cc): four neighbouring sheep walked together.
// Two SSE2 registers, or plain doubles without SSE2; the same IEEE operations either way, lane by lane, so a lane's
// sums do not depend on the build. A mask has all bits set in its lanes. Internal: not installed.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace herd::control::lanes {

constexpr int kWidth = 4;  //!< lanes in a Lanes: sheep walked together

inline double from_bits(std::uint64_t u) {
  double d;
  std::memcpy(&d, &u, sizeof d);
  return d;
}
inline std::uint64_t to_bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

#ifdef __SSE2__
static_assert(kWidth == 4, "the SSE2 lanes are two registers");
struct Lanes {
  __m128d lo, hi;
};
inline Lanes set1(double v) { return {_mm_set1_pd(v), _mm_set1_pd(v)}; }
inline Lanes load(const double* p) { return {_mm_loadu_pd(p), _mm_loadu_pd(p + 2)}; }
inline void store(const Lanes& a, double* p) {
  _mm_storeu_pd(p, a.lo);
  _mm_storeu_pd(p + 2, a.hi);
}
inline Lanes operator+(const Lanes& a, const Lanes& b) { return {_mm_add_pd(a.lo, b.lo), _mm_add_pd(a.hi, b.hi)}; }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return {_mm_sub_pd(a.lo, b.lo), _mm_sub_pd(a.hi, b.hi)}; }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return {_mm_mul_pd(a.lo, b.lo), _mm_mul_pd(a.hi, b.hi)}; }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return {_mm_div_pd(a.lo, b.lo), _mm_div_pd(a.hi, b.hi)}; }
inline Lanes sqrt(const Lanes& a) { return {_mm_sqrt_pd(a.lo), _mm_sqrt_pd(a.hi)}; }
inline Lanes max(const Lanes& a, const Lanes& b) { return {_mm_max_pd(a.lo, b.lo), _mm_max_pd(a.hi, b.hi)}; }
inline Lanes ge(const Lanes& a, const Lanes& b) { return {_mm_cmpge_pd(a.lo, b.lo), _mm_cmpge_pd(a.hi, b.hi)}; }
inline Lanes gt(const Lanes& a, const Lanes& b) { return {_mm_cmpgt_pd(a.lo, b.lo), _mm_cmpgt_pd(a.hi, b.hi)}; }
inline Lanes operator&(const Lanes& a, const Lanes& m) { return {_mm_and_pd(a.lo, m.lo), _mm_and_pd(a.hi, m.hi)}; }
inline int bits(const Lanes& m) { return _mm_movemask_pd(m.lo) | (_mm_movemask_pd(m.hi) << 2); }
inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {  // a in m's lanes, else b
  return {_mm_or_pd(_mm_and_pd(m.lo, a.lo), _mm_andnot_pd(m.lo, b.lo)),
          _mm_or_pd(_mm_and_pd(m.hi, a.hi), _mm_andnot_pd(m.hi, b.hi))};
}
#else
struct Lanes {
  double v[kWidth];
};
template <class F>
inline Lanes each(F f) {
  Lanes out;
  for (int l = 0; l < kWidth; ++l) out.v[l] = f(l);
  return out;
}
inline Lanes set1(double v) { return {{v, v, v, v}}; }
inline Lanes load(const double* p) { return {{p[0], p[1], p[2], p[3]}}; }
inline void store(const Lanes& a, double* p) { std::memcpy(p, a.v, sizeof a.v); }
inline Lanes operator+(const Lanes& a, const Lanes& b) { return each([&](int l) { return a.v[l] + b.v[l]; }); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return each([&](int l) { return a.v[l] - b.v[l]; }); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return each([&](int l) { return a.v[l] * b.v[l]; }); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return each([&](int l) { return a.v[l] / b.v[l]; }); }
inline Lanes sqrt(const Lanes& a) { return each([&](int l) { return std::sqrt(a.v[l]); }); }
inline Lanes max(const Lanes& a, const Lanes& b) { return each([&](int l) { return std::max(a.v[l], b.v[l]); }); }
inline Lanes ge(const Lanes& a, const Lanes& b) {
  return each([&](int l) { return from_bits(a.v[l] >= b.v[l] ? ~std::uint64_t{0} : 0); });
}
inline Lanes gt(const Lanes& a, const Lanes& b) {
  return each([&](int l) { return from_bits(a.v[l] > b.v[l] ? ~std::uint64_t{0} : 0); });
}
inline Lanes operator&(const Lanes& a, const Lanes& m) {
  return each([&](int l) { return from_bits(to_bits(a.v[l]) & to_bits(m.v[l])); });
}
inline int bits(const Lanes& m) {
  int out = 0;
  for (int l = 0; l < kWidth; ++l) out |= (to_bits(m.v[l]) >> 63 != 0 ? 1 : 0) << l;
  return out;
}
inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {
  return each([&](int l) { return to_bits(m.v[l]) != 0 ? a.v[l] : b.v[l]; });
}
#endif
//! The mask of the lanes set in `lanes` (bit l: lane l).
inline Lanes mask_of(int lanes) {
  alignas(16) double m[kWidth];
  const double all = from_bits(~std::uint64_t{0});
  for (int l = 0; l < kWidth; ++l) m[l] = (lanes >> l) & 1 ? all : 0.0;
  return load(m);
}
//! mask_of(lanes) from a table of all 2^kWidth.
inline const Lanes& lane_mask(int lanes) {
  static const std::array<Lanes, 1 << kWidth> table = [] {
    std::array<Lanes, 1 << kWidth> out;
    for (int k = 0; k < (1 << kWidth); ++k) out[static_cast<std::size_t>(k)] = mask_of(k);
    return out;
  }();
  return table[static_cast<std::size_t>(lanes)];
}

}  // namespace herd::control::lanes
