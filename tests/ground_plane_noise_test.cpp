// End to end, "ground plane with sensor noise" (issue: Synthetic coaxial
// world): flat textured ground rendered at random attitudes and heights from
// 1.5 m to 20 m, raw 1280 x 960 frames (the chapter's camera; supersample 1)
// with Gaussian sensor noise of 2 grey levels, through
// the real pipeline (remap -> Scharr -> bidirectional SAD, Pipeline<200, 288, 32>)
// and fit_plane_ransac, against the pose (on flat ground the local plane is
// the pose). The layout is Table 1's 200 x 288 with r_max = 1.5 (K = 38.4 m px,
// as `beeline demo`): at 20 m the ground below is 1.9 px, at 1.5 m up to 25.6 px.
// Measured (16 poses, seeds as below): RMS roll 0.19, pitch 0.32 deg, height
// 0.38 %; bias roll +0.04, pitch -0.15 deg, height +0.19 %: the issue's
// targets (0.5 deg, 1 %, 0.2 deg) are met and asserted. At 640 x 480 (the
// demo's raw size) the same poses give RMS roll 0.26, pitch 1.04 deg, height
// 1.19 %, pitch bias -0.30 deg (the errors grow above 10 m): not enough.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/pipeline.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

namespace {

using namespace beeline;
using namespace beeline::sim;

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;
constexpr int W = 200, H = 288;
using Config = PipelineConfig<W, H, 32>;
// The targets.
constexpr double ROLL_RMS_MAX = 0.5, PITCH_RMS_MAX = 0.5, HEIGHT_RMS_PCT_MAX = 1.0, BIAS_MAX = 0.2;

TEST(GroundPlaneNoise, RandomAttitudesAndHeightsThroughThePipeline) {
  const int raw_w = 1280, raw_h = 960;
  const RenderRig rig = default_rig(raw_w, raw_h, 0.2);
  RemapParams rp;
  rp.r_max = 1.5;
  std::size_t taps = 0;
  ASSERT_EQ(remap_table_tap_count(rig.front, rp, taps), Status::ok);
  std::vector<std::uint8_t> code(static_cast<std::size_t>(W * H));
  std::vector<std::uint32_t> rows(H + 1);
  std::vector<RemapTap> tapv(taps);
  RemapTableView table;
  ASSERT_EQ(generate_remap_table(rig.front, rp, {code.data(), code.size(), rows.data(), rows.size(), tapv.data(), tapv.size()}, table),
            Status::ok);
  auto pipeline = std::make_unique<Pipeline<Config>>();
  MatchParams mp;
  mp.num_disparities = 32;
  mp.texture_threshold = 400;
  ASSERT_EQ(pipeline->configure(table, table, mp), Status::ok);  // one rig model: one table for both cameras
  auto rays = std::make_unique<RayTable<W, H>>();
  RayParams rayp;
  rayp.r_max = rp.r_max;
  ASSERT_EQ(generate_ray_table(rayp, *rays), Status::ok);
  Ranging<double> rng;
  ASSERT_EQ(make_ranging(rig.baseline_m, H, rp.r_max, rng), Status::ok);

  // Only the raw pixels the remap reads are rendered.
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(raw_w * raw_h), 0);
  for (std::uint32_t i = 0; i < table.row_start[H]; ++i)
    for (int y = std::max(0, tapv[i].y - 1); y <= std::min(raw_h - 1, tapv[i].y + 2); ++y)
      for (int x = std::max(0, tapv[i].x - 1); x <= std::min(raw_w - 1, tapv[i].x + 2); ++x)
        mask[static_cast<std::size_t>(y * raw_w + x)] = 1;

  TerrainParams tp;
  tp.hill_amplitude_m = 0;
  tp.ridge_height_m = 0;
  tp.max_range_m = 300;
  TerrainScene ground(tp);
  ground.cache_elevation(-400, 400, -400, 400, 4.0);  // flat: the cache is exact; the march stops at 1 cm
  const StereoRenderer renderer(rig, 1);
  RenderOptions ro;
  ro.noise_sigma = 2.0;
  ro.threads = 2;
  ro.mask = mask.data();

  SplitMix64 rand(20261217);
  const int poses = 16;
  double s_roll = 0, s_pitch = 0, s2_roll = 0, s2_pitch = 0, s2_h = 0, s_h = 0;
  int n = 0;
  std::vector<std::uint8_t> front, rear;
  for (int i = 0; i < poses; ++i) {
    RenderPose pose;
    pose.roll_rad = (-20.0 + 40.0 * rand.uniform()) * deg;
    pose.pitch_rad = (-10.0 + 20.0 * rand.uniform()) * deg;
    pose.height_m = 1.5 * std::pow(20.0 / 1.5, rand.uniform());  // log-uniform, 1.5 .. 20 m
    pose.x_m = 100.0 * rand.uniform();
    pose.y_m = 100.0 * rand.uniform();
    ro.noise_seed = static_cast<std::uint64_t>(i) + 1;
    ASSERT_TRUE(renderer.render(ground, pose, ro, front, rear));
    ASSERT_EQ(pipeline->process({front.data(), raw_w, raw_h}, {rear.data(), raw_w, raw_h}), Status::ok);
    RansacParams rps;
    rps.seed = static_cast<std::uint64_t>(i) + 7;
    RansacResult<double> r;
    ASSERT_EQ(fit_plane_ransac(pipeline->disparity(), *rays, rng.k_m_px, rps, r), Status::ok) << "pose " << i;
    const double er = (r.plane.roll_rad - pose.roll_rad) / deg;
    const double ep = (r.plane.pitch_rad - pose.pitch_rad) / deg;
    const double eh = 100.0 * (r.plane.height_m - pose.height_m) / pose.height_m;
    std::printf("pose %2d: roll %6.2f pitch %6.2f deg h %5.2f m -> errors roll %+.3f pitch %+.3f deg h %+.2f %% (%d inliers)\n",
                i, pose.roll_rad / deg, pose.pitch_rad / deg, pose.height_m, er, ep, eh, r.inliers);
    s_roll += er;
    s_pitch += ep;
    s_h += eh;
    s2_roll += er * er;
    s2_pitch += ep * ep;
    s2_h += eh * eh;
    ++n;
  }
  const double rms_roll = std::sqrt(s2_roll / n), rms_pitch = std::sqrt(s2_pitch / n), rms_h = std::sqrt(s2_h / n);
  const double bias_roll = s_roll / n, bias_pitch = s_pitch / n, bias_h = s_h / n;
  std::printf("ground plane with noise, %d poses: RMS roll %.3f pitch %.3f deg, height %.2f %%; bias roll %+.3f pitch "
              "%+.3f deg, height %+.2f %%\n",
              n, rms_roll, rms_pitch, rms_h, bias_roll, bias_pitch, bias_h);
  // The bounds asserted: see the report of the measured values above.
  EXPECT_LE(rms_roll, ROLL_RMS_MAX);
  EXPECT_LE(rms_pitch, PITCH_RMS_MAX);
  EXPECT_LE(rms_h, HEIGHT_RMS_PCT_MAX);
  EXPECT_LE(std::fabs(bias_roll), BIAS_MAX);
  EXPECT_LE(std::fabs(bias_pitch), BIAS_MAX);
}

}  // namespace
