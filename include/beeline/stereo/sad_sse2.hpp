// SSE2 backend of the SAD matcher's per-row loops (stereo/sad.hpp). Each
// function does the vector body of one loop of sad.hpp, from column c up to
// the last whole block before n, and returns the column it reached; the
// scalar loop in sad.hpp, which is the specification, does the rest. Results
// are bit-exact with it (tests/sad_simd_test.cpp): every lane does the same
// 16-bit wrapping arithmetic and the same comparisons.
//
// Compiled on x86 with g++ or clang whatever the build's -m flags (function
// target attributes), so that the tests can run it beside the scalar code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <emmintrin.h>

#define BEELINE_SSE2_FN inline __attribute__((target("sse2")))

namespace beeline {
namespace sad_backend {
namespace sse2_ops {

BEELINE_SSE2_FN __m128i load16(const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); }
BEELINE_SSE2_FN __m128i load8(const void* p) { return _mm_loadl_epi64(static_cast<const __m128i*>(p)); }
BEELINE_SSE2_FN void store16(void* p, __m128i v) { _mm_storeu_si128(static_cast<__m128i*>(p), v); }
BEELINE_SSE2_FN void store8(void* p, __m128i v) { _mm_storel_epi64(static_cast<__m128i*>(p), v); }

// |a - b| of unsigned bytes: one of the two saturated differences is zero.
BEELINE_SSE2_FN __m128i absdiff_u8(__m128i a, __m128i b) {
  return _mm_or_si128(_mm_subs_epu8(a, b), _mm_subs_epu8(b, a));
}
// mask ? a : b, bitwise.
BEELINE_SSE2_FN __m128i select(__m128i mask, __m128i a, __m128i b) {
  return _mm_or_si128(_mm_and_si128(mask, a), _mm_andnot_si128(mask, b));
}

// v += |a - b| - |a_out - b_out| on 16 columns (HasOut false: v += |a - b|).
// Rows b and b_out may be null: the constant 128 (the texture measure).
template <bool HasOut>
BEELINE_SSE2_FN int absdiff_rows(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* a_out,
                                 const std::uint8_t* b_out, std::uint16_t* v, int c, int n) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i k128 = _mm_set1_epi8(static_cast<char>(-128));
  for (; c + 16 <= n; c += 16) {
    const __m128i in = absdiff_u8(load16(a + c), b ? load16(b + c) : k128);
    __m128i v0 = _mm_add_epi16(load16(v + c), _mm_unpacklo_epi8(in, zero));
    __m128i v1 = _mm_add_epi16(load16(v + c + 8), _mm_unpackhi_epi8(in, zero));
    if constexpr (HasOut) {
      const __m128i out = absdiff_u8(load16(a_out + c), b_out ? load16(b_out + c) : k128);
      v0 = _mm_sub_epi16(v0, _mm_unpacklo_epi8(out, zero));
      v1 = _mm_sub_epi16(v1, _mm_unpackhi_epi8(out, zero));
    }
    store16(v + c, v0);
    store16(v + c + 8, v1);
  }
  for (; c + 8 <= n; c += 8) {
    const __m128i in = absdiff_u8(load8(a + c), b ? load8(b + c) : k128);
    __m128i v0 = _mm_add_epi16(load16(v + c), _mm_unpacklo_epi8(in, zero));
    if constexpr (HasOut) {
      const __m128i out = absdiff_u8(load8(a_out + c), b_out ? load8(b_out + c) : k128);
      v0 = _mm_sub_epi16(v0, _mm_unpacklo_epi8(out, zero));
    }
    store16(v + c, v0);
  }
  return c;
}

// sad_detail::subpixel_q4 on 8 columns. The quotient is taken in float,
// which gives the same floor as the integer division (sad.hpp); a zero
// denominator gives 0 as there. Bit-exact where c0 <= min(cm, cp), which
// holds for every fit the matcher makes (c0 is the minimum).
BEELINE_SSE2_FN __m128i subpixel_q4(__m128i cm, __m128i c0, __m128i cp) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i cm_over = _mm_subs_epu16(cm, cp);  // cm - cp where cm > cp, else 0
  const __m128i a = _mm_or_si128(cm_over, _mm_subs_epu16(cp, cm));
  const __m128i h = _mm_subs_epu16(_mm_add_epi16(cp, cm_over), c0);  // max(cm, cp) - c0, or 0 below c0
  __m128i q[2];
  for (int half = 0; half < 2; ++half) {
    const __m128i a32 = half ? _mm_unpackhi_epi16(a, zero) : _mm_unpacklo_epi16(a, zero);
    const __m128i h32 = half ? _mm_unpackhi_epi16(h, zero) : _mm_unpacklo_epi16(h, zero);
    const __m128i num = _mm_add_epi32(_mm_slli_epi32(a32, 5), _mm_slli_epi32(h32, 1));  // 32 a + den2
    const __m128 quot = _mm_div_ps(_mm_cvtepi32_ps(num), _mm_cvtepi32_ps(_mm_slli_epi32(h32, 2)));  // / 2 den2
    q[half] = _mm_andnot_si128(_mm_cmpeq_epi32(h32, zero), _mm_cvttps_epi32(quot));
  }
  const __m128i q16 = _mm_packs_epi32(q[0], q[1]);
  return select(_mm_cmpeq_epi16(cm_over, zero), _mm_sub_epi16(zero, q16), q16);
}

// The decision of 8 columns: border, else no texture, else best + the fit where fit is set.
BEELINE_SSE2_FN __m128i disparity_code(__m128i best, __m128i q, __m128i fit, __m128i border, __m128i no_texture) {
  const __m128i v = _mm_add_epi16(_mm_slli_epi16(best, disparity_frac_bits), _mm_and_si128(fit, q));
  return select(border, _mm_set1_epi16(static_cast<short>(disparity_border)),
                select(no_texture, _mm_set1_epi16(static_cast<short>(disparity_no_texture)), v));
}

// Columns c .. c + 7 outside [r, w - 1 - r].
BEELINE_SSE2_FN __m128i border_columns(int c, int r, int w) {
  const __m128i idx = _mm_add_epi16(_mm_set1_epi16(static_cast<short>(c)), _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
  return _mm_or_si128(_mm_cmplt_epi16(idx, _mm_set1_epi16(static_cast<short>(r))),
                      _mm_cmpgt_epi16(idx, _mm_set1_epi16(static_cast<short>(w - 1 - r))));
}

// v lane l = p[off lane l + l] for l = 0..7: a gather by the 16-bit offsets off
// (pextrw, then pinsrw from memory).
template <int... L>
BEELINE_SSE2_FN __m128i gather16(const std::uint16_t* p, __m128i off, std::integer_sequence<int, L...>) {
  __m128i v = _mm_setzero_si128();
  ((v = _mm_insert_epi16(v, p[_mm_extract_epi16(off, L) + L], L)), ...);
  return v;
}
BEELINE_SSE2_FN __m128i gather16(const std::uint16_t* p, __m128i off) {
  return gather16(p, off, std::make_integer_sequence<int, 8>{});
}

// Lanes 4..7 of a, then 0..3 of b: the 16-bit sequence a, b moved by 4 lanes.
BEELINE_SSE2_FN __m128i shift4(__m128i a, __m128i b) {
  return _mm_castpd_si128(_mm_shuffle_pd(_mm_castsi128_pd(a), _mm_castsi128_pd(b), 1));
}
// The same moved by 2 lanes, given ab4 = shift4(a, b): lanes (a2 a3), (a4 a5), (a6 a7), (b0 b1).
BEELINE_SSE2_FN __m128i shift2(__m128i a, __m128i ab4) {
  return _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(a), _mm_castsi128_ps(ab4), _MM_SHUFFLE(2, 1, 2, 1)));
}

// in[c] + ... + in[c + Taps - 1] on 8 columns, summed directly (unrolled).
template <int Taps>
BEELINE_SSE2_FN __m128i taps_sum(const std::uint16_t* p) {
  __m128i s = load16(p);
  for (int j = 1; j < Taps; ++j) s = _mm_add_epi16(s, load16(p + j));
  return s;
}

// Pairs u(c) = in[c] + in[c + 1] of 8 columns.
BEELINE_SSE2_FN __m128i pairs(const std::uint16_t* p) { return _mm_add_epi16(load16(p), load16(p + 1)); }

// One step of box_sum_doubling at column c for R < 4, given u0 = u(c):
// returns u(c + 8).
template <int R>
BEELINE_SSE2_FN __m128i doubling_step(const std::uint16_t* in, std::uint16_t* out, int c, __m128i u0) {
  const __m128i u1 = pairs(in + c + 8);
  const __m128i u4 = shift4(u0, u1);
  __m128i s = _mm_add_epi16(u0, shift2(u0, u4));  // t4(c)
  if constexpr (R == 3) s = _mm_add_epi16(s, u4);
  store16(out + c, _mm_add_epi16(s, load16(in + c + 2 * R)));
  return u1;
}
// For R >= 4, given u1 = u(c + 8) and q0 = t4(c): leaves them for c + 8.
template <int R>
BEELINE_SSE2_FN void doubling_step(const std::uint16_t* in, std::uint16_t* out, int c, __m128i& u1, __m128i& q0) {
  const __m128i u2 = pairs(in + c + 16);
  const __m128i u12 = shift4(u1, u2);
  const __m128i q1 = _mm_add_epi16(u1, shift2(u1, u12));  // t4(c + 8)
  __m128i s = _mm_add_epi16(q0, shift4(q0, q1));           // t8(c)
  if constexpr (R == 5) s = _mm_add_epi16(s, u1);
  if constexpr (R >= 6) s = _mm_add_epi16(s, q1);
  if constexpr (R == 7) s = _mm_add_epi16(s, u12);
  store16(out + c, _mm_add_epi16(s, load16(in + c + 2 * R)));
  u1 = u2;
  q0 = q1;
}

// out[c] = in[c] + ... + in[c + 2R] by doubling: pairs u, quads t4 = u + u
// moved by 2, eights t8 = t4 + t4 moved by 4, and then the binary digits of
// R (2R + 1 = 8 + 4 + 2 + 1 at most), the moves being register shuffles of
// the blocks at c, c + 8 and c + 16 rather than loads: about 14
// instructions per 8 columns instead of 4R + 2 loads and adds. Any order of
// the 16-bit wrapping additions gives the same sums. The blocks ahead are
// computed one step early (pairs 16 columns ahead for R >= 4, 8 for R < 4),
// so the loop stops where they would read past in[n + 2R - 1], the last
// column of the row; the last blocks are summed directly. Two steps per
// iteration, so that the carried blocks change registers without copies.
template <int R>
BEELINE_SSE2_FN int box_sum_doubling(const std::uint16_t* in, std::uint16_t* out, int c, int n) {
  // c + ahead <= n: every read of a step inside the row (ahead >= 8, so the block fits too).
  constexpr int ahead = (R >= 4 ? 25 : 17) - 2 * R;
  if constexpr (R >= 2 && R < 4) {
    if (c + ahead <= n) {
      __m128i u0 = pairs(in + c);
      for (; c + 8 + ahead <= n; c += 16) u0 = doubling_step<R>(in, out, c + 8, doubling_step<R>(in, out, c, u0));
      if (c + ahead <= n) {
        doubling_step<R>(in, out, c, u0);
        c += 8;
      }
    }
  } else if constexpr (R >= 4) {
    if (c + ahead <= n) {
      const __m128i u0 = pairs(in + c);
      __m128i u1 = pairs(in + c + 8);
      __m128i q0 = _mm_add_epi16(u0, shift2(u0, shift4(u0, u1)));  // t4(c)
      for (; c + 8 + ahead <= n; c += 16) {
        doubling_step<R>(in, out, c, u1, q0);
        doubling_step<R>(in, out, c + 8, u1, q0);
      }
      if (c + ahead <= n) {
        doubling_step<R>(in, out, c, u1, q0);
        c += 8;
      }
    }
  }
  for (; c + 8 <= n; c += 8) store16(out + c, taps_sum<2 * R + 1>(in + c));
  return c;
}

}  // namespace sse2_ops

struct Sse2 {
  static constexpr Target target = Target::sse2;
  static constexpr bool rear_cost_ring = true;  // rear_fold, not fold

  // v[c] += |a[c] - b[c]| (b null: 128).
  BEELINE_SSE2_FN static int accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v, int c,
                                                int n) {
    return sse2_ops::absdiff_rows<false>(a, b, nullptr, nullptr, v, c, n);
  }

  // v[c] += |a_in[c] - b_in[c]| - |a_out[c] - b_out[c]| (b rows null: 128).
  BEELINE_SSE2_FN static int slide_absdiff(const std::uint8_t* a_in, const std::uint8_t* b_in,
                                           const std::uint8_t* a_out, const std::uint8_t* b_out, std::uint16_t* v,
                                           int c, int n) {
    return sse2_ops::absdiff_rows<true>(a_in, b_in, a_out, b_out, v, c, n);
  }

  // out[c] = in[c] + in[c + 1] + ... + in[c + taps - 1], 16-bit wrapping;
  // reads in[c .. n + taps - 2] only.
  BEELINE_SSE2_FN static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
    using namespace sse2_ops;
    switch (taps) {
      case 3: return box_sum_doubling<1>(in, out, c, n);
      case 5: return box_sum_doubling<2>(in, out, c, n);
      case 7: return box_sum_doubling<3>(in, out, c, n);
      case 9: return box_sum_doubling<4>(in, out, c, n);
      case 11: return box_sum_doubling<5>(in, out, c, n);
      case 13: return box_sum_doubling<6>(in, out, c, n);
      case 15: return box_sum_doubling<7>(in, out, c, n);
      default: break;  // not made by the matcher, whose windows are odd, 3..15
    }
    for (; taps >= 1 && c + 8 <= n; c += 8) {
      __m128i s0 = load16(in + c);
      for (int j = 1; j < taps; ++j) s0 = _mm_add_epi16(s0, load16(in + c + j));
      store16(out + c, s0);
    }
    return c;
  }

  // The lowest of planes[0..count)[c] and its index (the lowest on ties),
  // kept in registers across the planes. SSE2 has no unsigned 16-bit min or
  // compare: with s = b - p saturated, p < b is s != 0 and min(b, p) is
  // b - s. The index: d only grows, so where p is lower d exceeds the index
  // kept, which becomes max(index, d) (max of bytes, no select).
  BEELINE_SSE2_FN static int argmin(const std::uint16_t* const* planes, int count, std::uint16_t* best_cost,
                                    std::uint8_t* best_d, int c, int n) {
    using namespace sse2_ops;
    const __m128i zero = _mm_setzero_si128();
    const __m128i one = _mm_set1_epi8(1);
    for (; c + 16 <= n; c += 16) {
      __m128i b0 = load16(planes[0] + c), b1 = load16(planes[0] + c + 8);
      __m128i bd = zero, dv = zero;
      for (int d = 1; d < count; ++d) {
        dv = _mm_add_epi8(dv, one);
        const __m128i s0 = _mm_subs_epu16(b0, load16(planes[d] + c));
        const __m128i s1 = _mm_subs_epu16(b1, load16(planes[d] + c + 8));
        b0 = _mm_sub_epi16(b0, s0);
        b1 = _mm_sub_epi16(b1, s1);
        const __m128i kept = _mm_packs_epi16(_mm_cmpeq_epi16(s0, zero), _mm_cmpeq_epi16(s1, zero));
        bd = _mm_max_epu8(bd, _mm_andnot_si128(kept, dv));
      }
      store16(best_cost + c, b0);
      store16(best_cost + c + 8, b1);
      store16(best_d + c, bd);
    }
    for (; c + 8 <= n; c += 8) {
      __m128i b0 = load16(planes[0] + c);
      __m128i bd = zero, dv = zero;
      for (int d = 1; d < count; ++d) {
        dv = _mm_add_epi8(dv, one);
        const __m128i s0 = _mm_subs_epu16(b0, load16(planes[d] + c));
        b0 = _mm_sub_epi16(b0, s0);
        bd = _mm_max_epu8(bd, _mm_andnot_si128(_mm_packs_epi16(_mm_cmpeq_epi16(s0, zero), zero), dv));
      }
      store16(best_cost + c, b0);
      store8(best_d + c, bd);
    }
    return c;
  }

  // SadMatcher::rear_minimum_from_ring for columns c.. of a row of n: the
  // fold's state for 8 columns (the minimum, its index, its neighbours, the
  // previous cost, the flag) stays in registers while d goes from dmax to 0.
  BEELINE_SSE2_FN static int rear_fold(const std::uint16_t* const* planes, int dmax, std::uint16_t* best,
                                       std::uint16_t* plus, std::uint16_t* minus, std::uint8_t* bd, int c, int n) {
    using namespace sse2_ops;
    // SSE2's two-operand forms make every copy an instruction, so: costs with
    // the sign bit flipped, so that the signed minimum (pminsw) orders them as
    // unsigned and min(x, b) == x is x <= b; selects as b ^ ((a ^ b) & mask);
    // and the index as e = dmax - d, which grows with each step, so that a
    // new minimum's is the maximum of e & mask and the previous one.
    const __m128i sign = _mm_set1_epi16(static_cast<short>(0x8000));
    const __m128i none = _mm_set1_epi16(0x7FFF);  // sad_detail::cost_none, 0xFFFF, flipped
    const __m128i one = _mm_set1_epi16(1);
    const __m128i top = _mm_set1_epi16(static_cast<short>(dmax));
    for (; c + 8 <= n; c += 8) {
      __m128i b = _mm_xor_si128(load16(planes[dmax] + c), sign);
      __m128i p = none, m = none, prev = b, need = _mm_set1_epi16(-1);
      __m128i e = _mm_setzero_si128(), be = e;
      for (int d = dmax - 1; d >= 0; --d) {
        const __m128i x = _mm_xor_si128(load16(planes[d] + c), sign);
        e = _mm_add_epi16(e, one);
        m = _mm_xor_si128(m, _mm_and_si128(_mm_xor_si128(x, m), need));
        b = _mm_min_epi16(x, b);
        const __m128i lower = _mm_cmpeq_epi16(b, x);
        p = _mm_xor_si128(p, _mm_and_si128(_mm_xor_si128(prev, p), lower));
        be = _mm_max_epi16(be, _mm_and_si128(e, lower));
        need = lower;
        prev = x;
      }
      store16(best + c, _mm_xor_si128(b, sign));
      store16(plus + c, _mm_xor_si128(p, sign));
      store16(minus + c, _mm_xor_si128(m, sign));
      store8(bd + c, _mm_packus_epi16(_mm_sub_epi16(top, be), _mm_setzero_si128()));
    }
    return c;
  }

  // SadMatcher::decide_front_row without the uniqueness test, for columns
  // c.. of a row of width w. The fit's neighbours, planes[best -+ 1][c], are
  // gathered lane by lane: where the planes are equally spaced (as the
  // matcher's are) by 16-bit offsets from planes[0] computed in the vector
  // and extracted (pextrw, pinsrw), else through the plane pointers.
  BEELINE_SSE2_FN static int decide_front(const std::uint16_t* const* planes, int nd, int n, int r, int w,
                                          const std::uint8_t* best_d, const std::uint16_t* best_cost,
                                          const std::uint16_t* tex, int tex_threshold, disparity_q4* out, int c) {
    using namespace sse2_ops;
    if (w > 32767) return c;  // column indices in 16-bit lanes
    const __m128i zero = _mm_setzero_si128();
    const __m128i last = _mm_set1_epi16(static_cast<short>(nd - 1));
    const __m128i thr = _mm_set1_epi16(static_cast<short>(tex_threshold));
    const std::ptrdiff_t stride = nd > 1 ? planes[1] - planes[0] : 0;
    bool strided = stride >= 0 && (nd - 1) * stride <= 65535;
    for (int d = 2; d < nd && strided; ++d) strided = planes[d] == planes[0] + d * stride;
    const __m128i stride16 = _mm_set1_epi16(static_cast<short>(stride));
    for (; c + 8 <= w; c += 8) {
      const __m128i best = _mm_unpacklo_epi8(load8(best_d + c), zero);
      __m128i cm, cp;
      if (strided) {
        // Offsets of planes[best - (best > 0)] and planes[min(best + 1, nd - 1)].
        const __m128i om = _mm_mullo_epi16(_mm_subs_epu16(best, _mm_set1_epi16(1)), stride16);
        const __m128i op = _mm_mullo_epi16(_mm_min_epi16(_mm_add_epi16(best, _mm_set1_epi16(1)), last), stride16);
        cm = gather16(planes[0] + c, om);
        cp = gather16(planes[0] + c, op);
      } else {
        alignas(16) std::uint16_t m[8], pl[8];
        for (int l = 0; l < 8; ++l) {
          const int b = best_d[c + l];
          m[l] = planes[b - (b > 0)][c + l];
          pl[l] = planes[b + (b < nd - 1)][c + l];
        }
        cm = load16(m);
        cp = load16(pl);
      }
      const __m128i q = subpixel_q4(cm, load16(best_cost + c), cp);
      const __m128i fit = _mm_and_si128(_mm_cmpgt_epi16(best, zero), _mm_cmplt_epi16(best, last));
      __m128i border = border_columns(c, r, w);
      if (nd < n) border = _mm_or_si128(border, _mm_cmpeq_epi16(best, last));
      const __m128i no_texture = tex ? _mm_xor_si128(_mm_cmpeq_epi16(_mm_subs_epu16(thr, load16(tex + c)), zero),
                                                     _mm_set1_epi16(-1))
                                     : zero;  // tex < threshold
      store16(out + c, disparity_code(best, q, fit, border, no_texture));
    }
    return c;
  }

  // SadMatcher::decide_rear_row for columns c.. of a row of width w.
  BEELINE_SSE2_FN static int decide_rear(int dmax, int n, int r, int w, const std::uint8_t* bd,
                                         const std::uint16_t* minus, const std::uint16_t* best_cost,
                                         const std::uint16_t* plus, std::int16_t* out, int c) {
    using namespace sse2_ops;
    if (w > 32767) return c;
    const __m128i zero = _mm_setzero_si128();
    const __m128i top = _mm_set1_epi16(static_cast<short>(dmax));
    for (; c + 8 <= w; c += 8) {
      const __m128i best = _mm_unpacklo_epi8(load8(bd + c), zero);
      const __m128i q = subpixel_q4(load16(minus + c), load16(best_cost + c), load16(plus + c));
      const __m128i fit = _mm_and_si128(_mm_cmpgt_epi16(best, zero), _mm_cmplt_epi16(best, top));
      __m128i border = border_columns(c, r, w);
      if (dmax < n - 1) border = _mm_or_si128(border, _mm_cmpeq_epi16(best, top));
      store16(out + c, disparity_code(best, q, fit, border, zero));
    }
    return c;
  }

  // SadMatcher::check_row without lr_average, for columns c.. of a row of
  // width w: the rear row k + dr of front disparity v, dr = round(v / 16),
  // is at ring + ((slot0 + dr) mod n) w; its reverse disparity is gathered
  // by 16-bit offsets, as decide_front's neighbours.
  BEELINE_SSE2_FN static int check(const std::int16_t* ring, int slot0, int n, int w, int tol, disparity_q4* out,
                                   int c) {
    using namespace sse2_ops;
    if (w > 32767 || (n - 1) * w > 65535 || slot0 < 0 || slot0 >= n) return c;
    const __m128i minus1 = _mm_set1_epi16(-1);
    const __m128i nv = _mm_set1_epi16(static_cast<short>(n));
    const __m128i top = _mm_set1_epi16(static_cast<short>(n - 1));
    const __m128i s0 = _mm_set1_epi16(static_cast<short>(slot0));
    const __m128i w16 = _mm_set1_epi16(static_cast<short>(w));
    const __m128i tolv = _mm_set1_epi16(static_cast<short>(tol < 32767 ? tol : 32767));  // |v - rv| <= 32767
    const __m128i mismatch_code = _mm_set1_epi16(static_cast<short>(disparity_lr_mismatch));
    for (; c + 8 <= w; c += 8) {
      const __m128i v = load16(out + c);
      const __m128i valid = _mm_cmpgt_epi16(v, minus1);
      // dr (0 where v < 0; at most n - 1, which the matcher's disparities never exceed)
      const __m128i dr = _mm_min_epi16(_mm_and_si128(valid, _mm_srai_epi16(_mm_add_epi16(v, _mm_set1_epi16(disparity_one / 2)),
                                                                          disparity_frac_bits)),
                                       top);
      __m128i s = _mm_add_epi16(dr, s0);
      s = _mm_sub_epi16(s, _mm_and_si128(_mm_cmpgt_epi16(s, top), nv));
      const __m128i off = _mm_mullo_epi16(s, w16);
      const __m128i rv = gather16(reinterpret_cast<const std::uint16_t*>(ring) + c, off);  // as int16 lanes
      const __m128i diff = _mm_sub_epi16(v, rv);  // both in [0, 32767] where it counts
      const __m128i far = _mm_cmpgt_epi16(_mm_max_epi16(diff, _mm_sub_epi16(_mm_setzero_si128(), diff)), tolv);
      const __m128i reject = _mm_and_si128(valid, _mm_or_si128(_mm_cmplt_epi16(rv, _mm_setzero_si128()), far));
      store16(out + c, select(reject, mismatch_code, v));
    }
    return c;
  }
};

}  // namespace sad_backend
}  // namespace beeline

#undef BEELINE_SSE2_FN
#endif  // BEELINE_HAVE_X86_BACKENDS
