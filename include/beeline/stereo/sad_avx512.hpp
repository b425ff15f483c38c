// AVX-512 backend of the SAD matcher's per-row loops (stereo/sad.hpp): the
// same contract as the SSE2 and AVX2 backends (sad_sse2.hpp, sad_avx2.hpp),
// 32 columns of 16 bits a step, then the AVX2 code for the last block,
// then the scalar specification in sad.hpp for the rest. Bit-exact with the
// scalar code (tests/sad_simd_test.cpp). Needs AVX-512F and AVX-512BW.
//
// The mask registers change two things against AVX2: the winner-take-all
// and the reverse minimum keep their index with one masked move a plane,
// and the neighbours the sub-pixel fit needs (front: planes[best +- 1];
// the check: the rear row a disparity lands on) are selected plane by plane
// with masked moves instead of gathered lane by lane, which costs less while
// there are at most 32 planes.
//
// Compiled on x86 with g++ or clang without -mavx512* (function target
// attributes). No build defaults to it: the run-time dispatch
// (stereo/sad_dispatch.hpp) runs it where the CPU has AVX-512BW, and a
// program may name it, SadMatcher<W, D, sad_backend::Avx512>, to run on
// such CPUs only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "beeline/core/target.hpp"
#include "beeline/stereo/sad_avx2.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <immintrin.h>

#define BEELINE_AVX512_FN inline __attribute__((target("avx512f,avx512bw")))

// g++ 12's AVX-512 intrinsics start from self-initialized "undefined"
// registers, which -Wmaybe-uninitialized reports where they are inlined
// (GCC bug 105593, fixed in 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace beeline {
namespace sad_backend {
namespace avx512_ops {

BEELINE_AVX512_FN __m512i load64(const void* p) { return _mm512_loadu_si512(p); }
BEELINE_AVX512_FN void store64(void* p, __m512i v) { _mm512_storeu_si512(p, v); }
BEELINE_AVX512_FN __m512i absdiff_u8(__m512i a, __m512i b) {
  return _mm512_sub_epi8(_mm512_max_epu8(a, b), _mm512_min_epu8(a, b));
}
BEELINE_AVX512_FN __m512i lo_u16(__m512i bytes) { return _mm512_cvtepu8_epi16(_mm512_castsi512_si256(bytes)); }
BEELINE_AVX512_FN __m512i hi_u16(__m512i bytes) { return _mm512_cvtepu8_epi16(_mm512_extracti64x4_epi64(bytes, 1)); }
// 32 indices of 16 bits (each below 256) to bytes, in column order.
BEELINE_AVX512_FN void store_u8(std::uint8_t* p, __m512i v16) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm512_cvtepi16_epi8(v16));
}
BEELINE_AVX512_FN __m512i load_u8(const std::uint8_t* p) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}

template <bool HasOut>
BEELINE_AVX512_FN int absdiff_rows(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* a_out,
                                   const std::uint8_t* b_out, std::uint16_t* v, int c, int n) {
  const __m512i k128 = _mm512_set1_epi8(static_cast<char>(-128));
  for (; c + 64 <= n; c += 64) {
    const __m512i in = absdiff_u8(load64(a + c), b ? load64(b + c) : k128);
    __m512i v0 = _mm512_add_epi16(load64(v + c), lo_u16(in));
    __m512i v1 = _mm512_add_epi16(load64(v + c + 32), hi_u16(in));
    if constexpr (HasOut) {
      const __m512i out = absdiff_u8(load64(a_out + c), b_out ? load64(b_out + c) : k128);
      v0 = _mm512_sub_epi16(v0, lo_u16(out));
      v1 = _mm512_sub_epi16(v1, hi_u16(out));
    }
    store64(v + c, v0);
    store64(v + c + 32, v1);
  }
  return avx2_ops::absdiff_rows<HasOut>(a, b, a_out, b_out, v, c, n);
}

// in[c] + ... + in[c + Taps - 1] on 32 columns, unrolled.
template <int Taps>
BEELINE_AVX512_FN __m512i taps_sum(const std::uint16_t* p) {
  __m512i s = load64(p);
  for (int j = 1; j < Taps; ++j) s = _mm512_add_epi16(s, load64(p + j));
  return s;
}

// The 32 columns of a moved J places along (J <= 15), b the next 32: within
// each 128-bit lane, from a and the pair a moved 8 places (hi) or hi and a
// moved 16 (hi2).
template <int J>
BEELINE_AVX512_FN __m512i moved(__m512i a, __m512i hi, __m512i hi2) {
  if constexpr (J < 8)
    return _mm512_alignr_epi8(hi, a, 2 * J);
  else if constexpr (J == 8)
    return hi;
  else
    return _mm512_alignr_epi8(hi2, hi, 2 * (J - 8));
}
template <int... J>
BEELINE_AVX512_FN __m512i moved_sum(__m512i a, __m512i b, std::integer_sequence<int, J...>) {
  const __m512i hi = _mm512_alignr_epi32(b, a, 4);
  const __m512i hi2 = _mm512_alignr_epi32(b, a, 8);
  __m512i s = a;
  ((s = _mm512_add_epi16(s, moved<J + 1>(a, hi, hi2))), ...);
  return s;
}

// in[c .. c + n + Taps - 2] summed Taps at a time. A 512-bit load that is
// not aligned to 64 bytes spans two cache lines, and the direct sum makes
// Taps of them per block: where the next 32 columns can be read (inside the
// row), the taps are moved in registers from one load a block instead,
// which the loads no longer bound; the last blocks are summed directly.
template <int Taps>
BEELINE_AVX512_FN int box_sum_taps(const std::uint16_t* in, std::uint16_t* out, int c, int n) {
  static_assert(Taps >= 2 && Taps <= 16, "moved() reaches 15 places");
  if (c + 64 <= n + Taps - 1 && c + 32 <= n) {
    __m512i a = load64(in + c);
    for (; c + 64 <= n + Taps - 1 && c + 32 <= n; c += 32) {
      const __m512i b = load64(in + c + 32);
      store64(out + c, moved_sum(a, b, std::make_integer_sequence<int, Taps - 1>{}));
      a = b;
    }
  }
  for (; c + 32 <= n; c += 32) store64(out + c, taps_sum<Taps>(in + c));
  return c;
}

// sad_detail::subpixel_q4 on 32 columns: the float quotient of the SSE2 code
// (sse2_ops::subpixel_q4), in two halves of 16, where a zero denominator
// gives 0. Bit-exact where c0 <= min(cm, cp), as there.
BEELINE_AVX512_FN __m256i subpixel_half(__m256i a16, __m256i h16) {
  const __m512i a = _mm512_cvtepu16_epi32(a16);
  const __m512i h = _mm512_cvtepu16_epi32(h16);
  const __mmask16 nonzero = _mm512_test_epi32_mask(h, h);
  const __m512i num = _mm512_add_epi32(_mm512_slli_epi32(a, 5), _mm512_slli_epi32(h, 1));  // 32 a + den2
  const __m512 quot = _mm512_maskz_div_ps(nonzero, _mm512_cvtepi32_ps(num), _mm512_cvtepi32_ps(_mm512_slli_epi32(h, 2)));
  return _mm512_cvtepi32_epi16(_mm512_maskz_cvttps_epi32(nonzero, quot));
}
BEELINE_AVX512_FN __m512i subpixel_q4(__m512i cm, __m512i c0, __m512i cp) {
  const __m512i a = _mm512_sub_epi16(_mm512_max_epu16(cm, cp), _mm512_min_epu16(cm, cp));
  const __m512i h = _mm512_subs_epu16(_mm512_max_epu16(cm, cp), c0);  // max(cm, cp) - c0, or 0 below c0
  const __m256i lo = subpixel_half(_mm512_castsi512_si256(a), _mm512_castsi512_si256(h));
  const __m256i hi = subpixel_half(_mm512_extracti64x4_epi64(a, 1), _mm512_extracti64x4_epi64(h, 1));
  const __m512i q = _mm512_inserti64x4(_mm512_castsi256_si512(lo), hi, 1);
  // Negative where cm <= cp (q is 0 where they are equal).
  return _mm512_mask_sub_epi16(q, _mm512_cmple_epu16_mask(cm, cp), _mm512_setzero_si512(), q);
}

// Columns c .. c + 31 outside [r, w - 1 - r], as a mask: lanes below r - c
// and from w - r - c on.
inline __mmask32 border_columns(int c, int r, int w) {
  const int lo = r - c;              // lanes 0 .. lo - 1 are left of r
  const int hi = w - r - c;          // lanes hi .. 31 are right of w - 1 - r
  const std::uint32_t left = lo <= 0 ? 0u : lo >= 32 ? ~0u : (1u << lo) - 1u;
  const std::uint32_t right = hi <= 0 ? ~0u : hi >= 32 ? 0u : ~((1u << hi) - 1u);
  return static_cast<__mmask32>(left | right);
}

// The decision of 32 columns: border, else no texture, else best + the fit where fit is set.
BEELINE_AVX512_FN __m512i disparity_code(__m512i best, __m512i q, __mmask32 fit, __mmask32 border,
                                         __mmask32 no_texture) {
  const __m512i shifted = _mm512_slli_epi16(best, disparity_frac_bits);
  __m512i v = _mm512_mask_add_epi16(shifted, fit, shifted, q);
  v = _mm512_mask_mov_epi16(v, no_texture, _mm512_set1_epi16(static_cast<short>(disparity_no_texture)));
  return _mm512_mask_mov_epi16(v, border, _mm512_set1_epi16(static_cast<short>(disparity_border)));
}

}  // namespace avx512_ops

struct Avx512 {
  static constexpr Target target = Target::avx512;
  static constexpr bool rear_cost_ring = true;  // rear_fold, not fold
  // Planes up to which the neighbours are selected plane by plane; beyond,
  // the AVX2 code's lane-by-lane gathers cost less.
  static constexpr int max_select_planes = 32;

  BEELINE_AVX512_FN static int accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v,
                                                  int c, int n) {
    return avx512_ops::absdiff_rows<false>(a, b, nullptr, nullptr, v, c, n);
  }

  BEELINE_AVX512_FN static int slide_absdiff(const std::uint8_t* a_in, const std::uint8_t* b_in,
                                             const std::uint8_t* a_out, const std::uint8_t* b_out, std::uint16_t* v,
                                             int c, int n) {
    return avx512_ops::absdiff_rows<true>(a_in, b_in, a_out, b_out, v, c, n);
  }

  BEELINE_AVX512_FN static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
    using namespace avx512_ops;
    switch (taps) {
      case 3: c = box_sum_taps<3>(in, out, c, n); break;
      case 5: c = box_sum_taps<5>(in, out, c, n); break;
      case 7: c = box_sum_taps<7>(in, out, c, n); break;
      case 9: c = box_sum_taps<9>(in, out, c, n); break;
      case 11: c = box_sum_taps<11>(in, out, c, n); break;
      case 13: c = box_sum_taps<13>(in, out, c, n); break;
      case 15: c = box_sum_taps<15>(in, out, c, n); break;
      default: break;  // not made by the matcher: the AVX2 and SSE2 code
    }
    return Avx2::box_sum(in, out, taps, c, n);
  }

  // A strictly lower cost takes the plane's index, so ties keep the lowest d.
  BEELINE_AVX512_FN static int argmin(const std::uint16_t* const* planes, int count, std::uint16_t* best_cost,
                                      std::uint8_t* best_d, int c, int n) {
    using namespace avx512_ops;
    for (; c + 64 <= n; c += 64) {
      __m512i b0 = load64(planes[0] + c), b1 = load64(planes[0] + c + 32);
      __m512i d0 = _mm512_setzero_si512(), d1 = _mm512_setzero_si512();
      for (int d = 1; d < count; ++d) {
        const __m512i x0 = load64(planes[d] + c), x1 = load64(planes[d] + c + 32);
        const __m512i dv = _mm512_set1_epi16(static_cast<short>(d));
        d0 = _mm512_mask_mov_epi16(d0, _mm512_cmplt_epu16_mask(x0, b0), dv);
        d1 = _mm512_mask_mov_epi16(d1, _mm512_cmplt_epu16_mask(x1, b1), dv);
        b0 = _mm512_min_epu16(x0, b0);
        b1 = _mm512_min_epu16(x1, b1);
      }
      store64(best_cost + c, b0);
      store64(best_cost + c + 32, b1);
      store_u8(best_d + c, d0);
      store_u8(best_d + c + 32, d1);
    }
    for (; c + 32 <= n; c += 32) {
      __m512i b0 = load64(planes[0] + c), d0 = _mm512_setzero_si512();
      for (int d = 1; d < count; ++d) {
        const __m512i x0 = load64(planes[d] + c);
        d0 = _mm512_mask_mov_epi16(d0, _mm512_cmplt_epu16_mask(x0, b0), _mm512_set1_epi16(static_cast<short>(d)));
        b0 = _mm512_min_epu16(x0, b0);
      }
      store64(best_cost + c, b0);
      store_u8(best_d + c, d0);
    }
    return Avx2::argmin(planes, count, best_cost, best_d, c, n);
  }

  // As Avx2::rear_fold, 32 columns a step, the state's choices as masks.
  BEELINE_AVX512_FN static int rear_fold(const std::uint16_t* const* planes, int dmax, std::uint16_t* best,
                                         std::uint16_t* plus, std::uint16_t* minus, std::uint8_t* bd, int c, int n) {
    using namespace avx512_ops;
    const __m512i none = _mm512_set1_epi16(-1);  // sad_detail::cost_none, 0xFFFF
    for (; c + 32 <= n; c += 32) {
      __m512i b = load64(planes[dmax] + c), p = none, m = none, prev = b;
      __m512i bdv = _mm512_set1_epi16(static_cast<short>(dmax));
      __mmask32 need = ~__mmask32{0};
      for (int d = dmax - 1; d >= 0; --d) {
        const __m512i x = load64(planes[d] + c);
        m = _mm512_mask_mov_epi16(m, need, x);
        const __mmask32 lower = _mm512_cmple_epu16_mask(x, b);  // later planes win ties: lower d
        p = _mm512_mask_mov_epi16(p, lower, prev);
        b = _mm512_min_epu16(x, b);
        bdv = _mm512_mask_mov_epi16(bdv, lower, _mm512_set1_epi16(static_cast<short>(d)));
        need = lower;
        prev = x;
      }
      store64(best + c, b);
      store64(plus + c, p);
      store64(minus + c, m);
      store_u8(bd + c, bdv);
    }
    return Avx2::rear_fold(planes, dmax, best, plus, minus, bd, c, n);
  }

  // 32 columns a step, the fit's neighbours planes[best - 1] and
  // planes[best + 1] selected plane by plane; then the AVX2 code.
  BEELINE_AVX512_FN static int decide_front(const std::uint16_t* const* planes, int nd, int n, int r, int w,
                                            const std::uint8_t* best_d, const std::uint16_t* best_cost,
                                            const std::uint16_t* tex, int tex_threshold, disparity_q4* out, int c) {
    using namespace avx512_ops;
    if (nd > max_select_planes)
      return Avx2::decide_front(planes, nd, n, r, w, best_d, best_cost, tex, tex_threshold, out, c);
    const __m512i one = _mm512_set1_epi16(1);
    const __m512i last = _mm512_set1_epi16(static_cast<short>(nd - 1));
    const __m512i thr = _mm512_set1_epi16(static_cast<short>(tex_threshold));
    for (; c + 32 <= w; c += 32) {
      const __m512i best = load_u8(best_d + c);
      const __m512i below = _mm512_sub_epi16(best, one);  // the plane of C-
      const __m512i above = _mm512_add_epi16(best, one);  // the plane of C+
      __m512i cm = _mm512_setzero_si512(), cp = _mm512_setzero_si512();
      for (int d = 0; d < nd; ++d) {
        const __m512i x = load64(planes[d] + c);
        const __m512i dv = _mm512_set1_epi16(static_cast<short>(d));
        cm = _mm512_mask_mov_epi16(cm, _mm512_cmpeq_epi16_mask(below, dv), x);
        cp = _mm512_mask_mov_epi16(cp, _mm512_cmpeq_epi16_mask(above, dv), x);
      }
      const __mmask32 fit = _mm512_cmpgt_epi16_mask(best, _mm512_setzero_si512()) & _mm512_cmpgt_epi16_mask(last, best);
      // Outside fit, cm and cp may be anything: q is not used there.
      const __m512i q = subpixel_q4(cm, load64(best_cost + c), cp);
      __mmask32 border = border_columns(c, r, w);
      if (nd < n) border |= _mm512_cmpeq_epi16_mask(best, last);
      const __mmask32 no_texture = tex ? _mm512_cmplt_epu16_mask(load64(tex + c), thr) : 0;
      store64(out + c, disparity_code(best, q, fit, border, no_texture));
    }
    return Avx2::decide_front(planes, nd, n, r, w, best_d, best_cost, tex, tex_threshold, out, c);
  }

  BEELINE_AVX512_FN static int decide_rear(int dmax, int n, int r, int w, const std::uint8_t* bd,
                                           const std::uint16_t* minus, const std::uint16_t* best_cost,
                                           const std::uint16_t* plus, std::int16_t* out, int c) {
    using namespace avx512_ops;
    const __m512i top = _mm512_set1_epi16(static_cast<short>(dmax));
    for (; c + 32 <= w; c += 32) {
      const __m512i best = load_u8(bd + c);
      const __m512i q = subpixel_q4(load64(minus + c), load64(best_cost + c), load64(plus + c));
      const __mmask32 fit = _mm512_cmpgt_epi16_mask(best, _mm512_setzero_si512()) & _mm512_cmpgt_epi16_mask(top, best);
      __mmask32 border = border_columns(c, r, w);
      if (dmax < n - 1) border |= _mm512_cmpeq_epi16_mask(best, top);
      store64(out + c, disparity_code(best, q, fit, border, 0));
    }
    return Avx2::decide_rear(dmax, n, r, w, bd, minus, best_cost, plus, out, c);
  }

  // The check without lr_average: each valid v looks up rear row
  // k + min(round(v), n - 1), ring slot (slot0 + that) % n, selected plane
  // by plane; then the AVX2 code.
  BEELINE_AVX512_FN static int check(const std::int16_t* ring, int slot0, int n, int w, int tol, disparity_q4* out,
                                     int c) {
    using namespace avx512_ops;
    if (n > max_select_planes || slot0 < 0 || slot0 >= n) return Avx2::check(ring, slot0, n, w, tol, out, c);
    const std::size_t wz = static_cast<std::size_t>(w);
    const __m512i top = _mm512_set1_epi16(static_cast<short>(n - 1));
    const __m512i tolv = _mm512_set1_epi16(static_cast<short>(tol < 32767 ? tol : 32767));  // |v - rv| <= 32767
    const __m512i zero = _mm512_setzero_si512();
    const __m512i mismatch_code = _mm512_set1_epi16(static_cast<short>(disparity_lr_mismatch));
    for (; c + 32 <= w; c += 32) {
      const __m512i v = load64(out + c);
      const __mmask32 valid = _mm512_cmpge_epi16_mask(v, zero);
      if (valid == 0) continue;
      const __m512i dr = _mm512_min_epi16(
          _mm512_srai_epi16(_mm512_add_epi16(v, _mm512_set1_epi16(disparity_one / 2)), disparity_frac_bits), top);
      __m512i rv = zero;
      int s = slot0;
      for (int d = 0; d < n; ++d) {
        const __mmask32 here = _mm512_mask_cmpeq_epi16_mask(valid, dr, _mm512_set1_epi16(static_cast<short>(d)));
        rv = _mm512_mask_loadu_epi16(rv, here, ring + static_cast<std::size_t>(s) * wz + c);
        s = s + 1 == n ? 0 : s + 1;
      }
      const __m512i diff = _mm512_abs_epi16(_mm512_sub_epi16(v, rv));  // both in [0, 32767] where it counts
      const __mmask32 reject = valid & (_mm512_cmplt_epi16_mask(rv, zero) | _mm512_cmpgt_epi16_mask(diff, tolv));
      store64(out + c, _mm512_mask_mov_epi16(v, reject, mismatch_code));
    }
    return Avx2::check(ring, slot0, n, w, tol, out, c);
  }
};

}  // namespace sad_backend
}  // namespace beeline

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#undef BEELINE_AVX512_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
