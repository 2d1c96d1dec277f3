// Lanes of doubles for the far field's walks (control/flocking.cc): neighbouring sheep walked together. Four lane
// sets, one namespace each: portable (four plain doubles), sse2 (two SSE2 registers), avx (one 256-bit register) and
// avx512 (eight lanes in one 512-bit register). Each does the same IEEE operations lane by lane, without fused
// multiply-adds, so a lane's sums do not depend on the set. The x86 sets are compiled for their instructions by
// function attributes (HERD_LANES_<SET>_TARGET) and are taken only on a CPU that has them (flocking::simd_available).
// A mask has all bits set in its lanes. Internal: not installed.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__) && defined(__x86_64__)
#define HERD_LANES_X86 1
// GCC 12 warns that _mm512_undefined_pd(), the don't-care source of the unmasked AVX-512 operations, may be used
// uninitialized (a false positive: every lane is written).
#if defined(__clang__)
#include <immintrin.h>
#else
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif
#define HERD_LANES_AVX_TARGET [[gnu::target("avx")]]
#define HERD_LANES_AVX512_TARGET [[gnu::target("avx512f,avx512dq")]]
#endif

namespace herd::control::lanes {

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

namespace portable {
constexpr int kWidth = 4;  //!< lanes in a Lanes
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
inline Lanes max(const Lanes& a, const Lanes& b) {  // a > b ? a : b, as maxpd
  return each([&](int l) { return a.v[l] > b.v[l] ? a.v[l] : b.v[l]; });
}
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
inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {  // a in m's lanes, else b
  return each([&](int l) { return to_bits(m.v[l]) != 0 ? a.v[l] : b.v[l]; });
}
//! The mask of the lanes set in `lanes` (bit l: lane l).
inline Lanes lane_mask(int lanes) {
  return each([&](int l) { return from_bits((lanes >> l) & 1 ? ~std::uint64_t{0} : 0); });
}
//! bits(ge(a, b)): the lanes where a >= b.
inline int ge_bits(const Lanes& a, const Lanes& b) { return bits(ge(a, b)); }
//! Lane l < count: get(l) (a double); the others 0.
template <class Get>
inline Lanes gather(Get get, int count) {
  return each([&](int l) { return l < count ? get(l) : 0.0; });
}
}  // namespace portable

#ifdef HERD_LANES_X86
//! The masks of 4 lanes as doubles (all bits set or zero), by lane bits.
inline const std::array<std::array<double, 4>, 16>& mask_table() {
  static const auto table = [] {
    std::array<std::array<double, 4>, 16> out{};
    for (int k = 0; k < 16; ++k)
      for (int l = 0; l < 4; ++l) out[k][l] = from_bits((k >> l) & 1 ? ~std::uint64_t{0} : 0);
    return out;
  }();
  return table;
}

namespace sse2 {
constexpr int kWidth = 4;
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
inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {
  return {_mm_or_pd(_mm_and_pd(m.lo, a.lo), _mm_andnot_pd(m.lo, b.lo)),
          _mm_or_pd(_mm_and_pd(m.hi, a.hi), _mm_andnot_pd(m.hi, b.hi))};
}
inline Lanes lane_mask(int lanes) {
  return load(mask_table()[static_cast<std::size_t>(lanes)].data());
}
//! bits(ge(a, b)): the lanes where a >= b.
inline int ge_bits(const Lanes& a, const Lanes& b) { return bits(ge(a, b)); }
//! Lane l < count: get(l) (a double); the others 0.
template <class Get>
inline Lanes gather(Get get, int count) {
  auto at = [&](int l) { return l < count ? get(l) : 0.0; };
  return {_mm_set_pd(at(1), at(0)), _mm_set_pd(at(3), at(2))};
}
}  // namespace sse2

namespace avx {
constexpr int kWidth = 4;
struct Lanes {
  __m256d v;
};
HERD_LANES_AVX_TARGET inline Lanes set1(double v) { return {_mm256_set1_pd(v)}; }
HERD_LANES_AVX_TARGET inline Lanes load(const double* p) { return {_mm256_loadu_pd(p)}; }
HERD_LANES_AVX_TARGET inline void store(const Lanes& a, double* p) { _mm256_storeu_pd(p, a.v); }
HERD_LANES_AVX_TARGET inline Lanes operator+(const Lanes& a, const Lanes& b) { return {_mm256_add_pd(a.v, b.v)}; }
HERD_LANES_AVX_TARGET inline Lanes operator-(const Lanes& a, const Lanes& b) { return {_mm256_sub_pd(a.v, b.v)}; }
HERD_LANES_AVX_TARGET inline Lanes operator*(const Lanes& a, const Lanes& b) { return {_mm256_mul_pd(a.v, b.v)}; }
HERD_LANES_AVX_TARGET inline Lanes operator/(const Lanes& a, const Lanes& b) { return {_mm256_div_pd(a.v, b.v)}; }
HERD_LANES_AVX_TARGET inline Lanes sqrt(const Lanes& a) { return {_mm256_sqrt_pd(a.v)}; }
HERD_LANES_AVX_TARGET inline Lanes max(const Lanes& a, const Lanes& b) { return {_mm256_max_pd(a.v, b.v)}; }
HERD_LANES_AVX_TARGET inline Lanes ge(const Lanes& a, const Lanes& b) {
  return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)};
}
HERD_LANES_AVX_TARGET inline Lanes gt(const Lanes& a, const Lanes& b) {
  return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)};
}
HERD_LANES_AVX_TARGET inline Lanes operator&(const Lanes& a, const Lanes& m) { return {_mm256_and_pd(a.v, m.v)}; }
HERD_LANES_AVX_TARGET inline int bits(const Lanes& m) { return _mm256_movemask_pd(m.v); }
HERD_LANES_AVX_TARGET inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {
  return {_mm256_blendv_pd(b.v, a.v, m.v)};
}
HERD_LANES_AVX_TARGET inline Lanes lane_mask(int lanes) {
  return load(mask_table()[static_cast<std::size_t>(lanes)].data());
}
//! bits(ge(a, b)): the lanes where a >= b.
HERD_LANES_AVX_TARGET inline int ge_bits(const Lanes& a, const Lanes& b) { return bits(ge(a, b)); }
//! Lane l < count: get(l) (a double); the others 0.
template <class Get>
HERD_LANES_AVX_TARGET inline Lanes gather(Get get, int count) {
  double v[kWidth];
  for (int l = 0; l < kWidth; ++l) v[l] = l < count ? get(l) : 0.0;
  return {_mm256_set_pd(v[3], v[2], v[1], v[0])};
}
}  // namespace avx

// The arithmetic goes through the rounding-mode forms (the current mode): the compiler cannot fuse them into a
// multiply-add, whatever its flags, as AVX-512 has FMA.
namespace avx512 {
constexpr int kWidth = 8;
struct Lanes {
  __m512d v;
};
HERD_LANES_AVX512_TARGET inline Lanes set1(double v) { return {_mm512_set1_pd(v)}; }
HERD_LANES_AVX512_TARGET inline Lanes load(const double* p) { return {_mm512_loadu_pd(p)}; }
HERD_LANES_AVX512_TARGET inline void store(const Lanes& a, double* p) { _mm512_storeu_pd(p, a.v); }
HERD_LANES_AVX512_TARGET inline Lanes operator+(const Lanes& a, const Lanes& b) {
  return {_mm512_add_round_pd(a.v, b.v, _MM_FROUND_CUR_DIRECTION)};
}
HERD_LANES_AVX512_TARGET inline Lanes operator-(const Lanes& a, const Lanes& b) {
  return {_mm512_sub_round_pd(a.v, b.v, _MM_FROUND_CUR_DIRECTION)};
}
HERD_LANES_AVX512_TARGET inline Lanes operator*(const Lanes& a, const Lanes& b) {
  return {_mm512_mul_round_pd(a.v, b.v, _MM_FROUND_CUR_DIRECTION)};
}
HERD_LANES_AVX512_TARGET inline Lanes operator/(const Lanes& a, const Lanes& b) {
  return {_mm512_div_round_pd(a.v, b.v, _MM_FROUND_CUR_DIRECTION)};
}
HERD_LANES_AVX512_TARGET inline Lanes sqrt(const Lanes& a) { return {_mm512_sqrt_pd(a.v)}; }
HERD_LANES_AVX512_TARGET inline Lanes max(const Lanes& a, const Lanes& b) { return {_mm512_max_pd(a.v, b.v)}; }
//! The mask of the lanes set in `lanes` (bit l: lane l).
HERD_LANES_AVX512_TARGET inline Lanes lane_mask(int lanes) {
  return {_mm512_castsi512_pd(_mm512_movm_epi64(static_cast<__mmask8>(lanes)))};
}
HERD_LANES_AVX512_TARGET inline Lanes ge(const Lanes& a, const Lanes& b) {
  return lane_mask(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ));
}
HERD_LANES_AVX512_TARGET inline Lanes gt(const Lanes& a, const Lanes& b) {
  return lane_mask(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ));
}
HERD_LANES_AVX512_TARGET inline Lanes operator&(const Lanes& a, const Lanes& m) { return {_mm512_and_pd(a.v, m.v)}; }
HERD_LANES_AVX512_TARGET inline int bits(const Lanes& m) {
  return static_cast<int>(_mm512_movepi64_mask(_mm512_castpd_si512(m.v)));
}
HERD_LANES_AVX512_TARGET inline Lanes select(const Lanes& m, const Lanes& a, const Lanes& b) {
  return {_mm512_mask_blend_pd(_mm512_movepi64_mask(_mm512_castpd_si512(m.v)), b.v, a.v)};
}
//! bits(ge(a, b)): the lanes where a >= b, from the comparison's mask register.
HERD_LANES_AVX512_TARGET inline int ge_bits(const Lanes& a, const Lanes& b) {
  return static_cast<int>(_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ));
}
//! Lane l < count: get(l) (a double); the others 0 (set lane by lane, not stored and loaded whole: no stall on the
//! store's forwarding).
template <class Get>
HERD_LANES_AVX512_TARGET inline Lanes gather(Get get, int count) {
  double v[kWidth];
  for (int l = 0; l < kWidth; ++l) v[l] = l < count ? get(l) : 0.0;
  return {_mm512_set_pd(v[7], v[6], v[5], v[4], v[3], v[2], v[1], v[0])};
}
}  // namespace avx512
#endif

}  // namespace herd::control::lanes
