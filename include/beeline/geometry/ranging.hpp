// Ranging (chapter Eq. 2, geometry.md): the system constant
//   K = b H / r_max   (metres * px),
// radial distance rho = K / D from a Q4 disparity, and the reprojection of a
// pixel to its 3D point P = rho f = (K / D) f in the body frame (origin at the
// front camera's nodal point). With Table 1, K = 0.2 m * 288 / 3.5 = 16.457 m px:
// 11 px at 1.5 m, 0.33 px at 50 m.
//
// T is float (targets) or double (desktop). The fixed-point path
// (radial_mm) needs neither: K is also kept as an integer in mm * Q4 px.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

// radial_mm() results that are not distances.
constexpr std::uint32_t radial_mm_invalid = 0;            // invalid disparity code
constexpr std::uint32_t radial_mm_infinite = 0xFFFFFFFFu;  // zero disparity: beyond resolution

template <typename T>
struct Ranging {
  T k_m_px = T(0);             // K, metres * px
  std::uint32_t k_mm_q4 = 0;   // round(16 * K in mm px); below 2^31 (checked by make_ranging)

  // Radial distance in metres: +inf for D = 0, NaN for an invalid code.
  T radial_m(disparity_q4 d) const noexcept {
    if (d < 0) return std::numeric_limits<T>::quiet_NaN();
    if (d == 0) return std::numeric_limits<T>::infinity();
    return k_m_px * static_cast<T>(disparity_one) / static_cast<T>(d);
  }
  // Integer radial distance in mm, rounded to nearest:
  // rho_mm = (k_mm_q4 + d / 2) / d, all in uint32 (k_mm_q4 + 2^14 < 2^32).
  constexpr std::uint32_t radial_mm(disparity_q4 d) const noexcept {
    if (d < 0) return radial_mm_invalid;
    if (d == 0) return radial_mm_infinite;
    const auto ud = static_cast<std::uint32_t>(d);
    return (k_mm_q4 + ud / 2u) / ud;
  }
  // The disparity (px) at radial distance rho_m: D = K / rho.
  T disparity_px(T rho_m) const noexcept { return k_m_px / rho_m; }
};

// K from the baseline (metres), the remapped image height H (px) and r_max.
template <typename T>
Status make_ranging(T baseline_m, int height_px, T r_max, Ranging<T>& out) noexcept {
  if (!std::isfinite(baseline_m) || !std::isfinite(r_max)) return Status::non_finite;
  if (height_px <= 0) return Status::zero_size;
  if (!(baseline_m > T(0)) || !(r_max > T(0))) return Status::bad_parameter;
  const T k = baseline_m * static_cast<T>(height_px) / r_max;
  if (!std::isfinite(k)) return Status::too_large;
  // k_mm_q4 must leave room for the rounding term of radial_mm (d / 2 < 2^14).
  const T k_mm_q4 = k * T(1000) * static_cast<T>(disparity_one);
  if (!(k_mm_q4 < T(2147483648.0f))) return Status::too_large;
  out.k_m_px = k;
  out.k_mm_q4 = static_cast<std::uint32_t>(std::lround(k_mm_q4));
  return Status::ok;
}

// P = (K / D) f for pixel (c, k) of disparity d. Returns false (and leaves P)
// for an invalid code or D = 0 (a point at infinity).
template <typename T, int MaxW, int MaxH>
bool reproject(disparity_q4 d, int c, int k, const RayTable<MaxW, MaxH>& rays, const Ranging<T>& rng,
               T P[3]) noexcept {
  if (d <= 0) return false;
  const T rho = rng.k_m_px * static_cast<T>(disparity_one) / static_cast<T>(d);
  T f[3];
  rays.template ray<T>(c, k, f);
  P[0] = rho * f[0];
  P[1] = rho * f[1];
  P[2] = rho * f[2];
  return true;
}

// A float disparity map (px, e.g. read from a PFM) to Q4, rounded to nearest.
// NaN is the project's "no disparity" marker (io/pfm.hpp) and becomes
// disparity_border; negative values become disparity_border too (the coaxial
// disparity is never negative). An infinity is not a disparity: non_finite.
// Values at or above 2048 px do not fit Q4 int16: too_large.
inline Status quantize_disparities(ImageView<const float> px, ImageView<disparity_q4> out) noexcept {
  if (Status s = check_view(px); s != Status::ok) return s;
  if (Status s = check_view(out); s != Status::ok) return s;
  if (!out.same_size(px)) return Status::size_mismatch;
  for (int k = 0; k < px.height; ++k) {
    const float* in = px.row(k);
    for (int c = 0; c < px.width; ++c) {
      if (std::isinf(in[c])) return Status::non_finite;
      if (in[c] >= 2047.96875f) return Status::too_large;
    }
  }
  for (int k = 0; k < px.height; ++k) {
    const float* in = px.row(k);
    disparity_q4* o = out.row(k);
    for (int c = 0; c < px.width; ++c) {
      const float v = in[c];
      o[c] = (std::isnan(v) || v < 0.0f) ? static_cast<disparity_q4>(disparity_border)
                                         : static_cast<disparity_q4>(std::lround(v * static_cast<float>(disparity_one)));
    }
  }
  return Status::ok;
}

}  // namespace beeline
