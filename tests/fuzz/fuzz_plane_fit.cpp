// The plane fits (closed form, guarded, RANSAC) on arbitrary disparity maps,
// ray tables and parameters. Every call returns a Status (no crash, no
// sanitizer report, whatever the table: a table out of its format is
// refused); on a table in format, the exact integer sums equal a reference
// accumulated here in 128-bit integers, point by point.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "fuzz_util.hpp"

using beeline::Status;

namespace {

constexpr int max_w = 40;
constexpr int max_h = 40;
__extension__ typedef __int128 i128;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  static beeline::RayTable<max_w, max_h> rays;
  rays = {};
  rays.width = in.ConsumeIntegralInRange(-1, max_w + 2);
  rays.height = in.ConsumeIntegralInRange(-1, max_h + 2);
  const bool wild = in.ConsumeIntegralInRange(0, 7) == 0;  // values outside the format
  for (auto& r : rays.r_q14)
    r = wild ? in.ConsumeIntegral<std::int32_t>() : in.ConsumeIntegralInRange<std::int32_t>(0, (1 << 17) - 1);
  for (auto& s : rays.sin_q14)
    s = wild ? in.ConsumeIntegral<std::int16_t>() : in.ConsumeIntegralInRange<std::int16_t>(-16384, 16384);
  for (auto& c : rays.cos_q14)
    c = wild ? in.ConsumeIntegral<std::int16_t>() : in.ConsumeIntegralInRange<std::int16_t>(-16384, 16384);

  const int w = in.ConsumeIntegralInRange(1, max_w + 2);
  const int h = in.ConsumeIntegralInRange(1, max_h + 2);
  const int stride = w + in.ConsumeIntegralInRange(0, 3);
  const int pattern = in.ConsumeIntegralInRange(0, 2);
  std::vector<std::int16_t> disp(static_cast<std::size_t>(stride) * (h - 1) + w);
  for (auto& d : disp) {
    switch (pattern) {
      case 0: d = in.ConsumeIntegral<std::int16_t>(); break;
      case 1: d = in.ConsumeIntegralInRange<std::int16_t>(-4, 400); break;
      default: d = 32767; break;  // the accumulators' worst case
    }
  }
  const beeline::ImageView<const beeline::disparity_q4> dv(disp.data(), w, h, stride);
  const bool in_format = beeline::check_ray_table(rays) == Status::ok;

  beeline::PlaneSums sums;
  const Status sa = beeline::accumulate_plane_sums(dv, rays, sums);
  if (sa == Status::ok) {
    BEELINE_FUZZ_CHECK(in_format && rays.width == w && rays.height == h);
    i128 n = 0, d_sum = 0, dd = 0, a[6] = {}, b[3] = {};
    for (int k = 0; k < h; ++k)
      for (int c = 0; c < w; ++c) {
        const i128 d = disp[static_cast<std::size_t>(k) * stride + c];
        if (d < 0) continue;
        const i128 f[3] = {rays.r_q14[k], rays.sin_q14[c], rays.cos_q14[c]};
        n += 1, d_sum += d, dd += d * d;
        a[0] += f[0] * f[0], a[1] += f[0] * f[1], a[2] += f[0] * f[2];
        a[3] += f[1] * f[1], a[4] += f[1] * f[2], a[5] += f[2] * f[2];
        b[0] += d * f[0], b[1] += d * f[1], b[2] += d * f[2];
      }
    BEELINE_FUZZ_CHECK(sums.n == n && sums.d_sum == d_sum && sums.dd == dd);
    BEELINE_FUZZ_CHECK(sums.a_rr == a[0] && sums.a_rs == a[1] && sums.a_rc == a[2]);
    BEELINE_FUZZ_CHECK(sums.a_ss == a[3] && sums.a_sc == a[4] && sums.a_cc == a[5]);
    BEELINE_FUZZ_CHECK(sums.b_r == b[0] && sums.b_s == b[1] && sums.b_c == b[2]);
  }

  const double k_values[] = {16.457, 1.0, 0.0, -1.0, HUGE_VAL, std::nan("")};
  const double k_m_px = k_values[in.ConsumeIntegralInRange(0, 5)];
  beeline::PlaneEstimate<double> est;
  const Status sf = beeline::fit_plane(dv, rays, k_m_px, est);
  if (sf == Status::ok) BEELINE_FUZZ_CHECK(std::isfinite(est.height_m) && est.height_m > 0 && est.points >= 3);
  beeline::PlaneEstimate<float> estf;
  (void)beeline::fit_plane(dv, rays, static_cast<float>(k_m_px), estf);

  beeline::PlaneFitParams gp;
  gp.min_predicted_px = in.ConsumeFloatingPoint<float>();
  if (in.ConsumeBool()) gp.min_predicted_px = in.ConsumeFloatingPointInRange<float>(0.0f, 4.0f);
  gp.passes = in.ConsumeIntegralInRange(0, 9);
  (void)beeline::fit_plane_guarded(dv, rays, k_m_px, gp, est);

  beeline::RansacParams rp;
  rp.seed = in.ConsumeIntegral<std::uint64_t>();
  rp.max_iterations = in.ConsumeIntegralInRange(0, 40);
  rp.min_iterations = in.ConsumeIntegralInRange(-1, 40);
  rp.threshold_px = in.ConsumeBool() ? in.ConsumeFloatingPoint<float>() : in.ConsumeFloatingPointInRange(0.0f, 1100.0f);
  rp.score_row_step = in.ConsumeIntegralInRange(0, 5);
  rp.refit_rounds = in.ConsumeIntegralInRange(0, 4);
  rp.irls_iterations = in.ConsumeIntegralInRange(0, 3);
  rp.max_draws = in.ConsumeIntegralInRange(0, 70);
  rp.min_sample_volume = in.ConsumeFloatingPointInRange(-0.1f, 1.1f);
  rp.min_predicted_px = in.ConsumeFloatingPointInRange(-1.0f, 1100.0f);
  beeline::RansacResult<double> rr;
  const Status sr = beeline::fit_plane_ransac(dv, rays, k_m_px, rp, rr);
  if (sr == Status::ok) BEELINE_FUZZ_CHECK(rr.inliers >= 0 && rr.inliers <= rr.valid);
  // Clearance and gorge balance on the same map.
  beeline::Ranging<double> rng;
  const double baselines[] = {0.2, 0.0, 1e300, -1.0};
  const Status sm = beeline::make_ranging(baselines[in.ConsumeIntegralInRange(0, 3)], in.ConsumeIntegralInRange(-1, 300),
                                          3.5, rng);
  beeline::Clearance<double> cl;
  beeline::Clearance<double> profile[9];  // room for the largest sector count drawn below
  const int support = in.ConsumeIntegralInRange(0, 10);
  const Status sc = beeline::cylinder_clearance(dv, rng, cl, support);
  if (sc == Status::ok && cl.valid) BEELINE_FUZZ_CHECK(sm == Status::ok && cl.radius_m > 0);
  (void)beeline::clearance_profile(dv, rng, in.ConsumeIntegralInRange(0, 9), profile, support);
  beeline::Balance<double> bal;
  const Status sg = beeline::gorge_balance(dv, rays, rng, bal, in.ConsumeFloatingPointInRange(-0.5, 1.5), support);
  if (sg == Status::ok) BEELINE_FUZZ_CHECK(in_format);
  beeline::PlaneEstimate<double> p3;
  const Status s3 = beeline::fit_plane_3d(dv, rays, rng, p3);
  if (s3 == Status::ok) BEELINE_FUZZ_CHECK(in_format);
  if (!in_format) {
    // Out of format, nothing may be accepted.
    BEELINE_FUZZ_CHECK(sa != Status::ok && sf != Status::ok && sr != Status::ok);
  }
  return 0;
}
