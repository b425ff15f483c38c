// The remap table format: what the kernel reads, usable from read-only memory.
// No camera model here: firmware that flashes precomputed tables includes only
// this header and remap.hpp.
//
// Layout, for an output image of width x height pixels:
//   pixel_code[width * height]  one byte per output pixel, row-major:
//                                 bits 0-1: log2 of the taps across the pixel
//                                           along c (columns, azimuth),
//                                 bits 2-3: log2 of the taps along k (rows),
//                                 bits 4-7: zero;
//                               so 1, 2, 4 or 8 taps per axis and a power-of-two
//                               total. remap_unmapped (0xFF): outside the
//                               camera's image or valid field of view, no taps,
//                               the kernel writes 0.
//   row_start[height + 1]       index in taps[] of each output row's first tap;
//                               row_start[height] is the number of taps, so
//                               rows can be remapped independently (streaming).
//   taps[row_start[height]]     the pixels' taps in row-major pixel order.
// Memory: 1 byte per pixel + 6 bytes per tap + 4 bytes per row (+ 4), see
// remap_table_bytes().
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/status.hpp"

namespace beeline {

// One bilinear sample between raw pixels (x, y), (x+1, y), (x, y+1), (x+1, y+1),
// with Q7 weights fx, fy in 0..remap_one (inclusive). Always x <= raw_width - 2
// and y <= raw_height - 2: a position on the last column is x = raw_width - 2,
// fx = 128 (the same for rows), so the kernel never reads past the image.
struct RemapTap {
  std::uint16_t x, y;
  std::uint8_t fx, fy;
};
static_assert(sizeof(RemapTap) == 6, "RemapTap must pack to 6 bytes: tables are stored and flashed as bytes");

constexpr std::uint8_t remap_unmapped = 0xFF;
constexpr int remap_max_log2_taps_per_axis = 3;  // 8 taps per axis, 64 per pixel

constexpr std::uint8_t remap_code(int log2_taps_c, int log2_taps_k) noexcept {
  return static_cast<std::uint8_t>((log2_taps_c & 3) | ((log2_taps_k & 3) << 2));
}
constexpr int remap_code_log2_c(std::uint8_t code) noexcept { return code & 3; }
constexpr int remap_code_log2_k(std::uint8_t code) noexcept { return (code >> 2) & 3; }
// log2 of the pixel's total number of taps (0 for unmapped pixels).
constexpr int remap_code_log2_taps(std::uint8_t code) noexcept {
  return code == remap_unmapped ? 0 : remap_code_log2_c(code) + remap_code_log2_k(code);
}
constexpr std::uint32_t remap_code_taps(std::uint8_t code) noexcept {
  return code == remap_unmapped ? 0u : (1u << remap_code_log2_taps(code));
}
constexpr bool remap_code_valid(std::uint8_t code) noexcept { return code == remap_unmapped || code <= 0x0F; }

// Bytes of a table: 1 code byte per pixel, 4 bytes per row start (height + 1
// of them) and 6 bytes per tap.
constexpr std::size_t remap_table_bytes(int width, int height, std::size_t num_taps) noexcept {
  return (width <= 0 || height <= 0)
             ? 0
             : static_cast<std::size_t>(width) * static_cast<std::size_t>(height) +
                   (static_cast<std::size_t>(height) + 1) * sizeof(std::uint32_t) + num_taps * sizeof(RemapTap);
}

// A table in memory the kernel only reads (flash, or a RemapTableStorage).
struct RemapTableView {
  int raw_width = 0;   // the camera image this table samples
  int raw_height = 0;
  int width = 0;       // the remapped image it produces
  int height = 0;
  const std::uint8_t* pixel_code = nullptr;  // width * height
  const std::uint32_t* row_start = nullptr;  // height + 1
  const RemapTap* taps = nullptr;            // row_start[height]

  std::uint32_t num_taps() const noexcept { return row_start != nullptr && height > 0 ? row_start[height] : 0u; }
  std::size_t bytes() const noexcept { return remap_table_bytes(width, height, num_taps()); }
};

// A table owned by value, for static memory: up to W x H output pixels and
// MaxTaps taps. The runtime sizes are set by generation (or by the user who
// fills the arrays from a file).
template <int W, int H, std::size_t MaxTaps>
struct RemapTableStorage {
  static_assert(W > 0 && H > 0 && MaxTaps > 0, "capacity must be positive");
  static constexpr int max_width = W;
  static constexpr int max_height = H;
  static constexpr std::size_t max_taps = MaxTaps;
  static constexpr std::size_t bytes() noexcept { return remap_table_bytes(W, H, MaxTaps); }

  int raw_width = 0;
  int raw_height = 0;
  int width = 0;
  int height = 0;
  std::uint8_t pixel_code[static_cast<std::size_t>(W) * static_cast<std::size_t>(H)] = {};
  std::uint32_t row_start[static_cast<std::size_t>(H) + 1] = {};
  RemapTap taps[MaxTaps] = {};

  RemapTableView view() const noexcept { return {raw_width, raw_height, width, height, pixel_code, row_start, taps}; }
};

// Checks a whole table once, e.g. after loading it from flash or a file:
// sizes, row_start (starts at 0, never decreases, each row's span equals the
// taps its codes claim, total <= tap_capacity), every code, and every tap
// (inside the raw image, weights <= 128). Returns null_buffer, zero_size,
// too_large (more taps than tap_capacity) or table_corrupt.
// O(pixels + taps); the kernel itself keeps only checks that cost nothing per pixel.
inline Status validate_remap_table(const RemapTableView& t,
                                   std::size_t tap_capacity = static_cast<std::size_t>(-1)) noexcept {
  if (t.pixel_code == nullptr || t.row_start == nullptr || t.taps == nullptr) return Status::null_buffer;
  if (t.width <= 0 || t.height <= 0 || t.raw_width <= 0 || t.raw_height <= 0) return Status::zero_size;
  if (t.row_start[0] != 0) return Status::table_corrupt;
  if (t.row_start[t.height] > tap_capacity) return Status::too_large;
  const long xmax = static_cast<long>(t.raw_width) - 2;
  const long ymax = static_cast<long>(t.raw_height) - 2;
  const std::uint8_t* code = t.pixel_code;
  for (int k = 0; k < t.height; ++k) {
    const std::uint32_t begin = t.row_start[k];
    const std::uint32_t end = t.row_start[k + 1];
    if (end < begin || end > t.row_start[t.height]) return Status::table_corrupt;
    std::uint64_t claimed = 0;
    for (int c = 0; c < t.width; ++c, ++code) {
      if (!remap_code_valid(*code)) return Status::table_corrupt;
      claimed += remap_code_taps(*code);
    }
    if (claimed != end - begin) return Status::table_corrupt;
    for (std::uint32_t i = begin; i < end; ++i) {
      const RemapTap& p = t.taps[i];
      if (p.x > xmax || p.y > ymax || p.fx > remap_one || p.fy > remap_one) return Status::table_corrupt;
    }
  }
  return Status::ok;
}

}  // namespace beeline
