// NEON backend of the remap kernel (remap/remap.hpp), for AArch64 and
// ARMv7-A (-mfpu=neon): runs of pixels with the same code (remap_runs.hpp),
// 8 pixels at a time, their taps in blocks of 8 consecutive ones. Per block:
//   - one vld3 splits the 8 taps into x, y and fx | fy << 8;
//   - x, y and the weights are checked (raw image, <= 128) before anything
//     is read from the raw image;
//   - each tap's byte pairs p00 p01 and p10 p11 are read with two 16-bit
//     loads (offsets y stride + x in 32-bit lanes) and split into bytes;
//   - h0 = p00 (128 - fx) + p01 fx, h1 = p10 (128 - fx) + p11 fx in 16 bits
//     (<= 32640), v = h0 (128 - fy) + h1 fy in 32 bits: the specification's
//     factored form, so the same integer.
// The taps' values are added pairwise into the pixels' sums and rounded as
// the specification does. Bit-exact with it (tests/remap_simd_test.cpp);
// every case the vector code does not take is handed back to it
// (remap_runs.hpp), also a raw stride above 65535.
//
// Only intrinsics common to both architectures, but for the pairwise add and
// the any-lane test. Compiled when the compiler targets NEON (__ARM_NEON):
// BEELINE_HAVE_NEON_BACKEND (core/target.hpp). Elsewhere this header is empty.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/remap_runs.hpp"
#include "beeline/remap/table.hpp"

#if BEELINE_HAVE_NEON_BACKEND
#include <arm_neon.h>

namespace beeline {
namespace remap_backend {
namespace neon_ops {

// [a0 + a1, a2 + a3, b0 + b1, b2 + b3]
inline uint32x4_t padd(uint32x4_t a, uint32x4_t b) {
#if defined(__aarch64__)
  return vpaddq_u32(a, b);
#else
  return vcombine_u32(vpadd_u32(vget_low_u32(a), vget_high_u32(a)), vpadd_u32(vget_low_u32(b), vget_high_u32(b)));
#endif
}

inline bool any(uint16x8_t m) {
#if defined(__aarch64__)
  return vmaxvq_u16(m) != 0;
#else
  const uint32x2_t h = vorr_u32(vget_low_u32(vreinterpretq_u32_u16(m)), vget_high_u32(vreinterpretq_u32_u16(m)));
  return vget_lane_u32(vpmax_u32(h, h), 0) != 0;
#endif
}

inline std::uint16_t load_u16(const std::uint8_t* p) {
  std::uint16_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <int J>
inline void gather(const std::uint8_t* r0, const std::uint8_t* r1, std::uint32_t off,
                                      uint16x8_t& a, uint16x8_t& b) {
  a = vsetq_lane_u16(load_u16(r0 + off), a, J);
  b = vsetq_lane_u16(load_u16(r1 + off), b, J);
}

struct Consts {
  uint16x8_t xmax, ymax;
  uint8x16_t one;  // 128 as bytes
  uint8x8_t one8;
};

// The values v of the 8 taps from q (taps 0..3 in lo, 4..7 in hi); false
// (nothing read from the raw image) if one is outside it or has a weight above 128.
// Always inlined: g++ 12 otherwise calls it out of line once the packed
// kernel is in the same unit, 11 % more instructions on AArch64.
inline __attribute__((always_inline)) bool block(const RemapTap* q, const RemapFrame& f, const Consts& k, uint32x4_t& lo, uint32x4_t& hi) {
  const uint16x8x3_t t = vld3q_u16(reinterpret_cast<const std::uint16_t*>(q));
  const uint16x8_t bad = vorrq_u16(vorrq_u16(vcgtq_u16(t.val[0], k.xmax), vcgtq_u16(t.val[1], k.ymax)),
                                   vreinterpretq_u16_u8(vcgtq_u8(vreinterpretq_u8_u16(t.val[2]), k.one)));
  if (any(bad)) return false;
  const uint16x8_t x = t.val[0], y = t.val[1];
  const auto stride = static_cast<std::uint16_t>(f.stride);
  const uint32x4_t off_lo = vmlal_n_u16(vmovl_u16(vget_low_u16(x)), vget_low_u16(y), stride);
  const uint32x4_t off_hi = vmlal_n_u16(vmovl_u16(vget_high_u16(x)), vget_high_u16(y), stride);
  const std::uint8_t* r0 = f.raw;
  const std::uint8_t* r1 = f.raw + f.stride;
  uint16x8_t a = vdupq_n_u16(0), b = vdupq_n_u16(0);
  gather<0>(r0, r1, vgetq_lane_u32(off_lo, 0), a, b);
  gather<1>(r0, r1, vgetq_lane_u32(off_lo, 1), a, b);
  gather<2>(r0, r1, vgetq_lane_u32(off_lo, 2), a, b);
  gather<3>(r0, r1, vgetq_lane_u32(off_lo, 3), a, b);
  gather<4>(r0, r1, vgetq_lane_u32(off_hi, 0), a, b);
  gather<5>(r0, r1, vgetq_lane_u32(off_hi, 1), a, b);
  gather<6>(r0, r1, vgetq_lane_u32(off_hi, 2), a, b);
  gather<7>(r0, r1, vgetq_lane_u32(off_hi, 3), a, b);
  // [p00 x8, p10 x8] and [p01 x8, p11 x8]
  const uint8x16x2_t p = vuzpq_u8(vreinterpretq_u8_u16(a), vreinterpretq_u8_u16(b));
  const uint8x8_t fx = vmovn_u16(t.val[2]);
  const uint8x8_t fy = vshrn_n_u16(t.val[2], 8);
  const uint8x8_t wx0 = vsub_u8(k.one8, fx);
  const uint16x8_t h0 = vmlal_u8(vmull_u8(vget_low_u8(p.val[0]), wx0), vget_low_u8(p.val[1]), fx);
  const uint16x8_t h1 = vmlal_u8(vmull_u8(vget_high_u8(p.val[0]), wx0), vget_high_u8(p.val[1]), fx);
  const uint16x8_t wy0 = vsubl_u8(k.one8, fy);
  const uint16x8_t wy1 = vmovl_u8(fy);
  lo = vmlal_u16(vmull_u16(vget_low_u16(h0), vget_low_u16(wy0)), vget_low_u16(h1), vget_low_u16(wy1));
  hi = vmlal_u16(vmull_u16(vget_high_u16(h0), vget_high_u16(wy0)), vget_high_u16(h1), vget_high_u16(wy1));
  return true;
}

// Packed tables (packed_table.hpp): whether tap vectors [p, end) all have
// offsets <= omax and weights <= 128.
inline bool packed_vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                              std::uint32_t omax) {
  const uint32x4_t lim = vdupq_n_u32(omax);
  const uint8x16_t w128 = vdupq_n_u8(static_cast<std::uint8_t>(remap_one));
  uint16x8_t bad = vdupq_n_u16(0);
  for (std::uint32_t v = p; v < end; ++v) {
    const std::uint32_t* o = t.offset + static_cast<std::size_t>(v) * remap_packed_lanes;
    const uint32x4_t b32 = vorrq_u32(vcgtq_u32(vld1q_u32(o), lim), vcgtq_u32(vld1q_u32(o + 4), lim));
    const uint8x16_t w = vreinterpretq_u8_u16(vld1q_u16(t.weight + static_cast<std::size_t>(v) * remap_packed_lanes));
    bad = vorrq_u16(bad, vorrq_u16(vreinterpretq_u16_u32(b32), vreinterpretq_u16_u8(vcgtq_u8(w, w128))));
  }
  return !any(bad);
}

// A group of 2^l packed tap vectors (checked) into its 8 pixels: per tap
// vector, the lanes' byte pairs at their offsets, then the arithmetic of
// block(); unmapped lanes (mask bit clear) are zeroed.
inline void packed_group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                         const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) {
  const uint8x8_t one8 = vdup_n_u8(static_cast<std::uint8_t>(remap_one));
  uint32x4_t s_lo = vdupq_n_u32(0), s_hi = vdupq_n_u32(0);
  for (std::uint32_t i = 0, nv = 1u << l; i < nv; ++i, o += remap_packed_lanes, w += remap_packed_lanes) {
    uint16x8_t a = vdupq_n_u16(0), b = vdupq_n_u16(0);
    gather<0>(r0, r1, o[0], a, b);
    gather<1>(r0, r1, o[1], a, b);
    gather<2>(r0, r1, o[2], a, b);
    gather<3>(r0, r1, o[3], a, b);
    gather<4>(r0, r1, o[4], a, b);
    gather<5>(r0, r1, o[5], a, b);
    gather<6>(r0, r1, o[6], a, b);
    gather<7>(r0, r1, o[7], a, b);
    const uint16x8_t wf = vld1q_u16(w);
    const uint8x16x2_t pp = vuzpq_u8(vreinterpretq_u8_u16(a), vreinterpretq_u8_u16(b));
    const uint8x8_t fx = vmovn_u16(wf);
    const uint8x8_t fy = vshrn_n_u16(wf, 8);
    const uint8x8_t wx0 = vsub_u8(one8, fx);
    const uint16x8_t h0 = vmlal_u8(vmull_u8(vget_low_u8(pp.val[0]), wx0), vget_low_u8(pp.val[1]), fx);
    const uint16x8_t h1 = vmlal_u8(vmull_u8(vget_high_u8(pp.val[0]), wx0), vget_high_u8(pp.val[1]), fx);
    const uint16x8_t wy0 = vsubl_u8(one8, fy);
    const uint16x8_t wy1 = vmovl_u8(fy);
    s_lo = vmlal_u16(vmlal_u16(s_lo, vget_low_u16(h0), vget_low_u16(wy0)), vget_low_u16(h1), vget_low_u16(wy1));
    s_hi = vmlal_u16(vmlal_u16(s_hi, vget_high_u16(h0), vget_high_u16(wy0)), vget_high_u16(h1), vget_high_u16(wy1));
  }
  const int32x4_t shift = vdupq_n_s32(-(2 * remap_frac_bits + l));
  const uint32x4_t round = vdupq_n_u32(1u << (2 * remap_frac_bits - 1 + l));
  const uint16x8_t v16 = vcombine_u16(vmovn_u32(vshlq_u32(vaddq_u32(s_lo, round), shift)),
                                      vmovn_u32(vshlq_u32(vaddq_u32(s_hi, round), shift)));
  const uint8x8_t mapped = vtst_u8(vdup_n_u8(mask), vcreate_u8(0x8040201008040201ull));
  vst1_u8(px, vand_u8(vmovn_u16(v16), mapped));  // each <= 255
}

}  // namespace neon_ops

struct NeonKernel {
  static constexpr int lanes = 8;

  // 16-bit strides for the offset arithmetic; offsets in 32 bits.
  static bool frame_ok(const ImageView<const std::uint8_t>& raw) noexcept {
    return raw.stride <= 0xFFFF &&
           static_cast<std::uint64_t>(raw.height - 1) * static_cast<std::uint64_t>(raw.stride) +
                   static_cast<std::uint64_t>(raw.width) <=
               0xFFFFFFFFu;
  }

  // npx >= 8 pixels of 2^L taps each, taps in pixel order from `tap`.
  template <int L>
  static bool run(const RemapTap* tap, int npx, std::uint8_t* dst, const RemapFrame& f) noexcept {
    using namespace neon_ops;
    constexpr int n = 1 << L;
    const Consts k{vdupq_n_u16(static_cast<std::uint16_t>(f.xmax < 0xFFFFu ? f.xmax : 0xFFFFu)),
                   vdupq_n_u16(static_cast<std::uint16_t>(f.ymax < 0xFFFFu ? f.ymax : 0xFFFFu)),
                   vdupq_n_u8(static_cast<std::uint8_t>(remap_one)), vdup_n_u8(static_cast<std::uint8_t>(remap_one))};
    const uint32x4_t round = vdupq_n_u32(1u << (2 * remap_frac_bits - 1 + L));
    for (int g = 0;; g += lanes) {
      if (g > npx - lanes) g = npx - lanes;  // the last group overlaps the one before
      const RemapTap* q = tap + static_cast<std::ptrdiff_t>(g) * n;
      uint32x4_t s_lo, s_hi;  // the 8 pixels' sums
      if constexpr (L == 0) {
        if (!block(q, f, k, s_lo, s_hi)) return false;
      } else if constexpr (L == 1) {
        uint32x4_t a0, a1, b0, b1;
        if (!block(q, f, k, a0, a1) || !block(q + 8, f, k, b0, b1)) return false;
        s_lo = padd(a0, a1);
        s_hi = padd(b0, b1);
      } else if constexpr (L == 2) {
        uint32x4_t a0, a1, b0, b1, c0, c1, d0, d1;
        if (!block(q, f, k, a0, a1) || !block(q + 8, f, k, b0, b1) || !block(q + 16, f, k, c0, c1) ||
            !block(q + 24, f, k, d0, d1))
          return false;
        s_lo = padd(padd(a0, a1), padd(b0, b1));
        s_hi = padd(padd(c0, c1), padd(d0, d1));
      } else {
        constexpr int per_pixel = n / 8;  // blocks
        uint32x4_t w[8], a0, a1;
        for (int j = 0; j < 8; ++j) {
          w[j] = vdupq_n_u32(0);
          for (int b = 0; b < per_pixel; ++b) {
            if (!block(q + 8 * (j * per_pixel + b), f, k, a0, a1)) return false;
            w[j] = vaddq_u32(w[j], vaddq_u32(a0, a1));
          }
        }
        s_lo = padd(padd(w[0], w[1]), padd(w[2], w[3]));
        s_hi = padd(padd(w[4], w[5]), padd(w[6], w[7]));
      }
      const uint16x8_t px = vcombine_u16(vmovn_u32(vshrq_n_u32(vaddq_u32(s_lo, round), 2 * remap_frac_bits + L)),
                                         vmovn_u32(vshrq_n_u32(vaddq_u32(s_hi, round), 2 * remap_frac_bits + L)));
      vst1_u8(dst + g, vmovn_u16(px));  // each <= 255
      if (g + lanes >= npx) return true;
    }
  }
};

struct NeonPackedKernel {
  static bool vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                         std::uint32_t omax) noexcept {
    return neon_ops::packed_vectors_ok(t, p, end, omax);
  }
  static void group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                    const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) noexcept {
    neon_ops::packed_group(o, w, l, mask, r0, r1, px);
  }
};

struct Neon {
  static constexpr Target target = Target::neon;
  static bool row(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                  int k) noexcept {
    return remap_row_runs<NeonKernel>(t, raw, dst, k);
  }
  static bool packed_row(const PackedRemapTableView& t, const std::uint8_t* raw, std::uint8_t* dst, int k) noexcept {
    return remap_packed_row<NeonPackedKernel>(t, raw, dst, k);
  }
};

}  // namespace remap_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_NEON_BACKEND
