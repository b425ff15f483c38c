// NEON backend of the Scharr kernel (filter/scharr.hpp), AArch64 and
// ARMv7-A: the interior columns of one output row, 8 at a time, one 16-bit
// lane per column, the same arithmetic as the SSE2 backend (widening
// subtracts, |g| <= 4080 in 16 bits; for the 8-bit output an arithmetic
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

// The gradient of columns x .. x + 7 (reads columns x - 1 .. x + 8).
inline int16x8_t gradient(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int x,
                          Axis axis) noexcept {
  if (axis == Axis::y) {
    const int16x8_t dl = diff8(b + x - 1, a + x - 1), dc = diff8(b + x, a + x), dr = diff8(b + x + 1, a + x + 1);
    return vmlaq_n_s16(vmulq_n_s16(vaddq_s16(dl, dr), 3), dc, 10);
  }
  const int16x8_t da = diff8(a + x + 1, a + x - 1), dc = diff8(c + x + 1, c + x - 1), db = diff8(b + x + 1, b + x - 1);
  return vmlaq_n_s16(vmulq_n_s16(vaddq_s16(da, db), 3), dc, 10);
}

}  // namespace neon_ops

struct Neon {
  static constexpr Target target = Target::neon;

  // Columns [1, returned) of the row; the caller does the rest.
  static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                     std::int16_t* out) noexcept {
    int x = 1;
    for (; x + 9 <= width; x += 8) vst1q_s16(out + x, neon_ops::gradient(a, c, b, x, axis));
    return x;
  }

  static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int width, Axis axis,
                    int shift, std::uint8_t* out) noexcept {
    const int16x8_t rounding = vdupq_n_s16(static_cast<std::int16_t>(shift > 0 ? 1 << (shift - 1) : 0));
    const int16x8_t right = vdupq_n_s16(static_cast<std::int16_t>(-shift));  // vshl by -n: arithmetic >> n
    const int16x8_t bias = vdupq_n_s16(128);
    int x = 1;
    for (; x + 9 <= width; x += 8) {
      const int16x8_t g = neon_ops::gradient(a, c, b, x, axis);
      vst1_u8(out + x, vqmovun_s16(vaddq_s16(vshlq_s16(vaddq_s16(g, rounding), right), bias)));
    }
    return x;
  }
};

}  // namespace scharr_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
