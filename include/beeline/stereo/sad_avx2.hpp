// AVX2 backend of the SAD matcher's per-row loops (stereo/sad.hpp): the same
// contract as the SSE2 backend (sad_sse2.hpp), with 256-bit blocks, then the
// SSE2 code (VEX-encoded here) for a last 16- or 8-column block, then the
// scalar specification in sad.hpp for the rest. Bit-exact with the scalar
// code (tests/sad_simd_test.cpp).
//
// Compiled on x86 with g++ or clang without -mavx2 (function target
// attributes): a build for another x86 target keeps it for the tests, which
// run it only where the CPU has AVX2. The default backend is AVX2 only when
// the build targets it (core/target.hpp).
#pragma once

#include <cstdint>

#include "beeline/core/target.hpp"
#include "beeline/stereo/sad_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <immintrin.h>

#define BEELINE_AVX2_FN inline __attribute__((target("avx2")))

namespace beeline {
namespace sad_backend {
namespace avx2_ops {

BEELINE_AVX2_FN __m256i load32(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }
BEELINE_AVX2_FN void store32(void* p, __m256i v) { _mm256_storeu_si256(static_cast<__m256i*>(p), v); }
BEELINE_AVX2_FN __m256i absdiff_u8(__m256i a, __m256i b) {
  return _mm256_or_si256(_mm256_subs_epu8(a, b), _mm256_subs_epu8(b, a));
}
BEELINE_AVX2_FN __m256i lo_u16(__m256i bytes) { return _mm256_cvtepu8_epi16(_mm256_castsi256_si128(bytes)); }
BEELINE_AVX2_FN __m256i hi_u16(__m256i bytes) { return _mm256_cvtepu8_epi16(_mm256_extracti128_si256(bytes, 1)); }
// 16 masks of 16 bits -> 16 masks of 8 bits, in column order.
BEELINE_AVX2_FN __m128i narrow_mask(__m256i m) {
  return _mm_packs_epi16(_mm256_castsi256_si128(m), _mm256_extracti128_si256(m, 1));
}

template <bool HasOut>
BEELINE_AVX2_FN int absdiff_rows(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* a_out,
                                 const std::uint8_t* b_out, std::uint16_t* v, int c, int n) {
  const __m256i k128 = _mm256_set1_epi8(static_cast<char>(-128));
  for (; c + 32 <= n; c += 32) {
    const __m256i in = absdiff_u8(load32(a + c), b ? load32(b + c) : k128);
    __m256i v0 = _mm256_add_epi16(load32(v + c), lo_u16(in));
    __m256i v1 = _mm256_add_epi16(load32(v + c + 16), hi_u16(in));
    if constexpr (HasOut) {
      const __m256i out = absdiff_u8(load32(a_out + c), b_out ? load32(b_out + c) : k128);
      v0 = _mm256_sub_epi16(v0, lo_u16(out));
      v1 = _mm256_sub_epi16(v1, hi_u16(out));
    }
    store32(v + c, v0);
    store32(v + c + 16, v1);
  }
  return sse2_ops::absdiff_rows<HasOut>(a, b, a_out, b_out, v, c, n);
}

// in[c] + ... + in[c + Taps - 1] on 16 columns, unrolled.
template <int Taps>
BEELINE_AVX2_FN __m256i taps_sum(const std::uint16_t* p) {
  __m256i s = load32(p);
  for (int j = 1; j < Taps; ++j) s = _mm256_add_epi16(s, load32(p + j));
  return s;
}

template <int Taps>
BEELINE_AVX2_FN int box_sum_taps(const std::uint16_t* in, std::uint16_t* out, int c, int n) {
  for (; c + 32 <= n; c += 32) {
    const __m256i s0 = taps_sum<Taps>(in + c);
    const __m256i s1 = taps_sum<Taps>(in + c + 16);
    store32(out + c, s0);
    store32(out + c + 16, s1);
  }
  for (; c + 16 <= n; c += 16) store32(out + c, taps_sum<Taps>(in + c));
  return c;
}

// sse2_ops::subpixel_q4 on 16 columns: the same float quotient (the unpacks
// and the pack work within each 128-bit half, so the columns stay in order).
BEELINE_AVX2_FN __m256i subpixel_q4(__m256i cm, __m256i c0, __m256i cp) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i cm_over = _mm256_subs_epu16(cm, cp);  // cm - cp where cm > cp, else 0
  const __m256i a = _mm256_or_si256(cm_over, _mm256_subs_epu16(cp, cm));
  const __m256i h = _mm256_subs_epu16(_mm256_add_epi16(cp, cm_over), c0);  // max(cm, cp) - c0, or 0 below c0
  __m256i q[2];
  for (int half = 0; half < 2; ++half) {
    const __m256i a32 = half ? _mm256_unpackhi_epi16(a, zero) : _mm256_unpacklo_epi16(a, zero);
    const __m256i h32 = half ? _mm256_unpackhi_epi16(h, zero) : _mm256_unpacklo_epi16(h, zero);
    const __m256i num = _mm256_add_epi32(_mm256_slli_epi32(a32, 5), _mm256_slli_epi32(h32, 1));  // 32 a + den2
    const __m256 quot = _mm256_div_ps(_mm256_cvtepi32_ps(num), _mm256_cvtepi32_ps(_mm256_slli_epi32(h32, 2)));
    q[half] = _mm256_andnot_si256(_mm256_cmpeq_epi32(h32, zero), _mm256_cvttps_epi32(quot));
  }
  const __m256i q16 = _mm256_packs_epi32(q[0], q[1]);
  return _mm256_blendv_epi8(q16, _mm256_sub_epi16(zero, q16), _mm256_cmpeq_epi16(cm_over, zero));
}

// The decision of 16 columns: border, else no texture, else best + the fit where fit is set.
BEELINE_AVX2_FN __m256i disparity_code(__m256i best, __m256i q, __m256i fit, __m256i border, __m256i no_texture) {
  const __m256i v = _mm256_add_epi16(_mm256_slli_epi16(best, disparity_frac_bits), _mm256_and_si256(fit, q));
  const __m256i textured = _mm256_blendv_epi8(v, _mm256_set1_epi16(static_cast<short>(disparity_no_texture)), no_texture);
  return _mm256_blendv_epi8(textured, _mm256_set1_epi16(static_cast<short>(disparity_border)), border);
}

// Columns c .. c + 15 outside [r, w - 1 - r].
BEELINE_AVX2_FN __m256i border_columns(int c, int r, int w) {
  const __m256i idx = _mm256_add_epi16(_mm256_set1_epi16(static_cast<short>(c)),
                                       _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  return _mm256_or_si256(_mm256_cmpgt_epi16(_mm256_set1_epi16(static_cast<short>(r)), idx),
                         _mm256_cmpgt_epi16(idx, _mm256_set1_epi16(static_cast<short>(w - 1 - r))));
}

// sse2_ops::gather16 on 16 lanes: p[off lane l + l], l = 0..15, as two 8-lane gathers.
BEELINE_AVX2_FN __m256i gather16(const std::uint16_t* p, __m256i off) {
  const __m128i lo = sse2_ops::gather16(p, _mm256_castsi256_si128(off));
  const __m128i hi = sse2_ops::gather16(p + 8, _mm256_extracti128_si256(off, 1));
  return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
}

}  // namespace avx2_ops

struct Avx2 {
  static constexpr Target target = Target::avx2;
  static constexpr bool rear_cost_ring = true;  // rear_fold, not fold

  BEELINE_AVX2_FN static int accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v, int c,
                                                int n) {
    return avx2_ops::absdiff_rows<false>(a, b, nullptr, nullptr, v, c, n);
  }

  BEELINE_AVX2_FN static int slide_absdiff(const std::uint8_t* a_in, const std::uint8_t* b_in,
                                           const std::uint8_t* a_out, const std::uint8_t* b_out, std::uint16_t* v,
                                           int c, int n) {
    return avx2_ops::absdiff_rows<true>(a_in, b_in, a_out, b_out, v, c, n);
  }

  // Summed directly, unrolled: with VEX the unaligned loads fold into the
  // adds, so that 16 columns take about taps + 1 instructions, fewer than
  // the SSE2 backend's doubling would in 256-bit lanes (each move across
  // the two halves is a permute and an alignr).
  BEELINE_AVX2_FN static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
    using namespace avx2_ops;
    switch (taps) {
      case 3: c = box_sum_taps<3>(in, out, c, n); break;
      case 5: c = box_sum_taps<5>(in, out, c, n); break;
      case 7: c = box_sum_taps<7>(in, out, c, n); break;
      case 9: c = box_sum_taps<9>(in, out, c, n); break;
      case 11: c = box_sum_taps<11>(in, out, c, n); break;
      case 13: c = box_sum_taps<13>(in, out, c, n); break;
      case 15: c = box_sum_taps<15>(in, out, c, n); break;
      default: break;  // not made by the matcher: the SSE2 code
    }
    return Sse2::box_sum(in, out, taps, c, n);
  }

  // AVX2 has the unsigned 16-bit min: p < best exactly when min(p, best) != best.
  BEELINE_AVX2_FN static int argmin(const std::uint16_t* const* planes, int count, std::uint16_t* best_cost,
                                    std::uint8_t* best_d, int c, int n) {
    using namespace avx2_ops;
    for (; c + 32 <= n; c += 32) {
      __m256i b0 = load32(planes[0] + c), b1 = load32(planes[0] + c + 16);
      // Indices in the order _mm256_packs_epi16 leaves them (its two 128-bit
      // halves interleaved); put back in column order before the store.
      __m256i bd = _mm256_setzero_si256();
      for (int d = 1; d < count; ++d) {
        const __m256i m0 = _mm256_min_epu16(load32(planes[d] + c), b0);
        const __m256i m1 = _mm256_min_epu16(load32(planes[d] + c + 16), b1);
        const __m256i kept = _mm256_packs_epi16(_mm256_cmpeq_epi16(m0, b0), _mm256_cmpeq_epi16(m1, b1));
        b0 = m0;
        b1 = m1;
        bd = _mm256_blendv_epi8(_mm256_set1_epi8(static_cast<char>(d)), bd, kept);
      }
      store32(best_cost + c, b0);
      store32(best_cost + c + 16, b1);
      store32(best_d + c, _mm256_permute4x64_epi64(bd, 0xD8));
    }
    for (; c + 16 <= n; c += 16) {
      __m256i b0 = load32(planes[0] + c);
      __m128i bd = _mm_setzero_si128();
      for (int d = 1; d < count; ++d) {
        const __m256i m0 = _mm256_min_epu16(load32(planes[d] + c), b0);
        const __m128i kept = narrow_mask(_mm256_cmpeq_epi16(m0, b0));
        b0 = m0;
        bd = _mm_blendv_epi8(_mm_set1_epi8(static_cast<char>(d)), bd, kept);
      }
      store32(best_cost + c, b0);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(best_d + c), bd);
    }
    return Sse2::argmin(planes, count, best_cost, best_d, c, n);
  }

  // As Sse2::rear_fold, 16 columns a step.
  BEELINE_AVX2_FN static int rear_fold(const std::uint16_t* const* planes, int dmax, std::uint16_t* best,
                                       std::uint16_t* plus, std::uint16_t* minus, std::uint8_t* bd, int c, int n) {
    using namespace avx2_ops;
    const __m256i none = _mm256_set1_epi16(-1);  // sad_detail::cost_none, 0xFFFF
    const __m256i one = _mm256_set1_epi16(1);
    const __m256i top = _mm256_set1_epi16(static_cast<short>(dmax));
    for (; c + 16 <= n; c += 16) {
      __m256i b = load32(planes[dmax] + c), p = none, m = none, prev = b, need = none, dv = top, bdv = top;
      for (int d = dmax - 1; d >= 0; --d) {
        const __m256i x = load32(planes[d] + c);
        dv = _mm256_sub_epi16(dv, one);
        m = _mm256_blendv_epi8(m, x, need);
        const __m256i nb = _mm256_min_epu16(x, b);
        const __m256i lower = _mm256_cmpeq_epi16(nb, x);  // x <= b
        p = _mm256_blendv_epi8(p, prev, lower);
        b = nb;
        bdv = _mm256_blendv_epi8(bdv, dv, lower);
        need = lower;
        prev = x;
      }
      store32(best + c, b);
      store32(plus + c, p);
      store32(minus + c, m);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(bd + c),
                       _mm_packus_epi16(_mm256_castsi256_si128(bdv), _mm256_extracti128_si256(bdv, 1)));
    }
    return Sse2::rear_fold(planes, dmax, best, plus, minus, bd, c, n);
  }

  // Sse2::decide_front on 16 columns a step (its neighbours by two 8-lane
  // gathers), then the SSE2 code for the rest, and for planes that are not
  // equally spaced.
  BEELINE_AVX2_FN static int decide_front(const std::uint16_t* const* planes, int nd, int n, int r, int w,
                                          const std::uint8_t* best_d, const std::uint16_t* best_cost,
                                          const std::uint16_t* tex, int tex_threshold, disparity_q4* out, int c) {
    using namespace avx2_ops;
    const std::ptrdiff_t stride = nd > 1 ? planes[1] - planes[0] : 0;
    bool strided = w <= 32767 && stride >= 0 && (nd - 1) * stride <= 65535;
    for (int d = 2; d < nd && strided; ++d) strided = planes[d] == planes[0] + d * stride;
    if (!strided) return Sse2::decide_front(planes, nd, n, r, w, best_d, best_cost, tex, tex_threshold, out, c);
    const __m256i zero = _mm256_setzero_si256();
    const __m256i one = _mm256_set1_epi16(1);
    const __m256i last = _mm256_set1_epi16(static_cast<short>(nd - 1));
    const __m256i thr = _mm256_set1_epi16(static_cast<short>(tex_threshold));
    const __m256i stride16 = _mm256_set1_epi16(static_cast<short>(stride));
    for (; c + 16 <= w; c += 16) {
      const __m256i best = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(best_d + c)));
      // Offsets of planes[best - (best > 0)] and planes[min(best + 1, nd - 1)].
      const __m256i om = _mm256_mullo_epi16(_mm256_subs_epu16(best, one), stride16);
      const __m256i op = _mm256_mullo_epi16(_mm256_min_epi16(_mm256_add_epi16(best, one), last), stride16);
      const __m256i q = subpixel_q4(gather16(planes[0] + c, om), load32(best_cost + c), gather16(planes[0] + c, op));
      const __m256i fit = _mm256_and_si256(_mm256_cmpgt_epi16(best, zero), _mm256_cmpgt_epi16(last, best));
      __m256i border = border_columns(c, r, w);
      if (nd < n) border = _mm256_or_si256(border, _mm256_cmpeq_epi16(best, last));
      const __m256i no_texture = tex ? _mm256_xor_si256(_mm256_cmpeq_epi16(_mm256_subs_epu16(thr, load32(tex + c)), zero),
                                                        _mm256_set1_epi16(-1))
                                     : zero;  // tex < threshold
      store32(out + c, disparity_code(best, q, fit, border, no_texture));
    }
    return Sse2::decide_front(planes, nd, n, r, w, best_d, best_cost, tex, tex_threshold, out, c);
  }

  // Sse2::decide_rear on 16 columns a step, then the SSE2 code.
  BEELINE_AVX2_FN static int decide_rear(int dmax, int n, int r, int w, const std::uint8_t* bd,
                                         const std::uint16_t* minus, const std::uint16_t* best_cost,
                                         const std::uint16_t* plus, std::int16_t* out, int c) {
    using namespace avx2_ops;
    if (w > 32767) return c;
    const __m256i zero = _mm256_setzero_si256();
    const __m256i top = _mm256_set1_epi16(static_cast<short>(dmax));
    for (; c + 16 <= w; c += 16) {
      const __m256i best = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(bd + c)));
      const __m256i q = subpixel_q4(load32(minus + c), load32(best_cost + c), load32(plus + c));
      const __m256i fit = _mm256_and_si256(_mm256_cmpgt_epi16(best, zero), _mm256_cmpgt_epi16(top, best));
      __m256i border = border_columns(c, r, w);
      if (dmax < n - 1) border = _mm256_or_si256(border, _mm256_cmpeq_epi16(best, top));
      store32(out + c, disparity_code(best, q, fit, border, zero));
    }
    return Sse2::decide_rear(dmax, n, r, w, bd, minus, best_cost, plus, out, c);
  }

  // The check: the SSE2 code (VEX-encoded here).
  BEELINE_AVX2_FN static int check(const std::int16_t* ring, int slot0, int n, int w, int tol, disparity_q4* out,
                                   int c) {
    return Sse2::check(ring, slot0, n, w, tol, out, c);
  }
};

}  // namespace sad_backend
}  // namespace beeline

#undef BEELINE_AVX2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
