// AVX2 backend of the remap kernel (remap/remap.hpp): runs of pixels with the
// same code (remap_runs.hpp), 16 pixels at a time, one 16-bit lane per pixel.
// The same arithmetic as the SSE2 backend (remap_sse2.hpp), on 256-bit
// vectors: each half's lanes are gathered as there (16-bit loads inserted
// lane by lane, VEX-encoded), then the two halves are joined. The run's taps
// are checked first (remap_sse2.hpp's taps_ok). Bit-exact with the
// specification (tests/remap_simd_test.cpp); every case the vector code does
// not take is handed back to it (remap_runs.hpp). (The hardware gathers,
// four vpgatherdd per 8 taps, were measured 1.9 times slower than this on
// the build machine, a Zen 5; so were, for the packed tables, a tap's four
// bytes gathered by scalar loads into one dword lane with vpmaddubsw and
// vpmaddwd for its arithmetic, and AVX-512 gathers of 16 such lanes.)
//
// Compiled on x86 with g++ or clang without -mavx2 (function target
// attributes): a build for another x86 target keeps it for the tests, which
// run it only where the CPU has AVX2. The default backend is AVX2 only when
// the build targets it (core/target.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/target.hpp"
#include "beeline/remap/remap_runs.hpp"
#include "beeline/remap/remap_sse2.hpp"
#include "beeline/remap/table.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <immintrin.h>

#define BEELINE_REMAP_AVX2_FN inline __attribute__((target("avx2")))

namespace beeline {
namespace remap_backend {
namespace avx2_ops {

// Lanes 0..7 (lo) and 8..15 (hi) of the pixel pair and weight vectors for
// tap i of 16 pixels whose taps are n apart from q.
BEELINE_REMAP_AVX2_FN void gather8(const RemapTap* q, int n, const std::uint8_t* r0, const std::uint8_t* r1,
                                   std::ptrdiff_t stride, __m128i& a, __m128i& b, __m128i& wf) {
  using sse2_ops::gather;
  a = _mm_setzero_si128();
  b = _mm_setzero_si128();
  wf = _mm_setzero_si128();
  gather<0>(q, r0, r1, stride, a, b, wf);
  gather<1>(q + n, r0, r1, stride, a, b, wf);
  gather<2>(q + 2 * n, r0, r1, stride, a, b, wf);
  gather<3>(q + 3 * n, r0, r1, stride, a, b, wf);
  gather<4>(q + 4 * n, r0, r1, stride, a, b, wf);
  gather<5>(q + 5 * n, r0, r1, stride, a, b, wf);
  gather<6>(q + 6 * n, r0, r1, stride, a, b, wf);
  gather<7>(q + 7 * n, r0, r1, stride, a, b, wf);
}

BEELINE_REMAP_AVX2_FN __m256i join(__m128i lo, __m128i hi) {
  return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
}

// One tap of 16 lanes (two 8-lane halves) added to their sums:
// sse2_ops::accumulate in each 128-bit half.
BEELINE_REMAP_AVX2_FN void accumulate(__m256i a, __m256i b, __m256i wf, __m256i& acc_lo, __m256i& acc_hi) {
  const __m256i lo8 = _mm256_set1_epi16(0x00FF);
  const __m256i k128 = _mm256_set1_epi16(remap_one);
  const __m256i fx = _mm256_and_si256(wf, lo8), fy = _mm256_srli_epi16(wf, 8);
  const __m256i wx0 = _mm256_sub_epi16(k128, fx), wy0 = _mm256_sub_epi16(k128, fy);
  const __m256i h0 = _mm256_add_epi16(_mm256_mullo_epi16(_mm256_and_si256(a, lo8), wx0),
                                      _mm256_mullo_epi16(_mm256_srli_epi16(a, 8), fx));
  const __m256i h1 = _mm256_add_epi16(_mm256_mullo_epi16(_mm256_and_si256(b, lo8), wx0),
                                      _mm256_mullo_epi16(_mm256_srli_epi16(b, 8), fx));
  acc_lo = _mm256_add_epi32(acc_lo, _mm256_madd_epi16(_mm256_unpacklo_epi16(h0, h1), _mm256_unpacklo_epi16(wy0, fy)));
  acc_hi = _mm256_add_epi32(acc_hi, _mm256_madd_epi16(_mm256_unpackhi_epi16(h0, h1), _mm256_unpackhi_epi16(wy0, fy)));
}

// Packed tables (packed_table.hpp): whether tap vectors [p, end) all have
// offsets <= omax and weights <= 128, by unsigned maxima.
BEELINE_REMAP_AVX2_FN bool packed_vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                                             std::uint32_t omax) {
  const __m256i lim = _mm256_set1_epi32(static_cast<int>(omax));
  const __m256i w128 = _mm256_set1_epi8(static_cast<char>(remap_one));
  __m256i mo = _mm256_setzero_si256(), mw = _mm256_setzero_si256();
  const std::uint32_t* o = t.offset + static_cast<std::size_t>(p) * remap_packed_lanes;
  const std::uint16_t* w = t.weight + static_cast<std::size_t>(p) * remap_packed_lanes;
  std::uint32_t v = p;
  for (; v + 2 <= end; v += 2, o += 2 * remap_packed_lanes, w += 2 * remap_packed_lanes) {
    mo = _mm256_max_epu32(mo, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(o)));
    mo = _mm256_max_epu32(mo, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(o + 8)));
    mw = _mm256_max_epu8(mw, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w)));
  }
  if (v < end) {
    mo = _mm256_max_epu32(mo, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(o)));
    mw = _mm256_max_epu8(mw, join(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)), _mm_setzero_si128()));
  }
  const __m256i ok = _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_max_epu32(mo, lim), lim),
                                      _mm256_cmpeq_epi8(_mm256_max_epu8(mw, w128), w128));
  return _mm256_movemask_epi8(ok) == -1;
}

// A group of 2^l packed tap vectors (checked) into its 8 pixels: two tap
// vectors a step, one in each 128-bit half, with Sse2Kernel::run's arithmetic.
BEELINE_REMAP_AVX2_FN void packed_group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                                        const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) {
  __m256i acc_lo = _mm256_setzero_si256(), acc_hi = _mm256_setzero_si256();
  for (std::uint32_t i = 0, nv = 1u << l; i < nv; i += 2, o += 2 * remap_packed_lanes, w += 2 * remap_packed_lanes) {
    __m128i a0, b0, a1 = _mm_setzero_si128(), b1 = _mm_setzero_si128(), w1 = _mm_setzero_si128();
    sse2_ops::packed_gather(o, r0, r1, a0, b0);
    if (i + 1 < nv) {  // else the upper half is zero and adds nothing
      sse2_ops::packed_gather(o + remap_packed_lanes, r0, r1, a1, b1);
      w1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + remap_packed_lanes));
    }
    const __m256i a = join(a0, a1), b = join(b0, b1);
    const __m256i wf = join(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)), w1);
    accumulate(a, b, wf, acc_lo, acc_hi);
  }
  // Lanes 0..3 and 4..7: the two halves' sums.
  sse2_ops::packed_store(_mm_add_epi32(_mm256_castsi256_si128(acc_lo), _mm256_extracti128_si256(acc_lo, 1)),
                         _mm_add_epi32(_mm256_castsi256_si128(acc_hi), _mm256_extracti128_si256(acc_hi, 1)), l, mask,
                         px);
}

}  // namespace avx2_ops

struct Avx2Kernel {
  static constexpr int lanes = 16;
  static bool frame_ok(const ImageView<const std::uint8_t>&) noexcept { return true; }

  // npx >= 16 pixels of 2^L taps each, taps in pixel order from `tap`.
  template <int L>
  BEELINE_REMAP_AVX2_FN static bool run(const RemapTap* tap, int npx, std::uint8_t* dst, const RemapFrame& f) {
    using namespace avx2_ops;
    constexpr int n = 1 << L;
    if (!sse2_ops::taps_ok(tap, static_cast<std::size_t>(npx) << L, f)) return false;
    const std::uint8_t* const r0 = f.raw;
    const std::ptrdiff_t stride = f.stride;
    const std::uint8_t* const r1 = r0 + stride;
    const __m256i round = _mm256_set1_epi32(1 << (2 * remap_frac_bits - 1 + L));
    for (int g = 0;; g += lanes) {
      if (g > npx - lanes) g = npx - lanes;  // the last group overlaps the one before
      const RemapTap* q = tap + static_cast<std::ptrdiff_t>(g) * n;
      // Lanes of acc_lo: pixels 0..3 and 8..11; of acc_hi: 4..7 and 12..15 (unpacks work per 128-bit half).
      __m256i acc_lo = _mm256_setzero_si256(), acc_hi = _mm256_setzero_si256();
      for (int i = 0; i < n; ++i, ++q) {
        __m128i a0, b0, w0, a1, b1, w1;
        gather8(q, n, r0, r1, stride, a0, b0, w0);
        gather8(q + 8 * n, n, r0, r1, stride, a1, b1, w1);
        accumulate(join(a0, a1), join(b0, b1), join(w0, w1), acc_lo, acc_hi);
      }
      const __m256i lo = _mm256_srli_epi32(_mm256_add_epi32(acc_lo, round), 2 * remap_frac_bits + L);
      const __m256i hi = _mm256_srli_epi32(_mm256_add_epi32(acc_hi, round), 2 * remap_frac_bits + L);
      const __m256i px = _mm256_packs_epi32(lo, hi);       // pixels 0..7 | 8..15, each <= 255
      const __m256i bytes = _mm256_packus_epi16(px, px);   // 0..7 0..7 | 8..15 8..15
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + g),
                       _mm256_castsi256_si128(_mm256_permute4x64_epi64(bytes, 0x08)));  // qwords 0, 2
      if (g + lanes >= npx) return true;
    }
  }
};

struct Avx2PackedKernel {
  static bool vectors_ok(const PackedRemapTableView& t, std::uint32_t p, std::uint32_t end,
                         std::uint32_t omax) noexcept {
    return avx2_ops::packed_vectors_ok(t, p, end, omax);
  }
  BEELINE_REMAP_AVX2_FN static void group(const std::uint32_t* o, const std::uint16_t* w, int l, std::uint8_t mask,
                                          const std::uint8_t* r0, const std::uint8_t* r1, std::uint8_t* px) noexcept {
    avx2_ops::packed_group(o, w, l, mask, r0, r1, px);
  }
};

struct Avx2 {
  static constexpr Target target = Target::avx2;
  // Both compiled for AVX2 with everything they call inlined (flatten), so
  // that the shared walks, compiled for AVX2 here, take the kernels into
  // their loops.
  __attribute__((target("avx2"), flatten)) static bool row(const RemapTableView& t,
                                                          const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                                                          int k) noexcept {
    return remap_row_runs<Avx2Kernel>(t, raw, dst, k);
  }
  __attribute__((target("avx2"), flatten)) static bool packed_row(const PackedRemapTableView& t, const std::uint8_t* raw,
                                               std::uint8_t* dst, int k) noexcept {
    return remap_packed_row<Avx2PackedKernel>(t, raw, dst, k);
  }
};

}  // namespace remap_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
