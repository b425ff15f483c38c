// AVX2 backend of the Scharr kernel (filter/scharr.hpp): the SSE2 backend's
// arithmetic (filter/scharr_sse2.hpp: 16-bit lanes, |g| <= 4080, the 8-bit
// output by an arithmetic shift, + 128 and unsigned saturation) on 256-bit
// vectors, 32 columns a step. The bytes are widened per 128-bit half
// (unpacklo / unpackhi), which vpackuswb undoes in the same order; the int16
// output is put back in column order by two half permutes. Rows of fewer
// than 34 columns are the SSE2 code's. Bit-exact with the scalar code
// (tests/scharr_simd_test.cpp).
//
// Compiled on x86 with g++ or clang without -mavx2 (function target
// attributes); the tests run it where the CPU has AVX2. A plain x86-64 build
// runs it through the run-time dispatch (scharr_backend::X86Dispatch).
#pragma once

#include <cstdint>

#include "beeline/core/dispatch.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"
#include "beeline/filter/scharr_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <immintrin.h>

#define BEELINE_SCHARR_AVX2_FN inline __attribute__((target("avx2")))

namespace beeline {
namespace scharr_backend {
namespace avx2_ops {

// (Helpers, not lambdas: a lambda does not take its function's target.)
BEELINE_SCHARR_AVX2_FN __m256i ld(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// 128 + ((g + rounding) >> shift) in 16-bit lanes.
BEELINE_SCHARR_AVX2_FN __m256i scale(__m256i g, __m256i rounding, __m128i count) {
  return _mm256_add_epi16(_mm256_sra_epi16(_mm256_add_epi16(g, rounding), count), _mm256_set1_epi16(128));
}

// The gradient of columns x .. x + 31 (reads columns x - 1 .. x + 32) in two
// vectors of 16-bit lanes: lo holds columns x + 0..7 and x + 16..23, hi
// x + 8..15 and x + 24..31 (the halves' unpacks). As sse2_ops::gradient16.
BEELINE_SCHARR_AVX2_FN void gradient32(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x,
                                       Axis axis, __m256i& lo, __m256i& hi) {
  const __m256i z = _mm256_setzero_si256(), three = _mm256_set1_epi16(3), ten = _mm256_set1_epi16(10);
  const bool y = axis == Axis::y;
  const __m256i pl = ld(y ? b + x - 1 : a + x + 1), pr = ld(b + x + 1);
  const __m256i ql = ld(a + x - 1), qr = ld(y ? a + x + 1 : b + x - 1);
  const __m256i rp = ld(y ? b + x : c + x + 1), rq = ld(y ? a + x : c + x - 1);
  const __m256i s_lo = _mm256_sub_epi16(_mm256_add_epi16(_mm256_unpacklo_epi8(pl, z), _mm256_unpacklo_epi8(pr, z)),
                                        _mm256_add_epi16(_mm256_unpacklo_epi8(ql, z), _mm256_unpacklo_epi8(qr, z)));
  const __m256i s_hi = _mm256_sub_epi16(_mm256_add_epi16(_mm256_unpackhi_epi8(pl, z), _mm256_unpackhi_epi8(pr, z)),
                                        _mm256_add_epi16(_mm256_unpackhi_epi8(ql, z), _mm256_unpackhi_epi8(qr, z)));
  const __m256i r_lo = _mm256_sub_epi16(_mm256_unpacklo_epi8(rp, z), _mm256_unpacklo_epi8(rq, z));
  const __m256i r_hi = _mm256_sub_epi16(_mm256_unpackhi_epi8(rp, z), _mm256_unpackhi_epi8(rq, z));
  lo = _mm256_add_epi16(_mm256_mullo_epi16(s_lo, three), _mm256_mullo_epi16(r_lo, ten));
  hi = _mm256_add_epi16(_mm256_mullo_epi16(s_hi, three), _mm256_mullo_epi16(r_hi, ten));
}

}  // namespace avx2_ops

struct Avx2 {
  static constexpr Target target = Target::avx2;

  // Columns [1, returned) of the row; the caller does the rest. Rows of at
  // least 34 columns are done whole, 32 columns a step, the last block moved
  // back to end at the last interior column (recomputing a few columns with
  // the same values); narrower rows go to the SSE2 code.
  BEELINE_SCHARR_AVX2_FN static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b,
                                            int width, Axis axis, std::int16_t* out) noexcept {
    if (width < 34) return Sse2::row_s16(a, c, b, width, axis, out);
    for (int x = 1;; x += 32) {
      if (x > width - 33) x = width - 33;
      __m256i lo, hi;
      avx2_ops::gradient32(a, c, b, x, axis, lo, hi);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_permute2x128_si256(lo, hi, 0x20));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x + 16), _mm256_permute2x128_si256(lo, hi, 0x31));
      if (x == width - 33) return width - 1;
    }
  }

  BEELINE_SCHARR_AVX2_FN static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b,
                                           int width, Axis axis, int shift, std::uint8_t* out) noexcept {
    if (width < 34) return Sse2::row_u8(a, c, b, width, axis, shift, out);
    const __m256i rounding = _mm256_set1_epi16(static_cast<short>(shift > 0 ? 1 << (shift - 1) : 0));
    const __m128i count = _mm_cvtsi32_si128(shift);
    for (int x = 1;; x += 32) {
      if (x > width - 33) x = width - 33;
      __m256i lo, hi;
      avx2_ops::gradient32(a, c, b, x, axis, lo, hi);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_packus_epi16(avx2_ops::scale(lo, rounding, count), avx2_ops::scale(hi, rounding, count)));
      if (x == width - 33) return width - 1;
    }
  }
};

// The run-time dispatch (desktop x86, core/dispatch.hpp): every row to the
// AVX2 code where the CPU has AVX2, else to SSE2; bit for bit the same. Over
// any two backends, so that a test can tell which one ran.
template <typename Avx2Backend, typename Sse2Backend>
struct X86DispatchOf {
  static constexpr Target target = Target::x86_dispatch;
  static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                     std::int16_t* out) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::row_s16(a, c, b, width, axis, out)
                                                  : Sse2Backend::row_s16(a, c, b, width, axis, out);
  }
  static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                    int shift, std::uint8_t* out) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::row_u8(a, c, b, width, axis, shift, out)
                                                  : Sse2Backend::row_u8(a, c, b, width, axis, shift, out);
  }
};

using X86Dispatch = X86DispatchOf<Avx2, Sse2>;

}  // namespace scharr_backend
}  // namespace beeline

#undef BEELINE_SCHARR_AVX2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
