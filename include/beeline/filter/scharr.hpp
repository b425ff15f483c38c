// 3x3 Scharr derivative, scalar integer code. This is the specification that
// the SIMD backends (filter/scharr_sse2.hpp, filter/scharr_avx2.hpp,
// filter/scharr_neon.hpp, filter/scharr_dsp.hpp) must match bit for bit.
//
// Axis::y (the coaxial matching axis) is the derivative along the row index k:
//     [-3 -10 -3]
//     [ 0   0  0]      (cv::Scharr dx = 0, dy = 1)
//     [ 3  10  3]
// Axis::x is its transpose (cv::Scharr dx = 1, dy = 0). Borders follow
// OpenCV's default BORDER_REFLECT_101 (-1 -> 1, n -> n - 2; an extent of 1
// maps every neighbour to 0), so scharr() equals cv::Scharr(src, dst, CV_16S,
// dx, dy) exactly, for every size including 1-pixel-wide or -high images.
//
// The kernels work row by row from three source row pointers, so a caller
// can stream an image through a three-row ring buffer (scharr_row_*), or
// compute a band of rows of a whole image (scharr_rows, scharr_u8_rows).
// dst must not overlap src: each output row reads the source row below it.
//
// Backends. A backend computes the first interior columns of a row,
// [1, x) for the x it returns, and the scalar code here the rest and the two
// border columns. Each kernel takes it as a template parameter,
// scharr_backend::Default (core/target.hpp's choice) unless named: Avx2 on
// AVX2 builds, on a plain x86-64 build the run-time dispatch between it and
// Sse2 (X86Dispatch; Sse2 with BEELINE_NO_X86_DISPATCH), Neon on AArch64 and
// ARMv7-A with NEON, Dsp on the Cortex-M4/M7 builds (Axis::y only), and
// Scalar, whose call does nothing, elsewhere.
#pragma once

#include <cstddef>
#include <cstdint>

#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"
#include "beeline/filter/scharr_avx2.hpp"
#include "beeline/filter/scharr_dsp.hpp"
#include "beeline/filter/scharr_neon.hpp"
#include "beeline/filter/scharr_sse2.hpp"

namespace beeline {

namespace scharr_backend {

// The specification alone: the row calls do nothing.
struct Scalar {
  static constexpr Target target = Target::scalar;
  static int row_s16(const std::uint8_t*, const std::uint8_t*, const std::uint8_t*, int, Axis, std::int16_t*) noexcept {
    return 1;
  }
  static int row_u8(const std::uint8_t*, const std::uint8_t*, const std::uint8_t*, int, Axis, int,
                    std::uint8_t*) noexcept {
    return 1;
  }
};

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

}  // namespace scharr_backend

namespace detail {

// Gradient at column x given its left and right neighbour columns (already
// border-resolved). |g| <= 16 * 255 = 4080, so int arithmetic never overflows.
inline int scharr_at(const std::uint8_t* above, const std::uint8_t* centre, const std::uint8_t* below, int xl, int x,
                     int xr, Axis axis) noexcept {
  if (axis == Axis::y) {
    return 3 * (int{below[xl]} - int{above[xl]}) + 10 * (int{below[x]} - int{above[x]}) +
           3 * (int{below[xr]} - int{above[xr]});
  }
  return 3 * (int{above[xr]} - int{above[xl]}) + 10 * (int{centre[xr]} - int{centre[xl]}) +
         3 * (int{below[xr]} - int{below[xl]});
}

// Runs `store(x, g)` for every column of one output row but the interior
// columns [1, x_begin), which a backend has done. The border columns are
// resolved apart from the interior loop, which has no branches on x.
template <typename Store>
inline void scharr_row_apply(const std::uint8_t* above, const std::uint8_t* centre, const std::uint8_t* below,
                             int width, Axis axis, int x_begin, Store store) noexcept {
  if (width == 1) {
    store(0, scharr_at(above, centre, below, 0, 0, 0, axis));
    return;
  }
  store(0, scharr_at(above, centre, below, 1, 0, 1, axis));
  for (int x = x_begin; x < width - 1; ++x) store(x, scharr_at(above, centre, below, x - 1, x, x + 1, axis));
  store(width - 1, scharr_at(above, centre, below, width - 2, width - 1, width - 2, axis));
}

// Reflect-101 neighbour rows of row y in an image of `height` rows.
constexpr int reflect101_prev(int y, int height) noexcept { return y > 0 ? y - 1 : (height > 1 ? 1 : 0); }
constexpr int reflect101_next(int y, int height) noexcept {
  return y < height - 1 ? y + 1 : (height > 1 ? height - 2 : 0);
}

// The 8-bit mapping, without argument checks (shift in 0..8).
constexpr std::uint8_t scharr_to_u8(int g, int shift) noexcept {
  // For shift 0 there is nothing to round; 1 << -1 would be undefined.
  const int rounding = shift > 0 ? 1 << (shift - 1) : 0;
  // >> on a negative int is arithmetic on every supported compiler (and defined so in C++20).
  const int v = 128 + ((g + rounding) >> shift);
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

template <typename Dst>
constexpr Status scharr_check(const ImageView<const std::uint8_t>& src, const ImageView<Dst>& dst, Axis axis,
                              int row_begin, int row_end) noexcept {
  if (Status s = check_view(src); s != Status::ok) return s;
  if (Status s = check_view(dst); s != Status::ok) return s;
  if (!src.same_size(dst)) return Status::size_mismatch;
  if (axis != Axis::x && axis != Axis::y) return Status::bad_parameter;
  if (row_begin < 0 || row_end < row_begin || row_end > src.height) return Status::bad_parameter;
  return Status::ok;
}

}  // namespace detail

// The 8-bit scaled output used for matching: 128 + round(g / 2^shift),
// saturated to 0..255, rounding half up (arithmetic shift). Valid shift: 0..8.
// The default scale of the 8-bit output, g / 2^shift + 128. Shift 4 clips
// only beyond |g| = 2032 (a step of about 127 grey levels, g = 16 * step);
// a smaller shift keeps more resolution of weak texture but clips strong
// texture, which bends the SAD cost curve and costs sub-pixel accuracy (on
// the band-limited test texture: 0.12 px RMS at shift 2, 0.05 px at shift 4).
constexpr int scharr_default_shift = 4;

constexpr bool scharr_shift_valid(int shift) noexcept { return shift >= 0 && shift <= 8; }
constexpr std::uint8_t scharr_to_u8(int g, int shift) noexcept { return detail::scharr_to_u8(g, shift); }

// One output row from three source rows of `width` pixels: the row above, the
// row itself and the row below (for the image's first or last row, pass the
// reflect-101 neighbour, i.e. row 1 or row height - 2, or the row itself if
// the image has one row). No argument checks: this is the inner kernel
// (width >= 1, axis x or y, shift 0..8).
template <typename Backend = scharr_backend::Default>
inline void scharr_row_s16(const std::uint8_t* above, const std::uint8_t* centre, const std::uint8_t* below,
                           int width, Axis axis, std::int16_t* out) noexcept {
  const int x_begin = Backend::row_s16(above, centre, below, width, axis, out);
  detail::scharr_row_apply(above, centre, below, width, axis, x_begin,
                           [out](int x, int g) noexcept { out[x] = static_cast<std::int16_t>(g); });
}

template <typename Backend = scharr_backend::Default>
inline void scharr_row_u8(const std::uint8_t* above, const std::uint8_t* centre, const std::uint8_t* below, int width,
                          Axis axis, int shift, std::uint8_t* out) noexcept {
  const int x_begin = Backend::row_u8(above, centre, below, width, axis, shift, out);
  detail::scharr_row_apply(above, centre, below, width, axis, x_begin,
                           [out, shift](int x, int g) noexcept { out[x] = detail::scharr_to_u8(g, shift); });
}

// Output rows [row_begin, row_end) of the Scharr derivative of the whole
// image src (rows outside the band are read as neighbours, not written).
template <typename Backend = scharr_backend::Default>
inline Status scharr_rows(ImageView<const std::uint8_t> src, ImageView<std::int16_t> dst, int row_begin, int row_end,
                          Axis axis = Axis::y) noexcept {
  if (Status s = detail::scharr_check(src, dst, axis, row_begin, row_end); s != Status::ok) return s;
  for (int y = row_begin; y < row_end; ++y) {
    scharr_row_s16<Backend>(src.row(detail::reflect101_prev(y, src.height)), src.row(y),
                   src.row(detail::reflect101_next(y, src.height)), src.width, axis, dst.row(y));
  }
  return Status::ok;
}

template <typename Backend = scharr_backend::Default>
inline Status scharr_u8_rows(ImageView<const std::uint8_t> src, ImageView<std::uint8_t> dst, int row_begin,
                             int row_end, Axis axis = Axis::y, int shift = scharr_default_shift) noexcept {
  if (Status s = detail::scharr_check(src, dst, axis, row_begin, row_end); s != Status::ok) return s;
  if (!scharr_shift_valid(shift)) return Status::bad_parameter;
  for (int y = row_begin; y < row_end; ++y) {
    scharr_row_u8<Backend>(src.row(detail::reflect101_prev(y, src.height)), src.row(y),
                  src.row(detail::reflect101_next(y, src.height)), src.width, axis, shift, dst.row(y));
  }
  return Status::ok;
}

// The whole image; bit-exact with cv::Scharr(src, dst, CV_16S, axis == x, axis == y).
template <typename Backend = scharr_backend::Default>
inline Status scharr(ImageView<const std::uint8_t> src, ImageView<std::int16_t> dst, Axis axis = Axis::y) noexcept {
  return scharr_rows<Backend>(src, dst, 0, src.height, axis);
}

// The whole image, scaled to 8 bits for the SAD matcher (see scharr_to_u8).
template <typename Backend = scharr_backend::Default>
inline Status scharr_u8(ImageView<const std::uint8_t> src, ImageView<std::uint8_t> dst, Axis axis = Axis::y,
                        int shift = scharr_default_shift) noexcept {
  return scharr_u8_rows<Backend>(src, dst, 0, src.height, axis, shift);
}

}  // namespace beeline
