// The disparity-space ground-plane fit in closed form (geometry.md).
//
// A ground point seen along the pixel ray f has disparity D = K (n . f) / h
// = q . f with q = K n / h. The least-squares fit of the disparity surface,
// the chapter's objective (which it minimises with BOBYQA), is linear in q:
//     (sum f f^T) q = sum D f,
// then h = K / |q|, n = q / |q|, roll = atan2(n_y, n_z), pitch = asin(-n_x).
// No iteration: one pass over the disparity map accumulates integer sums,
// and a 3 x 3 symmetric solve (geometry/mat3.hpp, float or double) follows:
// fit_plane. fit_plane_guarded adds one more pass that drops the pixels
// whose PREDICTED disparity is within the noise of zero, where the matcher's
// non-negative disparities are censored (see "The censoring guard" below);
// that is the fit to use on real maps and at altitude.
//
// ---- The accumulation pass (fixed point) and its bounds
// Rays in Q14 (geometry/rays.hpp): r = r_q14 < 2^17 (r_max < 8),
// |s|, |c| <= 2^14 (s = sin psi, c = cos psi). Disparities d in Q4,
// 0 <= d <= 2^15 - 1. Because f = [r_k, s_c, c_c] is separable, each row k
// accumulates over its used columns (branch-free: an unused pixel enters
// through a zero mask)
//   n_k, S = sum s, C = sum c          int32: n_k <= W, |S| <= W 2^14 <= 2^26
//   Dk = sum d                         int32: <= W (2^15 - 1) < 2^27
//   SS = sum s s, SC, CC               int64: each term <= 2^28, row < 2^40
//   DS = sum d s, DC = sum d c         int64: each term < 2^29, row < 2^41
//   DD = sum d d                       int64: each term < 2^30, row < 2^42
// (W <= 4096 = 2^12). The products do not fit 32 bits (2^28 to 2^30 each,
// 2^36 to 2^42 per row), hence int64 per row for those; on a Cortex-M7 an
// int64 multiply-accumulate (SMLAL) costs what an int32 one does.
// The frame combines the rows with r_k, in int64 (W H <= 2^24 pixels):
//   a_rr = sum r^2 n_k   < 2^24 * 2^34 = 2^58
//   a_rs = sum r S, a_rc < 2^24 * 2^17 * 2^14 = 2^55
//   a_ss, a_sc, a_cc     <= 2^24 * 2^28 = 2^52
//   b_r = sum r Dk       < 2^24 * 2^17 * 2^15 = 2^56
//   b_s, b_c             < 2^24 * 2^29 = 2^53
//   dd                   < 2^24 * 2^30 = 2^54
// all below 2^63. RayTable's static_assert (MaxW, MaxH <= 4096) and the
// r_q14 < 2^17 checked at generation (check_ray_table for flashed tables)
// are the conditions of these bounds. Formats: the a_* are Q28 (f f^T), the
// b_* Q18 (Q4 * Q14), dd Q8; the sums are exact, so the fixed-point result is
// the exact least-squares fit of the quantised rays and disparities, rounded
// only by the final conversion to T.
//
// Backends. The scalar loop of plane_detail::accumulate is the
// specification; a backend sums the first columns of each row, [0, x) for
// the x it returns, into the row's sums, and the scalar loop the rest.
// accumulate_plane_sums and accumulate_plane_sums_predicted take it as a
// template parameter, plane_fit_backend::Default (core/target.hpp's choice)
// unless named: Avx2 on AVX2 builds (geometry/plane_fit_avx2.hpp), on a
// plain x86-64 build the run-time dispatch between it and Sse2
// (geometry/plane_fit_dispatch.hpp; Sse2 with BEELINE_NO_X86_DISPATCH),
// Neon on AArch64 and ARMv7-A with NEON, Dsp on the Cortex-M4/M7
// (geometry/plane_fit_dsp.hpp), and Scalar, which does no column, elsewhere.
// The sums are exact integers, so every backend gives the same bits.
#pragma once

#include <cmath>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"
#include "beeline/geometry/mat3.hpp"
#include "beeline/geometry/plane_fit_avx2.hpp"
#include "beeline/geometry/plane_fit_dispatch.hpp"
#include "beeline/geometry/plane_fit_dsp.hpp"
#include "beeline/geometry/plane_fit_neon.hpp"
#include "beeline/geometry/plane_fit_row.hpp"
#include "beeline/geometry/plane_fit_sse2.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

// The exact integer sums of one pass (see the bounds above).
struct PlaneSums {
  std::int64_t n = 0;      // points used
  std::int64_t d_sum = 0;  // sum of d (Q4): zero means every disparity is zero
  std::int64_t dd = 0;     // sum d^2, Q8
  std::int64_t a_rr = 0, a_rs = 0, a_rc = 0, a_ss = 0, a_sc = 0, a_cc = 0;  // sum f f^T, Q28
  std::int64_t b_r = 0, b_s = 0, b_c = 0;                                   // sum d f, Q18
};

// The weighted (or converted) normal equations in T, normalised by the weight
// sum: m = mean f f^T, v = mean D f (px), dd = mean D^2 (px^2).
template <typename T>
struct PlaneMoments {
  T m[3][3] = {};
  T v[3] = {};
  T dd = T(0);
  T weight = T(0);         // sum of weights (the point count when unweighted)
  std::int32_t points = 0; // points with a positive weight
  bool any_nonzero = false;  // some used disparity is non-zero
};

template <typename T>
struct PlaneEstimate {
  T roll_rad = T(0);      // phi, about x (geometry.md)
  T pitch_rad = T(0);     // theta, about y
  T height_m = T(0);      // h, of the origin above the plane
  T residual_px = T(0);   // RMS of D - q . f over the points used
  T normal[3] = {};       // n, world down in the body frame
  T q[3] = {};            // K n / h, px: the predicted disparity is q . f
  std::int32_t points = 0;
};

// The equilibrated pivot below which the support is called degenerate
// (mat3::solve_spd). Exactly singular supports (one column) give pivots at
// the rounding level (< 1e-6 in float); two columns 1 degree apart still
// give about 7e-5.
template <typename T>
constexpr T plane_pivot_tolerance() noexcept {
  return T(1e-5f);
}

namespace plane_fit_backend {

// The specification alone: the row calls do no column.
struct Scalar {
  static constexpr Target target = Target::scalar;
  static int row(const std::int16_t*, const std::int16_t*, const std::int16_t*, int, RowSums&) noexcept { return 0; }
  static int row_predicted(const std::int16_t*, const std::int16_t*, const std::int16_t*, const std::int32_t*,
                           std::int32_t, int, RowSums&) noexcept {
    return 0;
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

}  // namespace plane_fit_backend

namespace plane_detail {

template <int MaxW, int MaxH>
Status check_inputs(const ImageView<const disparity_q4>& disp, const RayTable<MaxW, MaxH>& rays) noexcept {
  if (Status s = check_view(disp); s != Status::ok) return s;
  if (rays.width <= 0 || rays.height <= 0) return Status::not_configured;
  if (!disp.same_size(rays.width, rays.height)) return Status::size_mismatch;
  // The accumulator bounds above hold only for a table in format (sizes
  // within the capacity, r_q14 < 2^17, |sin|, |cos| <= 2^14): a table set by
  // hand or read from flash is checked here, O(W + H) against the pass's O(W H).
  return check_ray_table(rays);
}

// The pass, for any per-pixel selection keep(d, c, k) -> bool (d >= 0 given).
// vector(row, k, sums) -> x sums the row's columns [0, x) with the same
// selection (a backend's row call); the scalar loop does the rest.
template <int MaxW, int MaxH, typename Keep, typename Vector>
void accumulate(const ImageView<const disparity_q4>& disp, const RayTable<MaxW, MaxH>& rays, Keep keep,
                Vector vector, PlaneSums& out) noexcept {
  PlaneSums t;
  const std::int16_t* sn = rays.sin_q14;
  const std::int16_t* cs = rays.cos_q14;
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    plane_fit_backend::RowSums v;
    const int c_begin = vector(row, k, v);
    std::int32_t n = v.n, S = v.s, C = v.c, Dk = v.d;
    std::int64_t SS = v.ss, SC = v.sc, CC = v.cc, DS = v.ds, DC = v.dc, DD = v.dd;
    // Branch-free: an unused pixel contributes through a zero mask, so the
    // loop has no data-dependent branch and vectorises (the products are
    // formed in int32, exact by the bounds above, then widened).
    for (int c = c_begin; c < disp.width; ++c) {
      const std::int32_t d = row[c];
      const std::int32_t m = -static_cast<std::int32_t>(d >= 0 && keep(d, c, k));  // all ones or zero
      const std::int32_t s = sn[c] & m, co = cs[c] & m, dm = d & m;
      n += m & 1;
      S += s;
      C += co;
      Dk += dm;
      SS += static_cast<std::int64_t>(s * s);  // <= 2^28: the int32 product is exact
      SC += static_cast<std::int64_t>(s * co);
      CC += static_cast<std::int64_t>(co * co);
      DS += static_cast<std::int64_t>(dm * s);  // < 2^29
      DC += static_cast<std::int64_t>(dm * co);
      DD += static_cast<std::int64_t>(dm * dm);  // < 2^30
    }
    if (n == 0) continue;
    const std::int64_t r = rays.r_q14[k];
    t.n += n;
    t.d_sum += Dk;
    t.dd += DD;
    t.a_rr += r * r * n;
    t.a_rs += r * S;
    t.a_rc += r * C;
    t.a_ss += SS;
    t.a_sc += SC;
    t.a_cc += CC;
    t.b_r += r * Dk;
    t.b_s += DS;
    t.b_c += DC;
  }
  out = t;
}

// The pass with the scalar loop alone (selections no backend has, as RANSAC's).
template <int MaxW, int MaxH, typename Keep>
void accumulate(const ImageView<const disparity_q4>& disp, const RayTable<MaxW, MaxH>& rays, Keep keep,
                PlaneSums& out) noexcept {
  accumulate(disp, rays, keep, [](const disparity_q4*, int, plane_fit_backend::RowSums&) noexcept { return 0; }, out);
}

// Predictions beyond +-2^20 (Q4) are never within reach of a disparity
// (< 2^15), so they are clamped before rounding (no out-of-range lround).
template <typename T>
std::int32_t to_q4_clamped(T px) noexcept {
  const T lim = static_cast<T>(std::int32_t{1} << 20);
  const T v = px * static_cast<T>(disparity_one);
  return static_cast<std::int32_t>(std::lround(v > lim ? lim : (v < -lim ? -lim : v)));
}

// The Q4 prediction tables of hypothesis q.
template <typename T, int MaxW, int MaxH>
void predict_q4(const RayTable<MaxW, MaxH>& rays, const T q[3], std::int32_t* row_q4, std::int32_t* col_q4) noexcept {
  for (int k = 0; k < rays.height; ++k) row_q4[k] = to_q4_clamped(q[0] * rays.template r<T>(k));
  for (int c = 0; c < rays.width; ++c)
    col_q4[c] = to_q4_clamped(q[1] * rays.template sin_psi<T>(c) + q[2] * rays.template cos_psi<T>(c));
}

}  // namespace plane_detail

// One pass over the map: every valid disparity (d >= 0) is used.
template <typename Backend = plane_fit_backend::Default, int MaxW, int MaxH>
Status accumulate_plane_sums(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays,
                             PlaneSums& out) noexcept {
  if (Status s = plane_detail::check_inputs(disp, rays); s != Status::ok) return s;
  const int w = disp.width;
  plane_detail::accumulate(
      disp, rays, [](std::int32_t, int, int) { return true; },
      [&](const disparity_q4* row, int, plane_fit_backend::RowSums& v) {
        return Backend::row(row, rays.sin_q14, rays.cos_q14, w, v);
      },
      out);
  return Status::ok;
}

// One point (c, k, d) added to the sums: the same exact integers as the pass,
// for sparse disparities (a point list) instead of a map. d must be valid
// (>= 0) and (c, k) inside the table; returns false otherwise.
template <int MaxW, int MaxH>
constexpr bool add_plane_point(PlaneSums& s, const RayTable<MaxW, MaxH>& rays, int c, int k, disparity_q4 d) noexcept {
  if (d < 0 || c < 0 || k < 0 || c >= rays.width || k >= rays.height || c >= MaxW || k >= MaxH) return false;
  const std::int64_t r = rays.r_q14[k], sn = rays.sin_q14[c], co = rays.cos_q14[c], dv = d;
  s.n += 1;
  s.d_sum += dv;
  s.dd += dv * dv;
  s.a_rr += r * r;
  s.a_rs += r * sn;
  s.a_rc += r * co;
  s.a_ss += sn * sn;
  s.a_sc += sn * co;
  s.a_cc += co * co;
  s.b_r += r * dv;
  s.b_s += sn * dv;
  s.b_c += co * dv;
  return true;
}

// The integer sums as normalised moments in T (the only rounding step).
template <typename T>
void plane_moments(const PlaneSums& s, PlaneMoments<T>& m) noexcept {
  m = PlaneMoments<T>{};
  m.points = static_cast<std::int32_t>(s.n);
  m.weight = static_cast<T>(s.n);
  m.any_nonzero = s.d_sum > 0;
  if (s.n <= 0) return;
  const T inv_n = T(1) / static_cast<T>(s.n);
  const T qa = inv_n / static_cast<T>(std::int64_t{1} << 28);
  const T qb = inv_n / static_cast<T>(std::int64_t{1} << 18);
  m.m[0][0] = static_cast<T>(s.a_rr) * qa;
  m.m[0][1] = m.m[1][0] = static_cast<T>(s.a_rs) * qa;
  m.m[0][2] = m.m[2][0] = static_cast<T>(s.a_rc) * qa;
  m.m[1][1] = static_cast<T>(s.a_ss) * qa;
  m.m[1][2] = m.m[2][1] = static_cast<T>(s.a_sc) * qa;
  m.m[2][2] = static_cast<T>(s.a_cc) * qa;
  m.v[0] = static_cast<T>(s.b_r) * qb;
  m.v[1] = static_cast<T>(s.b_s) * qb;
  m.v[2] = static_cast<T>(s.b_c) * qb;
  m.dd = static_cast<T>(s.dd) * (inv_n / static_cast<T>(std::int64_t{1} << 8));
}

// Roll, pitch and height from q = K n / h. Returns plane_at_infinity for q = 0.
template <typename T>
Status plane_from_q(const T q[3], T k_m_px, PlaneEstimate<T>& out) noexcept {
  const T len = mat3::norm(q);
  if (!(len > T(0)) || !std::isfinite(len)) return Status::plane_at_infinity;
  for (int i = 0; i < 3; ++i) {
    out.q[i] = q[i];
    out.normal[i] = q[i] / len;
  }
  out.height_m = k_m_px / len;
  out.roll_rad = std::atan2(out.normal[1], out.normal[2]);
  const T sx = -out.normal[0];
  out.pitch_rad = std::asin(sx > T(1) ? T(1) : (sx < T(-1) ? T(-1) : sx));
  return Status::ok;
}

// The closed-form solve of normalised moments. Statuses: too_few_points
// (fewer than 3 points), plane_at_infinity (every disparity zero, or q = 0),
// degenerate_support (the rays used span less than 3 dimensions, e.g. one
// column), non_finite (K not finite), bad_parameter (K <= 0).
template <typename T>
Status solve_plane_moments(const PlaneMoments<T>& m, T k_m_px, PlaneEstimate<T>& out) noexcept {
  if (!std::isfinite(k_m_px)) return Status::non_finite;
  if (!(k_m_px > T(0))) return Status::bad_parameter;
  if (m.points < 3 || !(m.weight > T(0))) return Status::too_few_points;
  if (!m.any_nonzero) return Status::plane_at_infinity;
  T q[3];
  if (!mat3::solve_spd(m.m, m.v, q, plane_pivot_tolerance<T>())) return Status::degenerate_support;
  PlaneEstimate<T> e;
  if (Status s = plane_from_q(q, k_m_px, e); s != Status::ok) return s;
  // At the optimum, mean (D - q.f)^2 = mean D^2 - q . v.
  const T ms = m.dd - mat3::dot(q, m.v);
  e.residual_px = std::sqrt(ms > T(0) ? ms : T(0));
  e.points = m.points;
  out = e;
  return Status::ok;
}

template <typename T>
Status solve_plane(const PlaneSums& s, T k_m_px, PlaneEstimate<T>& out) noexcept {
  PlaneMoments<T> m;
  plane_moments(s, m);
  return solve_plane_moments(m, k_m_px, out);
}

// Accumulation and solve in one call.
template <typename T, int MaxW, int MaxH>
Status fit_plane(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, T k_m_px,
                 PlaneEstimate<T>& out) noexcept {
  PlaneSums s;
  if (Status st = accumulate_plane_sums(disp, rays, s); st != Status::ok) return st;
  return solve_plane(s, k_m_px, out);
}

// ---- The censoring guard (a second pass)
// The matcher cannot report a negative disparity: where the true disparity
// is within a few noise sigmas of zero (near the horizon, and everywhere at
// altitude: 0.55 px below the aircraft at 30 m), the measurements are
// censored at 0 (or dropped), and least squares over them is biased
// (upwards by 0.1 px at a true 0, 0.02 px at 1 sigma, 0.002 px at 2 sigma
// for Gaussian noise). Selecting the pixels by their PREDICTED disparity,
// a function of the ray and not of the measurement, removes that bias
// without introducing another. fit_plane_guarded does the one-pass fit,
// then refits (passes - 1 times) on the valid pixels whose disparity
// predicted by the previous fit is at least min_predicted_px. The default,
// 0.375 px, is 1.5 times the chapter's disparity error (0.25 px): over the
// accuracy test's poses it gave the lowest errors of 0.25, 0.375 and 0.5 px
// (the bias falls with the threshold, the support with it).
struct PlaneFitParams {
  float min_predicted_px = 0.375f;  // >= 0; 0 keeps every pixel the plane sees from above
  int passes = 2;                  // 1 (the plain closed form) to 8
};

// The valid pixels with predicted q . f >= min_px, accumulated exactly.
template <typename Backend = plane_fit_backend::Default, typename T, int MaxW, int MaxH>
Status accumulate_plane_sums_predicted(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays,
                                       const T q[3], T min_px, PlaneSums& out) noexcept {
  if (Status s = plane_detail::check_inputs(disp, rays); s != Status::ok) return s;
  if (!std::isfinite(min_px) || !std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
    return Status::non_finite;
  std::int32_t row_q4[MaxH];
  std::int32_t col_q4[MaxW];
  plane_detail::predict_q4(rays, q, row_q4, col_q4);
  const std::int32_t lo = plane_detail::to_q4_clamped(min_px);
  // The predictions and lo are within +-2^20, so the backends' col_q4[c] >= lo - row_q4[k] is the same test.
  const int w = disp.width;
  plane_detail::accumulate(
      disp, rays, [&](std::int32_t, int c, int k) { return row_q4[k] + col_q4[c] >= lo; },
      [&](const disparity_q4* row, int k, plane_fit_backend::RowSums& v) {
        return Backend::row_predicted(row, rays.sin_q14, rays.cos_q14, col_q4, lo - row_q4[k], w, v);
      },
      out);
  return Status::ok;
}

template <typename T, int MaxW, int MaxH>
Status fit_plane_guarded(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, T k_m_px,
                         const PlaneFitParams& p, PlaneEstimate<T>& out) noexcept {
  if (!std::isfinite(p.min_predicted_px)) return Status::non_finite;
  if (!(p.min_predicted_px >= 0.0f) || p.min_predicted_px > 1024.0f || p.passes < 1 || p.passes > 8)
    return Status::bad_parameter;
  PlaneEstimate<T> e;
  if (Status s = fit_plane(disp, rays, k_m_px, e); s != Status::ok) return s;
  for (int i = 1; i < p.passes; ++i) {
    PlaneSums sums;
    if (Status s = accumulate_plane_sums_predicted(disp, rays, e.q, static_cast<T>(p.min_predicted_px), sums);
        s != Status::ok)
      return s;
    if (Status s = solve_plane(sums, k_m_px, e); s != Status::ok) return s;
  }
  out = e;
  return Status::ok;
}

// The disparity-space objective sum (D - q . f)^2 over the valid pixels, px^2,
// evaluated directly (for tests and benchmarks: comparing optimisers).
template <typename T, int MaxW, int MaxH>
T plane_objective(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, const T q[3]) noexcept {
  T sum = T(0);
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    const T rq = q[0] * rays.template r<T>(k);
    for (int c = 0; c < disp.width; ++c) {
      if (row[c] < 0) continue;
      const T e = static_cast<T>(row[c]) * (T(1) / static_cast<T>(disparity_one)) - rq -
                  q[1] * rays.template sin_psi<T>(c) - q[2] * rays.template cos_psi<T>(c);
      sum += e * e;
    }
  }
  return sum;
}

}  // namespace beeline
