// Clearance from the disparities (chapter 3.1, geometry.md):
//  - the radius of the collision-free cylinder around the optical axis,
//    rho_min = K / D_max, over the forward range r_max * rho ahead;
//  - the clearance profile over azimuth: the minimum radial distance per
//    sector of columns (a sector of one column gives the per-column profile);
//  - the left/right balance used for gorge following.
//
// Robustness: the maximum disparity is never the single largest value, which
// one mismatch could set. It is the `support`-th largest valid disparity
// (support >= 1, at most clearance_max_support): the nearest distance that
// at least `support` pixels agree on. With support = 1 it is the plain
// maximum; the default, 8, survives up to 7 outliers anywhere in the region.
// A region with fewer than `support` valid pixels gives no measurement.
//
// Each result is in metres with a validity flag: valid means enough support
// and a finite radius; when the support-th largest disparity is zero the
// region is clear beyond the resolution, radius_m = +inf and valid = false
// with `clear_to_infinity` set.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

constexpr int clearance_max_support = 64;
constexpr int clearance_default_support = 8;

template <typename T>
struct Clearance {
  T radius_m = std::numeric_limits<T>::infinity();
  bool valid = false;              // enough support and a finite radius
  bool clear_to_infinity = false;  // enough support, but the robust maximum disparity is 0
  disparity_q4 d_q4 = disparity_border;  // the robust maximum disparity (negative: none)
  std::int32_t valid_pixels = 0;   // valid disparities in the region
};

namespace clearance_detail {

// The `support` largest values seen so far, in descending order.
class TopN {
 public:
  explicit constexpr TopN(int n) noexcept : n_(n) {}
  constexpr void add(disparity_q4 d) noexcept {
    if (size_ == n_ && d <= v_[size_ - 1]) return;
    int i = size_ < n_ ? size_++ : n_ - 1;
    while (i > 0 && v_[i - 1] < d) {
      v_[i] = v_[i - 1];
      --i;
    }
    v_[i] = d;
  }
  constexpr bool full() const noexcept { return size_ == n_; }
  constexpr disparity_q4 last() const noexcept { return v_[size_ - 1]; }

 private:
  disparity_q4 v_[clearance_max_support] = {};
  int n_ = 1;
  int size_ = 0;
};

template <typename T>
void finish(const TopN& top, std::int32_t valid, const Ranging<T>& rng, Clearance<T>& out) noexcept {
  out = Clearance<T>{};
  out.valid_pixels = valid;
  if (!top.full()) return;
  out.d_q4 = top.last();
  if (out.d_q4 == 0) {
    out.clear_to_infinity = true;
    return;
  }
  out.radius_m = rng.radial_m(out.d_q4);
  out.valid = true;
}

// The robust maximum over the columns c with select(c), all rows.
template <typename T, typename Select>
void region(const ImageView<const disparity_q4>& disp, int c0, int c1, Select select, int support,
            const Ranging<T>& rng, Clearance<T>& out) noexcept {
  TopN top(support);
  std::int32_t valid = 0;
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    for (int c = c0; c < c1; ++c) {
      if (row[c] < 0 || !select(c)) continue;
      ++valid;
      top.add(row[c]);
    }
  }
  finish(top, valid, rng, out);
}

template <typename T>
Status check(const ImageView<const disparity_q4>& disp, int support, const Ranging<T>& rng) noexcept {
  if (Status s = check_view(disp); s != Status::ok) return s;
  if (support < 1 || support > clearance_max_support) return Status::bad_parameter;
  if (!(rng.k_m_px > T(0))) return Status::not_configured;
  return Status::ok;
}

}  // namespace clearance_detail

// The collision-free cylinder: K over the support-th largest disparity of the frame.
template <typename T>
Status cylinder_clearance(ImageView<const disparity_q4> disp, const Ranging<T>& rng, Clearance<T>& out,
                          int support = clearance_default_support) noexcept {
  if (Status s = clearance_detail::check(disp, support, rng); s != Status::ok) return s;
  clearance_detail::region(disp, 0, disp.width, [](int) { return true; }, support, rng, out);
  return Status::ok;
}

// The clearance profile: `sectors` equal sectors of columns (the last takes
// the remainder; sectors = width gives one per column), out[0 .. sectors).
template <typename T>
Status clearance_profile(ImageView<const disparity_q4> disp, const Ranging<T>& rng, int sectors, Clearance<T>* out,
                         int support = clearance_default_support) noexcept {
  if (Status s = clearance_detail::check(disp, support, rng); s != Status::ok) return s;
  if (out == nullptr) return Status::null_buffer;
  if (sectors < 1 || sectors > disp.width) return Status::bad_parameter;
  const int per = disp.width / sectors;
  for (int i = 0; i < sectors; ++i) {
    const int c0 = i * per, c1 = i + 1 == sectors ? disp.width : c0 + per;
    clearance_detail::region(disp, c0, c1, [](int) { return true; }, support, rng, out[i]);
  }
  return Status::ok;
}

// Gorge following: the nearest robust radial distance on each side, over the
// columns whose azimuth is at least asin(min_abs_sin) from straight down
// (left: sin psi <= -min_abs_sin, y < 0; right: sin psi >= min_abs_sin).
// The default, sin 45 deg, keeps the ground below out of the side windows
// (at level flight, the ground at psi = 45 deg is 1.41 h away). For a
// vehicle between two walls, offset_m = (right - left) / 2 is the lateral
// position of the gorge's centreline relative to the vehicle, positive to the
// right: steer right when positive. valid needs both sides valid.
template <typename T>
struct Balance {
  Clearance<T> left, right;
  T offset_m = T(0);
  bool valid = false;
};

template <typename T, int MaxW, int MaxH>
Status gorge_balance(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, const Ranging<T>& rng,
                     Balance<T>& out, T min_abs_sin = T(0.70710678f),
                     int support = clearance_default_support) noexcept {
  if (Status s = clearance_detail::check(disp, support, rng); s != Status::ok) return s;
  if (rays.width <= 0 || rays.height <= 0) return Status::not_configured;
  if (!disp.same_size(rays.width, rays.height)) return Status::size_mismatch;
  if (Status s = check_ray_table(rays); s != Status::ok) return s;  // a width beyond MaxW would read past sin_q14
  if (!std::isfinite(min_abs_sin)) return Status::non_finite;
  if (!(min_abs_sin >= T(0)) || !(min_abs_sin < T(1))) return Status::bad_parameter;
  const auto lim = static_cast<std::int32_t>(std::lround(min_abs_sin * static_cast<T>(ray_one)));
  clearance_detail::region(disp, 0, disp.width, [&](int c) { return rays.sin_q14[c] <= -lim; }, support, rng,
                           out.left);
  clearance_detail::region(disp, 0, disp.width, [&](int c) { return rays.sin_q14[c] >= lim; }, support, rng,
                           out.right);
  out.valid = out.left.valid && out.right.valid;
  out.offset_m = out.valid ? (out.right.radius_m - out.left.radius_m) / T(2) : T(0);
  return Status::ok;
}

}  // namespace beeline
