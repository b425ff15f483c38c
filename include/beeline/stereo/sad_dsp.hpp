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
//    (__uxtb16 and the halfword packs PKHBT / PKHTB, core/dsp.hpp) and
//    added or subtracted with __uadd16 / __usub16, which wrap as the scalar
//    uint16 arithmetic does.
//  - box sums: a running sum along the row, two columns a step in the two
//    16-bit lanes of a word, instead of the 2r + 1 additions of the direct
//    sum (which sad.hpp keeps so that wide SIMD vectorises). Equal modulo
//    2^16 at every step, and the true window sums fit 16 bits, so the result
//    is the same integer.
//  - winner-take-all and fold: two columns per word. __usub16 sets the GE
//    flags of each 16-bit lane (no borrow: the first operand is not lower),
//    and __sel picks each lane by them, so a compare and its selects are
//    two instructions; g++ and clang model the GE flags, so the selects stay
//    with their compare. The per-column bytes (d, the fold's flag) travel as
//    16-bit lanes and are packed back on the store.
//  - the decisions and the check stay scalar.
//
// Compiled when the compiler targets the DSP extension (__ARM_FEATURE_DSP
// with g++ or clang): BEELINE_HAVE_DSP_BACKEND (core/target.hpp). Elsewhere
// this header is empty.
#pragma once

#include <cstdint>
#include <cstring>

#include "beeline/core/dsp.hpp"
#include "beeline/core/fixed_point.hpp"
#include "beeline/core/target.hpp"
#include "beeline/stereo/sad_scalar.hpp"

#if BEELINE_HAVE_DSP_BACKEND
#include <arm_acle.h>

namespace beeline {
namespace sad_backend {
namespace dsp_ops {

using dsp::load32;
using dsp::pkhbt;
using dsp::pkhtb;
using dsp::store32;

// |a - b| of each of the four bytes.
inline std::uint32_t absdiff8(std::uint32_t a, std::uint32_t b) noexcept { return __uqsub8(a, b) | __uqsub8(b, a); }

// Bytes [b0 b1 b2 b3] as the 16-bit lanes of two words, (b0, b1) and (b2, b3), and back.
inline void widen(std::uint32_t x, std::uint32_t& lo, std::uint32_t& hi) noexcept {
  const std::uint32_t even = __uxtb16(x);   // b0 | b2 << 16
  const std::uint32_t odd = dsp::uxtb16_ror8(x);  // b1 | b3 << 16
  lo = pkhbt(even, odd);
  hi = pkhtb(odd, even);
}
inline std::uint32_t narrow(std::uint32_t lo, std::uint32_t hi) noexcept {  // lanes <= 255
  return pkhbt(lo, hi) | pkhtb(hi, lo) << 8;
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

// Bytes p[0], p[1] as the 16-bit lanes of a word, and back (lanes <= 255).
inline std::uint32_t load_bytes2(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 16;
}
inline void store_bytes2(std::uint8_t* p, std::uint32_t lanes) noexcept {
  const auto v = static_cast<std::uint16_t>(lanes | lanes >> 8);  // p[0] | p[1] << 8: one halfword store
  std::memcpy(p, &v, sizeof v);
}

constexpr std::uint32_t lanes_one = 0x00010001u;
constexpr std::uint16_t cost_none = 0xFFFF;  // sad_detail::cost_none (stereo/sad.hpp)

}  // namespace dsp_ops

// The decisions and the check stay Scalar's (empty bodies).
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

  // out[c] = in[c] + ... + in[c + taps - 1], as a running sum (16-bit
  // wrapping), two columns a step: with E(m) the lanes (in[m + taps] - in[m],
  // in[m + 1 + taps] - in[m + 1]), the pair (out[k + 2], out[k + 3]) is
  // (out[k], out[k + 1]) + E(k) + E(k + 1), and E(k + 1) is made of the high
  // lane of E(k) and the low lane of E(k + 2), the next step's load. Reads
  // in[c .. n + taps - 2] only; the last columns are finished one at a time.
  static int box_sum(const std::uint16_t* in, std::uint16_t* out, int taps, int c, int n) noexcept {
    using namespace dsp_ops;
    if (c >= n || taps < 1) return c;
    std::uint32_t s0 = 0, s1 = 0;
    for (int j = 0; j < taps; ++j) s0 += in[c + j];
    int k = c;
    if (n - c >= 5) {
      for (int j = 1; j <= taps; ++j) s1 += in[c + j];
      std::uint32_t pair = (s0 & 0xFFFFu) | s1 << 16;
      std::uint32_t e = __usub16(load32(in + k + taps), load32(in + k));
      for (; k + 7 <= n; k += 4) {  // two steps an iteration: the loop's compare and branch are a fifth of a step
        store32(out + k, pair);
        const std::uint32_t e2 = __usub16(load32(in + k + 2 + taps), load32(in + k + 2));  // in[.. k + 3 + taps]
        pair = __uadd16(pair, __uadd16(e, (e >> 16) | (e2 << 16)));
        store32(out + k + 2, pair);
        e = __usub16(load32(in + k + 4 + taps), load32(in + k + 4));  // in[.. k + 5 + taps]
        pair = __uadd16(pair, __uadd16(e2, (e2 >> 16) | (e << 16)));
      }
      for (; k + 5 <= n; k += 2) {
        store32(out + k, pair);
        const std::uint32_t e2 = __usub16(load32(in + k + 2 + taps), load32(in + k + 2));  // in[.. k + 3 + taps]
        pair = __uadd16(pair, __uadd16(e, (e >> 16) | (e2 << 16)));
        e = e2;
      }
      s0 = pair & 0xFFFFu;  // out[k], not yet stored
    }
    out[k] = static_cast<std::uint16_t>(s0);
    for (++k; k < n; ++k) {
      s0 += static_cast<std::uint32_t>(in[k + taps - 1]) - in[k - 1];
      out[k] = static_cast<std::uint16_t>(s0);
    }
    return n;
  }

  // The lowest of planes[0..count)[c] and its d (the lowest on ties), four
  // columns (two words) at a time, kept in registers across the planes:
  // __usub16(p, best) sets GE where p >= best, where best and its d are kept.
  static int argmin(const std::uint16_t* const* planes, int count, std::uint16_t* best_cost, std::uint8_t* best_d,
                    int c, int n) noexcept {
    using namespace dsp_ops;
    for (; c + 4 <= n; c += 4) {
      std::uint32_t b0 = load32(planes[0] + c), b1 = load32(planes[0] + c + 2);
      std::uint32_t d0 = 0, d1 = 0, dv = 0;
      for (int d = 1; d < count; ++d) {
        dv += lanes_one;
        const std::uint32_t p0 = load32(planes[d] + c), p1 = load32(planes[d] + c + 2);
        (void)__usub16(p0, b0);
        b0 = __sel(b0, p0);
        d0 = __sel(d0, dv);
        (void)__usub16(p1, b1);
        b1 = __sel(b1, p1);
        d1 = __sel(d1, dv);
      }
      store32(best_cost + c, b0);
      store32(best_cost + c + 2, b1);
      store32(best_d + c, narrow(d0, d1));
    }
    return c;
  }

  // The fold of plane d into the rear rows' running minima (sad.hpp's
  // fold_into_rear_rows), two columns a step. (Four a step, or the row in
  // two passes, keeps more row pointers live than the core's 13 registers
  // hold, and the spills cost more than they save.)
  static int fold(const std::uint16_t* x, std::uint16_t* best, std::uint16_t* plus, std::uint16_t* minus,
                  std::uint16_t* prev, std::uint8_t* bd, std::uint8_t* need, int d, int c, int n) noexcept {
    using namespace dsp_ops;
    const std::uint32_t dv = static_cast<std::uint32_t>(d) * lanes_one;
    for (; c + 2 <= n; c += 2) {
      const std::uint32_t xv = load32(x + c);
      (void)__usub16(load_bytes2(need + c), lanes_one);  // GE: need != 0
      store32(minus + c, __sel(xv, load32(minus + c)));
      const std::uint32_t b = load32(best + c);
      (void)__usub16(b, xv);  // GE: x <= best, lower
      store32(plus + c, __sel(load32(prev + c), load32(plus + c)));
      store32(best + c, __sel(xv, b));
      store_bytes2(bd + c, __sel(dv, load_bytes2(bd + c)));
      store_bytes2(need + c, __sel(lanes_one, 0));
      store32(prev + c, xv);
    }
    return c;
  }

  // The first contribution to a rear row: its state starts from plane d.
  static int fold_first(const std::uint16_t* x, std::uint16_t* best, std::uint16_t* plus, std::uint16_t* minus,
                        std::uint16_t* prev, std::uint8_t* bd, std::uint8_t* need, int d, int c, int n) noexcept {
    using namespace dsp_ops;
    const std::uint32_t none = 0xFFFFFFFFu;  // sad_detail::cost_none in both lanes
    const std::uint32_t dv = static_cast<std::uint32_t>(d) * 0x01010101u;
    for (; c + 4 <= n; c += 4) {
      const std::uint32_t x0 = load32(x + c), x1 = load32(x + c + 2);
      store32(best + c, x0);
      store32(best + c + 2, x1);
      store32(prev + c, x0);
      store32(prev + c + 2, x1);
      store32(plus + c, none);
      store32(plus + c + 2, none);
      store32(minus + c, none);
      store32(minus + c + 2, none);
      store32(bd + c, dv);
      store32(need + c, 0x01010101u);
    }
    return c;
  }

  // The reverse minimum from the ring of cost planes (DspCostRing below):
  // the lowest of planes[dmax..0][c] (the lowest d on ties: scanning down,
  // x <= best replaces), four columns in two words kept in registers across
  // the planes, so a plane costs a load and three instructions per word
  // against the fold's six loads and stores. Only the minimum and its d are
  // carried; the neighbours planes[d -+ 1][c] are read once at the end, by
  // their index, which two lanes a word make cheaper than carrying them.
  static int rear_fold(const std::uint16_t* const* planes, int dmax, std::uint16_t* best, std::uint16_t* plus,
                       std::uint16_t* minus, std::uint8_t* bd, int c, int n) noexcept {
    using namespace dsp_ops;
    for (; c + 4 <= n; c += 4) {
      std::uint32_t b0 = load32(planes[dmax] + c), b1 = load32(planes[dmax] + c + 2);
      std::uint32_t dv = static_cast<std::uint32_t>(dmax) * lanes_one, d0 = dv, d1 = dv;
      const std::uint16_t* const* pp = planes + dmax;
      while (dv != 0) {  // d = dmax - 1 .. 0; the counter is d in both lanes
        dv -= lanes_one;
        const std::uint16_t* p = *--pp + c;
        const std::uint32_t x0 = load32(p), x1 = load32(p + 2);
        (void)__usub16(b0, x0);  // GE: x <= best
        b0 = __sel(x0, b0);
        d0 = __sel(dv, d0);
        (void)__usub16(b1, x1);
        b1 = __sel(x1, b1);
        d1 = __sel(dv, d1);
      }
      store32(best + c, b0);
      store32(best + c + 2, b1);
      store32(bd + c, narrow(d0, d1));
      const std::uint32_t lanes[4] = {d0 & 0xFFFFu, d0 >> 16, d1 & 0xFFFFu, d1 >> 16};
      for (int l = 0; l < 4; ++l) {
        const int k = static_cast<int>(lanes[l]);
        const std::uint16_t* const* q = planes + k;
        plus[c + l] = k < dmax ? q[1][c + l] : cost_none;
        minus[c + l] = q[k > 0 ? -1 : 0][c + l];  // only read where k > 0
      }
    }
    return c;
  }
};

// Dsp with the ring of cost planes (SadMatcher's cost_ring): the reverse
// minimum in registers (rear_fold above) for 2 W D (D + 2) + 14 W bytes
// against the fold's 16 W D + 7 W (118,000 against 52,600 at the reference
// configuration). The firmware uses it; Dsp, the default, keeps the fold,
// whose memory stays small for wide disparity ranges.
struct DspCostRing : Dsp {
  static constexpr bool rear_cost_ring = true;
};

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
