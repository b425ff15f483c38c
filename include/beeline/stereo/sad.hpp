// 1-D SAD block matching along the rows (the coaxial axis), equiangular
// sub-pixel fit and bidirectional check, streaming over rows.
//
// Scalar integer code: this is the specification every SIMD backend matches
// bit for bit.
//
// Backends. The loops that dominate (the column-sum update, the box sums, the
// argmin across the disparity planes, the reverse minimum (the fold into the
// rear rows, or its form over the ring of cost planes), and the
// per-column decisions with their sub-pixel fit, except the uniqueness test,
// and the bidirectional check, except lr_average)
// each start with one call to the backend, `c = Backend::loop(..., 0, width)`,
// which does the vector body and returns the column it reached; the scalar
// loop after it, the specification, finishes the row (all of it for
// sad_backend::Scalar, stereo/sad_scalar.hpp, whose calls do nothing). The
// backend is a template parameter, defaulting to the build's target
// (core/target.hpp): SSE2
// (stereo/sad_sse2.hpp), AVX2 (stereo/sad_avx2.hpp), NEON (stereo/sad_neon.hpp),
// the Cortex-M DSP extension (stereo/sad_dsp.hpp), or Scalar; a plain
// x86-64 build defaults to X86Dispatch (stereo/sad_dispatch.hpp), AVX-512
// (stereo/sad_avx512.hpp), AVX2 or SSE2 as the CPU allows. So
// SadMatcher<W, D, sad_backend::Scalar> and SadMatcher<W, D,
// sad_backend::Avx2> are distinct types that one program can hold side by
// side.
//
// Convention (geometry.md): the front pixel at (column c, row k) matches the
// rear pixel at (c, k + d), d >= 0. The cost of disparity d at front row k is
//   C(k, c, d) = sum over the window of |F(k + i, c + j) - R(k + i + d, c + j)|.
// The reverse (rear-referenced) cost is read from the same costs along the
// other diagonal, C_rear(k', c, d) = C(k' - d, c, d), so the bidirectional
// check needs no second cost volume: each front cost row is folded, as it is
// made, into a running minimum for the D rear rows it reaches; or (the SIMD
// backends, Backend::rear_cost_ring) the last D front rows' cost planes are
// kept, and each rear row takes the same minimum from them when its last
// contribution, front row k', is made.
//
// Matching along image columns (Middlebury's x axis) is the same problem on
// transposed images; the CLI does that transposition.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"
#include "beeline/stereo/sad_avx2.hpp"
#include "beeline/stereo/sad_avx512.hpp"
#include "beeline/stereo/sad_dispatch.hpp"
#include "beeline/stereo/sad_dsp.hpp"
#include "beeline/stereo/sad_neon.hpp"
#include "beeline/stereo/sad_scalar.hpp"
#include "beeline/stereo/sad_sse2.hpp"

namespace beeline {

struct MatchParams {
  int window = 9;              // odd, 3..31: the window's rows, along the search (square unless window_cols)
  int num_disparities = 16;    // d in [0, num_disparities)
  bool lr_check = true;        // bidirectional check
  int lr_tolerance_q4 = 16;    // largest |forward - reverse| kept, in 1/16 px
  int uniqueness_percent = 0;  // reject if another d (not a neighbour) costs <= (1 + p/100) C0; 0: off
  int texture_threshold = 0;   // reject if the window's sum of |F - 128| is below this; 0: off
  // With lr_check: a kept pixel's output is the mean of its forward disparity
  // and the reverse disparity where it lands (interpolated between the two
  // rear rows about k + v). The two sub-pixel estimates come from different
  // windows, so their errors partly cancel: the arena's disparity RMS drops
  // from 0.112 to 0.096 px (README). Off: the forward disparity, as matched.
  bool lr_average = false;
  // The window's columns, odd, 3..15; 0: window (square). rows x cols is
  // at most sad_max_window_area. Across the columns the disparity changes
  // with the viewing angle (on a floor 13 px below the axis, by about 1 px
  // over 9 columns at 30 degrees), and a wide window averages those
  // disparities with the texture's weights; a narrow, tall window keeps the
  // texture without that spread (the arena's mean radial error: 0.91 % at
  // 9 x 9, 0.48 % at 21 rows x 5 columns; README).
  int window_cols = 0;

  constexpr int rows() const noexcept { return window; }
  constexpr int cols() const noexcept { return window_cols == 0 ? window : window_cols; }
};

constexpr int sad_max_window = 15;       // the largest square window, and the most columns
constexpr int sad_max_window_rows = 31;  // the most rows of a window
constexpr int sad_max_window_area = sad_max_window * sad_max_window;

// The window rules configure() applies, for callers that check a setting
// first and name it in their message (the rig file, the CLI).
constexpr bool sad_window_rows_valid(int rows) noexcept {
  return rows >= 3 && rows <= sad_max_window_rows && rows % 2 == 1;
}
constexpr bool sad_window_cols_valid(int cols) noexcept {  // 0: square
  return cols == 0 || (cols >= 3 && cols <= sad_max_window && cols % 2 == 1);
}
constexpr bool sad_window_area_valid(const MatchParams& p) noexcept {
  return p.rows() * p.cols() <= sad_max_window_area;
}

namespace sad_detail {

// Whether a backend is a run-time dispatch (stereo/sad_dispatch.hpp): one
// that names its two backends, so that the matcher chooses once per match().
template <typename B, typename = void>
struct dispatches {
  static constexpr bool value = false;
};
template <typename B>
struct dispatches<B, std::void_t<typename B::avx512_backend, typename B::avx2_backend, typename B::sse2_backend>> {
  static constexpr bool value = true;
};

constexpr std::uint16_t cost_none = 0xFFFF;  // no match possible; real costs are <= 225 * 255 = 57375
static_assert(sad_max_window_area * 255 < cost_none, "window sums must fit 16 bits");
static_assert(sad_max_window_rows * 255 < cost_none, "column sums must fit 16 bits");
// configure() caps uniqueness_percent at 1000: c0 (100 + p) must fit a 32-bit long (Cortex-M).
constexpr long sad_max_uniqueness_percent = 1000;
static_assert(long{sad_max_window_area * 255} * (100 + sad_max_uniqueness_percent) <= 2147483647L,
              "the uniqueness product must fit 32 bits");

inline int absdiff(int a, int b) noexcept { return a > b ? a - b : b - a; }

// Equiangular (V-shaped) fit of Shimizu and Okutomi, geometry.md:
//   delta = (C- - C+) / (2 (max(C-, C+) - C0)), in [-1/2, 1/2],
// rounded to 1/16 px, half away from zero. The quotient is an exact integer
// division here; because 32a + den2 < 2^23 and 2 den2 < 2^18, a float
// division gives the same floor, which is what the SIMD backends use.
inline int subpixel_q4(int c_minus, int c0, int c_plus) noexcept {
  const int hi = c_minus > c_plus ? c_minus : c_plus;
  const int den2 = 2 * (hi - c0);
  if (den2 <= 0) return 0;
  const int a = absdiff(c_minus, c_plus);
  const int q = (32 * a + den2) / (2 * den2);
  return c_minus > c_plus ? q : -q;
}

}  // namespace sad_detail

namespace sad_backend {

// The build's backend.
#if BEELINE_TARGET_AVX2
using Default = Avx2;
#elif BEELINE_X86_DISPATCH
using Default = X86Dispatch;  // AVX-512, AVX2 or SSE2, chosen at run time
#elif BEELINE_TARGET_SSE2
using Default = Sse2;
#elif BEELINE_TARGET_NEON
using Default = Neon;
#elif BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
using Default = Dsp;
#else
using Default = Scalar;
#endif

}  // namespace sad_backend

// MaxWidth and MaxDisparities fix the working memory (static arrays, no heap),
// O(W x D) and independent of the image height and the window: the column
// sums and the current cost row (D x W each, 16-bit), the running reverse
// minimum of the D rear rows in flight (10 bytes per column and row), their
// reverse disparities (D x W, 16-bit), the texture sums (2 W) and the front
// minimum (3 W): working_bytes = 16 W D + 7 W. Reference configuration
// (W = 200, D = 16): 52,600 bytes. The SSE2, AVX2, AVX-512 and NEON backends
// keep the last D front rows' cost planes instead of the rear rows' running
// minima, fewer instructions for more memory: 2 W D (D + 2) + 14 W, 118,000
// bytes at the reference configuration. Place the object in static memory.
// Layouts are d-major (one contiguous row of columns per disparity), so that
// every step vectorises across columns.
template <int MaxWidth, int MaxDisparities, typename Backend = sad_backend::Default>
class SadMatcher {
  static_assert(MaxWidth >= 3, "MaxWidth must hold a window");
  static_assert(MaxDisparities >= 1 && MaxDisparities <= 64, "disparity ranges up to 64");
  // d fits best_d_'s uint8 and the Q4 disparity (d + 1/2) * 16 fits int16.
  static_assert((MaxDisparities - 1) * disparity_one + disparity_one / 2 <= 32767, "Q4 disparities must fit int16");

 public:
  static constexpr int max_width = MaxWidth;
  static constexpr int max_disparities = MaxDisparities;
  using backend = Backend;
  // How the reverse minimum is kept: folded into each rear row as the front
  // rows arrive, or read from a ring of the last D front rows' cost planes.
  static constexpr bool cost_ring = Backend::rear_cost_ring;

 private:
  static constexpr std::size_t cost_rows = cost_ring ? MaxDisparities : 1;
  static constexpr std::size_t fold_rows = cost_ring ? 1 : MaxDisparities;

 public:
  static constexpr std::size_t working_bytes =
      cost_ring ? 2 * static_cast<std::size_t>(MaxWidth) * MaxDisparities * (MaxDisparities + 2) +
                      14 * static_cast<std::size_t>(MaxWidth)
                : 16 * static_cast<std::size_t>(MaxWidth) * MaxDisparities + 7 * static_cast<std::size_t>(MaxWidth);

  // Checks the parameters for images of width x height; match() then
  // accepts only images of that size.
  Status configure(const MatchParams& p, int width, int height) noexcept {
    configured_ = false;
    if (width <= 0 || height <= 0) return Status::zero_size;
    if (width > MaxWidth) return Status::too_large;
    if (!sad_window_rows_valid(p.window) || !sad_window_cols_valid(p.window_cols) || !sad_window_area_valid(p))
      return Status::bad_window;
    if (p.cols() > width || p.rows() > height) return Status::window_too_large;
    if (p.num_disparities < 1 || p.num_disparities > MaxDisparities || p.num_disparities >= height)
      return Status::bad_disparity_range;
    if (p.lr_tolerance_q4 < 0 || p.uniqueness_percent < 0 ||
        p.uniqueness_percent > sad_detail::sad_max_uniqueness_percent ||
        p.texture_threshold < 0 || p.texture_threshold > 65535)
      return Status::bad_parameter;
    params_ = p;
    width_ = width;
    height_ = height;
    configured_ = true;
    return Status::ok;
  }

  // The configured parameters (all zero before a configure() succeeds).
  const MatchParams& params() const noexcept { return params_; }

  // Writes the front-referenced disparity (Q4; negative = invalid, with the
  // reason) for every pixel of `disparity`.
  Status match(ImageView<const std::uint8_t> front, ImageView<const std::uint8_t> rear,
               ImageView<disparity_q4> disparity) noexcept {
    Status s = check_view(front);
    if (s == Status::ok) s = check_view(rear);
    if (s == Status::ok) s = check_view(disparity);
    if (s != Status::ok) return s;
    if (!configured_) return Status::not_configured;
    if (!front.same_size(rear) || !front.same_size(disparity)) return Status::size_mismatch;
    if (!front.same_size(width_, height_)) return Status::size_mismatch;

    const int r = params_.window / 2;
    for (int k = 0; k < height_; ++k) {
      if (k < r || k > height_ - 1 - r) fill_row(disparity.row(k), disparity_border);
    }
    fill_cost_borders();
    if constexpr (sad_detail::dispatches<Backend>::value) {  // the run-time choice, once per call
      const Target t = Backend::chosen();
      if (t == Target::avx512)
        match_rows<typename Backend::avx512_backend>(front, rear, disparity);
      else if (t == Target::avx2)
        match_rows<typename Backend::avx2_backend>(front, rear, disparity);
      else
        match_rows<typename Backend::sse2_backend>(front, rear, disparity);
    } else {
      match_rows<Backend>(front, rear, disparity);
    }
    return Status::ok;
  }

 private:
  // The rows, each of B's calls made directly (B: Backend, or the backend a
  // run-time dispatch chose).
  template <typename B>
  void match_rows(const ImageView<const std::uint8_t>& front, const ImageView<const std::uint8_t>& rear,
                  ImageView<disparity_q4>& disparity) noexcept {
    const int h = height_;
    const int n = params_.num_disparities;
    const int r = params_.window / 2;
    int next_check = r;  // the next front row awaiting its reverse check
    for (int k = r; k <= h - 1 - r; ++k) {
      // Disparities whose rear window stays inside the image: k + r + d <= h - 1.
      const int nd = (h - r - k) < n ? (h - r - k) : n;
      update_column_sums<B>(front, rear, k, nd);
      std::uint16_t* cost = cost_row(k);
      aggregate_row<B>(cost, nd);
      decide_front_row<B>(cost, nd, disparity.row(k));
      if (params_.lr_check) {
        if constexpr (cost_ring)
          rear_minimum_from_ring<B>(k);
        else
          fold_into_rear_rows<B>(cost, k, nd);
        decide_rear_row<B>(k);
        // Front row kk needs rear rows up to kk + n - 1, all decided by now.
        for (; next_check <= k - (n - 1); ++next_check) check_row<B>(disparity.row(next_check), next_check);
      }
    }
    if (params_.lr_check) {
      for (; next_check <= h - 1 - r; ++next_check) check_row<B>(disparity.row(next_check), next_check);
    }
  }

  std::size_t w() const noexcept { return static_cast<std::size_t>(width_); }
  template <typename T>  // std::uint16_t, or const
  T* plane(T* base, int d) const noexcept {
    return base + static_cast<std::size_t>(d) * w();
  }
  std::size_t slot(int k) const noexcept {
    return static_cast<std::size_t>(k % params_.num_disparities) * w();
  }
  // Front row k's cost planes: the one row, or the ring's slot k % n.
  std::uint16_t* cost_row(int k) noexcept {
    return cost_ring ? cost_ + slot(k) * static_cast<std::size_t>(params_.num_disparities) : cost_;
  }
  // Rear row k's running minimum: slot k % n of the fold's, or the one row.
  std::size_t rear_slot(int k) const noexcept { return cost_ring ? 0 : slot(k); }
  std::int16_t* rear_row(int k) noexcept { return rear_ring_ + slot(k); }
  void fill_row(disparity_q4* out, disparity_q4 v) const noexcept {
    for (int c = 0; c < width_; ++c) out[c] = v;
  }

  // Column sums over the window rows, V(d, c) = sum_i |F(k+i, c) - R(k+i+d, c)|,
  // computed at the first row and then slid down one row at a time. The valid
  // range nd only shrinks as k grows, so every d < nd was valid at k - 1.
  // 16-bit lanes throughout: a column sum is at most 31 * 255.
  template <typename B>
  void update_column_sums(const ImageView<const std::uint8_t>& f, const ImageView<const std::uint8_t>& b, int k,
                          int nd) noexcept {
    const int wi = width_;
    const int r = params_.window / 2;
    const bool texture = params_.texture_threshold > 0;
    if (k == r) {
      for (int d = 0; d < nd; ++d) {
        std::uint16_t* v = plane(vsum_, d);
        for (int c = 0; c < wi; ++c) v[c] = 0;
        for (int i = 0; i < 2 * r + 1; ++i) accumulate_absdiff<B>(f.row(i), b.row(i + d), v, wi);
      }
      if (texture) {
        for (int c = 0; c < wi; ++c) tex_col_[c] = 0;
        for (int i = 0; i < 2 * r + 1; ++i) accumulate_absdiff<B>(f.row(i), nullptr, tex_col_, wi);
      }
      return;
    }
    const std::uint8_t* f_in = f.row(k + r);
    const std::uint8_t* f_out = f.row(k - r - 1);
    for (int d = 0; d < nd; ++d) {
      std::uint16_t* v = plane(vsum_, d);
      const std::uint8_t* b_in = b.row(k + r + d);
      const std::uint8_t* b_out = b.row(k - r - 1 + d);
      for (int c = B::slide_absdiff(f_in, b_in, f_out, b_out, v, 0, wi); c < wi; ++c)
        v[c] = static_cast<std::uint16_t>(v[c] + absdiff_u8(f_in[c], b_in[c]) - absdiff_u8(f_out[c], b_out[c]));
    }
    if (texture) {
      for (int c = B::slide_absdiff(f_in, nullptr, f_out, nullptr, tex_col_, 0, wi); c < wi; ++c)
        tex_col_[c] = static_cast<std::uint16_t>(tex_col_[c] + absdiff_u8(f_in[c], 128) - absdiff_u8(f_out[c], 128));
    }
  }

  static std::uint8_t absdiff_u8(std::uint8_t a, std::uint8_t b) noexcept {
    return static_cast<std::uint8_t>(a > b ? a - b : b - a);
  }
  // v += |a - b| (b == nullptr: |a - 128|, the texture measure).
  template <typename B>
  static void accumulate_absdiff(const std::uint8_t* a, const std::uint8_t* b, std::uint16_t* v, int wi) noexcept {
    for (int c = B::accumulate_absdiff(a, b, v, 0, wi); c < wi; ++c)
      v[c] = static_cast<std::uint16_t>(v[c] + absdiff_u8(a[c], b ? b[c] : static_cast<std::uint8_t>(128)));
  }

  // Horizontal window sums of the column sums: the window cost of each
  // column. Border columns and disparities out of range get cost_none.
  template <typename B>
  void aggregate_row(std::uint16_t* cost, int nd) noexcept {
    const int n = params_.num_disparities;
    const int r = params_.cols() / 2;  // across the columns
    for (int d = 0; d < n; ++d) {
      std::uint16_t* out = plane(cost, d);
      if (d < nd) {
        box_sum<B>(plane(vsum_, d), out, r);
      } else {
        for (int c = 0; c < width_; ++c) out[c] = sad_detail::cost_none;
      }
    }
    if (params_.texture_threshold > 0) box_sum<B>(tex_col_, tex_row_, r);
  }

  // The r border columns at each end of every cost plane (and of the
  // texture row) are cost_none at every row: written once per match(), so
  // that box_sum writes the interior only (per plane and row, the two short
  // fills cost more than the sums of a narrow row's last block).
  void fill_cost_borders() noexcept {
    const int wi = width_;
    const int n = params_.num_disparities;
    const int r = params_.cols() / 2;
    for (int k = 0; k < (cost_ring ? n : 1); ++k)
      for (int d = 0; d < n; ++d) {
        std::uint16_t* out = plane(cost_row(k), d);
        for (int c = 0; c < r; ++c) out[c] = out[wi - 1 - c] = sad_detail::cost_none;
      }
    for (int c = 0; c < r; ++c) tex_row_[c] = tex_row_[wi - 1 - c] = sad_detail::cost_none;
  }

  // out[c] = sum of in[c - r .. c + r] for c in [r, w - r), summed directly
  // (not as a running sum) so that columns are independent and the loop
  // vectorises. The border columns are fill_cost_borders()'s.
  template <typename B>
  void box_sum(const std::uint16_t* in, std::uint16_t* out, int r) const noexcept {
    const int wi = width_;
    const int n = wi - 2 * r;
    std::uint16_t* o = out + r;
    const int c0 = B::box_sum(in, o, 2 * r + 1, 0, n);
    for (int c = c0; c < n; ++c) o[c] = in[c];
    for (int j = 1; j <= 2 * r; ++j) {
      const std::uint16_t* src = in + j;
      for (int c = c0; c < n; ++c) o[c] = static_cast<std::uint16_t>(o[c] + src[c]);
    }
  }

  // Running winner-take-all across the planes, columns independent: the
  // lowest cost and its d (the lowest d on ties) for every column.
  template <typename B>
  void argmin_planes(const std::uint16_t* const* planes, int count) noexcept {
    const int wi = width_;
    const int c0 = B::argmin(planes, count, best_cost_, best_d_, 0, wi);
    for (int c = c0; c < wi; ++c) best_cost_[c] = planes[0][c], best_d_[c] = 0;
    for (int d = 1; d < count; ++d) {
      const std::uint16_t* p = planes[d];
      for (int c = c0; c < wi; ++c) {
        const bool lower = p[c] < best_cost_[c];
        best_cost_[c] = lower ? p[c] : best_cost_[c];
        best_d_[c] = lower ? static_cast<std::uint8_t>(d) : best_d_[c];
      }
    }
  }

  // Winner-take-all over d, then the search-range cut, texture, uniqueness
  // and the sub-pixel fit.
  template <typename B>
  void decide_front_row(std::uint16_t* cost, int nd, disparity_q4* out) noexcept {
    const int wi = width_;
    const int n = params_.num_disparities;
    const int r = params_.cols() / 2;  // border columns
    const int uniq = params_.uniqueness_percent;
    const std::uint16_t* planes[64];
    planes[0] = plane(cost, 0);  // nd >= 1; set apart so that the compiler sees it set
    for (int d = 1; d < nd; ++d) planes[d] = plane(cost, d);
    argmin_planes<B>(planes, nd);
    // The backend decides without the uniqueness test only.
    const int c_start = uniq > 0 ? 0
                                 : B::decide_front(planes, nd, n, r, wi, best_d_, best_cost_,
                                                         params_.texture_threshold > 0 ? tex_row_ : nullptr,
                                                         params_.texture_threshold, out, 0);
    for (int c = c_start; c < wi; ++c) {
      if (c < r || c > wi - 1 - r) {
        out[c] = disparity_border;
        continue;
      }
      const int best = best_d_[c];
      const int c0 = best_cost_[c];
      // Near the bottom edge the search is cut short (nd < n); a minimum at
      // the cut is no evidence of a match, only of a disparity out of reach.
      if (best == nd - 1 && nd < n) {
        out[c] = disparity_border;
        continue;
      }
      if (params_.texture_threshold > 0 && tex_row_[c] < params_.texture_threshold) {
        out[c] = disparity_no_texture;
        continue;
      }
      if (uniq > 0) {
        const long limit = static_cast<long>(c0) * (100 + uniq);
        bool unique = true;
        for (int d = 0; d < nd && unique; ++d)
          unique = (d >= best - 1 && d <= best + 1) || 100L * planes[d][c] > limit;
        if (!unique) {
          out[c] = disparity_not_unique;
          continue;
        }
      }
      int q = 0;
      if (best > 0 && best < nd - 1) q = sad_detail::subpixel_q4(planes[best - 1][c], c0, planes[best + 1][c]);
      out[c] = static_cast<disparity_q4>(best * disparity_one + q);
    }
  }

  // The reverse costs of rear row k' are C_rear(k', c, d) = C(k' - d, c, d):
  // front row k contributes plane d to rear row k + d. A rear row receives
  // d = dmax(k') = min(n - 1, k' - r) first, from front row k' - dmax, then
  // d - 1 from the next front row, down to d = 0 from front row k'. The
  // running state per rear row and column keeps the minimum (lowest d on
  // ties: later contributions have lower d, so <= replaces), the cost at
  // d + 1 seen just before it, and the cost at d - 1 that arrives just after.
  // Rear rows past h - 1 - r (d >= nd) are never decided and get nothing.
  template <typename B>
  void fold_into_rear_rows(const std::uint16_t* cost, int k, int nd) noexcept {
    const int wi = width_;
    const int n = params_.num_disparities;
    const int r = params_.window / 2;
    for (int d = 0; d < nd; ++d) {
      const int kr = k + d;
      const int dmax = (kr - r) < (n - 1) ? (kr - r) : (n - 1);
      const std::uint16_t* v = plane(cost, d);
      const std::size_t s0 = slot(kr);
      std::uint16_t* best = rear_best_ + s0;
      std::uint16_t* plus = rear_plus_ + s0;
      std::uint16_t* minus = rear_minus_ + s0;
      std::uint16_t* prev = rear_prev_ + s0;
      std::uint8_t* bd = rear_d_ + s0;
      std::uint8_t* need = rear_need_minus_ + s0;
      if (d == dmax) {  // the first contribution to rear row kr
        for (int c = B::fold_first(v, best, plus, minus, prev, bd, need, d, 0, wi); c < wi; ++c) {
          best[c] = v[c], bd[c] = static_cast<std::uint8_t>(d), plus[c] = sad_detail::cost_none;
          minus[c] = sad_detail::cost_none, prev[c] = v[c], need[c] = 1;
        }
        continue;
      }
      for (int c = B::fold(v, best, plus, minus, prev, bd, need, d, 0, wi); c < wi; ++c) {
        const std::uint16_t x = v[c];
        minus[c] = need[c] ? x : minus[c];
        const bool lower = x <= best[c];
        plus[c] = lower ? prev[c] : plus[c];
        best[c] = lower ? x : best[c];
        bd[c] = lower ? static_cast<std::uint8_t>(d) : bd[c];
        need[c] = lower ? 1 : 0;
        prev[c] = x;
      }
    }
  }

  // The same minimum from the ring of the last n front rows' cost planes
  // (Backend::rear_cost_ring): rear row k takes d = dmax .. 0 from front
  // rows k - dmax .. k in turn, as the fold receives them, but a column at a
  // time, so that the running state stays in registers.
  template <typename B>
  void rear_minimum_from_ring(int k) noexcept {
    const int wi = width_;
    const int n = params_.num_disparities;
    const int r = params_.window / 2;
    const int dmax = (k - r) < (n - 1) ? (k - r) : (n - 1);
    const std::uint16_t* planes[64];
    for (int d = 0; d <= dmax; ++d) planes[d] = plane(cost_row(k - d), d);
    std::uint16_t* best = rear_best_;
    std::uint16_t* plus = rear_plus_;
    std::uint16_t* minus = rear_minus_;
    std::uint8_t* bd = rear_d_;
    for (int c = B::rear_fold(planes, dmax, best, plus, minus, bd, 0, wi); c < wi; ++c) {
      std::uint16_t b = planes[dmax][c], p = sad_detail::cost_none, m = sad_detail::cost_none, prev = b;
      std::uint8_t bdc = static_cast<std::uint8_t>(dmax);
      bool need = true;
      for (int d = dmax - 1; d >= 0; --d) {
        const std::uint16_t x = planes[d][c];
        m = need ? x : m;
        const bool lower = x <= b;
        p = lower ? prev : p;
        b = lower ? x : b;
        bdc = lower ? static_cast<std::uint8_t>(d) : bdc;
        need = lower;
        prev = x;
      }
      best[c] = b, plus[c] = p, minus[c] = m, bd[c] = bdc;
    }
  }

  // Rear row k is complete once front row k has contributed d = 0.
  template <typename B>
  void decide_rear_row(int k) noexcept {
    const int wi = width_;
    const int n = params_.num_disparities;
    const int r = params_.rows() / 2;
    const int rc = params_.cols() / 2;  // border columns
    const int dmax = (k - r) < (n - 1) ? (k - r) : (n - 1);
    const std::size_t s0 = rear_slot(k);
    std::int16_t* out = rear_row(k);
    const int c_start = B::decide_rear(dmax, n, rc, wi, rear_d_ + s0, rear_minus_ + s0, rear_best_ + s0,
                                             rear_plus_ + s0, out, 0);
    for (int c = c_start; c < wi; ++c) {
      const int best = rear_d_[s0 + static_cast<std::size_t>(c)];
      if (c < rc || c > wi - 1 - rc || (best == dmax && dmax < n - 1)) {
        // As for the front: a minimum where the search was cut short is out of reach.
        out[c] = disparity_border;
        continue;
      }
      int q = 0;
      if (best > 0 && best < dmax)
        q = sad_detail::subpixel_q4(rear_minus_[s0 + static_cast<std::size_t>(c)],
                                    rear_best_[s0 + static_cast<std::size_t>(c)],
                                    rear_plus_[s0 + static_cast<std::size_t>(c)]);
      out[c] = static_cast<std::int16_t>(best * disparity_one + q);
    }
  }

  // A front pixel with disparity v is kept when the rear pixel it lands on,
  // row k + round(v), has a reverse disparity within the tolerance of v.
  // That row is at most k + nd(k) - 1 <= h - 1 - r, so it was decided.
  // lr_average: rear rows k0 = k + floor(v) and k0 + 1 (only read when the
  // fraction a = v mod 16 is non-zero, so v < (nd - 1) 16 and k0 + 1 <=
  // k + nd - 1: decided and still in the ring) give the reverse disparity at
  // k + v, ((16 - a) rv0 + a rv1) / 16; the output is the mean with v,
  // (16 v + (16 - a) rv0 + a rv1 + 16) >> 5, rounded half up (all terms
  // non-negative, at most 2^15 * 32: int). Where rv0 or rv1 is invalid or
  // not within the tolerance of v, v is kept: so |output - v| <= tol / 2.
  template <typename B>
  void check_row(disparity_q4* out, int k) noexcept {
    const int tol = params_.lr_tolerance_q4;
    const bool average = params_.lr_average;
    // The backend checks without lr_average only.
    const int c_start =
        average ? 0 : B::check(rear_ring_, k % params_.num_disparities, params_.num_disparities, width_, tol, out, 0);
    for (int c = c_start; c < width_; ++c) {
      const int v = out[c];
      if (v < 0) continue;
      const int rv = rear_row(k + ((v + disparity_one / 2) >> disparity_frac_bits))[c];
      if (rv < 0 || sad_detail::absdiff(v, rv) > tol) {
        out[c] = disparity_lr_mismatch;
        continue;
      }
      if (!average) continue;
      const int k0 = k + (v >> disparity_frac_bits);
      const int a = v & (disparity_one - 1);
      const int rv0 = rear_row(k0)[c];
      const int rv1 = a != 0 ? rear_row(k0 + 1)[c] : 0;
      if (rv0 < 0 || rv1 < 0 || sad_detail::absdiff(v, rv0) > tol || (a != 0 && sad_detail::absdiff(v, rv1) > tol))
        continue;
      const int sum = disparity_one * v + (disparity_one - a) * rv0 + a * rv1;
      out[c] = static_cast<disparity_q4>((sum + disparity_one) >> (disparity_frac_bits + 1));
    }
  }

  // All zero until configure(): with every member zero-initialized, a
  // static matcher is placed in .bss (a nonzero default here would put the
  // whole object, 52.6 KB at the reference size, in .data, whose initial
  // image firmware also carries in flash).
  MatchParams params_{0, 0, false, 0, 0, 0};
  int width_ = 0;
  int height_ = 0;
  bool configured_ = false;
  std::uint16_t vsum_[static_cast<std::size_t>(MaxWidth) * MaxDisparities] = {};
  // The current front row's cost planes, or the ring of the last n rows'.
  std::uint16_t cost_[static_cast<std::size_t>(MaxWidth) * MaxDisparities * cost_rows] = {};
  // Running reverse minimum of the rear rows in flight, slot k % n each
  // (the ring: of one rear row; prev and need are the fold's alone).
  std::uint16_t rear_best_[static_cast<std::size_t>(MaxWidth) * fold_rows] = {};
  std::uint16_t rear_plus_[static_cast<std::size_t>(MaxWidth) * fold_rows] = {};
  std::uint16_t rear_minus_[static_cast<std::size_t>(MaxWidth) * fold_rows] = {};
  std::uint16_t rear_prev_[cost_ring ? 1 : static_cast<std::size_t>(MaxWidth) * MaxDisparities] = {};
  std::uint8_t rear_d_[static_cast<std::size_t>(MaxWidth) * fold_rows] = {};
  std::uint8_t rear_need_minus_[cost_ring ? 1 : static_cast<std::size_t>(MaxWidth) * MaxDisparities] = {};
  std::int16_t rear_ring_[static_cast<std::size_t>(MaxWidth) * MaxDisparities] = {};
  std::uint16_t tex_col_[MaxWidth] = {};
  std::uint16_t tex_row_[MaxWidth] = {};
  std::uint16_t best_cost_[MaxWidth] = {};
  std::uint8_t best_d_[MaxWidth] = {};
};

}  // namespace beeline
