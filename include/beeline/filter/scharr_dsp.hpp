// Cortex-M DSP-extension backend of the Scharr kernel (filter/scharr.hpp),
// for Cortex-M4/M7: the interior columns of one output row along Axis::y
// (the matching axis, the firmware's filter), 4 columns a step. Per step,
// two word loads (the rows above and below) give the column differences
// d = below - above as signed 16-bit pairs, e = (d0, d2) and o = (d1, d3)
// (__uxtb16, __ssub16); the outer terms s(x) = d(x - 1) + d(x + 1) are two
// halfword packs and an __sadd16 for each pair, with d(x - 1) from the step
// before and d(x + 4) from the step after, so each difference is formed
// once; then g = 3 s + 10 d is one __smlad of the pair (s, d) with (3, 10),
// whose accumulator adds the 8-bit output's rounding and its 128 << shift
// ((g + r + (128 << shift)) >> shift is the specification's
// 128 + ((g + r) >> shift)), and __usat(v, 8) is its clamp to 0..255.
// |s| <= 510 and |d| <= 255: the products fit, as in the specification.
// Axis::x is left to the scalar code (the call returns 1). Bit-exact with the
// specification (tests/scharr_simd_test.cpp, run on the boards by tests/mcu
// and on ARMv7-A, which has the same instructions).
//
// Compiled when the compiler targets the DSP extension (BEELINE_HAVE_DSP_BACKEND,
// core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstdint>

#include "beeline/core/dsp.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_DSP_BACKEND
#include <arm_acle.h>

namespace beeline {
namespace scharr_backend {
namespace dsp_ops {

// d = below - above at columns x .. x + 3: e = (d0, d2), o = (d1, d3).
inline void differences(const std::uint8_t* a, const std::uint8_t* b, int x, std::uint32_t& e,
                        std::uint32_t& o) noexcept {
  const std::uint32_t wa = dsp::load32(a + x), wb = dsp::load32(b + x);
  e = __ssub16(__uxtb16(wb), __uxtb16(wa));
  o = __ssub16(dsp::uxtb16_ror8(wb), dsp::uxtb16_ror8(wa));
}

// The (s, d) pairs of columns x .. x + 3 from e, o, the step before's o
// (d(x - 1) in its upper half) and the next step's e (d(x + 4) in its lower).
struct Pairs {
  std::uint32_t p[4];
};
inline Pairs pairs(std::uint32_t e, std::uint32_t o, std::uint32_t prev_o, std::uint32_t next_e) noexcept {
  // (d(x-1), d(x+1)) + (d(x+1), d(x+3)): s of columns x and x + 2.
  const std::uint32_t se = __sadd16(dsp::pkhtb(o << 16, prev_o), o);
  // (d(x), d(x+2)) + (d(x+2), d(x+4)): s of columns x + 1 and x + 3.
  const std::uint32_t so = __sadd16(e, dsp::pkhtb(next_e << 16, e));
  return {{dsp::pkhbt(se, e), dsp::pkhbt(so, o), dsp::pkhtb(e, se), dsp::pkhtb(o, so)}};
}

constexpr std::uint32_t weights = 3u | 10u << 16;  // 3 s + 10 d

// Runs emit(x, pairs) over the columns [1, returned) in steps of 4; each
// step's last load reads up to column x + 7 <= width - 1.
template <typename Emit>
inline int row_steps(const std::uint8_t* a, const std::uint8_t* b, int width, Emit emit) noexcept {
  if (width < 9) return 1;
  // d(0), in the upper half, as a step before would leave it.
  std::uint32_t prev_o = static_cast<std::uint32_t>(int{b[0]} - int{a[0]}) << 16;
  std::uint32_t e, o;
  differences(a, b, 1, e, o);
  int x = 1;
  for (; x + 8 <= width; x += 4) {
    std::uint32_t ne, no;
    differences(a, b, x + 4, ne, no);
    emit(x, pairs(e, o, prev_o, ne));
    prev_o = o;
    e = ne;
    o = no;
  }
  return x;
}

}  // namespace dsp_ops

struct Dsp {
  static constexpr Target target = Target::dsp;

  static int row_s16(const std::uint8_t* a, const std::uint8_t*, const std::uint8_t* b, int width, Axis axis,
                     std::int16_t* out) noexcept {
    if (axis != Axis::y) return 1;
    return dsp_ops::row_steps(a, b, width, [out](int x, const dsp_ops::Pairs& q) noexcept {
      const std::uint32_t g0 = static_cast<std::uint32_t>(__smuad(q.p[0], dsp_ops::weights));
      const std::uint32_t g1 = static_cast<std::uint32_t>(__smuad(q.p[1], dsp_ops::weights));
      const std::uint32_t g2 = static_cast<std::uint32_t>(__smuad(q.p[2], dsp_ops::weights));
      const std::uint32_t g3 = static_cast<std::uint32_t>(__smuad(q.p[3], dsp_ops::weights));
      dsp::store32(out + x, dsp::pkhbt(g0, g1));
      dsp::store32(out + x + 2, dsp::pkhbt(g2, g3));
    });
  }

  static int row_u8(const std::uint8_t* a, const std::uint8_t*, const std::uint8_t* b, int width, Axis axis,
                    int shift, std::uint8_t* out) noexcept {
    if (axis != Axis::y) return 1;
    const std::int32_t bias = (shift > 0 ? 1 << (shift - 1) : 0) + (128 << shift);
    return dsp_ops::row_steps(a, b, width, [out, shift, bias](int x, const dsp_ops::Pairs& q) noexcept {
      // >> on a negative int is arithmetic, as in the specification.
      const auto v = [&](std::uint32_t p) noexcept {
        return static_cast<std::uint32_t>(__usat(__smlad(p, dsp_ops::weights, bias) >> shift, 8));
      };
      dsp::store32(out + x, v(q.p[0]) | v(q.p[1]) << 8 | v(q.p[2]) << 16 | v(q.p[3]) << 24);
    });
  }
};

}  // namespace scharr_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
