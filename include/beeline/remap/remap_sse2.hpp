// SSE2 backend of the remap kernel (remap/remap.hpp): runs of pixels with the
// same code (remap_runs.hpp), 8 pixels at a time, one 16-bit lane per pixel.
// For tap i of the 8 pixels, each lane gathers its tap's two byte pairs
// (p00 p01 and p10 p11, one 16-bit load each) and its weights (fx fy, one
// 16-bit load) and computes, with weights <= 128 (checked),
//   h0 = p00 (128 - fx) + p01 fx,  h1 = p10 (128 - fx) + p11 fx    (<= 32640, 16 bits)
//   v  = h0 (128 - fy) + h1 fy                                      (pmaddwd, 32 bits)
// the specification's factored form, so the same integer; the lanes add up
// the pixel's taps and round as the specification does. Bit-exact with it
// (tests/remap_simd_test.cpp); every case the vector code does not take is
// handed back to it (remap_runs.hpp).
//
// Compiled on x86 with g++ or clang whatever the build's -m flags (function
// target attributes), so that the tests can run it beside the scalar code.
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

#if BEELINE_HAVE_X86_BACKENDS
#include <emmintrin.h>

#define BEELINE_REMAP_SSE2_FN inline __attribute__((target("sse2")))

namespace beeline {
namespace remap_backend {
namespace sse2_ops {

// 16 bits from p, as the short the 16-bit lane insertion takes.
BEELINE_REMAP_SSE2_FN short load_u16(const void* p) {
  std::uint16_t v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<short>(v);
}
BEELINE_REMAP_SSE2_FN __m128i load16(const void* p) { return _mm_loadu_si128(static_cast<const __m128i*>(p)); }

// Whether taps [0, count) are all inside the raw image with weights <= 128:
// 8 taps (48 bytes, three vectors) at a time, x and y against their limits
// as unsigned 16-bit words, fx and fy against 128 as unsigned bytes.
BEELINE_REMAP_SSE2_FN bool taps_ok(const RemapTap* tap, std::size_t count, const RemapFrame& f) {
  const auto xl = static_cast<short>(f.xmax < 0xFFFFu ? f.xmax : 0xFFFFu);
  const auto yl = static_cast<short>(f.ymax < 0xFFFFu ? f.ymax : 0xFFFFu);
  const short ff = -1;                             // a word nothing exceeds
  const char b = static_cast<char>(remap_one), o = static_cast<char>(-1);
  // Words x y f x y f x y | f x y f x y f x | y f x y f x y f
  const __m128i lw0 = _mm_setr_epi16(xl, yl, ff, xl, yl, ff, xl, yl);
  const __m128i lw1 = _mm_setr_epi16(ff, xl, yl, ff, xl, yl, ff, xl);
  const __m128i lw2 = _mm_setr_epi16(yl, ff, xl, yl, ff, xl, yl, ff);
  const __m128i lb0 = _mm_setr_epi8(o, o, o, o, b, b, o, o, o, o, b, b, o, o, o, o);
  const __m128i lb1 = _mm_setr_epi8(b, b, o, o, o, o, b, b, o, o, o, o, b, b, o, o);
  const __m128i lb2 = _mm_setr_epi8(o, o, b, b, o, o, o, o, b, b, o, o, o, o, b, b);
  __m128i bad = _mm_setzero_si128();
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m128i v0 = load16(tap + i), v1 = load16(reinterpret_cast<const std::uint8_t*>(tap + i) + 16),
                  v2 = load16(reinterpret_cast<const std::uint8_t*>(tap + i) + 32);
    bad = _mm_or_si128(bad, _mm_or_si128(_mm_subs_epu16(v0, lw0), _mm_subs_epu8(v0, lb0)));
    bad = _mm_or_si128(bad, _mm_or_si128(_mm_subs_epu16(v1, lw1), _mm_subs_epu8(v1, lb1)));
    bad = _mm_or_si128(bad, _mm_or_si128(_mm_subs_epu16(v2, lw2), _mm_subs_epu8(v2, lb2)));
  }
  if (_mm_movemask_epi8(_mm_cmpeq_epi8(bad, _mm_setzero_si128())) != 0xFFFF) return false;
  for (; i < count; ++i)
    if (tap[i].x > f.xmax || tap[i].y > f.ymax || tap[i].fx > remap_one || tap[i].fy > remap_one) return false;
  return true;
}

// Lane J of the pixel pair vectors a (row y) and b (row y + 1) and of the
// weight vector wf from tap `tap` (checked).
template <int J>
BEELINE_REMAP_SSE2_FN void gather(const RemapTap* tap, const std::uint8_t* r0, const std::uint8_t* r1,
                                  std::ptrdiff_t stride, __m128i& a, __m128i& b, __m128i& wf) {
  const std::ptrdiff_t off = static_cast<std::ptrdiff_t>(tap->y) * stride + tap->x;
  a = _mm_insert_epi16(a, load_u16(r0 + off), J);
  b = _mm_insert_epi16(b, load_u16(r1 + off), J);
  wf = _mm_insert_epi16(wf, load_u16(&tap->fx), J);
}

// One tap of 8 lanes added to their sums (lanes 0..3 in acc_lo, 4..7 in
// acc_hi): byte pairs a = p00 | p01 << 8 (row y) and b (row y + 1), weights
// wf = fx | fy << 8, each <= 128.
BEELINE_REMAP_SSE2_FN void accumulate(__m128i a, __m128i b, __m128i wf, __m128i& acc_lo, __m128i& acc_hi) {
  const __m128i lo8 = _mm_set1_epi16(0x00FF);
  const __m128i k128 = _mm_set1_epi16(remap_one);
  const __m128i fx = _mm_and_si128(wf, lo8), fy = _mm_srli_epi16(wf, 8);
  const __m128i wx0 = _mm_sub_epi16(k128, fx), wy0 = _mm_sub_epi16(k128, fy);
  const __m128i h0 =
      _mm_add_epi16(_mm_mullo_epi16(_mm_and_si128(a, lo8), wx0), _mm_mullo_epi16(_mm_srli_epi16(a, 8), fx));
  const __m128i h1 =
      _mm_add_epi16(_mm_mullo_epi16(_mm_and_si128(b, lo8), wx0), _mm_mullo_epi16(_mm_srli_epi16(b, 8), fx));
  acc_lo = _mm_add_epi32(acc_lo, _mm_madd_epi16(_mm_unpacklo_epi16(h0, h1), _mm_unpacklo_epi16(wy0, fy)));
  acc_hi = _mm_add_epi32(acc_hi, _mm_madd_epi16(_mm_unpackhi_epi16(h0, h1), _mm_unpackhi_epi16(wy0, fy)));
}

// Packed tables (packed_table.hpp): whether tap vectors [p, end) all have
// offsets <= omax (< 2^31) and weights <= 128.
BEELINE_REMAP_SSE2_FN bool packed_vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                                             std::uint32_t omax) {
  const __m128i sign = _mm_set1_epi32(static_cast<int>(0x80000000u));
  const __m128i lim = _mm_xor_si128(_mm_set1_epi32(static_cast<int>(omax)), sign);
  const __m128i w128 = _mm_set1_epi8(static_cast<char>(remap_one));
  __m128i bad = _mm_setzero_si128();
  for (std::uint32_t v = p; v < end; ++v) {
    const std::uint32_t* o = t.offset + static_cast<std::size_t>(v) * remap_packed_lanes;
    const __m128i o0 = _mm_xor_si128(load16(o), sign), o1 = _mm_xor_si128(load16(o + 4), sign);
    bad = _mm_or_si128(bad, _mm_or_si128(_mm_cmpgt_epi32(o0, lim), _mm_cmpgt_epi32(o1, lim)));
    bad = _mm_or_si128(bad, _mm_subs_epu8(load16(t.weight + static_cast<std::size_t>(v) * remap_packed_lanes), w128));
  }
  return _mm_movemask_epi8(_mm_cmpeq_epi8(bad, _mm_setzero_si128())) == 0xFFFF;
}

// The byte pairs of one packed tap vector's 8 lanes: a from row y, b from
// row y + 1, at offsets o[0..7] (checked).
BEELINE_REMAP_SSE2_FN void packed_gather(const std::uint32_t* o, const std::uint8_t* r0, const std::uint8_t* r1,
                                         __m128i& a, __m128i& b) {
  a = _mm_cvtsi32_si128(static_cast<std::uint16_t>(load_u16(r0 + o[0])));
  b = _mm_cvtsi32_si128(static_cast<std::uint16_t>(load_u16(r1 + o[0])));
  a = _mm_insert_epi16(a, load_u16(r0 + o[1]), 1);
  b = _mm_insert_epi16(b, load_u16(r1 + o[1]), 1);
  a = _mm_insert_epi16(a, load_u16(r0 + o[2]), 2);
  b = _mm_insert_epi16(b, load_u16(r1 + o[2]), 2);
  a = _mm_insert_epi16(a, load_u16(r0 + o[3]), 3);
  b = _mm_insert_epi16(b, load_u16(r1 + o[3]), 3);
  a = _mm_insert_epi16(a, load_u16(r0 + o[4]), 4);
  b = _mm_insert_epi16(b, load_u16(r1 + o[4]), 4);
  a = _mm_insert_epi16(a, load_u16(r0 + o[5]), 5);
  b = _mm_insert_epi16(b, load_u16(r1 + o[5]), 5);
  a = _mm_insert_epi16(a, load_u16(r0 + o[6]), 6);
  b = _mm_insert_epi16(b, load_u16(r1 + o[6]), 6);
  a = _mm_insert_epi16(a, load_u16(r0 + o[7]), 7);
  b = _mm_insert_epi16(b, load_u16(r1 + o[7]), 7);
}

// The 8 pixels of a group from its lanes' sums (lanes 0..3 in lo, 4..7 in
// hi): rounded and shifted as the specification does, unmapped lanes zeroed.
BEELINE_REMAP_SSE2_FN void packed_store(__m128i lo, __m128i hi, int l, std::uint8_t mask, std::uint8_t* px) {
  const __m128i bits = _mm_setr_epi16(1, 2, 4, 8, 16, 32, 64, 128);
  const __m128i round = _mm_set1_epi32(1 << (2 * remap_frac_bits - 1 + l));
  const __m128i shift = _mm_cvtsi32_si128(2 * remap_frac_bits + l);
  lo = _mm_srl_epi32(_mm_add_epi32(lo, round), shift);
  hi = _mm_srl_epi32(_mm_add_epi32(hi, round), shift);
  const __m128i mapped = _mm_cmpeq_epi16(_mm_and_si128(_mm_set1_epi16(mask), bits), bits);
  const __m128i v = _mm_and_si128(_mm_packs_epi32(lo, hi), mapped);  // each <= 255
  _mm_storel_epi64(reinterpret_cast<__m128i*>(px), _mm_packus_epi16(v, v));
}

// A group of 2^l packed tap vectors (checked) into its 8 pixels: per tap
// vector, the lanes' byte pairs at their offsets, then the arithmetic of
// Sse2Kernel::run; unmapped lanes (mask bit clear) are zeroed.
BEELINE_REMAP_SSE2_FN void packed_group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                                        const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) {
  __m128i acc_lo = _mm_setzero_si128(), acc_hi = _mm_setzero_si128();
  for (std::uint32_t i = 0, nv = 1u << l; i < nv; ++i, o += remap_packed_lanes, w += remap_packed_lanes) {
    __m128i a, b;
    packed_gather(o, r0, r1, a, b);
    accumulate(a, b, load16(w), acc_lo, acc_hi);
  }
  packed_store(acc_lo, acc_hi, l, mask, px);
}

}  // namespace sse2_ops

struct Sse2Kernel {
  static constexpr int lanes = 8;
  static bool frame_ok(const ImageView<const std::uint8_t>&) noexcept { return true; }

  // npx >= 8 pixels of 2^L taps each, taps in pixel order from `tap`.
  template <int L>
  BEELINE_REMAP_SSE2_FN static bool run(const RemapTap* tap, int npx, std::uint8_t* dst, const RemapFrame& f) {
    using namespace sse2_ops;
    constexpr int n = 1 << L;
    if (!taps_ok(tap, static_cast<std::size_t>(npx) << L, f)) return false;
    const std::uint8_t* const r0 = f.raw;
    const std::ptrdiff_t stride = f.stride;
    const std::uint8_t* const r1 = r0 + stride;
    const __m128i round = _mm_set1_epi32(1 << (2 * remap_frac_bits - 1 + L));
    for (int g = 0;; g += lanes) {
      if (g > npx - lanes) g = npx - lanes;  // the last group overlaps the one before
      const RemapTap* q = tap + static_cast<std::ptrdiff_t>(g) * n;
      __m128i acc_lo = _mm_setzero_si128(), acc_hi = _mm_setzero_si128();
      for (int i = 0; i < n; ++i, ++q) {
        __m128i a = _mm_setzero_si128(), b = _mm_setzero_si128(), wf = _mm_setzero_si128();
        gather<0>(q, r0, r1, stride, a, b, wf);
        gather<1>(q + n, r0, r1, stride, a, b, wf);
        gather<2>(q + 2 * n, r0, r1, stride, a, b, wf);
        gather<3>(q + 3 * n, r0, r1, stride, a, b, wf);
        gather<4>(q + 4 * n, r0, r1, stride, a, b, wf);
        gather<5>(q + 5 * n, r0, r1, stride, a, b, wf);
        gather<6>(q + 6 * n, r0, r1, stride, a, b, wf);
        gather<7>(q + 7 * n, r0, r1, stride, a, b, wf);
        accumulate(a, b, wf, acc_lo, acc_hi);
      }
      const __m128i lo = _mm_srli_epi32(_mm_add_epi32(acc_lo, round), 2 * remap_frac_bits + L);
      const __m128i hi = _mm_srli_epi32(_mm_add_epi32(acc_hi, round), 2 * remap_frac_bits + L);
      const __m128i px = _mm_packs_epi32(lo, hi);  // each <= 255
      _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + g), _mm_packus_epi16(px, px));
      if (g + lanes >= npx) return true;
    }
  }
};

struct Sse2PackedKernel {
  static bool vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                         std::uint32_t omax) noexcept {
    return sse2_ops::packed_vectors_ok(t, p, end, omax);
  }
  static void group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                    const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) noexcept {
    sse2_ops::packed_group(o, w, l, mask, r0, r1, px);
  }
};

struct Sse2 {
  static constexpr Target target = Target::sse2;
  static bool row(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                  int k) noexcept {
    return remap_row_runs<Sse2Kernel>(t, raw, dst, k);
  }
  static bool packed_row(const PackedRemapTableView& t, const std::uint8_t* raw, std::uint8_t* dst, int k) noexcept {
    return remap_packed_row<Sse2PackedKernel>(t, raw, dst, k);
  }
};

}  // namespace remap_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
