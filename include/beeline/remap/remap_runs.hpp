// The row walk shared by the remap kernel's backends (remap_sse2.hpp,
// remap_avx2.hpp, remap_neon.hpp, remap_dsp.hpp): one output row taken in
// runs of pixels with the same code. A run of unmapped pixels is zeroed; a
// run of at least Kernel::lanes mapped pixels goes to the backend's kernel,
// Kernel::run<L>(taps, pixels, dst, frame) for pixels of 2^L taps each; a
// shorter one is done here pixel by pixel. Not a backend itself: a backend's
// row() is remap_row_runs<Kernel>.
//
// The contract with remap.hpp's specification (remap_rows): the row walk
// either does the whole row exactly as the specification would and returns
// true, or returns false having written only pixels the specification
// writes, with the values it writes (pixels before the first one it would
// stop at); the specification then does the row again and reports its
// Status. So it returns false, before reading anything, on a row span that
// is decreasing or past the table's end, a code that is not one, taps the
// codes claim beyond the row's span (or fewer), a tap outside the raw image,
// and a raw image under 2 x 2; and on a weight above 128 (the specification
// wraps such weights modulo 2^32, which the vector arithmetic does not
// reproduce). A kernel never reads outside the raw image (it checks a tap's
// position before it reads the pixels there, or reads at the position
// clamped to the image), and checks all taps of a group of pixels (positions
// and weights) before it stores the group.
//
// Kernels may process a last group of pixels that overlaps the one before (a
// run of 13 pixels in groups of 8: pixels 0..7, then 5..12), writing some
// pixels twice with the same value.
//
// Packed tables (packed_table.hpp) have their own walk, remap_packed_row
// <Kernel>, under the same contract with remap_packed_rows: it checks the
// row's span, then all its tap vectors at once with
// Kernel::vectors_ok(t, p, end, omax) (offsets <= omax, weights <= 128),
// then each group's code and span, and has Kernel::group(o, w, l, mask, r0,
// r1, px) compute a group of 2^l tap vectors into its 8 pixels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/table.hpp"

namespace beeline {
namespace remap_backend {

// What a kernel needs of the raw image.
struct RemapFrame {
  const std::uint8_t* raw;   // raw(0, 0)
  std::ptrdiff_t stride;     // >= raw width >= 2
  std::uint32_t xmax, ymax;  // raw width - 2, raw height - 2: the largest legal tap x, y
};

namespace runs {

// Pixels [0, npx) of 2^log2n taps each, one by one: the specification's
// arithmetic on taps checked first (false on the first bad tap, before its
// pixel is written).
inline bool pixels(const RemapTap* tap, int log2n, int npx, std::uint8_t* dst, const RemapFrame& f) noexcept {
  const std::uint32_t n = 1u << log2n;
  const int shift = 2 * remap_frac_bits + log2n;
  for (int c = 0; c < npx; ++c) {
    std::uint32_t sum = 0;
    for (std::uint32_t i = 0; i < n; ++i, ++tap) {
      if (tap->x > f.xmax || tap->y > f.ymax || tap->fx > remap_one || tap->fy > remap_one) return false;
      const std::uint8_t* s0 = f.raw + static_cast<std::ptrdiff_t>(tap->y) * f.stride + tap->x;
      const std::uint8_t* s1 = s0 + f.stride;
      const std::uint32_t wx1 = tap->fx;
      const std::uint32_t wx0 = static_cast<std::uint32_t>(remap_one) - wx1;
      const std::uint32_t wy1 = tap->fy;
      const std::uint32_t wy0 = static_cast<std::uint32_t>(remap_one) - wy1;
      sum += (s0[0] * wx0 + s0[1] * wx1) * wy0 + (s1[0] * wx0 + s1[1] * wx1) * wy1;
    }
    dst[c] = static_cast<std::uint8_t>((sum + (1u << (shift - 1))) >> shift);
  }
  return true;
}

// The end of the run of code cd from c1 (code[c1 - 1] == cd): four codes a
// compare while they last, since a row is mostly a few long runs.
inline int run_end(const std::uint8_t* code, int c1, int w, std::uint8_t cd) noexcept {
  const std::uint32_t four = cd * 0x01010101u;
  for (; c1 + 4 <= w; c1 += 4) {
    std::uint32_t v;
    std::memcpy(&v, code + c1, sizeof v);
    if (v != four) break;
  }
  while (c1 < w && code[c1] == cd) ++c1;
  return c1;
}

template <typename Kernel>
inline bool run(int log2n, const RemapTap* tap, int npx, std::uint8_t* dst, const RemapFrame& f) noexcept {
  switch (log2n) {
    case 0: return Kernel::template run<0>(tap, npx, dst, f);
    case 1: return Kernel::template run<1>(tap, npx, dst, f);
    case 2: return Kernel::template run<2>(tap, npx, dst, f);
    case 3: return Kernel::template run<3>(tap, npx, dst, f);
    case 4: return Kernel::template run<4>(tap, npx, dst, f);
    case 5: return Kernel::template run<5>(tap, npx, dst, f);
    case 6: return Kernel::template run<6>(tap, npx, dst, f);
    default: return false;
  }
}

}  // namespace runs

// Row k of table t into dst (out.row(k)); see the contract above.
template <typename Kernel>
inline bool remap_row_runs(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                           int k) noexcept {
  if (t.raw_width < 2 || t.raw_height < 2 || !Kernel::frame_ok(raw)) return false;
  const std::uint32_t total = t.row_start[t.height];
  std::uint32_t p = t.row_start[k];
  const std::uint32_t end = t.row_start[k + 1];
  if (end < p || end > total) return false;
  const RemapFrame f{raw.data, raw.stride, static_cast<std::uint32_t>(t.raw_width - 2),
                     static_cast<std::uint32_t>(t.raw_height - 2)};
  const std::uint8_t* code = t.pixel_code + static_cast<std::ptrdiff_t>(k) * t.width;
  const int w = t.width;
  for (int c = 0; c < w;) {
    const std::uint8_t cd = code[c];
    const int c1 = runs::run_end(code, c + 1, w, cd);
    const int npx = c1 - c;
    if (cd == remap_unmapped) {
      for (int i = c; i < c1; ++i) dst[i] = 0;
    } else {
      if (cd > 0x0F) return false;
      const int log2n = remap_code_log2_c(cd) + remap_code_log2_k(cd);
      const std::uint64_t need = static_cast<std::uint64_t>(npx) << log2n;
      if (need > end - p) return false;
      const RemapTap* tap = t.taps + p;
      const bool ok = npx >= Kernel::lanes ? runs::run<Kernel>(log2n, tap, npx, dst + c, f)
                                           : runs::pixels(tap, log2n, npx, dst + c, f);
      if (!ok) return false;
      p += static_cast<std::uint32_t>(need);
    }
    c = c1;
  }
  return p == end;
}

// Row k of packed table t into dst; see the contract above.
template <typename Kernel>
inline bool remap_packed_row(const PackedRemapTableView& t, const std::uint8_t* raw, std::uint8_t* dst,
                             int k) noexcept {
  if (t.raw_width < 2 || t.raw_height < 2) return false;
  const std::uint64_t omax = t.max_offset();
  if (omax > 0x7FFFFFFFu) return false;
  std::uint32_t p = t.row_start[k];
  const std::uint32_t end = t.row_start[k + 1];
  if (end < p || end > t.row_start[t.height]) return false;
  if (!Kernel::vectors_ok(t, p, end, static_cast<std::uint32_t>(omax))) return false;
  const std::uint8_t* const r1 = raw + t.raw_stride;
  const int groups = t.groups_per_row();
  const int npx = remap_packed_group_pixels(t.width);
  const std::uint8_t* codes = t.group_log2 + static_cast<std::ptrdiff_t>(k) * groups;
  const std::uint8_t* masks = t.group_mask + static_cast<std::ptrdiff_t>(k) * groups;
  for (int g = 0; g < groups; ++g) {
    const std::uint8_t l = codes[g];
    std::uint8_t px[remap_packed_lanes] = {};
    if (l != remap_packed_empty) {
      if (l > remap_packed_max_log2) return false;
      const std::uint32_t nv = 1u << l;
      if (nv > end - p) return false;
      Kernel::group(t.offset + static_cast<std::size_t>(p) * remap_packed_lanes,
                    t.weight + static_cast<std::size_t>(p) * remap_packed_lanes, l, masks[g], raw, r1, px);
      p += nv;
    }
    std::uint8_t* out = dst + remap_packed_group_column(g, t.width);
    if (npx == remap_packed_lanes)
      std::memcpy(out, px, remap_packed_lanes);
    else
      std::memcpy(out, px, static_cast<std::size_t>(npx));
  }
  return p == end;
}

}  // namespace remap_backend
}  // namespace beeline
