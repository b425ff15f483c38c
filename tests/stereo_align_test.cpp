// Stereo alignment (io/stereo_align.hpp, chapter 3.2): a known rear-camera
// misalignment is recovered from rendered frames of a distant scene, and the
// recovered correction restores the arena's end-to-end range accuracy.
#if BEELINE_HAVE_NLOPT
#include "support/remap_table.hpp"
#include "beeline/io/stereo_align.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"
#include "beeline/stereo/sad.hpp"

namespace {

using namespace beeline;
using namespace beeline::sim;
using beeline::io::AlignMat3;
using beeline::io::AlignVec3;

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;

// The misalignment of the tests: about 1.9 degrees in all.
AlignMat3 true_misalignment() { return small_rotation(0.7 * deg, -1.1 * deg, 1.3 * deg); }

// A distant scene: flat textured ground 2 km below, so that with the 0.2 m
// baseline the parallax is at most b / rho = 1e-4 rad (0.006 degrees, about
// 0.002 px in these frames). The texture is scaled with the distance (the
// scenes are scale-free but for the baseline) so that it stays resolved.
TerrainScene distant_ground() {
  TerrainParams tp;
  tp.hill_amplitude_m = 0;
  tp.ridge_height_m = 0;
  tp.texture_scale_m = 10.0;
  tp.max_range_m = 60000.0;
  return TerrainScene(tp);
}

struct AlignRun {
  io::StereoAlignResult result;
  double error_deg = 0.0;
  double seconds = 0.0;
};

AlignRun align_distant(int width, int height, int levels, const AlignMat3& truth) {
  const TerrainScene ground = distant_ground();
  RenderPose pose;
  pose.height_m = 2000.0;
  pose.roll_rad = 3.0 * deg;
  pose.pitch_rad = -2.0 * deg;
  RenderRig rig = default_rig(width, height, 0.2);
  rig.rear.R_corr = truth;
  const StereoRenderer renderer(rig, 1);
  std::vector<std::uint8_t> front, rear;
  RenderOptions ro;
  ro.threads = 2;
  EXPECT_TRUE(renderer.render(ground, pose, ro, front, rear));
  // The rig as calibrated so far: both cameras nominal.
  const RemapCamera front_cam = default_fisheye(width, height);
  const RemapCamera rear_cam = front_cam;
  io::StereoAlignParams ap;
  ap.layout.width = 400;  // twice Table 1's layout
  ap.layout.height = 576;
  ap.levels = levels;
  int calls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  AlignRun run;
  run.result = io::align_stereo({front.data(), width, height}, {rear.data(), width, height}, front_cam, rear_cam, ap,
                                [&calls](const io::StereoAlignProgress& p) {
                                  ++calls;
                                  EXPECT_EQ(p.total_evaluations, calls);
                                  EXPECT_LE(p.best_cost, p.cost);
                                });
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(calls, run.result.evaluations);
  run.error_deg = io::rotation_angle_between(run.result.R_corr, truth) / deg;
  return run;
}

// One alignment run shared by the tests below (rendering and aligning is the
// slow part).
const AlignRun& distant_run() {
  static const AlignRun run = align_distant(640, 480, 3, true_misalignment());
  return run;
}

TEST(StereoAlign, RotationLogInvertsExp) {
  for (const AlignVec3& w : {AlignVec3(0.01, -0.02, 0.03), AlignVec3(1.0, 0.5, -2.0), AlignVec3(0, 0, 0),
                             AlignVec3(1e-10, 0, 0)}) {
    const AlignMat3 r = io::rotation_exp(w);
    EXPECT_NEAR((r.transpose() * r - AlignMat3::Identity()).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    EXPECT_NEAR((io::rotation_log(r) - w).norm(), 0.0, 1e-9);
  }
  EXPECT_NEAR(io::rotation_angle_between(small_rotation(0, 0, 0.3), AlignMat3::Identity()), 0.3, 1e-12);
}

TEST(StereoAlign, BadInputsAreOneLineErrors) {
  const RemapCamera cam = default_fisheye(64, 48);
  std::vector<std::uint8_t> img(64 * 48, 100);
  io::StereoAlignResult r = io::align_stereo({img.data(), 64, 48}, {img.data(), 48, 64}, cam, cam);
  EXPECT_FALSE(r.ok());
  io::StereoAlignParams ap;
  ap.levels = 0;
  r = io::align_stereo({img.data(), 64, 48}, {img.data(), 64, 48}, cam, cam, ap);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.find('\n'), std::string::npos);
}

// A known misalignment of 1.9 degrees, recovered from 640 x 480 frames of a
// distant scene to within 0.05 degrees.
TEST(StereoAlign, RecoversKnownMisalignmentFromDistantScene) {
  const AlignMat3 truth = true_misalignment();
  const AlignRun& run = distant_run();
  ASSERT_TRUE(run.result.ok()) << run.result.error;
  const AlignVec3 w_true = io::rotation_log(truth) / deg;
  std::printf("align 640x480, 3 levels: truth [%.3f %.3f %.3f] deg (%.3f), found [%.3f %.3f %.3f] deg, error %.4f deg; "
              "mean |front - rear| %.2f -> %.2f grey levels over %zu px; %d evaluations, %.2f s\n",
              w_true.x(), w_true.y(), w_true.z(), w_true.norm(), run.result.w_deg.x(), run.result.w_deg.y(),
              run.result.w_deg.z(), run.error_deg, run.result.cost_before, run.result.cost_after, run.result.pixels,
              run.result.evaluations, run.seconds);
  EXPECT_LT(run.error_deg, 0.05);
  EXPECT_FALSE(run.result.at_bound);
  EXPECT_LT(run.result.cost_after, 0.5 * run.result.cost_before);
}

// ---------------------------------------------------------------- the arena

using beeline_test::make_table;
using beeline_test::remap_frame;
using beeline_test::Table;

// Mean |radial error| (%) and density of the pipeline (Scharr, SAD 9 x 9,
// 16 disparities, bidirectional) against the truth, as in render_test.cpp's
// ArenaEndToEndRadialAccuracy.
struct Figures {
  double mean_abs_pct = 0.0;
  double density = 0.0;
};

Figures pipeline(const Table& ft, const Table& rt, const std::vector<std::uint8_t>& front,
                 const std::vector<std::uint8_t>& rear, const TruthMaps& truth) {
  const int w = ft.view.width, h = ft.view.height;
  const std::vector<std::uint8_t> fr = remap_frame(ft, front), rr = remap_frame(rt, rear);
  std::vector<std::uint8_t> ff(fr.size()), fl(rr.size());
  EXPECT_EQ(scharr_u8({fr.data(), w, h}, {ff.data(), w, h}, Axis::y, scharr_default_shift), Status::ok);
  EXPECT_EQ(scharr_u8({rr.data(), w, h}, {fl.data(), w, h}, Axis::y, scharr_default_shift), Status::ok);
  auto m = std::make_unique<SadMatcher<256, 32>>();
  MatchParams mp;
  mp.window = 9;
  mp.num_disparities = 16;
  mp.lr_check = true;
  EXPECT_EQ(m->configure(mp, w, h), Status::ok);
  std::vector<disparity_q4> d(fr.size());
  EXPECT_EQ(m->match({ff.data(), w, h}, {fl.data(), w, h}, {d.data(), w, h}), Status::ok);
  Figures f;
  double s = 0.0;
  std::size_t cand = 0, valid = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (ft.code[i] == remap_unmapped || !std::isfinite(truth.range[i]) || d[i] == disparity_border) continue;
    ++cand;
    if (!disparity_valid(d[i]) || d[i] == 0) continue;
    ++valid;
    const double rho = truth.k_m_px / disparity_to_px(d[i]);
    s += 100.0 * std::fabs(rho - truth.range[i]) / truth.range[i];
  }
  f.mean_abs_pct = valid ? s / static_cast<double>(valid) : 100.0;
  f.density = cand ? static_cast<double>(valid) / static_cast<double>(cand) : 0.0;
  return f;
}

// The arena of the end-to-end test (render_test.cpp: 1280 x 960, b 0.094 m,
// 200 x 96, r_max 1.2; mean |radial error| 0.91 % with a perfect rig),
// rendered with the misaligned rear camera, through (a) the nominal tables
// and (b) the correction recovered from the distant scene.
TEST(StereoAlign, RecoveredCorrectionRestoresArenaAccuracy) {
  const auto t0 = std::chrono::steady_clock::now();
  const AlignMat3 truth = true_misalignment();
  const AlignRun& run = distant_run();
  ASSERT_TRUE(run.result.ok()) << run.result.error;

  const ArenaScene arena;
  RenderPose pose;
  pose.height_m = 0.575;
  const double b = 0.094;
  RenderRig rig = default_rig(1280, 960, b);
  RemapParams p;
  p.width = 200;
  p.height = 96;
  p.r_max = 1.2;
  p.max_taps_per_axis = 8;
  const StereoRenderer renderer(rig, 2);
  RenderOptions ro;
  ro.threads = 2;
  std::vector<std::uint8_t> front, rear_perfect, rear_misaligned;
  ASSERT_TRUE(renderer.render(arena, pose, ro, front, rear_perfect));
  RemapCamera rear_cam = rig.rear;
  rear_cam.R_corr = truth;
  ASSERT_TRUE(render_camera(arena, pose, rear_cam, renderer.bundle(), {-b, 0, 0}, 1.0, ro, 1, rear_misaligned));
  TruthMaps t;
  ASSERT_TRUE(render_truth(arena, pose, p, b, t));

  const Table nominal = make_table(rig.front, p);
  RemapCamera corrected = rig.rear;
  corrected.R_corr = run.result.R_corr;
  const Table recovered = make_table(corrected, p);
  const Figures perfect = pipeline(nominal, nominal, front, rear_perfect, t);
  const Figures misaligned = pipeline(nominal, nominal, front, rear_misaligned, t);
  const Figures fixed = pipeline(nominal, recovered, front, rear_misaligned, t);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("arena, rear misaligned by %.3f deg, correction error %.4f deg: mean |radial error| perfect rig %.2f %% "
              "(density %.1f %%), misaligned %.2f %% (%.1f %%), corrected %.2f %% (%.1f %%); %.1f s in all\n",
              io::rotation_log(truth).norm() / deg, run.error_deg, perfect.mean_abs_pct, 100.0 * perfect.density,
              misaligned.mean_abs_pct, 100.0 * misaligned.density, fixed.mean_abs_pct, 100.0 * fixed.density, seconds);
  EXPECT_LT(perfect.mean_abs_pct, 1.0);
  EXPECT_GT(misaligned.mean_abs_pct, 3.0 * perfect.mean_abs_pct);
  EXPECT_LT(fixed.mean_abs_pct, perfect.mean_abs_pct + 0.15);
  EXPECT_GT(fixed.density, perfect.density - 0.02);
}

}  // namespace
#endif  // BEELINE_HAVE_NLOPT
