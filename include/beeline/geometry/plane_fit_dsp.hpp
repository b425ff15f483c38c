// Cortex-M DSP-extension backend of the plane fit's accumulation pass
// (geometry/plane_fit.hpp), for Cortex-M4/M7: one row's sums, two columns a
// step, one 16-bit half of a word per column (the int16 rows loaded as
// words). The same contract as the SSE2 and NEON backends.
//   mask     no GE flags: a column is dropped when its d is negative (the
//            halfword's sign bit, (d2 >> 15) & 0x00010001) or, guarded, when
//            col_q4[c] < min_col ((col - min_col) >> 31, exact within the
//            +-2^21 the caller guarantees); the drop bits times 0xFFFF clear
//            the dropped halves of s, c and d (BIC).
//   n, S, C, Dk   __smlad(x, 0x00010001, acc): the two halves added into int32.
//   SS, SC, CC, DS, DC, DD   __smlald(x, y, acc): x0 y0 + x1 y1 added into
//            int64, the products signed 16 x 16 as the specification's int32
//            ones (d >= 0 once masked, so DD's halves are the same numbers).
// The sums are exact, so they equal the scalar code's whatever the order:
// bit-exact (tests/plane_fit_simd_test.cpp, run on the boards by tests/mcu).
// An odd last column is left to the scalar code.
//
// Compiled when the compiler targets the DSP extension (BEELINE_HAVE_DSP_BACKEND,
// core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstdint>

#include "beeline/core/dsp.hpp"
#include "beeline/core/target.hpp"
#include "beeline/geometry/plane_fit_row.hpp"

#if BEELINE_HAVE_DSP_BACKEND
#include <arm_acle.h>

namespace beeline {
namespace plane_fit_backend {
namespace dsp_ops {

// Two int16 columns as one word.
inline std::int32_t load2(const std::int16_t* p) noexcept { return static_cast<std::int32_t>(dsp::load32(p)); }

template <bool Predicted>
inline int row(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs, const std::int32_t* col_q4,
               std::int32_t min_col, int width, RowSums& out) noexcept {
  constexpr std::int32_t ones = 0x00010001;
  std::int32_t n = 0, s = 0, c = 0, dk = 0;
  std::int64_t ss = 0, sc = 0, cc = 0, ds = 0, dc = 0, dd = 0;
  const int end = width & ~1;
  for (int x = 0; x < end; x += 2) {
    const std::int32_t d2 = load2(d + x);
    std::uint32_t drop = (static_cast<std::uint32_t>(d2) >> 15) & 0x00010001u;  // the halves' sign bits
    if (Predicted) {
      drop |= static_cast<std::uint32_t>(col_q4[x] - min_col) >> 31;
      drop |= (static_cast<std::uint32_t>(col_q4[x + 1] - min_col) >> 31) << 16;
    }
    const std::uint32_t keep = ~(drop * 0xFFFFu);  // 0xFFFF in the kept halves
    const std::int32_t dm = static_cast<std::int32_t>(static_cast<std::uint32_t>(d2) & keep);
    const std::int32_t sm = static_cast<std::int32_t>(static_cast<std::uint32_t>(load2(sn + x)) & keep);
    const std::int32_t cm = static_cast<std::int32_t>(static_cast<std::uint32_t>(load2(cs + x)) & keep);
    n = __smlad(static_cast<std::int32_t>(keep & 0x00010001u), ones, n);
    s = __smlad(sm, ones, s);
    c = __smlad(cm, ones, c);
    dk = __smlad(dm, ones, dk);
    ss = __smlald(sm, sm, ss);
    sc = __smlald(sm, cm, sc);
    cc = __smlald(cm, cm, cc);
    ds = __smlald(dm, sm, ds);
    dc = __smlald(dm, cm, dc);
    dd = __smlald(dm, dm, dd);
  }
  out.n += n;
  out.s += s;
  out.c += c;
  out.d += dk;
  out.ss += ss;
  out.sc += sc;
  out.cc += cc;
  out.ds += ds;
  out.dc += dc;
  out.dd += dd;
  return end;
}

}  // namespace dsp_ops

struct Dsp {
  static constexpr Target target = Target::dsp;

  // The sums of columns [0, returned) of a row of `width` <= 4096 columns
  // added to out: every valid pixel (d >= 0).
  static int row(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14, int width,
                 RowSums& out) noexcept {
    return dsp_ops::row<false>(d, sin_q14, cos_q14, nullptr, 0, width, out);
  }

  // The same for the valid pixels with col_q4[c] >= min_col (|both| <= 2^21).
  static int row_predicted(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14,
                           const std::int32_t* col_q4, std::int32_t min_col, int width, RowSums& out) noexcept {
    return dsp_ops::row<true>(d, sin_q14, cos_q14, col_q4, min_col, width, out);
  }
};

}  // namespace plane_fit_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
