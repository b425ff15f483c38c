// The packed remap table: a remap table (table.hpp) laid out for 8 vector
// lanes and bound to one raw image stride, so that the kernel
// (remap_packed.hpp) loads each tap's raw offset and weights instead of
// computing and gathering them. It holds the same 6 bytes per tap as the
// table it is packed from, plus the lanes' padding, and gives the same image
// bit for bit.
//
// Layout, for an output image of width x height pixels, G = ceil(width / 8)
// groups per row. Group g of row k covers the 8 output pixels from column
// c0 = min(8 g, width - 8) (so the last group of a row overlaps the one before
// when width is not a multiple of 8), or c0 = 0 and only the first width
// lanes when width < 8.
//   group_log2[height * G]   log2 of the taps every lane of the group takes
//                            (0..6), or remap_packed_empty: no mapped pixel,
//                            the group writes zeros and has no taps;
//   group_mask[height * G]   bit j set: lane j is a mapped pixel (an unmapped
//                            one writes 0);
//   row_start[height + 1]    index of each row's first tap vector;
//                            row_start[height] is the number of tap vectors;
//   offset[8 * vectors]      tap vector i, lane j at [8 i + j]: the raw byte
//                            offset y * raw_stride + x of the lane's tap;
//   weight[8 * vectors]      likewise fx | fy << 8, Q7 weights <= 128.
// A group of 2^L taps per lane has 2^L tap vectors. A pixel of 2^l < 2^L taps
// takes each of its taps 2^(L - l) times: its sum is then 2^(L - l) times the
// specification's and the kernel's shift by 2 * 7 + L rounds it to the same
// integer, since (2^d S + 2^d 2^(13 + l)) >> (14 + l + d) = (S + 2^(13 + l)) >> (14 + l).
// Unmapped lanes of a mapped group read raw offset 0 with weight 0 and are
// masked to 0.
//
// pack_remap_table() fills caller memory from a checked table; the raw
// stride is fixed there and the kernel refuses a raw view of another.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/status.hpp"
#include "beeline/remap/table.hpp"

namespace beeline {

constexpr int remap_packed_lanes = 8;
constexpr std::uint8_t remap_packed_empty = 0xFF;
constexpr int remap_packed_max_log2 = 2 * remap_max_log2_taps_per_axis;  // 64 taps a lane

constexpr int remap_packed_groups_per_row(int width) noexcept {
  return width <= 0 ? 0 : (width + remap_packed_lanes - 1) / remap_packed_lanes;
}
// First output column of group g in a row of `width` pixels.
constexpr int remap_packed_group_column(int g, int width) noexcept {
  const int c0 = g * remap_packed_lanes;
  return width < remap_packed_lanes ? 0 : (c0 > width - remap_packed_lanes ? width - remap_packed_lanes : c0);
}
// Output pixels group g writes: 8, or width when width < 8.
constexpr int remap_packed_group_pixels(int width) noexcept {
  return width < remap_packed_lanes ? width : remap_packed_lanes;
}

// Bytes of a packed table: 2 bytes per group, 4 per row start, 6 per tap lane.
constexpr std::size_t remap_packed_bytes(int width, int height, std::size_t vectors) noexcept {
  return (width <= 0 || height <= 0)
             ? 0
             : 2 * static_cast<std::size_t>(remap_packed_groups_per_row(width)) * static_cast<std::size_t>(height) +
                   (static_cast<std::size_t>(height) + 1) * sizeof(std::uint32_t) +
                   vectors * remap_packed_lanes * (sizeof(std::uint32_t) + sizeof(std::uint16_t));
}

// A packed table the kernel only reads.
struct PackedRemapTableView {
  int raw_width = 0;
  int raw_height = 0;
  std::ptrdiff_t raw_stride = 0;  // the raw views it accepts have this stride
  int width = 0;
  int height = 0;
  const std::uint8_t* group_log2 = nullptr;  // height * groups_per_row()
  const std::uint8_t* group_mask = nullptr;  // height * groups_per_row()
  const std::uint32_t* row_start = nullptr;  // height + 1
  const std::uint32_t* offset = nullptr;     // 8 * vectors()
  const std::uint16_t* weight = nullptr;     // 8 * vectors()

  int groups_per_row() const noexcept { return remap_packed_groups_per_row(width); }
  std::uint32_t vectors() const noexcept { return row_start != nullptr && height > 0 ? row_start[height] : 0u; }
  std::size_t bytes() const noexcept { return remap_packed_bytes(width, height, vectors()); }
  // The largest legal offset: a tap there reads up to the raw image's last
  // byte (0 for a raw image under 2 x 2, which no tap fits).
  std::uint64_t max_offset() const noexcept {
    if (raw_width < 2 || raw_height < 2) return 0;
    return static_cast<std::uint64_t>(raw_height - 2) * static_cast<std::uint64_t>(raw_stride) +
           static_cast<std::uint64_t>(raw_width - 2);
  }
};

// Caller memory for pack_remap_table(): arrays and their capacities, in
// groups (group_log2, group_mask), rows (row_start: height + 1) and tap
// vectors (offset, weight: 8 entries each).
struct PackedRemapMemory {
  std::uint8_t* group_log2 = nullptr;
  std::uint8_t* group_mask = nullptr;
  std::size_t group_capacity = 0;
  std::uint32_t* row_start = nullptr;
  std::size_t row_capacity = 0;  // entries of row_start: height + 1 needed
  std::uint32_t* offset = nullptr;
  std::uint16_t* weight = nullptr;
  std::size_t vector_capacity = 0;
};

// A packed table owned by value, for static memory: up to W x H pixels and
// MaxVectors tap vectors (remap_packed_vectors() of the table to pack).
template <int W, int H, std::size_t MaxVectors>
struct PackedRemapTableStorage {
  static_assert(W > 0 && H > 0 && MaxVectors > 0, "capacity must be positive");
  static constexpr std::size_t max_groups =
      static_cast<std::size_t>(remap_packed_groups_per_row(W)) * static_cast<std::size_t>(H);
  static constexpr std::size_t bytes() noexcept { return remap_packed_bytes(W, H, MaxVectors); }

  PackedRemapTableView table{};  // set by pack_remap_table(memory(), ...)
  std::uint8_t group_log2[max_groups] = {};
  std::uint8_t group_mask[max_groups] = {};
  std::uint32_t row_start[static_cast<std::size_t>(H) + 1] = {};
  alignas(16) std::uint32_t offset[MaxVectors * remap_packed_lanes] = {};
  alignas(16) std::uint16_t weight[MaxVectors * remap_packed_lanes] = {};

  PackedRemapMemory memory() noexcept {
    return {group_log2, group_mask, max_groups, row_start, static_cast<std::size_t>(H) + 1,
            offset,     weight,     MaxVectors};
  }
  PackedRemapTableView view() const noexcept { return table; }
};

namespace detail {

// log2 of the taps of the group's largest pixel, or remap_packed_empty.
inline std::uint8_t packed_group_log2(const std::uint8_t* code, int c0, int n) noexcept {
  int l = -1;
  for (int j = 0; j < n; ++j)
    if (code[c0 + j] != remap_unmapped && remap_code_log2_taps(code[c0 + j]) > l) l = remap_code_log2_taps(code[c0 + j]);
  return l < 0 ? remap_packed_empty : static_cast<std::uint8_t>(l);
}

// Tap vectors the packed form of a valid table t needs.
inline std::size_t packed_vectors_of_valid(const RemapTableView& t) noexcept {
  const int groups = remap_packed_groups_per_row(t.width);
  const int n = remap_packed_group_pixels(t.width);
  std::size_t v = 0;
  for (int k = 0; k < t.height; ++k) {
    const std::uint8_t* code = t.pixel_code + static_cast<std::ptrdiff_t>(k) * t.width;
    for (int g = 0; g < groups; ++g) {
      const std::uint8_t l = packed_group_log2(code, remap_packed_group_column(g, t.width), n);
      if (l != remap_packed_empty) v += std::size_t{1} << l;
    }
  }
  return v;
}

}  // namespace detail

// Tap vectors the packed form of table t needs (0 if t is not a valid table).
inline std::size_t remap_packed_vectors(const RemapTableView& t) noexcept {
  return validate_remap_table(t) == Status::ok ? detail::packed_vectors_of_valid(t) : 0;
}

// Packs table t for raw images of stride raw_stride into m, and sets *out to
// the packed table's view. Errors: those of validate_remap_table(t)
// (null_buffer, zero_size, table_corrupt), null_buffer (m's arrays or out),
// stride_too_small (raw_stride < t.raw_width), too_large (raw offsets beyond
// 2^31 - 1), table_capacity (m too small; remap_packed_vectors() says how
// many tap vectors). O(taps); at start-up.
inline Status pack_remap_table(const RemapTableView& t, std::ptrdiff_t raw_stride, const PackedRemapMemory& m,
                               PackedRemapTableView* out) noexcept {
  if (Status s = validate_remap_table(t); s != Status::ok) return s;
  if (out == nullptr || m.group_log2 == nullptr || m.group_mask == nullptr || m.row_start == nullptr ||
      m.offset == nullptr || m.weight == nullptr)
    return Status::null_buffer;
  if (raw_stride < t.raw_width) return Status::stride_too_small;
  if (static_cast<std::uint64_t>(t.raw_height - 1) * static_cast<std::uint64_t>(raw_stride) +
          static_cast<std::uint64_t>(t.raw_width) >
      0x7FFFFFFFu)
    return Status::too_large;
  const int groups = remap_packed_groups_per_row(t.width);
  const int n = remap_packed_group_pixels(t.width);
  if (static_cast<std::size_t>(groups) * static_cast<std::size_t>(t.height) > m.group_capacity ||
      static_cast<std::size_t>(t.height) + 1 > m.row_capacity)
    return Status::table_capacity;
  const std::size_t need = detail::packed_vectors_of_valid(t);  // t validated above
  if (need > m.vector_capacity || need > 0xFFFFFFFFu) return Status::table_capacity;

  std::size_t v = 0;  // tap vectors written
  for (int k = 0; k < t.height; ++k) {
    m.row_start[k] = static_cast<std::uint32_t>(v);
    const std::uint8_t* code = t.pixel_code + static_cast<std::ptrdiff_t>(k) * t.width;
    // first[j]: index in t.taps of lane j's first tap, found by walking the
    // row's codes from its start (forward only but for a row's last group).
    int col = 0;
    std::uint32_t at = t.row_start[k];
    for (int g = 0; g < groups; ++g) {
      const int c0 = remap_packed_group_column(g, t.width);
      if (c0 < col) {
        col = 0;
        at = t.row_start[k];
      }
      for (; col < c0; ++col) at += remap_code_taps(code[col]);
      std::uint32_t first[remap_packed_lanes] = {};
      std::uint8_t mask = 0;
      std::uint32_t a = at;
      for (int j = 0; j < n; ++j) {
        first[j] = a;
        if (code[c0 + j] != remap_unmapped) mask = static_cast<std::uint8_t>(mask | (1u << j));
        a += remap_code_taps(code[c0 + j]);
      }
      const std::size_t gi = static_cast<std::size_t>(k) * static_cast<std::size_t>(groups) + static_cast<std::size_t>(g);
      const std::uint8_t l = detail::packed_group_log2(code, c0, n);
      m.group_log2[gi] = l;
      m.group_mask[gi] = mask;
      if (l == remap_packed_empty) continue;
      for (std::uint32_t i = 0; i < (1u << l); ++i, ++v) {
        for (int j = 0; j < remap_packed_lanes; ++j) {
          std::uint32_t off = 0;
          std::uint16_t w = 0;
          if (j < n && code[c0 + j] != remap_unmapped) {
            const RemapTap& tap = t.taps[first[j] + (i & (remap_code_taps(code[c0 + j]) - 1))];
            off = static_cast<std::uint32_t>(static_cast<std::uint64_t>(tap.y) * static_cast<std::uint64_t>(raw_stride) +
                                             tap.x);
            w = static_cast<std::uint16_t>(tap.fx | (tap.fy << 8));
          }
          m.offset[v * remap_packed_lanes + static_cast<std::size_t>(j)] = off;
          m.weight[v * remap_packed_lanes + static_cast<std::size_t>(j)] = w;
        }
      }
    }
  }
  m.row_start[t.height] = static_cast<std::uint32_t>(v);
  *out = {t.raw_width, t.raw_height, raw_stride, t.width, t.height, m.group_log2, m.group_mask, m.row_start,
          m.offset, m.weight};
  return Status::ok;
}

// Checks a whole packed table once, e.g. after loading it from outside:
// sizes, row_start (starts at 0, never decreases, each row's span equals its
// groups' tap vectors, total <= vector_capacity), group codes, every offset
// (<= max_offset()) and weight (<= 128 each). Returns null_buffer, zero_size,
// stride_too_small, too_large (more vectors than vector_capacity or offsets
// beyond 2^31 - 1) or table_corrupt. The kernel itself checks only what keeps
// its reads inside the raw image, and weights where that is free.
inline Status validate_packed_remap_table(const PackedRemapTableView& t,
                                          std::size_t vector_capacity = static_cast<std::size_t>(-1)) noexcept {
  if (t.group_log2 == nullptr || t.group_mask == nullptr || t.row_start == nullptr || t.offset == nullptr ||
      t.weight == nullptr)
    return Status::null_buffer;
  if (t.width <= 0 || t.height <= 0 || t.raw_width <= 0 || t.raw_height <= 0) return Status::zero_size;
  if (t.raw_stride < t.raw_width) return Status::stride_too_small;
  if (static_cast<std::uint64_t>(t.raw_height - 1) * static_cast<std::uint64_t>(t.raw_stride) +
          static_cast<std::uint64_t>(t.raw_width) >
      0x7FFFFFFFu)
    return Status::too_large;
  if (t.row_start[0] != 0) return Status::table_corrupt;
  if (t.row_start[t.height] > vector_capacity) return Status::too_large;
  const int groups = t.groups_per_row();
  const int n = remap_packed_group_pixels(t.width);
  const std::uint64_t omax = t.raw_width < 2 || t.raw_height < 2 ? 0 : t.max_offset();
  for (int k = 0; k < t.height; ++k) {
    const std::uint32_t begin = t.row_start[k], end = t.row_start[k + 1];
    if (end < begin || end > t.row_start[t.height]) return Status::table_corrupt;
    std::uint64_t claimed = 0;
    for (int g = 0; g < groups; ++g) {
      const std::size_t gi = static_cast<std::size_t>(k) * static_cast<std::size_t>(groups) + static_cast<std::size_t>(g);
      const std::uint8_t l = t.group_log2[gi];
      if (l == remap_packed_empty) continue;
      if (l > remap_packed_max_log2 || (n < remap_packed_lanes && (t.group_mask[gi] >> n) != 0))
        return Status::table_corrupt;
      claimed += std::uint64_t{1} << l;
    }
    if (claimed != end - begin) return Status::table_corrupt;
    if (end != begin && (t.raw_width < 2 || t.raw_height < 2)) return Status::table_corrupt;  // no tap fits
    for (std::size_t i = std::size_t{begin} * remap_packed_lanes; i < std::size_t{end} * remap_packed_lanes; ++i)
      if (t.offset[i] > omax || (t.weight[i] & 0xFF) > remap_one || (t.weight[i] >> 8) > remap_one)
        return Status::table_corrupt;
  }
  return Status::ok;
}

}  // namespace beeline
