// The remap kernel: raw camera image -> remapped ("mirror") image through a
// precomputed table. Integer only; the scalar code here is the specification.
//
// Per tap, with p00 = raw(x, y), p01 = raw(x+1, y), p10 = raw(x, y+1),
// p11 = raw(x+1, y+1) and Q7 weights fx, fy:
//   v = p00 (128-fx)(128-fy) + p01 fx (128-fy) + p10 (128-fx) fy + p11 fx fy   (Q14)
// A pixel with n = 2^L taps writes (sum v + 2^(13+L)) >> (14+L): the mean of
// its taps rounded to nearest (halves up). The sum fits uint32 (64 taps max).
//
// Backends. Each output row starts with one call to the backend,
// `Backend::row(t, raw, dst, k)`, which either does the whole row and returns
// true, or writes nothing the specification would not write and returns
// false; the scalar loop below, the specification, then does the row (all of
// them for remap_backend::Scalar, whose call does nothing). A vector backend
// takes the row in runs of pixels with the same code and returns false for
// anything out of the ordinary (a bad code or row span, a tap outside the raw
// image, a weight above 128, a raw image under 2 x 2), so results and Status
// are the specification's bit for bit, on every table
// (tests/remap_simd_test.cpp). The backend is a template parameter,
// defaulting to the build's target (core/target.hpp): SSE2
// (remap/remap_sse2.hpp), AVX2 (remap/remap_avx2.hpp), NEON
// (remap/remap_neon.hpp), the Cortex-M DSP extension (remap/remap_dsp.hpp),
// or Scalar; a plain x86-64 build defaults to X86Dispatch
// (remap/remap_dispatch.hpp), AVX2 or SSE2 as the CPU allows.
// remap<remap_backend::Scalar>(...) runs the specification alone.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"
#include "beeline/remap/remap_avx2.hpp"
#include "beeline/remap/remap_dispatch.hpp"
#include "beeline/remap/remap_dsp.hpp"
#include "beeline/remap/remap_neon.hpp"
#include "beeline/remap/remap_sse2.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/table.hpp"

namespace beeline {

// The pixel sum's bound: 64 taps (8 per axis) of 255 * 2^14, plus the rounding term.
static_assert((std::uint64_t{255} << (2 * remap_frac_bits + 2 * remap_max_log2_taps_per_axis)) +
                      (std::uint64_t{1} << (2 * remap_frac_bits + 2 * remap_max_log2_taps_per_axis - 1)) <=
                  0xFFFFFFFFu,
              "remap: the largest pixel sum must fit uint32");

namespace remap_backend {

// The specification alone: the row call does nothing.
struct Scalar {
  static constexpr Target target = Target::scalar;
  static bool row(const RemapTableView&, const ImageView<const std::uint8_t>&, std::uint8_t*, int) noexcept {
    return false;
  }
  static bool packed_row(const PackedRemapTableView&, const std::uint8_t*, std::uint8_t*, int) noexcept {
    return false;
  }
};

// The build's backend.
#if BEELINE_TARGET_AVX2
using Default = Avx2;
#elif BEELINE_X86_DISPATCH
using Default = X86Dispatch;  // AVX2 or SSE2, chosen at run time
#elif BEELINE_TARGET_SSE2
using Default = Sse2;
#elif BEELINE_TARGET_NEON
using Default = Neon;
#elif BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
using Default = Dsp;
#else
using Default = Scalar;
#endif

}  // namespace remap_backend

namespace detail {

inline Status check_remap_args(const RemapTableView& t, const ImageView<const std::uint8_t>& raw,
                               const ImageView<std::uint8_t>& out) noexcept {
  if (t.pixel_code == nullptr || t.row_start == nullptr || t.taps == nullptr) return Status::null_buffer;
  if (Status s = check_view(raw); s != Status::ok) return s;
  if (Status s = check_view(out); s != Status::ok) return s;
  if (!raw.same_size(t.raw_width, t.raw_height) || !out.same_size(t.width, t.height)) return Status::table_mismatch;
  return Status::ok;
}

}  // namespace detail

// Remaps output rows [row_begin, row_end) of `out` (the full remapped image;
// other rows are left untouched), so that rows can be produced in strips or
// by several threads. The table is trusted for what it costs per tap to check
// beyond the raw image bounds: tap coordinates are bounds-checked (a compare
// per tap), codes and row spans are checked per pixel and per row, weights are
// not (a weight above 128 gives wrong grey levels, never a wrong address).
// Use validate_remap_table() once on a table loaded from outside.
// Errors: null_buffer, zero_size, stride_too_small (views), table_mismatch
// (raw or out not the table's sizes), bad_parameter (row range), table_corrupt
// (rows before the corrupt one are already written).
template <typename Backend = remap_backend::Default>
inline Status remap_rows(const RemapTableView& t, ImageView<const std::uint8_t> raw, ImageView<std::uint8_t> out,
                         int row_begin, int row_end) noexcept {
  if (Status s = detail::check_remap_args(t, raw, out); s != Status::ok) return s;
  if (row_begin < 0 || row_end < row_begin || row_end > t.height) return Status::bad_parameter;

  // Unsigned compares: a tap at x <= raw_width - 2 reads columns x and x + 1.
  const auto xmax = static_cast<std::uint32_t>(t.raw_width - 2);
  const auto ymax = static_cast<std::uint32_t>(t.raw_height - 2);
  const bool raw_too_small = t.raw_width < 2 || t.raw_height < 2;
  const std::uint32_t total = t.row_start[t.height];
  const std::ptrdiff_t stride = raw.stride;

  for (int k = row_begin; k < row_end; ++k) {
    if (Backend::row(t, raw, out.row(k), k)) continue;
    std::uint32_t p = t.row_start[k];
    const std::uint32_t end = t.row_start[k + 1];
    if (end < p || end > total) return Status::table_corrupt;
    const std::uint8_t* code = t.pixel_code + static_cast<std::ptrdiff_t>(k) * t.width;
    std::uint8_t* dst = out.row(k);
    for (int c = 0; c < t.width; ++c) {
      const std::uint8_t cd = code[c];
      if (cd == remap_unmapped) {
        dst[c] = 0;
        continue;
      }
      if (cd > 0x0F || raw_too_small) return Status::table_corrupt;
      const int log2n = remap_code_log2_c(cd) + remap_code_log2_k(cd);
      const std::uint32_t n = 1u << log2n;
      if (n > end - p) return Status::table_corrupt;
      std::uint32_t sum = 0;
      for (const RemapTap* tap = t.taps + p; tap != t.taps + p + n; ++tap) {
        if (tap->x > xmax || tap->y > ymax) return Status::table_corrupt;
        const std::uint8_t* s0 = raw.data + static_cast<std::ptrdiff_t>(tap->y) * stride + tap->x;
        const std::uint8_t* s1 = s0 + stride;
        const std::uint32_t wx1 = tap->fx;
        const std::uint32_t wx0 = static_cast<std::uint32_t>(remap_one) - wx1;
        const std::uint32_t wy1 = tap->fy;
        const std::uint32_t wy0 = static_cast<std::uint32_t>(remap_one) - wy1;
        // Factored form of the four products above: the same integer.
        sum += (s0[0] * wx0 + s0[1] * wx1) * wy0 + (s1[0] * wx0 + s1[1] * wx1) * wy1;
      }
      p += n;
      const int shift = 2 * remap_frac_bits + log2n;
      dst[c] = static_cast<std::uint8_t>((sum + (1u << (shift - 1))) >> shift);
    }
    if (p != end) return Status::table_corrupt;
  }
  return Status::ok;
}

// Remaps the whole image.
template <typename Backend = remap_backend::Default>
inline Status remap(const RemapTableView& t, ImageView<const std::uint8_t> raw, ImageView<std::uint8_t> out) noexcept {
  if (Status s = detail::check_remap_args(t, raw, out); s != Status::ok) return s;
  return remap_rows<Backend>(t, raw, out, 0, t.height);
}

// The packed table's kernel (remap/packed_table.hpp): the same image as
// remap() on the table it was packed from, bit for bit, with the raw offsets
// and weights loaded instead of computed. The scalar code here is its
// specification; each output row starts with one call to
// `Backend::packed_row(t, raw, dst, k)`, under the contract of remap_rows.
// Checked per row and group: row spans, group codes, and every tap's offset
// against max_offset() (a compare per tap); weights are not (a weight above
// 128 gives wrong grey levels, never a wrong address; validate once with
// validate_packed_remap_table()). Errors: null_buffer, zero_size,
// stride_too_small (views), table_mismatch (raw or out not the table's sizes,
// or raw not its stride), bad_parameter (row range), table_corrupt.
template <typename Backend = remap_backend::Default>
inline Status remap_packed_rows(const PackedRemapTableView& t, ImageView<const std::uint8_t> raw,
                                ImageView<std::uint8_t> out, int row_begin, int row_end) noexcept {
  if (t.group_log2 == nullptr || t.group_mask == nullptr || t.row_start == nullptr || t.offset == nullptr ||
      t.weight == nullptr)
    return Status::null_buffer;
  if (Status s = check_view(raw); s != Status::ok) return s;
  if (Status s = check_view(out); s != Status::ok) return s;
  if (!raw.same_size(t.raw_width, t.raw_height) || raw.stride != t.raw_stride || !out.same_size(t.width, t.height))
    return Status::table_mismatch;
  if (row_begin < 0 || row_end < row_begin || row_end > t.height) return Status::bad_parameter;

  const bool raw_too_small = t.raw_width < 2 || t.raw_height < 2;
  const std::uint64_t omax = raw_too_small ? 0 : t.max_offset();
  const std::uint32_t total = t.row_start[t.height];
  const std::ptrdiff_t stride = raw.stride;
  const int groups = t.groups_per_row();
  const int npx = remap_packed_group_pixels(t.width);

  for (int k = row_begin; k < row_end; ++k) {
    std::uint8_t* dst = out.row(k);
    if (Backend::packed_row(t, raw.data, dst, k)) continue;
    std::uint32_t p = t.row_start[k];
    const std::uint32_t end = t.row_start[k + 1];
    if (end < p || end > total) return Status::table_corrupt;
    for (int g = 0; g < groups; ++g) {
      const std::size_t gi = static_cast<std::size_t>(k) * static_cast<std::size_t>(groups) + static_cast<std::size_t>(g);
      const int c0 = remap_packed_group_column(g, t.width);
      const std::uint8_t l = t.group_log2[gi];
      if (l == remap_packed_empty) {
        for (int j = 0; j < npx; ++j) dst[c0 + j] = 0;
        continue;
      }
      if (l > remap_packed_max_log2 || raw_too_small) return Status::table_corrupt;
      const std::uint32_t nv = 1u << l;
      if (nv > end - p) return Status::table_corrupt;
      std::uint32_t sum[remap_packed_lanes] = {};
      for (std::uint32_t i = 0; i < nv; ++i) {
        const std::size_t base = (static_cast<std::size_t>(p) + i) * remap_packed_lanes;
        for (int j = 0; j < remap_packed_lanes; ++j) {
          const std::uint32_t off = t.offset[base + static_cast<std::size_t>(j)];
          if (off > omax) return Status::table_corrupt;
          const std::uint8_t* s0 = raw.data + off;
          const std::uint8_t* s1 = s0 + stride;
          const std::uint32_t w = t.weight[base + static_cast<std::size_t>(j)];
          const std::uint32_t wx1 = w & 0xFFu;
          const std::uint32_t wx0 = static_cast<std::uint32_t>(remap_one) - wx1;
          const std::uint32_t wy1 = w >> 8;
          const std::uint32_t wy0 = static_cast<std::uint32_t>(remap_one) - wy1;
          sum[j] += (s0[0] * wx0 + s0[1] * wx1) * wy0 + (s1[0] * wx0 + s1[1] * wx1) * wy1;
        }
      }
      p += nv;
      const int shift = 2 * remap_frac_bits + l;
      for (int j = 0; j < npx; ++j)
        dst[c0 + j] = ((t.group_mask[gi] >> j) & 1u) != 0
                          ? static_cast<std::uint8_t>((sum[j] + (1u << (shift - 1))) >> shift)
                          : std::uint8_t{0};
    }
    if (p != end) return Status::table_corrupt;
  }
  return Status::ok;
}

template <typename Backend = remap_backend::Default>
inline Status remap_packed(const PackedRemapTableView& t, ImageView<const std::uint8_t> raw,
                           ImageView<std::uint8_t> out) noexcept {
  return remap_packed_rows<Backend>(t, raw, out, 0, t.height);
}

}  // namespace beeline
