// Cortex-M DSP-extension backend of the remap kernel (remap/remap.hpp), for
// Cortex-M4/M7: runs of pixels with the same code (remap_runs.hpp), one pixel
// at a time. The gain is in the per-tap arithmetic and in leaving the
// specification's per-pixel code checks to the run walk: 25 instructions for
// a one-tap pixel, about 70 in the specification's loop (two pixels a step
// spill registers and cost more). Per tap, from two word loads of the 6-byte
// tap, xy = x | y << 16 and yw = y | fx << 16 | fy << 24:
//   check   __uqsub16(xy, xmax | ymax << 16) | __uqsub8(yw, 0x8080FFFF) is
//           zero iff x, y are inside the raw image and fx, fy <= 128; else
//           false before anything is read from the raw image;
//   offset  __smuad(xy, 1 | stride << 16) = x + y stride (the halves are
//           signed: frame_ok keeps the raw image's sizes and stride under 2^15);
//   pixels  two 16-bit loads, p00 p01 and p10 p11, joined in one word and
//           split by __uxtb16 into e = p00 | p10 << 16, o = p01 | p11 << 16;
//   weights wy = (128 - fy) | fy << 16 = fy 0xFFFF + 128, wo = fx wy and
//           we = 128 wy - wo: (128-fx)(128-fy) | (128-fx) fy << 16 and
//           fx (128-fy) | fx fy << 16, each <= 16384, so no half carries;
//   value   __smlad(e, we, __smlad(o, wo, sum)): p00 w00 + p10 w10 + p01 w01 +
//           p11 w11, the specification's factored form multiplied out: the
//           same integer (exact; the pixel's sum stays below 2^28).
// The sum starts at the rounding term and is shifted as the specification
// does. Bit-exact with it (tests/remap_simd_test.cpp, run on the boards by
// tests/mcu); every case this code does not take is handed back to it
// (remap_runs.hpp).
//
// Compiled when the compiler targets the DSP extension (BEELINE_HAVE_DSP_BACKEND,
// core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/dsp.hpp"
#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/remap_runs.hpp"
#include "beeline/remap/table.hpp"

#if BEELINE_HAVE_DSP_BACKEND
#include <arm_acle.h>

namespace beeline {
namespace remap_backend {
struct DspKernel {
  static constexpr int lanes = 1;

  // The offset's signed 16-bit halves: x, y and the stride below 2^15.
  static bool frame_ok(const ImageView<const std::uint8_t>& raw) noexcept {
    return raw.width <= 0x7FFF && raw.height <= 0x7FFF && raw.stride <= 0x7FFF;
  }

  struct Frame {
    std::uint32_t lim;  // xmax | ymax << 16
    std::int32_t sc;    // 1 | stride << 16
    const std::uint8_t* r0;
    const std::uint8_t* r1;
  };

  // sum += the value of tap q; false, before reading the raw image, if the
  // tap is outside it or has a weight above 128.
  static bool add_tap(const RemapTap* q, const Frame& f, std::int32_t& sum) noexcept {
    using dsp::load16;
    using dsp::load32;
    const std::uint32_t xy = load32(q);
    const std::uint32_t yw = load32(reinterpret_cast<const std::uint8_t*>(q) + 2);
    if ((__uqsub16(xy, f.lim) | __uqsub8(yw, 0x8080FFFFu)) != 0) return false;
    const std::int32_t off = __smuad(static_cast<std::int32_t>(xy), f.sc);
    const std::uint32_t px = load16(f.r0 + off) | (load16(f.r1 + off) << 16);  // p00 p01 p10 p11
    const std::uint32_t e = __uxtb16(px);
    const std::uint32_t o = dsp::uxtb16_ror8(px);
    const std::uint32_t fx = (yw >> 16) & 0xFFu;
    const std::uint32_t wy = (yw >> 24) * 0xFFFFu + static_cast<std::uint32_t>(remap_one);
    const std::uint32_t wo = fx * wy;
    const std::uint32_t we = (wy << remap_frac_bits) - wo;
    sum = __smlad(static_cast<std::int32_t>(o), static_cast<std::int32_t>(wo), sum);
    sum = __smlad(static_cast<std::int32_t>(e), static_cast<std::int32_t>(we), sum);
    return true;
  }

  // npx >= 1 pixels of 2^L taps each, taps in pixel order from `tap`.
  template <int L>
  static bool run(const RemapTap* tap, int npx, std::uint8_t* dst, const RemapFrame& rf) noexcept {
    constexpr int n = 1 << L;
    constexpr std::int32_t round = 1 << (2 * remap_frac_bits - 1 + L);
    constexpr int shift = 2 * remap_frac_bits + L;
    const Frame f{rf.xmax | (rf.ymax << 16), static_cast<std::int32_t>(1u | (static_cast<std::uint32_t>(rf.stride) << 16)),
                  rf.raw, rf.raw + rf.stride};
    for (int c = 0; c < npx; ++c) {
      std::int32_t sum = round;
      for (int i = 0; i < n; ++i, ++tap)
        if (!add_tap(tap, f, sum)) return false;
      dst[c] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(sum) >> shift);
    }
    return true;
  }
};

struct Dsp {
  static constexpr Target target = Target::dsp;
  static bool row(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                  int k) noexcept {
    return remap_row_runs<DspKernel>(t, raw, dst, k);
  }
  // Packed tables: the scalar kernel (remap_packed_rows).
  static bool packed_row(const PackedRemapTableView&, const std::uint8_t*, std::uint8_t*, int) noexcept {
    return false;
  }
};

}  // namespace remap_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
