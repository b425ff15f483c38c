// NEON backend of the plane fit's accumulation pass (geometry/plane_fit.hpp),
// AArch64 and ARMv7-A: one row's sums, 16 columns a step, one 16-bit lane
// per column, a used pixel's lanes through a mask of all ones as in the
// specification. Per step, with sm = s & m (cm, dm likewise):
//   n            16-bit lanes, minus the mask (+1 per used pixel; <= 2 W / 16 + 2 per lane)
//   S, C, Dk     vpadal of sm, cm, dm: int32 lanes, < 2^26 per row
//   SS = sm s, SC, CC, DS, DC: vmull + 3 vmlal, 4 products per int32 lane,
//                |SS|, |SC|, |CC| <= 2^30, |DS|, |DC| <= 4 (2^15 - 1) 2^14 < 2^31,
//                then vpadal (sign-extending) into int64 lanes;
//   DD = dm dm   the same unsigned: 4 (2^15 - 1)^2 < 2^32, vpadal into uint64.
// The sums are exact, so they equal the scalar code's whatever the order:
// bit-exact (tests/plane_fit_simd_test.cpp). Rows of 16 columns or more are
// done whole, the last block moved back to end at the row's end with the
// columns it repeats masked off; narrower rows are left to the scalar code.
// Compiled whenever the compiler targets NEON, BEELINE_HAVE_NEON_BACKEND
// (core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstdint>

#include "beeline/core/target.hpp"
#include "beeline/geometry/plane_fit_row.hpp"

#if BEELINE_HAVE_NEON_BACKEND
#include <arm_neon.h>

namespace beeline {
namespace plane_fit_backend {
namespace neon_ops {

struct Acc {
  int16x8_t n;  // the count (minus the all-ones masks)
  int32x4_t s, c, d;
  int64x2_t ss, sc, cc, ds, dc;
  uint64x2_t dd;
};

// The 4 products a[i] b[i] of two 8-lane pairs, lane by lane: lane j holds
// a0[j] b0[j] + a0[j + 4] b0[j + 4] + a1[j] b1[j] + a1[j + 4] b1[j + 4].
inline int32x4_t dot4(int16x8_t a0, int16x8_t b0, int16x8_t a1, int16x8_t b1) noexcept {
  int32x4_t v = vmull_s16(vget_low_s16(a0), vget_low_s16(b0));
#if defined(__aarch64__)  // smlal2 reads the high halves in place (g++ otherwise moves each out first)
  v = vmlal_high_s16(v, a0, b0);
  v = vmlal_s16(v, vget_low_s16(a1), vget_low_s16(b1));
  return vmlal_high_s16(v, a1, b1);
#else  // ARMv7: the halves are the D registers themselves
  v = vmlal_s16(v, vget_high_s16(a0), vget_high_s16(b0));
  v = vmlal_s16(v, vget_low_s16(a1), vget_low_s16(b1));
  return vmlal_s16(v, vget_high_s16(a1), vget_high_s16(b1));
#endif
}

// Columns x .. x + 15, those with k = all ones in their lane; with Predicted,
// only those with col_q4[c] >= min_col as well.
template <bool Predicted>
inline void block(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs, const std::int32_t* col_q4,
                  int32x4_t min_col, int x, uint16x8_t k0, uint16x8_t k1, Acc& a) noexcept {
  const int16x8_t d0 = vld1q_s16(d + x), d1 = vld1q_s16(d + x + 8);
  const int16x8_t s0 = vld1q_s16(sn + x), s1 = vld1q_s16(sn + x + 8);
  const int16x8_t c0 = vld1q_s16(cs + x), c1 = vld1q_s16(cs + x + 8);
  const int16x8_t zero = vdupq_n_s16(0);
  uint16x8_t m0 = vandq_u16(vcgeq_s16(d0, zero), k0);
  uint16x8_t m1 = vandq_u16(vcgeq_s16(d1, zero), k1);
  if (Predicted) {
    const auto ge = [&](int i) noexcept { return vmovn_u32(vcgeq_s32(vld1q_s32(col_q4 + x + i), min_col)); };
    m0 = vandq_u16(m0, vcombine_u16(ge(0), ge(4)));
    m1 = vandq_u16(m1, vcombine_u16(ge(8), ge(12)));
  }
  const int16x8_t n0 = vreinterpretq_s16_u16(m0), n1 = vreinterpretq_s16_u16(m1);
  a.n = vsubq_s16(vsubq_s16(a.n, n0), n1);
  const int16x8_t sm0 = vandq_s16(s0, n0), sm1 = vandq_s16(s1, n1);
  const int16x8_t cm0 = vandq_s16(c0, n0), cm1 = vandq_s16(c1, n1);
  const int16x8_t dm0 = vandq_s16(d0, n0), dm1 = vandq_s16(d1, n1);
  a.s = vpadalq_s16(vpadalq_s16(a.s, sm0), sm1);
  a.c = vpadalq_s16(vpadalq_s16(a.c, cm0), cm1);
  a.d = vpadalq_s16(vpadalq_s16(a.d, dm0), dm1);
  a.ss = vpadalq_s32(a.ss, dot4(sm0, s0, sm1, s1));
  a.sc = vpadalq_s32(a.sc, dot4(sm0, c0, sm1, c1));
  a.cc = vpadalq_s32(a.cc, dot4(cm0, c0, cm1, c1));
  a.ds = vpadalq_s32(a.ds, dot4(dm0, s0, dm1, s1));
  a.dc = vpadalq_s32(a.dc, dot4(dm0, c0, dm1, c1));
  const uint16x8_t du0 = vreinterpretq_u16_s16(dm0), du1 = vreinterpretq_u16_s16(dm1);
  uint32x4_t dd = vmull_u16(vget_low_u16(du0), vget_low_u16(du0));
#if defined(__aarch64__)
  dd = vmlal_high_u16(dd, du0, du0);
  dd = vmlal_u16(dd, vget_low_u16(du1), vget_low_u16(du1));
  dd = vmlal_high_u16(dd, du1, du1);
#else
  dd = vmlal_u16(dd, vget_high_u16(du0), vget_high_u16(du0));
  dd = vmlal_u16(dd, vget_low_u16(du1), vget_low_u16(du1));
  dd = vmlal_u16(dd, vget_high_u16(du1), vget_high_u16(du1));
#endif
  a.dd = vpadalq_u32(a.dd, dd);
}

// Lane sums without AArch64's vaddv (ARMv7 has none).
inline std::int64_t sum64(int64x2_t v) noexcept { return vgetq_lane_s64(v, 0) + vgetq_lane_s64(v, 1); }
inline std::int32_t sum32(int32x4_t v) noexcept { return static_cast<std::int32_t>(sum64(vpaddlq_s32(v))); }

template <bool Predicted>
inline int row(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs, const std::int32_t* col_q4,
               std::int32_t min_col, int width, RowSums& out) noexcept {
  if (width < 16) return 0;
  const int32x4_t min_col_v = vdupq_n_s32(min_col);
  const uint16x8_t all = vdupq_n_u16(0xFFFF);
  Acc a{vdupq_n_s16(0), vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s32(0), vdupq_n_s64(0),
        vdupq_n_s64(0), vdupq_n_s64(0), vdupq_n_s64(0), vdupq_n_s64(0), vdupq_n_u64(0)};
  int x = 0;
  for (; x <= width - 16; x += 16) block<Predicted>(d, sn, cs, col_q4, min_col_v, x, all, all, a);
  if (x < width) {
    const int o = x - (width - 16);  // 1 .. 15 columns already done
    const uint16x8_t k0 = vreinterpretq_u16_s16(vld1q_s16(tail_mask + 16 - o));
    const uint16x8_t k1 = vreinterpretq_u16_s16(vld1q_s16(tail_mask + 24 - o));
    block<Predicted>(d, sn, cs, col_q4, min_col_v, width - 16, k0, k1, a);
  }
  out.n += sum32(vpaddlq_s16(a.n));
  out.s += sum32(a.s);
  out.c += sum32(a.c);
  out.d += sum32(a.d);
  out.ss += sum64(a.ss);
  out.sc += sum64(a.sc);
  out.cc += sum64(a.cc);
  out.ds += sum64(a.ds);
  out.dc += sum64(a.dc);
  out.dd += static_cast<std::int64_t>(vgetq_lane_u64(a.dd, 0) + vgetq_lane_u64(a.dd, 1));  // < 2^42
  return width;
}

}  // namespace neon_ops

struct Neon {
  static constexpr Target target = Target::neon;

  // The sums of columns [0, returned) of a row of `width` <= 4096 columns
  // (the bounds of plane_fit.hpp) added to out: every valid pixel (d >= 0).
  static int row(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14, int width,
                 RowSums& out) noexcept {
    return neon_ops::row<false>(d, sin_q14, cos_q14, nullptr, 0, width, out);
  }

  // The same over the valid pixels with col_q4[c] >= min_col.
  static int row_predicted(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14,
                           const std::int32_t* col_q4, std::int32_t min_col, int width, RowSums& out) noexcept {
    return neon_ops::row<true>(d, sin_q14, cos_q14, col_q4, min_col, width, out);
  }
};

}  // namespace plane_fit_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
