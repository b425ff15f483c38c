// NEON backend of the Scharr kernel (filter/scharr.hpp), AArch64 and
// ARMv7-A: the interior columns of one output row, 16 at a time, one 16-bit
// lane per column, the same arithmetic as the SSE2 backend (widening adds
// and subtracts, |g| <= 4080 in 16 bits; for the 8-bit output an arithmetic
// shift by a negative left shift and a narrowing with unsigned saturation,
// the specification's clamp). Bit-exact with the scalar code
// (tests/scharr_simd_test.cpp). Compiled whenever the compiler targets NEON,
// BEELINE_HAVE_NEON_BACKEND (core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstdint>

#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_NEON_BACKEND
#include <arm_neon.h>

namespace beeline {
namespace scharr_backend {
namespace neon_ops {

// p[i] - q[i] of 8 bytes, as 16-bit lanes.
inline int16x8_t diff8(const std::uint8_t* p, const std::uint8_t* q) noexcept {
  return vreinterpretq_s16_u16(vsubl_u8(vld1_u8(p), vld1_u8(q)));
}

// The gradient of columns x .. x + 7 (reads columns x - 1 .. x + 8), the
// rows and columns chosen as in gradient16 below.
inline int16x8_t gradient(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x,
                          Axis axis) noexcept {
  const bool y = axis == Axis::y;
  const int16x8_t s = vsubq_s16(vreinterpretq_s16_u16(vaddl_u8(vld1_u8(y ? b + x - 1 : a + x + 1), vld1_u8(b + x + 1))),
                                vreinterpretq_s16_u16(vaddl_u8(vld1_u8(a + x - 1), vld1_u8(y ? a + x + 1 : b + x - 1))));
  const int16x8_t r = diff8(y ? b + x : c + x + 1, y ? a + x : c + x - 1);
  return vmlaq_n_s16(vmulq_n_s16(s, 3), r, 10);
}

// The gradient of columns x .. x + 15 (reads columns x - 1 .. x + 16), as
// two halves: one 16-byte load per row and offset, the widening adds and
// subtracts on each half. Both axes are 3 (p_l + p_r - q_l - q_r) + 10 r:
// for y the rows below (p) and above (q) at the outer columns, r the centre
// column's difference; for x the right (p) and left (q) columns of the outer
// rows, r the centre row's difference.
inline void gradient16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x, Axis axis,
                       int16x8_t& lo, int16x8_t& hi) noexcept {
  const bool y = axis == Axis::y;
  const uint8x16_t pl = vld1q_u8(y ? b + x - 1 : a + x + 1), pr = vld1q_u8(b + x + 1);
  const uint8x16_t ql = vld1q_u8(a + x - 1), qr = vld1q_u8(y ? a + x + 1 : b + x - 1);
  const uint8x16_t rp = vld1q_u8(y ? b + x : c + x + 1), rq = vld1q_u8(y ? a + x : c + x - 1);
  const auto s16 = [](uint16x8_t v) noexcept { return vreinterpretq_s16_u16(v); };
  const int16x8_t s_lo = vsubq_s16(s16(vaddl_u8(vget_low_u8(pl), vget_low_u8(pr))),
                                   s16(vaddl_u8(vget_low_u8(ql), vget_low_u8(qr))));
  const int16x8_t s_hi = vsubq_s16(s16(vaddl_u8(vget_high_u8(pl), vget_high_u8(pr))),
                                   s16(vaddl_u8(vget_high_u8(ql), vget_high_u8(qr))));
  const int16x8_t r_lo = s16(vsubl_u8(vget_low_u8(rp), vget_low_u8(rq)));
  const int16x8_t r_hi = s16(vsubl_u8(vget_high_u8(rp), vget_high_u8(rq)));
  lo = vmlaq_n_s16(vmulq_n_s16(s_lo, 3), r_lo, 10);
  hi = vmlaq_n_s16(vmulq_n_s16(s_hi, 3), r_hi, 10);
}

}  // namespace neon_ops

struct Neon {
  static constexpr Target target = Target::neon;

  // Columns [1, returned) of the row; the caller does the rest. Rows of at
  // least 10 columns are done whole, 16 columns a step (8 below 18 columns):
  // the last block is moved back to end at the last interior column,
  // recomputing a few columns with the same values.
  static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                     std::int16_t* out) noexcept {
    if (width < 10) return 1;
    if (width < 18) {
      vst1q_s16(out + 1, neon_ops::gradient(a, c, b, 1, axis));
      vst1q_s16(out + width - 9, neon_ops::gradient(a, c, b, width - 9, axis));
      return width - 1;
    }
    for (int x = 1;; x += 16) {
      if (x > width - 17) x = width - 17;
      int16x8_t lo, hi;
      neon_ops::gradient16(a, c, b, x, axis, lo, hi);
      vst1q_s16(out + x, lo);
      vst1q_s16(out + x + 8, hi);
      if (x == width - 17) return width - 1;
    }
  }

  static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                    int shift, std::uint8_t* out) noexcept {
    if (width < 10) return 1;
    const int16x8_t rounding = vdupq_n_s16(static_cast<std::int16_t>(shift > 0 ? 1 << (shift - 1) : 0));
    const int16x8_t right = vdupq_n_s16(static_cast<std::int16_t>(-shift));  // vshl by -n: arithmetic >> n
    const int16x8_t bias = vdupq_n_s16(128);
    const auto to_u8 = [&](int16x8_t g) noexcept {
      return vqmovun_s16(vaddq_s16(vshlq_s16(vaddq_s16(g, rounding), right), bias));
    };
    if (width < 18) {
      vst1_u8(out + 1, to_u8(neon_ops::gradient(a, c, b, 1, axis)));
      vst1_u8(out + width - 9, to_u8(neon_ops::gradient(a, c, b, width - 9, axis)));
      return width - 1;
    }
    for (int x = 1;; x += 16) {
      if (x > width - 17) x = width - 17;
      int16x8_t lo, hi;
      neon_ops::gradient16(a, c, b, x, axis, lo, hi);
      vst1q_u8(out + x, vcombine_u8(to_u8(lo), to_u8(hi)));
      if (x == width - 17) return width - 1;
    }
  }
};

}  // namespace scharr_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
