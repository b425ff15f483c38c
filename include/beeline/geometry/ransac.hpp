// RANSAC for the ground plane in disparity space.
//
// A hypothesis q (D = q . f, plane_fit.hpp) comes from a minimal sample of
// three pixels: the 3 x 3 linear solve [f1; f2; f3] q = [D1, D2, D3]. Because
// the ray is separable, the predicted disparity of pixel (c, k) is
//     q . f = q_r r_k + (q_s sin psi_c + q_c cos psi_c) = row_k + col_c,
// so scoring a hypothesis costs one table of W + H predictions (Q4 integers)
// and then an add, a subtract, a compare and a multiply-add per pixel, in
// integers.
//
// Hypotheses are ranked by their MSAC cost (Torr and Zisserman: the sum of
// min(e^2, t^2)), not by their inlier count alone: at altitude the ground's
// whole disparity range is a few thresholds wide, and counting lets a plane
// tilted through ground and obstacle win.
//
// Deterministic: the generator is PCG32 (O'Neill), seeded by the caller, so a
// seed gives the same result on every platform. Bounded: at most
// max_iterations hypotheses, stopping early once the standard bound
//     N = log(1 - confidence) / log(1 - w^3)
// (w the inlier ratio of the best hypothesis) is reached, after
// min_iterations. The best hypothesis's inliers (|D - q . f| <= threshold)
// are then refitted with the exact closed form (refit_rounds times, the
// inlier set updated each time; from the second round on with the censoring
// guard of plane_fit.hpp), optionally followed by IRLS with Tukey's biweight
// (irls_iterations, floating point).
//
// No heap: the prediction tables are arrays on the stack, sized by the ray
// table's capacity (4 bytes per row and per column in the integer path, plus
// 3 sizeof(T) per column for IRLS).
#pragma once

#include <cmath>
#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/mat3.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

// PCG32 (XSH RR, 64-bit state): small, fast, and the same sequence everywhere.
class Pcg32 {
 public:
  explicit constexpr Pcg32(std::uint64_t seed, std::uint64_t stream = 0x14057b7ef767814fULL) noexcept
      : inc_((stream << 1u) | 1u) {
    next();
    state_ += seed;
    next();
  }
  constexpr std::uint32_t next() noexcept {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, n) by multiply-shift (Lemire); bias below n / 2^32.
  constexpr std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next()) * n) >> 32u);
  }

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_;
};

struct RansacParams {
  std::uint64_t seed = 1;
  int max_iterations = 200;    // hypotheses at most, 1..100000
  int min_iterations = 16;     // hypotheses at least, before early termination
  float threshold_px = 0.75f;  // inlier if |D - q . f| <= this (3 sigma at the chapter's 0.25 px)
  float confidence = 0.999f;   // of having drawn one all-inlier sample, in (0, 1)
  int score_row_step = 2;      // hypotheses are scored on every n-th row (refits use all rows)
  int refit_rounds = 3;        // closed-form refits on the inliers, 1..100
  int irls_iterations = 0;     // Tukey IRLS steps after the refits, 0 (off) to 100
  int max_draws = 64;          // random pixel draws per sample point before giving up on the sample
  float min_sample_volume = 0.05f;  // |det [f1; f2; f3]| / (|f1| |f2| |f3|) below this: sample rejected
  float min_predicted_px = 0.375f;  // the censoring guard of the refits (plane_fit.hpp), >= 0
};

template <typename T>
struct RansacResult {
  PlaneEstimate<T> plane;     // the final fit (points: the pixels it used)
  std::int32_t inliers = 0;   // valid pixels within threshold_px of the final plane
  std::int32_t valid = 0;     // valid pixels in the map
  int iterations = 0;         // hypotheses drawn
};

namespace ransac_detail {

inline std::int32_t absdiff32(std::int32_t a, std::int32_t b) noexcept { return a > b ? a - b : b - a; }

struct Score {
  std::int32_t inliers = 0;
  std::int64_t cost = -1;  // MSAC: sum of min(e^2, t^2), Q8 px^2; -1: not scored
};

// The score of a prediction on rows 0, step, 2 step, ... Integers only: e is
// clamped to t before squaring, so cost < W H t^2 <= 2^24 * 2^28.
inline Score score(const ImageView<const disparity_q4>& disp, const std::int32_t* row_q4, const std::int32_t* col_q4,
                   std::int32_t thr_q4, int step) noexcept {
  Score s;
  s.cost = 0;
  const std::int32_t t2 = thr_q4 * thr_q4;
  for (int k = 0; k < disp.height; k += step) {
    const disparity_q4* row = disp.row(k);
    const std::int32_t rk = row_q4[k];
    std::int32_t n = 0;
    std::int64_t cost = 0;
    for (int c = 0; c < disp.width; ++c) {
      const std::int32_t d = row[c];
      if (d < 0) continue;
      const std::int32_t e = absdiff32(d, rk + col_q4[c]);
      const bool in = e <= thr_q4;
      n += in ? 1 : 0;
      cost += in ? e * e : t2;
    }
    s.inliers += n;
    s.cost += cost;
  }
  return s;
}

// Weighted normal equations: Tukey's biweight of the residuals to q with
// scale cw, over the pixels predicted at least min_pred_px (the guard).
template <typename T, int MaxW, int MaxH>
void weighted_moments(const ImageView<const disparity_q4>& disp, const RayTable<MaxW, MaxH>& rays, const T q[3],
                      T cw, T min_pred_px, PlaneMoments<T>& m) noexcept {
  T col_pred[MaxW];
  T s_t[MaxW], c_t[MaxW];
  for (int c = 0; c < disp.width; ++c) {
    s_t[c] = rays.template sin_psi<T>(c);
    c_t[c] = rays.template cos_psi<T>(c);
    col_pred[c] = q[1] * s_t[c] + q[2] * c_t[c];
  }
  const T inv_cw2 = T(1) / (cw * cw);
  const T to_px = T(1) / static_cast<T>(disparity_one);
  T W = T(0), Arr = T(0), Ars = T(0), Arc = T(0), Ass = T(0), Asc = T(0), Acc = T(0), Br = T(0), Bs = T(0),
    Bc = T(0), DD = T(0);
  std::int32_t points = 0;
  bool nonzero = false;
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    const T r = rays.template r<T>(k);
    const T rp = q[0] * r;
    T w_k = T(0), S = T(0), C = T(0), SS = T(0), SC = T(0), CC = T(0), D = T(0), DS = T(0), DC = T(0), D2 = T(0);
    for (int c = 0; c < disp.width; ++c) {
      if (row[c] < 0) continue;
      const T pred = rp + col_pred[c];
      if (pred < min_pred_px) continue;
      const T d = static_cast<T>(row[c]) * to_px;
      const T e = d - pred;
      const T u2 = e * e * inv_cw2;
      if (!(u2 < T(1))) continue;
      const T w = (T(1) - u2) * (T(1) - u2);
      const T ws = w * s_t[c], wc = w * c_t[c];
      w_k += w;
      S += ws;
      C += wc;
      SS += ws * s_t[c];
      SC += ws * c_t[c];
      CC += wc * c_t[c];
      D += w * d;
      DS += ws * d;
      DC += wc * d;
      D2 += w * d * d;
      ++points;
      nonzero = nonzero || row[c] > 0;
    }
    W += w_k;
    Arr += r * r * w_k;
    Ars += r * S;
    Arc += r * C;
    Ass += SS;
    Asc += SC;
    Acc += CC;
    Br += r * D;
    Bs += DS;
    Bc += DC;
    DD += D2;
  }
  m = PlaneMoments<T>{};
  m.points = points;
  m.weight = W;
  m.any_nonzero = nonzero;
  if (!(W > T(0))) return;
  const T inv = T(1) / W;
  m.m[0][0] = Arr * inv;
  m.m[0][1] = m.m[1][0] = Ars * inv;
  m.m[0][2] = m.m[2][0] = Arc * inv;
  m.m[1][1] = Ass * inv;
  m.m[1][2] = m.m[2][1] = Asc * inv;
  m.m[2][2] = Acc * inv;
  m.v[0] = Br * inv;
  m.v[1] = Bs * inv;
  m.v[2] = Bc * inv;
  m.dd = DD * inv;
}

}  // namespace ransac_detail

inline Status check_ransac_params(const RansacParams& p) noexcept {
  if (!std::isfinite(p.threshold_px) || !std::isfinite(p.confidence) || !std::isfinite(p.min_sample_volume) ||
      !std::isfinite(p.min_predicted_px))
    return Status::non_finite;
  if (p.max_iterations < 1 || p.max_iterations > 100000 || p.min_iterations < 0 ||
      p.min_iterations > p.max_iterations || !(p.threshold_px > 0.0f) || p.threshold_px > 1024.0f ||
      !(p.confidence > 0.0f) || !(p.confidence < 1.0f) || p.score_row_step < 1 || p.refit_rounds < 1 ||
      p.refit_rounds > 100 || p.irls_iterations < 0 || p.irls_iterations > 100 || p.max_draws < 1 ||
      p.max_draws > 100000 || !(p.min_sample_volume >= 0.0f) || !(p.min_sample_volume < 1.0f) ||
      !(p.min_predicted_px >= 0.0f) || p.min_predicted_px > 1024.0f)
    return Status::bad_parameter;
  return Status::ok;
}

// Robust fit. Statuses as fit_plane (too_few_points, plane_at_infinity,
// degenerate_support), no_solution when no sample gave a hypothesis, and
// non_finite / bad_parameter for K and the params.
template <typename T, int MaxW, int MaxH>
Status fit_plane_ransac(ImageView<const disparity_q4> disp, const RayTable<MaxW, MaxH>& rays, T k_m_px,
                        const RansacParams& p, RansacResult<T>& out) noexcept {
  if (Status s = plane_detail::check_inputs(disp, rays); s != Status::ok) return s;
  if (Status s = check_ransac_params(p); s != Status::ok) return s;
  if (!std::isfinite(k_m_px)) return Status::non_finite;
  if (!(k_m_px > T(0))) return Status::bad_parameter;

  // The valid pixels, overall and on the scored rows; the bad inputs first.
  std::int32_t valid = 0, valid_scored = 0;
  bool nonzero = false;
  for (int k = 0; k < disp.height; ++k) {
    const disparity_q4* row = disp.row(k);
    std::int32_t n = 0;
    for (int c = 0; c < disp.width; ++c) {
      n += row[c] >= 0 ? 1 : 0;
      nonzero = nonzero || row[c] > 0;
    }
    valid += n;
    if (k % p.score_row_step == 0) valid_scored += n;
  }
  if (valid < 3) return Status::too_few_points;
  if (!nonzero) return Status::plane_at_infinity;

  Pcg32 rng(p.seed);
  std::int32_t row_q4[MaxH];
  std::int32_t col_q4[MaxW];
  const auto thr_q4 = static_cast<std::int32_t>(std::lround(p.threshold_px * static_cast<float>(disparity_one)));
  const std::int32_t guard_q4 = plane_detail::to_q4_clamped(static_cast<T>(p.min_predicted_px));
  const T to_px = T(1) / static_cast<T>(disparity_one);
  const T log_fail = std::log(T(1) - static_cast<T>(p.confidence));
  const auto W = static_cast<std::uint32_t>(disp.width), H = static_cast<std::uint32_t>(disp.height);

  T best_q[3] = {T(0), T(0), T(0)};
  ransac_detail::Score best;
  int needed = p.max_iterations;
  int it = 0;
  for (; it < p.max_iterations && (it < p.min_iterations || it < needed); ++it) {
    T f[3][3], d[3];
    int got = 0;
    for (int tries = 0; got < 3 && tries < 3 * p.max_draws; ++tries) {
      const auto c = static_cast<int>(rng.below(W));
      const auto k = static_cast<int>(rng.below(H));
      const disparity_q4 v = disp(c, k);
      if (v < 0) continue;
      rays.template ray<T>(c, k, f[got]);
      d[got] = static_cast<T>(v) * to_px;
      ++got;
    }
    if (got < 3) continue;
    T q[3];
    if (!mat3::solve_general(f, d, q, static_cast<T>(p.min_sample_volume))) continue;
    if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2])) continue;
    plane_detail::predict_q4(rays, q, row_q4, col_q4);
    const ransac_detail::Score sc = ransac_detail::score(disp, row_q4, col_q4, thr_q4, p.score_row_step);
    if (best.cost >= 0 && sc.cost >= best.cost) continue;
    best = sc;
    for (int i = 0; i < 3; ++i) best_q[i] = q[i];
    const T w = static_cast<T>(sc.inliers) / static_cast<T>(valid_scored > 0 ? valid_scored : 1);
    const T miss = T(1) - w * w * w;
    if (!(miss > T(0))) {
      needed = 0;
    } else if (miss < T(1)) {
      const T est = log_fail / std::log(miss);
      needed = est < static_cast<T>(p.max_iterations) ? static_cast<int>(std::ceil(est)) : p.max_iterations;
    }
  }
  if (best.cost < 0 || best.inliers < 3) return Status::no_solution;

  // Refits with the exact integer pass. The first round selects by residual
  // only (the hypothesis's predictions can be poor, and the guard would then
  // drop good pixels); later rounds add the censoring guard, and if it leaves
  // too little support, the previous estimate stays.
  T q[3] = {best_q[0], best_q[1], best_q[2]};
  PlaneEstimate<T> est;
  for (int round = 0; round < p.refit_rounds; ++round) {
    plane_detail::predict_q4(rays, q, row_q4, col_q4);
    const std::int32_t lo = round == 0 ? std::int32_t{-(1 << 21)} : guard_q4;
    PlaneSums sums;
    plane_detail::accumulate(
        disp, rays,
        [&](std::int32_t dv, int c, int k) {
          const std::int32_t pred = row_q4[k] + col_q4[c];
          return pred >= lo && ransac_detail::absdiff32(dv, pred) <= thr_q4;
        },
        sums);
    PlaneEstimate<T> next;
    const Status s = solve_plane(sums, k_m_px, next);
    if (s != Status::ok) {
      if (round == 0) return s;
      break;
    }
    est = next;
    for (int i = 0; i < 3; ++i) q[i] = est.q[i];
  }
  // Tukey IRLS: c = 4.685 sigma, sigma the inliers' residual (at least 1/16 px).
  for (int i = 0; i < p.irls_iterations; ++i) {
    const T sigma = est.residual_px > to_px ? est.residual_px : to_px;
    PlaneMoments<T> m;
    ransac_detail::weighted_moments(disp, rays, q, T(4.685f) * sigma, static_cast<T>(p.min_predicted_px), m);
    PlaneEstimate<T> next;
    if (solve_plane_moments(m, k_m_px, next) != Status::ok) break;  // keep the refit
    est = next;
    for (int j = 0; j < 3; ++j) q[j] = est.q[j];
  }
  plane_detail::predict_q4(rays, q, row_q4, col_q4);
  out.plane = est;
  out.inliers = ransac_detail::score(disp, row_q4, col_q4, thr_q4, 1).inliers;
  out.valid = valid;
  out.iterations = it;
  return Status::ok;
}

}  // namespace beeline
