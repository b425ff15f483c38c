// Cortex-M DSP-extension backend of the SAD matcher's per-row loops
// (stereo/sad.hpp), for Cortex-M4/M7 (and any core with the ARMv6/v7 SIMD32
// instructions): the same contract as the other backends. Each function does
// its loop from column c as far as it can and returns the column it reached;
// the scalar loop in sad.hpp, the specification, does the rest. Bit-exact
// with it: the same 16-bit wrapping arithmetic on the same values.
//
//  - column sums (accumulate_absdiff, slide_absdiff): 4 columns per step.
//    |a - b| per byte is __uqsub8(a, b) | __uqsub8(b, a) (one of the two is
//    zero; no GE flags involved); the bytes are widened to two 16-bit lanes
//    (__uxtb16) and added or subtracted with __uadd16 / __usub16, which wrap
//    as the scalar uint16 arithmetic does.
//  - box sums: a running sum along the row, 2 operations per column instead
//    of the 2r + 1 of the direct sum (which sad.hpp keeps so that wide SIMD
//    vectorises). Equal modulo 2^16 at every step, and the true window sums
//    fit 16 bits, so the result is the same integer.
//  - the other loops (winner-take-all, fold, decisions) stay scalar.
//
// Compiled when the compiler targets the DSP extension (__ARM_FEATURE_DSP
// with g++ or clang): BEELINE_HAVE_DSP_BACKEND (core/target.hpp). Elsewhere
// this header is empty.
#pragma once

#include <cstdint>
#include <cstring>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/target.hpp"
#include "beeline/stereo/sad_scalar.hpp"

#if BEELINE_HAVE_DSP_BACKEND
#include <arm_acle.h>

namespace beeline {
namespace sad_backend {
namespace dsp_ops {

inline std::uint32_t load32(const void* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);  // an LDR: unaligned word loads are allowed on ARMv7-M
  return v;
}
inline void store32(void* p, std::uint32_t v) noexcept { std::memcpy(p, &v, sizeof v); }

// |a - b| of each of the four bytes.
inline std::uint32_t absdiff8(std::uint32_t a, std::uint32_t b) noexcept { return __uqsub8(a, b) | __uqsub8(b, a); }

// Bytes [b0 b1 b2 b3] as the 16-bit lanes of two words: (b0, b1) and (b2, b3).
inline void widen(std::uint32_t x, std::uint32_t& lo, std::uint32_t& hi) noexcept {
  const std::uint32_t even = __uxtb16(x);                  // b0 | b2 << 16
  const std::uint32_t odd = __uxtb16((x >> 8) | (x << 24));  // b1 | b3 << 16 (a rotated operand)
  lo = (even & 0xFFFFu) | (odd << 16);                     // b0 | b1 << 16
  hi = (even >> 16) | (odd & 0xFFFF0000u);                 // b2 | b3 << 16
}

// v += |a - b| [- |a_out - b_out|] on 4 columns at a time (b rows null: 128).
template <bool HasOut>
inline int absdiff_rows(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* a_out,
                        const std::uint8_t* b_out, std::uint16_t* v, int c, int n) noexcept {
  constexpr std::uint32_t k128 = 0x80808080u;
  for (; c + 4 <= n; c += 4) {
    std::uint32_t lo = 0, hi = 0;
    widen(absdiff8(load32(a + c), b ? load32(b + c) : k128), lo, hi);
    std::uint32_t v0 = __uadd16(load32(v + c), lo);
    std::uint32_t v1 = __uadd16(load32(v + c + 2), hi);
    if constexpr (HasOut) {
      widen(absdiff8(load32(a_out + c), b_out ? load32(b_out + c) : k128), lo, hi);
      v0 = __usub16(v0, lo);
      v1 = __usub16(v1, hi);
    }
    store32(v + c, v0);
    store32(v + c + 2, v1);
  }
  return c;
}

}  // namespace dsp_ops

// The winner-take-all, fold and decisions stay Scalar's (empty bodies).
struct Dsp : Scalar {
  static constexpr Target target = Target::dsp;

  // v[c] += |a[c] - b[c]| (b null: 128).
  static int accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v, int c,
                                int n) noexcept {
    return dsp_ops::absdiff_rows<false>(a, b, nullptr, nullptr, v, c, n);
  }

  // v[c] += |a_in[c] - b_in[c]| - |a_out[c] - b_out[c]| (b rows null: 128).
  static int slide_absdiff(const std::uint8_t* a_in, const std::uint8_t* b_in, const std::uint8_t* a_out,
                           const std::uint8_t* b_out, std::uint16_t* v, int c, int n) noexcept {
    if ((b_in == nullptr) != (b_out == nullptr)) return c;  // mixed: not made by the matcher
    return dsp_ops::absdiff_rows<true>(a_in, b_in, a_out, b_out, v, c, n);
  }

  // out[c] = in[c] + ... + in[c + taps - 1], as a running sum (16-bit wrapping).
  static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) noexcept {
    if (c >= n || taps < 1) return c;
    std::uint32_t s = 0;
    for (int j = 0; j < taps; ++j) s += in[c + j];
    out[c] = static_cast<std::uint16_t>(s);
    for (int k = c + 1; k < n; ++k) {
      s += static_cast<std::uint32_t>(in[k + taps - 1]) - in[k - 1];
      out[k] = static_cast<std::uint16_t>(s);
    }
    return n;
  }
};

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
