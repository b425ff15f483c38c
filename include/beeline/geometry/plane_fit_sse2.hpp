// SSE2 backend of the plane fit's accumulation pass (geometry/plane_fit.hpp):
// one row's sums, 16 columns a step, one 16-bit lane per column. A used
// pixel's lanes pass through a mask of all ones, an unused one's are zeroed,
// as in the specification. Per step, with sm = s & m (cm, dm likewise):
//   n            16-bit lanes, minus the mask (+1 per used pixel; <= 2 W / 16 + 2 per lane)
//   S, C, Dk     pmaddwd(s, m): minus the sum of a lane pair; int32 lanes, < 2^26 per row
//   SS = pmaddwd(sm, s), SC, CC, DS, DC, DD = pmaddwd(dm, d): two steps of
//                8 columns added in int32 hold 4 products per lane, |SS|,
//                |SC|, |CC| <= 2^30, |DS|, |DC| <= 4 (2^15 - 1) 2^14 < 2^31,
//                and DD <= 4 (2^15 - 1)^2 < 2^32 (unsigned), then widened
//                to int64 lanes (sign-extended for SC, DS, DC).
// The sums are exact, so they equal the scalar code's whatever the order:
// bit-exact (tests/plane_fit_simd_test.cpp). Rows of 16 columns or more are
// done whole, the last block moved back to end at the row's end with the
// columns it repeats masked off; narrower rows are left to the scalar code.
//
// Compiled on x86 with g++ or clang whatever the build's -m flags (function
// target attributes), so that the tests can run it beside the scalar code.
#pragma once

#include <cstdint>

#include "beeline/core/target.hpp"
#include "beeline/geometry/plane_fit_row.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <emmintrin.h>

#define BEELINE_PLANE_FIT_SSE2_FN inline __attribute__((target("sse2")))

namespace beeline {
namespace plane_fit_backend {
namespace sse2_ops {

struct Acc {
  __m128i n, s, c, d;              // n: 16-bit lanes; s, c, d: minus the sums, int32 lanes
  __m128i ss, sc, cc, ds, dc, dd;  // int64 lanes
};

BEELINE_PLANE_FIT_SSE2_FN __m128i ld(const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); }

// The 4 unsigned int32 lanes of v added to the int64 lanes of acc.
BEELINE_PLANE_FIT_SSE2_FN __m128i widen_u(__m128i acc, __m128i v) {
  const __m128i z = _mm_setzero_si128();
  return _mm_add_epi64(acc, _mm_add_epi64(_mm_unpacklo_epi32(v, z), _mm_unpackhi_epi32(v, z)));
}

// The same for signed lanes: each is paired with its sign.
BEELINE_PLANE_FIT_SSE2_FN __m128i widen_s(__m128i acc, __m128i v) {
  const __m128i sign = _mm_srai_epi32(v, 31);
  return _mm_add_epi64(acc, _mm_add_epi64(_mm_unpacklo_epi32(v, sign), _mm_unpackhi_epi32(v, sign)));
}

// Columns x .. x + 15, those with k = all ones in their lane; with Predicted,
// only those with col_q4[c] > min_col_m1 as well.
template <bool Predicted>
BEELINE_PLANE_FIT_SSE2_FN void block(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs,
                                     const std::int32_t* col_q4, __m128i min_col_m1, int x, __m128i k0, __m128i k1,
                                     Acc& a) {
  const __m128i minus1 = _mm_set1_epi16(-1);
  const __m128i d0 = ld(d + x), d1 = ld(d + x + 8);
  const __m128i s0 = ld(sn + x), s1 = ld(sn + x + 8);
  const __m128i c0 = ld(cs + x), c1 = ld(cs + x + 8);
  __m128i m0 = _mm_and_si128(_mm_cmpgt_epi16(d0, minus1), k0);  // d >= 0
  __m128i m1 = _mm_and_si128(_mm_cmpgt_epi16(d1, minus1), k1);
  if (Predicted) {
    // The int32 compare masks (0 or -1) narrow exactly with signed saturation.
    m0 = _mm_and_si128(m0, _mm_packs_epi32(_mm_cmpgt_epi32(ld(col_q4 + x), min_col_m1),
                                           _mm_cmpgt_epi32(ld(col_q4 + x + 4), min_col_m1)));
    m1 = _mm_and_si128(m1, _mm_packs_epi32(_mm_cmpgt_epi32(ld(col_q4 + x + 8), min_col_m1),
                                           _mm_cmpgt_epi32(ld(col_q4 + x + 12), min_col_m1)));
  }
  a.n = _mm_sub_epi16(_mm_sub_epi16(a.n, m0), m1);
  a.s = _mm_add_epi32(a.s, _mm_add_epi32(_mm_madd_epi16(s0, m0), _mm_madd_epi16(s1, m1)));
  a.c = _mm_add_epi32(a.c, _mm_add_epi32(_mm_madd_epi16(c0, m0), _mm_madd_epi16(c1, m1)));
  a.d = _mm_add_epi32(a.d, _mm_add_epi32(_mm_madd_epi16(d0, m0), _mm_madd_epi16(d1, m1)));
  const __m128i sm0 = _mm_and_si128(s0, m0), sm1 = _mm_and_si128(s1, m1);
  const __m128i cm0 = _mm_and_si128(c0, m0), cm1 = _mm_and_si128(c1, m1);
  const __m128i dm0 = _mm_and_si128(d0, m0), dm1 = _mm_and_si128(d1, m1);
  a.ss = widen_u(a.ss, _mm_add_epi32(_mm_madd_epi16(sm0, s0), _mm_madd_epi16(sm1, s1)));
  a.sc = widen_s(a.sc, _mm_add_epi32(_mm_madd_epi16(sm0, c0), _mm_madd_epi16(sm1, c1)));
  a.cc = widen_u(a.cc, _mm_add_epi32(_mm_madd_epi16(cm0, c0), _mm_madd_epi16(cm1, c1)));
  a.ds = widen_s(a.ds, _mm_add_epi32(_mm_madd_epi16(dm0, s0), _mm_madd_epi16(dm1, s1)));
  a.dc = widen_s(a.dc, _mm_add_epi32(_mm_madd_epi16(dm0, c0), _mm_madd_epi16(dm1, c1)));
  a.dd = widen_u(a.dd, _mm_add_epi32(_mm_madd_epi16(dm0, d0), _mm_madd_epi16(dm1, d1)));  // mod 2^32: unsigned
}

BEELINE_PLANE_FIT_SSE2_FN std::int32_t sum32(__m128i v) {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0x4E));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0xB1));
  return _mm_cvtsi128_si32(v);
}

BEELINE_PLANE_FIT_SSE2_FN std::int64_t sum64(__m128i v) {
  std::int64_t r;
  _mm_storel_epi64(reinterpret_cast<__m128i*>(&r), _mm_add_epi64(v, _mm_unpackhi_epi64(v, v)));
  return r;
}

template <bool Predicted>
BEELINE_PLANE_FIT_SSE2_FN int row(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs,
                                  const std::int32_t* col_q4, std::int32_t min_col, int width, RowSums& out) {
  if (width < 16) return 0;
  const __m128i z = _mm_setzero_si128(), all = _mm_set1_epi16(-1);
  // col >= min_col as col > min_col - 1 (min_col > INT32_MIN: see Sse2::row_predicted).
  const __m128i min_col_m1 = _mm_set1_epi32(min_col - 1);
  Acc a{z, z, z, z, z, z, z, z, z, z};
  int x = 0;
  for (; x <= width - 16; x += 16) block<Predicted>(d, sn, cs, col_q4, min_col_m1, x, all, all, a);
  if (x < width) {
    const int o = x - (width - 16);  // 1 .. 15 columns already done
    block<Predicted>(d, sn, cs, col_q4, min_col_m1, width - 16, ld(tail_mask + 16 - o), ld(tail_mask + 24 - o), a);
  }
  out.n += sum32(_mm_madd_epi16(a.n, _mm_set1_epi16(1)));
  out.s -= sum32(a.s);
  out.c -= sum32(a.c);
  out.d -= sum32(a.d);
  out.ss += sum64(a.ss);
  out.sc += sum64(a.sc);
  out.cc += sum64(a.cc);
  out.ds += sum64(a.ds);
  out.dc += sum64(a.dc);
  out.dd += sum64(a.dd);
  return width;
}

}  // namespace sse2_ops

struct Sse2 {
  static constexpr Target target = Target::sse2;

  // The sums of columns [0, returned) of a row of `width` <= 4096 columns
  // (the bounds of plane_fit.hpp) added to out: every valid pixel (d >= 0).
  BEELINE_PLANE_FIT_SSE2_FN static int row(const std::int16_t* d, const std::int16_t* sin_q14,
                                           const std::int16_t* cos_q14, int width, RowSums& out) noexcept {
    return sse2_ops::row<false>(d, sin_q14, cos_q14, nullptr, 0, width, out);
  }

  // The same over the valid pixels with col_q4[c] >= min_col, where
  // |col_q4[c]| <= 2^21 and |min_col| <= 2^22 (plane_fit.hpp's predictions).
  BEELINE_PLANE_FIT_SSE2_FN static int row_predicted(const std::int16_t* d, const std::int16_t* sin_q14,
                                                     const std::int16_t* cos_q14, const std::int32_t* col_q4,
                                                     std::int32_t min_col, int width, RowSums& out) noexcept {
    return sse2_ops::row<true>(d, sin_q14, cos_q14, col_q4, min_col, width, out);
  }
};

}  // namespace plane_fit_backend
}  // namespace beeline

#undef BEELINE_PLANE_FIT_SSE2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
