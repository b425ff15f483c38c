// SSE2 backend of the Scharr kernel (filter/scharr.hpp): the interior columns
// of one output row, 16 at a time, one 16-bit lane per column. Each lane
// computes the specification's sum, |g| <= 4080, in 16 bits; the 8-bit
// output adds the rounding and shifts arithmetically (|g| + 128 fits), adds
// 128 and narrows with unsigned saturation, which is the specification's
// clamp to 0..255. Bit-exact with the scalar code (tests/scharr_simd_test.cpp).
//
// Compiled on x86 with g++ or clang whatever the build's -m flags (function
// target attributes), so that the tests can run it beside the scalar code.
#pragma once

#include <cstdint>

#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <emmintrin.h>

#define BEELINE_SCHARR_SSE2_FN inline __attribute__((target("sse2")))

namespace beeline {
namespace scharr_backend {
namespace sse2_ops {

// 8 bytes at p, widened to 16-bit lanes.
BEELINE_SCHARR_SSE2_FN __m128i load8(const std::uint8_t* p) {
  return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)), _mm_setzero_si128());
}

// The gradient of columns x .. x + 7 (reads columns x - 1 .. x + 8), the
// rows and columns chosen as in gradient16 below.
BEELINE_SCHARR_SSE2_FN __m128i gradient(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x,
                                        Axis axis) {
  const bool y = axis == Axis::y;
  const __m128i s = _mm_sub_epi16(_mm_add_epi16(load8(y ? b + x - 1 : a + x + 1), load8(b + x + 1)),
                                  _mm_add_epi16(load8(a + x - 1), load8(y ? a + x + 1 : b + x - 1)));
  const __m128i r = _mm_sub_epi16(load8(y ? b + x : c + x + 1), load8(y ? a + x : c + x - 1));
  return _mm_add_epi16(_mm_mullo_epi16(s, _mm_set1_epi16(3)), _mm_mullo_epi16(r, _mm_set1_epi16(10)));
}

// The gradient of columns x .. x + 15 (reads columns x - 1 .. x + 16), as
// two halves of 8: one 16-byte load per row and offset, widened to both halves.
BEELINE_SCHARR_SSE2_FN void gradient16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x,
                                       Axis axis, __m128i& lo, __m128i& hi) {
  const __m128i z = _mm_setzero_si128(), three = _mm_set1_epi16(3), ten = _mm_set1_epi16(10);
  const auto ld = [](const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  // 3 (p_l + p_r - q_l - q_r) + 10 r: for y the rows below (p) and above (q)
  // at the outer columns, r the centre column's difference; for x the right
  // (p) and left (q) columns of the outer rows, r the centre row's difference.
  const bool y = axis == Axis::y;
  const __m128i pl = ld(y ? b + x - 1 : a + x + 1), pr = ld(b + x + 1);
  const __m128i ql = ld(a + x - 1), qr = ld(y ? a + x + 1 : b + x - 1);
  const __m128i rp = ld(y ? b + x : c + x + 1), rq = ld(y ? a + x : c + x - 1);
  const __m128i s_lo = _mm_sub_epi16(_mm_add_epi16(_mm_unpacklo_epi8(pl, z), _mm_unpacklo_epi8(pr, z)),
                                     _mm_add_epi16(_mm_unpacklo_epi8(ql, z), _mm_unpacklo_epi8(qr, z)));
  const __m128i s_hi = _mm_sub_epi16(_mm_add_epi16(_mm_unpackhi_epi8(pl, z), _mm_unpackhi_epi8(pr, z)),
                                     _mm_add_epi16(_mm_unpackhi_epi8(ql, z), _mm_unpackhi_epi8(qr, z)));
  const __m128i r_lo = _mm_sub_epi16(_mm_unpacklo_epi8(rp, z), _mm_unpacklo_epi8(rq, z));
  const __m128i r_hi = _mm_sub_epi16(_mm_unpackhi_epi8(rp, z), _mm_unpackhi_epi8(rq, z));
  lo = _mm_add_epi16(_mm_mullo_epi16(s_lo, three), _mm_mullo_epi16(r_lo, ten));
  hi = _mm_add_epi16(_mm_mullo_epi16(s_hi, three), _mm_mullo_epi16(r_hi, ten));
}

}  // namespace sse2_ops

struct Sse2 {
  static constexpr Target target = Target::sse2;

  // Columns [1, returned) of the row; the caller does the rest. Rows of at
  // least 10 columns are done whole, 16 columns a step (8 below 18 columns):
  // the last block is moved back to end at the last interior column,
  // recomputing a few columns with the same values.
  BEELINE_SCHARR_SSE2_FN static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b,
                                            int width, Axis axis, std::int16_t* out) noexcept {
    if (width < 10) return 1;
    const auto st = [out](int x, __m128i v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), v); };
    if (width < 18) {
      st(1, sse2_ops::gradient(a, c, b, 1, axis));
      st(width - 9, sse2_ops::gradient(a, c, b, width - 9, axis));
      return width - 1;
    }
    for (int x = 1;; x += 16) {
      if (x > width - 17) x = width - 17;
      __m128i lo, hi;
      sse2_ops::gradient16(a, c, b, x, axis, lo, hi);
      st(x, lo);
      st(x + 8, hi);
      if (x == width - 17) return width - 1;
    }
  }

  BEELINE_SCHARR_SSE2_FN static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b,
                                           int width, Axis axis, int shift, std::uint8_t* out) noexcept {
    if (width < 10) return 1;
    const __m128i rounding = _mm_set1_epi16(static_cast<short>(shift > 0 ? 1 << (shift - 1) : 0));
    const __m128i count = _mm_cvtsi32_si128(shift);
    const __m128i bias = _mm_set1_epi16(128);
    const auto scale = [&](__m128i g) { return _mm_add_epi16(_mm_sra_epi16(_mm_add_epi16(g, rounding), count), bias); };
    if (width < 18) {
      const __m128i v0 = scale(sse2_ops::gradient(a, c, b, 1, axis));
      const __m128i v1 = scale(sse2_ops::gradient(a, c, b, width - 9, axis));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 1), _mm_packus_epi16(v0, v0));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + width - 9), _mm_packus_epi16(v1, v1));
      return width - 1;
    }
    for (int x = 1;; x += 16) {
      if (x > width - 17) x = width - 17;
      __m128i lo, hi;
      sse2_ops::gradient16(a, c, b, x, axis, lo, hi);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(scale(lo), scale(hi)));
      if (x == width - 17) return width - 1;
    }
  }
};

}  // namespace scharr_backend
}  // namespace beeline

#undef BEELINE_SCHARR_SSE2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
