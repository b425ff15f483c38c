// AVX2 backend of the plane fit's accumulation pass (geometry/plane_fit.hpp):
// the SSE2 backend's sums (geometry/plane_fit_sse2.hpp, where the lanes and
// their bounds are set out) on 256-bit vectors, 32 columns a step: two
// pmaddwd results of 16 columns added hold 4 products per int32 lane, as
// there. The last block is moved back to end at the row's end, the columns
// it repeats masked off; rows of fewer than 32 columns are the SSE2 code's. The sums are exact, so they equal the scalar
// code's whatever the order (tests/plane_fit_simd_test.cpp).
//
// Compiled on x86 with g++ or clang without -mavx2 (function target
// attributes); the tests run it where the CPU has AVX2. A plain x86-64 build
// runs it through the run-time dispatch (plane_fit_backend::X86Dispatch).
#pragma once

#include <cstdint>

#include "beeline/core/target.hpp"
#include "beeline/geometry/plane_fit_row.hpp"
#include "beeline/geometry/plane_fit_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <immintrin.h>

#define BEELINE_PLANE_FIT_AVX2_FN inline __attribute__((target("avx2")))

namespace beeline {
namespace plane_fit_backend {
namespace avx2_ops {

struct Acc {
  __m256i n, s, c, d;              // as sse2_ops::Acc, 16 and 8 lanes
  __m256i ss, sc, cc, ds, dc, dd;  // int64 lanes
};

BEELINE_PLANE_FIT_AVX2_FN __m256i ld(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }

// The 8 unsigned (widen_u) or signed (widen_s) int32 lanes of v added to
// the int64 lanes of acc, each 128-bit half with its own.
BEELINE_PLANE_FIT_AVX2_FN __m256i widen_u(__m256i acc, __m256i v) {
  const __m256i z = _mm256_setzero_si256();
  return _mm256_add_epi64(acc, _mm256_add_epi64(_mm256_unpacklo_epi32(v, z), _mm256_unpackhi_epi32(v, z)));
}
BEELINE_PLANE_FIT_AVX2_FN __m256i widen_s(__m256i acc, __m256i v) {
  const __m256i sign = _mm256_srai_epi32(v, 31);
  return _mm256_add_epi64(acc, _mm256_add_epi64(_mm256_unpacklo_epi32(v, sign), _mm256_unpackhi_epi32(v, sign)));
}

// The 16 predicted-selection lanes of columns x .. x + 15: the int32
// compares narrowed with signed saturation (packs works per 128-bit half,
// hence the qword permute back to column order).
BEELINE_PLANE_FIT_AVX2_FN __m256i predicted(const std::int32_t* col_q4, __m256i min_col_m1, int x) {
  const __m256i p = _mm256_packs_epi32(_mm256_cmpgt_epi32(ld(col_q4 + x), min_col_m1),
                                       _mm256_cmpgt_epi32(ld(col_q4 + x + 8), min_col_m1));
  return _mm256_permute4x64_epi64(p, 0xD8);
}

// Columns x .. x + 31, those with k0 (x .. x + 15) or k1 (x + 16 ..
// x + 31) all ones in their lane, as sse2_ops::block.
template <bool Predicted>
BEELINE_PLANE_FIT_AVX2_FN void block(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs,
                                     const std::int32_t* col_q4, __m256i min_col_m1, int x, __m256i k0, __m256i k1,
                                     Acc& a) {
  const __m256i minus1 = _mm256_set1_epi16(-1);
  const __m256i d0 = ld(d + x), d1 = ld(d + x + 16);
  const __m256i s0 = ld(sn + x), s1 = ld(sn + x + 16);
  const __m256i c0 = ld(cs + x), c1 = ld(cs + x + 16);
  __m256i m0 = _mm256_and_si256(_mm256_cmpgt_epi16(d0, minus1), k0);  // d >= 0
  __m256i m1 = _mm256_and_si256(_mm256_cmpgt_epi16(d1, minus1), k1);
  if (Predicted) {
    m0 = _mm256_and_si256(m0, predicted(col_q4, min_col_m1, x));
    m1 = _mm256_and_si256(m1, predicted(col_q4, min_col_m1, x + 16));
  }
  a.n = _mm256_sub_epi16(_mm256_sub_epi16(a.n, m0), m1);
  a.s = _mm256_add_epi32(a.s, _mm256_add_epi32(_mm256_madd_epi16(s0, m0), _mm256_madd_epi16(s1, m1)));
  a.c = _mm256_add_epi32(a.c, _mm256_add_epi32(_mm256_madd_epi16(c0, m0), _mm256_madd_epi16(c1, m1)));
  a.d = _mm256_add_epi32(a.d, _mm256_add_epi32(_mm256_madd_epi16(d0, m0), _mm256_madd_epi16(d1, m1)));
  const __m256i sm0 = _mm256_and_si256(s0, m0), sm1 = _mm256_and_si256(s1, m1);
  const __m256i cm0 = _mm256_and_si256(c0, m0), cm1 = _mm256_and_si256(c1, m1);
  const __m256i dm0 = _mm256_and_si256(d0, m0), dm1 = _mm256_and_si256(d1, m1);
  a.ss = widen_u(a.ss, _mm256_add_epi32(_mm256_madd_epi16(sm0, s0), _mm256_madd_epi16(sm1, s1)));
  a.sc = widen_s(a.sc, _mm256_add_epi32(_mm256_madd_epi16(sm0, c0), _mm256_madd_epi16(sm1, c1)));
  a.cc = widen_u(a.cc, _mm256_add_epi32(_mm256_madd_epi16(cm0, c0), _mm256_madd_epi16(cm1, c1)));
  a.ds = widen_s(a.ds, _mm256_add_epi32(_mm256_madd_epi16(dm0, s0), _mm256_madd_epi16(dm1, s1)));
  a.dc = widen_s(a.dc, _mm256_add_epi32(_mm256_madd_epi16(dm0, c0), _mm256_madd_epi16(dm1, c1)));
  a.dd = widen_u(a.dd, _mm256_add_epi32(_mm256_madd_epi16(dm0, d0), _mm256_madd_epi16(dm1, d1)));  // mod 2^32: unsigned
}

BEELINE_PLANE_FIT_AVX2_FN __m128i halves32(__m256i v) {
  return _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
}
BEELINE_PLANE_FIT_AVX2_FN __m128i halves64(__m256i v) {
  return _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
}

template <bool Predicted>
BEELINE_PLANE_FIT_AVX2_FN int row(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs,
                                  const std::int32_t* col_q4, std::int32_t min_col, int width, RowSums& out) {
  if (width < 32) return sse2_ops::row<Predicted>(d, sn, cs, col_q4, min_col, width, out);
  const __m256i z = _mm256_setzero_si256();
  // col >= min_col as col > min_col - 1 (min_col > INT32_MIN: see Sse2::row_predicted).
  const __m256i min_col_m1 = _mm256_set1_epi32(min_col - 1);
  const __m256i all = _mm256_set1_epi16(-1);
  Acc a{z, z, z, z, z, z, z, z, z, z};
  int x = 0;
  for (; x <= width - 32; x += 32) block<Predicted>(d, sn, cs, col_q4, min_col_m1, x, all, all, a);
  if (x < width) {
    // The last block moved back to end at the row's end, its first o
    // columns (done already) masked off: tail_mask + 16 - j has j lanes off.
    const int o = x - (width - 32);  // 1 .. 31
    const int o0 = o < 16 ? o : 16, o1 = o > 16 ? o - 16 : 0;
    block<Predicted>(d, sn, cs, col_q4, min_col_m1, width - 32, ld(tail_mask + 16 - o0), ld(tail_mask + 16 - o1), a);
  }
  using sse2_ops::sum32;
  using sse2_ops::sum64;
  out.n += sum32(halves32(_mm256_madd_epi16(a.n, _mm256_set1_epi16(1))));
  out.s -= sum32(halves32(a.s));
  out.c -= sum32(halves32(a.c));
  out.d -= sum32(halves32(a.d));
  out.ss += sum64(halves64(a.ss));
  out.sc += sum64(halves64(a.sc));
  out.cc += sum64(halves64(a.cc));
  out.ds += sum64(halves64(a.ds));
  out.dc += sum64(halves64(a.dc));
  out.dd += sum64(halves64(a.dd));
  return width;
}

}  // namespace avx2_ops

struct Avx2 {
  static constexpr Target target = Target::avx2;

  // As Sse2::row and Sse2::row_predicted (the same contract and bounds).
  BEELINE_PLANE_FIT_AVX2_FN static int row(const std::int16_t* d, const std::int16_t* sin_q14,
                                           const std::int16_t* cos_q14, int width, RowSums& out) noexcept {
    return avx2_ops::row<false>(d, sin_q14, cos_q14, nullptr, 0, width, out);
  }
  BEELINE_PLANE_FIT_AVX2_FN static int row_predicted(const std::int16_t* d, const std::int16_t* sin_q14,
                                                     const std::int16_t* cos_q14, const std::int32_t* col_q4,
                                                     std::int32_t min_col, int width, RowSums& out) noexcept {
    return avx2_ops::row<true>(d, sin_q14, cos_q14, col_q4, min_col, width, out);
  }
};

}  // namespace plane_fit_backend
}  // namespace beeline

#undef BEELINE_PLANE_FIT_AVX2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
