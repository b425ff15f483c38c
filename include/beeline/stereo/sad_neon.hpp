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

// Pairs u(c) = in[c] + in[c + 1] of 8 columns.
inline uint16x8_t pairs(const std::uint16_t* p) { return vaddq_u16(vld1q_u16(p), vld1q_u16(p + 1)); }

// One step of box_sum_doubling at column c for R < 4, given u0 = u(c): returns u(c + 8).
template <int R>
inline uint16x8_t doubling_step(const std::uint16_t* in, std::uint16_t* out, int c, uint16x8_t u0) {
  const uint16x8_t u1 = pairs(in + c + 8);
  uint16x8_t s = vaddq_u16(u0, vextq_u16(u0, u1, 2));  // t4(c)
  if constexpr (R == 3) s = vaddq_u16(s, vextq_u16(u0, u1, 4));
  vst1q_u16(out + c, vaddq_u16(s, vld1q_u16(in + c + 2 * R)));
  return u1;
}
// For R >= 4, given u1 = u(c + 8) and q0 = t4(c): leaves them for c + 8.
template <int R>
inline void doubling_step(const std::uint16_t* in, std::uint16_t* out, int c, uint16x8_t& u1, uint16x8_t& q0) {
  const uint16x8_t u2 = pairs(in + c + 16);
  const uint16x8_t q1 = vaddq_u16(u1, vextq_u16(u1, u2, 2));  // t4(c + 8)
  uint16x8_t s = vaddq_u16(q0, vextq_u16(q0, q1, 4));        // t8(c)
  if constexpr (R == 5) s = vaddq_u16(s, u1);
  if constexpr (R >= 6) s = vaddq_u16(s, q1);
  if constexpr (R == 7) s = vaddq_u16(s, vextq_u16(u1, u2, 4));
  vst1q_u16(out + c, vaddq_u16(s, vld1q_u16(in + c + 2 * R)));
  u1 = u2;
  q0 = q1;
}

// out[c] = in[c] + ... + in[c + 2R] by doubling, as the SSE2 backend's
// (sad_sse2.hpp, box_sum_doubling): pairs, quads and eights, moved along the
// row by vext instead of loads; about 11 instructions per 8 columns instead
// of 4R + 2. The blocks ahead stop the loop where they would read past
// in[n + 2R - 1]; the last blocks are summed directly.
template <int R>
inline int box_sum_doubling(const std::uint16_t* in, std::uint16_t* out, int c, int n) {
  constexpr int ahead = (R >= 4 ? 25 : 17) - 2 * R;  // c + ahead <= n: a step reads inside the row
  if constexpr (R >= 2 && R < 4) {
    if (c + ahead <= n) {
      uint16x8_t u0 = pairs(in + c);
      for (; c + ahead <= n; c += 8) u0 = doubling_step<R>(in, out, c, u0);
    }
  } else if constexpr (R >= 4) {
    if (c + ahead <= n) {
      const uint16x8_t u0 = pairs(in + c);
      uint16x8_t u1 = pairs(in + c + 8);
      uint16x8_t q0 = vaddq_u16(u0, vextq_u16(u0, u1, 2));  // t4(c)
      for (; c + ahead <= n; c += 8) doubling_step<R>(in, out, c, u1, q0);
    }
  }
  using seq = std::make_index_sequence<static_cast<std::size_t>(2 * R)>;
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

// v lane l = p[off lane l + l] for l = 0..7: a gather by 16-bit offsets.
template <int... L>
inline uint16x8_t gather16(const std::uint16_t* p, uint16x8_t off, std::integer_sequence<int, L...>) {
  uint16x8_t v = vdupq_n_u16(0);
  ((v = vld1q_lane_u16(p + vgetq_lane_u16(off, L) + L, v, L)), ...);
  return v;
}
inline uint16x8_t gather16(const std::uint16_t* p, uint16x8_t off) {
  return gather16(p, off, std::make_integer_sequence<int, 8>{});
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

// The fold's running state of 8 columns (SadMatcher::rear_minimum_from_ring),
// from the first contribution x at d = dmax.
struct RearState {
  uint16x8_t b, p, m, prev, need, bdv;
  RearState(uint16x8_t x, uint16x8_t none, uint16x8_t dmax) : b(x), p(none), m(none), prev(x), need(none), bdv(dmax) {}
  // The contribution x at disparity dv.
  void step(uint16x8_t x, uint16x8_t dv) {
    m = vbslq_u16(need, x, m);
    const uint16x8_t lower = vcleq_u16(x, b);
    b = vminq_u16(x, b);
    p = vbslq_u16(lower, prev, p);
    bdv = vbslq_u16(lower, dv, bdv);
    need = lower;
    prev = x;
  }
  void store(std::uint16_t* best, std::uint16_t* plus, std::uint16_t* minus, std::uint8_t* bd) const {
    vst1q_u16(best, b);
    vst1q_u16(plus, p);
    vst1q_u16(minus, m);
    vst1_u8(bd, vmovn_u16(bdv));
  }
};

}  // namespace neon_ops

struct Neon {
  static constexpr Target target = Target::neon;
  static constexpr bool rear_cost_ring = true;  // rear_fold, not fold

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

  // out[c] = in[c] + in[c + 1] + ... + in[c + taps - 1], 16-bit wrapping;
  // reads in[c .. n + taps - 2] only.
  static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) {
    using namespace neon_ops;
    switch (taps) {
      case 3: return box_sum_doubling<1>(in, out, c, n);
      case 5: return box_sum_doubling<2>(in, out, c, n);
      case 7: return box_sum_doubling<3>(in, out, c, n);
      case 9: return box_sum_doubling<4>(in, out, c, n);
      case 11: return box_sum_doubling<5>(in, out, c, n);
      case 13: return box_sum_doubling<6>(in, out, c, n);
      case 15: return box_sum_doubling<7>(in, out, c, n);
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

  // SadMatcher::rear_minimum_from_ring for columns c.. of a row of n: the
  // fold's state for 8 columns (the minimum, its index, its neighbours, the
  // previous cost, the flag) stays in registers while d goes from dmax to 0.
  static int rear_fold(const std::uint16_t* const* planes, int dmax, std::uint16_t* best, std::uint16_t* plus,
                       std::uint16_t* minus, std::uint8_t* bd, int c, int n) {
    using namespace neon_ops;
    const uint16x8_t none = u16(0xFFFF);  // sad_detail::cost_none
    const uint16x8_t one = u16(1);
    const uint16x8_t top = u16(dmax);
#if defined(__aarch64__)
    // 16 columns a step where there are 32 registers: the pointer loads and
    // the loop's control are shared by two blocks.
    for (; c + 16 <= n; c += 16) {
      RearState s0(vld1q_u16(planes[dmax] + c), none, top), s1(vld1q_u16(planes[dmax] + c + 8), none, top);
      uint16x8_t dv = top;
      for (int d = dmax - 1; d >= 0; --d) {
        const std::uint16_t* pd = planes[d] + c;
        dv = vsubq_u16(dv, one);
        s0.step(vld1q_u16(pd), dv);
        s1.step(vld1q_u16(pd + 8), dv);
      }
      s0.store(best + c, plus + c, minus + c, bd + c);
      s1.store(best + c + 8, plus + c + 8, minus + c + 8, bd + c + 8);
    }
#endif
    for (; c + 8 <= n; c += 8) {
      RearState s0(vld1q_u16(planes[dmax] + c), none, top);
      uint16x8_t dv = top;
      for (int d = dmax - 1; d >= 0; --d) {
        dv = vsubq_u16(dv, one);
        s0.step(vld1q_u16(planes[d] + c), dv);
      }
      s0.store(best + c, plus + c, minus + c, bd + c);
    }
    return c;
  }

  // SadMatcher::decide_front_row without the uniqueness test, for columns
  // c.. of a row of width w. The fit's neighbours, planes[best -+ 1][c], are
  // gathered lane by lane: where the planes are equally spaced (as the
  // matcher's are) by 16-bit offsets from planes[0] computed in the vector,
  // else through the plane pointers.
  static int decide_front(const std::uint16_t* const* planes, int nd, int n, int r, int w,
                          const std::uint8_t* best_d, const std::uint16_t* best_cost, const std::uint16_t* tex,
                          int tex_threshold, disparity_q4* out, int c) {
    using namespace neon_ops;
    if (w > 32767) return c;  // column indices in 16-bit lanes
    const uint16x8_t zero = vdupq_n_u16(0);
    const uint16x8_t one = vdupq_n_u16(1);
    const uint16x8_t last = u16(nd - 1);
    const uint16x8_t thr = u16(tex_threshold);
    const std::ptrdiff_t stride = nd > 1 ? planes[1] - planes[0] : 0;
    bool strided = stride >= 0 && (nd - 1) * stride <= 65535;
    for (int d = 2; d < nd && strided; ++d) strided = planes[d] == planes[0] + d * stride;
    const uint16x8_t stride16 = u16(static_cast<int>(stride));
    for (; c + 8 <= w; c += 8) {
      const uint16x8_t best = vmovl_u8(vld1_u8(best_d + c));
      uint16x8_t cm, cp;
      if (strided) {
        // Offsets of planes[best - (best > 0)] and planes[min(best + 1, nd - 1)].
        cm = gather16(planes[0] + c, vmulq_u16(vqsubq_u16(best, one), stride16));
        cp = gather16(planes[0] + c, vmulq_u16(vminq_u16(vaddq_u16(best, one), last), stride16));
      } else {
        alignas(16) std::uint16_t m[8], p[8];
        for (int l = 0; l < 8; ++l) {
          const int b = best_d[c + l];
          m[l] = planes[b - (b > 0)][c + l];
          p[l] = planes[b + (b < nd - 1)][c + l];
        }
        cm = vld1q_u16(m);
        cp = vld1q_u16(p);
      }
      const int16x8_t q = subpixel_q4(cm, vld1q_u16(best_cost + c), cp);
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

  // SadMatcher::check_row without lr_average, for columns c.. of a row of
  // width w: the rear row k + dr of front disparity v, dr = round(v / 16),
  // is at ring + ((slot0 + dr) mod n) w; its reverse disparity is gathered
  // by 16-bit offsets, as decide_front's neighbours.
  static int check(const std::int16_t* ring, int slot0, int n, int w, int tol, disparity_q4* out, int c) {
    using namespace neon_ops;
    if (w > 32767 || (n - 1) * w > 65535 || slot0 < 0 || slot0 >= n) return c;
    const int16x8_t zero = vdupq_n_s16(0);
    const uint16x8_t nv = u16(n);
    const uint16x8_t top = u16(n - 1);
    const uint16x8_t s0 = u16(slot0);
    const uint16x8_t w16 = u16(w);
    const uint16x8_t tolv = u16(tol < 32767 ? tol : 32767);  // |v - rv| <= 32767
    const int16x8_t mismatch_code = vdupq_n_s16(static_cast<std::int16_t>(disparity_lr_mismatch));
    for (; c + 8 <= w; c += 8) {
      const int16x8_t v = vld1q_s16(out + c);
      const uint16x8_t valid = vcgeq_s16(v, zero);
      // dr (0 where v < 0; at most n - 1, which the matcher's disparities never exceed)
      const uint16x8_t dr = vminq_u16(
          vandq_u16(valid, vreinterpretq_u16_s16(vshrq_n_s16(vaddq_s16(v, vdupq_n_s16(disparity_one / 2)),
                                                             disparity_frac_bits))),
          top);
      uint16x8_t s = vaddq_u16(dr, s0);
      s = vsubq_u16(s, vandq_u16(vcgtq_u16(s, top), nv));
      const int16x8_t rv =
          vreinterpretq_s16_u16(gather16(reinterpret_cast<const std::uint16_t*>(ring) + c, vmulq_u16(s, w16)));
      const uint16x8_t far = vcgtq_u16(vreinterpretq_u16_s16(vabdq_s16(v, rv)), tolv);  // both in [0, 32767] where it counts
      const uint16x8_t reject = vandq_u16(valid, vorrq_u16(vcltq_s16(rv, zero), far));
      vst1q_s16(out + c, vbslq_s16(reject, mismatch_code, v));
    }
    return c;
  }
};

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
