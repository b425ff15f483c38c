// The chapter's second approach (section 4.1), kept for comparison: reproject
// the disparities to 3D points P = (K / D) f and fit the plane n . P = h by
// total least squares (the centroid, then the eigenvector of the scatter
// matrix with the smallest eigenvalue). Single step, but the points' noise
// grows with rho^2 and they are not sampled uniformly on the plane, so it is
// less accurate than the disparity-space fit (plane_fit.hpp), more so at
// altitude. Floating point (T float or double), two passes (centroid, then
// the scatter about it, which avoids the cancellation of one-pass moments).
#pragma once

#include <cmath>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/mat3.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

template <typename T>
struct Point3 {
  T x = T(0), y = T(0), z = T(0);
};

template <typename T>
struct Plane3d {
  T normal[3] = {};       // unit, oriented so that the origin is above the plane
  T height_m = T(0);      // n . centroid, the origin's distance to the plane
  T rms_distance_m = T(0);
  std::int32_t points = 0;
};

namespace plane3d_detail {

// The plane from a centroid and the (unnormalised) scatter about it.
// degenerate_support when the points do not span a plane (the second
// smallest eigenvalue at the rounding level) or the plane passes through the
// origin (a single image column reprojects into a plane through the axis).
template <typename T>
Status finish(const T centroid[3], const T scatter[3][3], std::int32_t count, Plane3d<T>& out) noexcept {
  T ev[3], V[3][3];
  mat3::symmetric_eigen(scatter, ev, V);
  int lo = 0, hi = 0;
  for (int i = 1; i < 3; ++i) {
    if (ev[i] < ev[lo]) lo = i;
    if (ev[i] > ev[hi]) hi = i;
  }
  const int mid = 3 - lo - hi;
  if (lo == hi || !(ev[mid] > ev[hi] * T(1e-6f))) return Status::degenerate_support;
  T n[3] = {V[0][lo], V[1][lo], V[2][lo]};
  const T len = mat3::norm(n);
  if (!(len > T(0))) return Status::degenerate_support;
  T h = mat3::dot(n, centroid) / len;
  const T sign = h < T(0) ? T(-1) : T(1);
  for (T& x : n) x = x * sign / len;
  h = h * sign;
  const T spread = std::sqrt(ev[hi] / static_cast<T>(count));
  if (!(h > spread * T(1e-4f))) return Status::degenerate_support;
  out.normal[0] = n[0];
  out.normal[1] = n[1];
  out.normal[2] = n[2];
  out.height_m = h;
  const T lo_ev = ev[lo] > T(0) ? ev[lo] : T(0);
  out.rms_distance_m = std::sqrt(lo_ev / static_cast<T>(count));
  out.points = count;
  return Status::ok;
}

}  // namespace plane3d_detail

// Total least squares over caller points. non_finite for a NaN or infinity in
// any coordinate, too_few_points below 3, degenerate_support as above.
template <typename T>
Status fit_plane_3d(const Point3<T>* pts, std::int32_t count, Plane3d<T>& out) noexcept {
  if (count > 0 && pts == nullptr) return Status::null_buffer;
  for (std::int32_t i = 0; i < count; ++i)
    if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y) || !std::isfinite(pts[i].z)) return Status::non_finite;
  if (count < 3) return Status::too_few_points;
  T c[3] = {T(0), T(0), T(0)};
  for (std::int32_t i = 0; i < count; ++i) {
    c[0] += pts[i].x;
    c[1] += pts[i].y;
    c[2] += pts[i].z;
  }
  const T inv = T(1) / static_cast<T>(count);
  for (T& x : c) x *= inv;
  T S[3][3] = {};
  for (std::int32_t i = 0; i < count; ++i) {
    const T e[3] = {pts[i].x - c[0], pts[i].y - c[1], pts[i].z - c[2]};
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) S[a][b] += e[a] * e[b];
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < a; ++b) S[a][b] = S[b][a];
  return plane3d_detail::finish(c, S, count, out);
}

// The same fit over a disparity map: every pixel with D > 0 is reprojected
// (D = 0 is a point at infinity; the 3D fit cannot use it). The result is
// reported like the disparity-space fit, including its disparity residual
// (RMS of D - q . f over the valid pixels, q = K n / h), so the two compare
// on the same terms. plane_at_infinity if every valid disparity is zero.
template <typename T, int MaxW, int MaxH>
Status fit_plane_3d(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, const Ranging<T>& rng,
                    PlaneEstimate<T>& out) noexcept {
  if (Status s = plane_detail::check_inputs(disp, rays); s != Status::ok) return s;
  if (!std::isfinite(rng.k_m_px)) return Status::non_finite;
  if (!(rng.k_m_px > T(0))) return Status::bad_parameter;
  const T kq = rng.k_m_px * static_cast<T>(disparity_one);
  std::int32_t count = 0, valid = 0;
  T c[3] = {T(0), T(0), T(0)};
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    const T r = rays.template r<T>(k);
    for (int col = 0; col < disp.width; ++col) {
      if (row[col] < 0) continue;
      ++valid;
      if (row[col] == 0) continue;
      const T rho = kq / static_cast<T>(row[col]);
      c[0] += rho * r;
      c[1] += rho * rays.template sin_psi<T>(col);
      c[2] += rho * rays.template cos_psi<T>(col);
      ++count;
    }
  }
  if (valid < 3) return Status::too_few_points;
  if (count == 0) return Status::plane_at_infinity;
  if (count < 3) return Status::too_few_points;
  const T inv = T(1) / static_cast<T>(count);
  for (T& x : c) x *= inv;
  T S[3][3] = {};
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    const T r = rays.template r<T>(k);
    for (int col = 0; col < disp.width; ++col) {
      if (row[col] <= 0) continue;
      const T rho = kq / static_cast<T>(row[col]);
      const T e[3] = {rho * r - c[0], rho * rays.template sin_psi<T>(col) - c[1],
                      rho * rays.template cos_psi<T>(col) - c[2]};
      for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) S[a][b] += e[a] * e[b];
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < a; ++b) S[a][b] = S[b][a];
  Plane3d<T> p;
  if (Status s = plane3d_detail::finish(c, S, count, p); s != Status::ok) return s;
  T q[3];
  for (int i = 0; i < 3; ++i) q[i] = rng.k_m_px * p.normal[i] / p.height_m;
  PlaneEstimate<T> e;
  if (Status s = plane_from_q(q, rng.k_m_px, e); s != Status::ok) return s;
  const T sse = plane_objective(disp, rays, q);
  e.residual_px = std::sqrt(sse / static_cast<T>(valid));
  e.points = count;
  out = e;
  return Status::ok;
}

}  // namespace beeline
