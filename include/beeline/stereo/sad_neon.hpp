// NEON backend of the SAD matcher's per-row loops (stereo/sad.hpp), for
// AArch64 and ARMv7-A (-mfpu=neon): the same contract as the SSE2 backend
// (sad_sse2.hpp). Each function does the vector body of one loop of sad.hpp,
// 16 then 8 columns at a time, from column c up to the last whole block
// before n, and returns the column it reached; the scalar loop in sad.hpp,
// the specification, does the rest. Bit-exact with it
// (tests/sad_simd_test.cpp): every lane does the same 16-bit wrapping
// arithmetic and the same comparisons, and the sub-pixel quotient is exact
// (a float division on AArch64, a reciprocal estimate corrected to the exact
// floor in integers on ARMv7, which has no vector division).
//
// Only intrinsics common to both architectures, except the division. Compiled
// when the compiler targets NEON (__ARM_NEON: every AArch64 build, ARMv7 with
// -mfpu=neon): BEELINE_HAVE_NEON_BACKEND (core/target.hpp). Elsewhere this
// header is empty.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_NEON_BACKEND
#include <arm_neon.h>

namespace beeline {
namespace sad_backend {
namespace neon_ops {

inline uint16x8_t u16(int v) { return vdupq_n_u16(static_cast<std::uint16_t>(v)); }
inline uint16x8_t widen_mask(uint8x8_t m) { return vreinterpretq_u16_s16(vmovl_s8(vreinterpret_s8_u8(m))); }

// v += |a - b| - |a_out - b_out| on 16 then 8 columns (HasOut false: v += |a - b|).
// Const128: rows b and b_out are the constant 128 (the texture measure).
template <bool HasOut, bool Const128>
inline int absdiff_rows(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* a_out,
                        const std::uint8_t* b_out, std::uint16_t* v, int c, int n) {
  const uint8x16_t k128 = vdupq_n_u8(128);
  for (; c + 16 <= n; c += 16) {
    const uint8x16_t x = vld1q_u8(a + c);
    const uint8x16_t y = Const128 ? k128 : vld1q_u8(b + c);
    uint16x8_t v0 = vabal_u8(vld1q_u16(v + c), vget_low_u8(x), vget_low_u8(y));
    uint16x8_t v1 = vabal_u8(vld1q_u16(v + c + 8), vget_high_u8(x), vget_high_u8(y));
    if constexpr (HasOut) {
      const uint8x16_t out = vabdq_u8(vld1q_u8(a_out + c), Const128 ? k128 : vld1q_u8(b_out + c));
      v0 = vsubw_u8(v0, vget_low_u8(out));
      v1 = vsubw_u8(v1, vget_high_u8(out));
    }
    vst1q_u16(v + c, v0);
    vst1q_u16(v + c + 8, v1);
  }
  for (; c + 8 <= n; c += 8) {
    const uint8x8_t y = Const128 ? vget_low_u8(k128) : vld1_u8(b + c);
    uint16x8_t v0 = vabal_u8(vld1q_u16(v + c), vld1_u8(a + c), y);
    if constexpr (HasOut) {
      const uint8x8_t y_out = Const128 ? vget_low_u8(k128) : vld1_u8(b_out + c);
      v0 = vsubw_u8(v0, vabd_u8(vld1_u8(a_out + c), y_out));
    }
    vst1q_u16(v + c, v0);
  }
  return c;
}

// in[c] + in[c + 1] + ... + in[c + taps - 1] on 8 columns, unrolled.
template <std::size_t... J>
inline uint16x8_t taps_sum(const std::uint16_t* p, std::index_sequence<J...>) {
  uint16x8_t s = vld1q_u16(p);
  ((s = vaddq_u16(s, vld1q_u16(p + J + 1))), ...);
  return s;
}

template <int Taps>
inline int box_sum_taps(const std::uint16_t* in, std::uint16_t* out, int c, int n) {
  using seq = std::make_index_sequence<static_cast<std::size_t>(Taps - 1)>;
  for (; c + 16 <= n; c += 16) {
    const uint16x8_t s0 = taps_sum(in + c, seq{});
    const uint16x8_t s1 = taps_sum(in + c + 8, seq{});
    vst1q_u16(out + c, s0);
    vst1q_u16(out + c + 8, s1);
  }
  for (; c + 8 <= n; c += 8) vst1q_u16(out + c, taps_sum(in + c, seq{}));
  return c;
}

// Any other tap count (not made by the matcher, whose windows are odd, 3..15).
inline int box_sum_any(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
  for (; c + 8 <= n; c += 8) {
    uint16x8_t s = vld1q_u16(in + c);
    for (int j = 1; j < taps; ++j) s = vaddq_u16(s, vld1q_u16(in + c + j));
    vst1q_u16(out + c, s);
  }
  return c;
}

// floor(num / den) for num < 2^23, 0 < den < 2^19, 4 lanes; den == 0 gives
// some value (the caller masks it).
inline uint32x4_t div_floor(uint32x4_t num, uint32x4_t den) {
#if defined(__aarch64__)
  // Both operands are exact in float and the quotient is correctly rounded;
  // it cannot round up to the next integer (the gap below an integer is at
  // least 1 / den, far above half an ulp), so truncation is the floor.
  return vcvtq_u32_f32(vdivq_f32(vcvtq_f32_u32(num), vcvtq_f32_u32(den)));
#else
  // ARMv7 has no vector division: a reciprocal estimate and two Newton steps
  // give the quotient to within one, then two integer checks make it exact.
  const float32x4_t df = vcvtq_f32_u32(den);
  float32x4_t r = vrecpeq_f32(df);
  r = vmulq_f32(vrecpsq_f32(df, r), r);
  r = vmulq_f32(vrecpsq_f32(df, r), r);
  uint32x4_t q = vcvtq_u32_f32(vmulq_f32(vcvtq_f32_u32(num), r));
  q = vaddq_u32(q, vcgtq_u32(vmulq_u32(q, den), num));  // q den > num: one less
  q = vsubq_u32(q, vcleq_u32(vmulq_u32(vaddq_u32(q, vdupq_n_u32(1)), den), num));  // (q + 1) den <= num: one more
  return q;
#endif
}

// sad_detail::subpixel_q4 on 8 columns: q = (32 a + den2) / (2 den2) with
// den2 = 2 (max(cm, cp) - c0), a = |cm - cp|; 0 where den2 is 0. Bit-exact
// where c0 <= min(cm, cp), which holds for every fit the matcher makes.
inline int16x8_t subpixel_q4(uint16x8_t cm, uint16x8_t c0, uint16x8_t cp) {
  const uint16x8_t a = vabdq_u16(cm, cp);
  const uint16x8_t h = vqsubq_u16(vmaxq_u16(cm, cp), c0);  // max(cm, cp) - c0, or 0 below c0
  uint32x4_t q[2];
  for (int half = 0; half < 2; ++half) {
    const uint32x4_t a32 = vmovl_u16(half ? vget_high_u16(a) : vget_low_u16(a));
    const uint32x4_t h32 = vmovl_u16(half ? vget_high_u16(h) : vget_low_u16(h));
    const uint32x4_t num = vaddq_u32(vshlq_n_u32(a32, 5), vshlq_n_u32(h32, 1));  // 32 a + den2
    const uint32x4_t quot = div_floor(num, vshlq_n_u32(h32, 2));                 // / 2 den2
    q[half] = vandq_u32(quot, vtstq_u32(h32, h32));
  }
  const int16x8_t q16 = vreinterpretq_s16_u16(vcombine_u16(vmovn_u32(q[0]), vmovn_u32(q[1])));
  return vbslq_s16(vcgtq_u16(cm, cp), q16, vnegq_s16(q16));
}

// The decision of 8 columns: border, else no texture, else best + the fit where fit is set.
inline int16x8_t disparity_code(uint16x8_t best, int16x8_t q, uint16x8_t fit, uint16x8_t border,
                                uint16x8_t no_texture) {
  const int16x8_t v = vaddq_s16(vreinterpretq_s16_u16(vshlq_n_u16(best, disparity_frac_bits)),
                                vandq_s16(vreinterpretq_s16_u16(fit), q));
  return vbslq_s16(border, vdupq_n_s16(static_cast<std::int16_t>(disparity_border)),
                   vbslq_s16(no_texture, vdupq_n_s16(static_cast<std::int16_t>(disparity_no_texture)), v));
}

// Columns c .. c + 7 outside [r, w - 1 - r].
inline uint16x8_t border_columns(int c, int r, int w) {
  static const std::uint16_t lane[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  const uint16x8_t idx = vaddq_u16(u16(c), vld1q_u16(lane));
  return vorrq_u16(vcltq_u16(idx, u16(r)), vcgtq_u16(idx, u16(w - 1 - r)));
}

// One step of fold on 8 columns: see SadMatcher::fold_into_rear_rows.
inline uint16x8_t fold8(uint16x8_t x, uint16x8_t need_mask, std::uint16_t* best, std::uint16_t* plus,
                        std::uint16_t* minus, std::uint16_t* prev) {
  const uint16x8_t b = vld1q_u16(best);
  vst1q_u16(minus, vbslq_u16(need_mask, x, vld1q_u16(minus)));
  const uint16x8_t lower = vcleq_u16(x, b);
  vst1q_u16(plus, vbslq_u16(lower, vld1q_u16(prev), vld1q_u16(plus)));
  vst1q_u16(best, vminq_u16(x, b));  // x <= best ? x : best
  vst1q_u16(prev, x);
  return lower;
}

}  // namespace neon_ops

struct Neon {
  static constexpr Target target = Target::neon;

  // v[c] += |a[c] - b[c]| (b null: 128).
  static int accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v, int c, int n) {
    return b ? neon_ops::absdiff_rows<false, false>(a, b, nullptr, nullptr, v, c, n)
             : neon_ops::absdiff_rows<false, true>(a, nullptr, nullptr, nullptr, v, c, n);
  }

  // v[c] += |a_in[c] - b_in[c]| - |a_out[c] - b_out[c]| (b rows null: 128).
  static int slide_absdiff(const std::uint8_t* a_in, const std::uint8_t* b_in, const std::uint8_t* a_out,
                           const std::uint8_t* b_out, std::uint16_t* v, int c, int n) {
    if (b_in && b_out) return neon_ops::absdiff_rows<true, false>(a_in, b_in, a_out, b_out, v, c, n);
    if (!b_in && !b_out) return neon_ops::absdiff_rows<true, true>(a_in, nullptr, a_out, nullptr, v, c, n);
    return c;  // mixed: not made by the matcher; the scalar loop does it
  }

  // out[c] = in[c] + in[c + 1] + ... + in[c + taps - 1], 16-bit wrapping.
  static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
    using namespace neon_ops;
    switch (taps) {
      case 3: return box_sum_taps<3>(in, out, c, n);
      case 5: return box_sum_taps<5>(in, out, c, n);
      case 7: return box_sum_taps<7>(in, out, c, n);
      case 9: return box_sum_taps<9>(in, out, c, n);
      case 11: return box_sum_taps<11>(in, out, c, n);
      case 13: return box_sum_taps<13>(in, out, c, n);
      case 15: return box_sum_taps<15>(in, out, c, n);
      default: return taps >= 1 ? box_sum_any(in, out, taps, c, n) : c;
    }
  }

  // The lowest of planes[0..count)[c] and its index (the lowest on ties),
  // kept in registers across the planes; indices in 16-bit lanes, narrowed
  // once at the store.
  static int argmin(const std::uint16_t* const* planes, int count, std::uint16_t* best_cost, std::uint8_t* best_d,
                    int c, int n) {
    const uint16x8_t one = vdupq_n_u16(1);
    for (; c + 16 <= n; c += 16) {
      uint16x8_t b0 = vld1q_u16(planes[0] + c), b1 = vld1q_u16(planes[0] + c + 8);
      uint16x8_t i0 = vdupq_n_u16(0), i1 = i0, dv = i0;
      for (int d = 1; d < count; ++d) {
        dv = vaddq_u16(dv, one);
        const uint16x8_t p0 = vld1q_u16(planes[d] + c), p1 = vld1q_u16(planes[d] + c + 8);
        i0 = vbslq_u16(vcltq_u16(p0, b0), dv, i0);
        i1 = vbslq_u16(vcltq_u16(p1, b1), dv, i1);
        b0 = vminq_u16(p0, b0);
        b1 = vminq_u16(p1, b1);
      }
      vst1q_u16(best_cost + c, b0);
      vst1q_u16(best_cost + c + 8, b1);
      vst1q_u8(best_d + c, vcombine_u8(vmovn_u16(i0), vmovn_u16(i1)));
    }
    for (; c + 8 <= n; c += 8) {
      uint16x8_t b0 = vld1q_u16(planes[0] + c);
      uint16x8_t i0 = vdupq_n_u16(0), dv = i0;
      for (int d = 1; d < count; ++d) {
        dv = vaddq_u16(dv, one);
        const uint16x8_t p0 = vld1q_u16(planes[d] + c);
        i0 = vbslq_u16(vcltq_u16(p0, b0), dv, i0);
        b0 = vminq_u16(p0, b0);
      }
      vst1q_u16(best_cost + c, b0);
      vst1_u8(best_d + c, vmovn_u16(i0));
    }
    return c;
  }

  // One later contribution (disparity d, costs x) to the running reverse
  // minimum of a rear row: see SadMatcher::fold_into_rear_rows.
  static int fold(const std::uint16_t* x, std::uint16_t* best, std::uint16_t* plus, std::uint16_t* minus,
                  std::uint16_t* prev, std::uint8_t* bd, std::uint8_t* need, int d, int c, int n) {
    using namespace neon_ops;
    const uint8x16_t one = vdupq_n_u8(1);
    const uint8x16_t dv = vdupq_n_u8(static_cast<std::uint8_t>(d));
    for (; c + 16 <= n; c += 16) {
      const uint8x16_t nd = vld1q_u8(need + c);
      const uint8x16_t need_mask = vtstq_u8(nd, nd);
      const uint16x8_t l0 = fold8(vld1q_u16(x + c), widen_mask(vget_low_u8(need_mask)), best + c, plus + c,
                                  minus + c, prev + c);
      const uint16x8_t l1 = fold8(vld1q_u16(x + c + 8), widen_mask(vget_high_u8(need_mask)), best + c + 8,
                                  plus + c + 8, minus + c + 8, prev + c + 8);
      const uint8x16_t lower = vcombine_u8(vmovn_u16(l0), vmovn_u16(l1));
      vst1q_u8(bd + c, vbslq_u8(lower, dv, vld1q_u8(bd + c)));
      vst1q_u8(need + c, vandq_u8(lower, one));
    }
    for (; c + 8 <= n; c += 8) {
      const uint8x8_t nd = vld1_u8(need + c);
      const uint16x8_t l0 = fold8(vld1q_u16(x + c), widen_mask(vtst_u8(nd, nd)), best + c, plus + c, minus + c,
                                  prev + c);
      const uint8x8_t lower = vmovn_u16(l0);
      vst1_u8(bd + c, vbsl_u8(lower, vget_low_u8(dv), vld1_u8(bd + c)));
      vst1_u8(need + c, vand_u8(lower, vget_low_u8(one)));
    }
    return c;
  }

  // SadMatcher::decide_front_row without the uniqueness test, for columns
  // c.. of a row of width w; the fit's neighbours are gathered lane by lane.
  static int decide_front(const std::uint16_t* const* planes, int nd, int n, int r, int w,
                          const std::uint8_t* best_d, const std::uint16_t* best_cost, const std::uint16_t* tex,
                          int tex_threshold, disparity_q4* out, int c) {
    using namespace neon_ops;
    if (w > 32767) return c;  // column indices in 16-bit lanes
    const uint16x8_t zero = vdupq_n_u16(0);
    const uint16x8_t last = u16(nd - 1);
    const uint16x8_t thr = u16(tex_threshold);
    for (; c + 8 <= w; c += 8) {
      const uint16x8_t best = vmovl_u8(vld1_u8(best_d + c));
      alignas(16) std::uint16_t cm[8], cp[8];
      for (int l = 0; l < 8; ++l) {
        const int b = best_d[c + l];
        cm[l] = planes[b - (b > 0)][c + l];
        cp[l] = planes[b + (b < nd - 1)][c + l];
      }
      const int16x8_t q = subpixel_q4(vld1q_u16(cm), vld1q_u16(best_cost + c), vld1q_u16(cp));
      const uint16x8_t fit = vandq_u16(vtstq_u16(best, best), vcltq_u16(best, last));
      uint16x8_t border = border_columns(c, r, w);
      if (nd < n) border = vorrq_u16(border, vceqq_u16(best, last));
      const uint16x8_t no_texture = tex ? vcltq_u16(vld1q_u16(tex + c), thr) : zero;  // tex < threshold
      vst1q_s16(out + c, disparity_code(best, q, fit, border, no_texture));
    }
    return c;
  }

  // SadMatcher::decide_rear_row for columns c.. of a row of width w.
  static int decide_rear(int dmax, int n, int r, int w, const std::uint8_t* bd, const std::uint16_t* minus,
                         const std::uint16_t* best_cost, const std::uint16_t* plus, std::int16_t* out, int c) {
    using namespace neon_ops;
    if (w > 32767) return c;
    const uint16x8_t zero = vdupq_n_u16(0);
    const uint16x8_t top = u16(dmax);
    for (; c + 8 <= w; c += 8) {
      const uint16x8_t best = vmovl_u8(vld1_u8(bd + c));
      const int16x8_t q = subpixel_q4(vld1q_u16(minus + c), vld1q_u16(best_cost + c), vld1q_u16(plus + c));
      const uint16x8_t fit = vandq_u16(vtstq_u16(best, best), vcltq_u16(best, top));
      uint16x8_t border = border_columns(c, r, w);
      if (dmax < n - 1) border = vorrq_u16(border, vceqq_u16(best, top));
      vst1q_s16(out + c, disparity_code(best, q, fit, border, zero));
    }
    return c;
  }
};

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
