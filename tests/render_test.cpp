// The synthetic coaxial world: the renderer's geometry against geometry.md
// written again here, and the chapter's arena range test end to end
// (raw frames -> remap -> Scharr -> SAD -> K / D -> against the truth).
#include "support/remap_table.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/stereo/sad.hpp"
#if BEELINE_HAVE_STB
#include <string>

#include "beeline/io/image_io.hpp"
#endif

namespace {

using namespace beeline;
using namespace beeline::sim;

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;

using beeline_test::make_table;
using beeline_test::remap_frame;
using beeline_test::Table;

using Matcher = SadMatcher<256, 32>;

// Remapped front/rear -> Scharr along the rows -> SAD, bidirectional.
// window x window_cols (0: square).
std::vector<disparity_q4> match_pair(const std::vector<std::uint8_t>& front, const std::vector<std::uint8_t>& rear,
                                     int w, int h, int disparities, int window, int shift, bool lr_average = false,
                                     int window_cols = 0) {
  std::vector<std::uint8_t> ff(front.size()), fr(rear.size());
  EXPECT_EQ(scharr_u8({front.data(), w, h}, {ff.data(), w, h}, Axis::y, shift), Status::ok);
  EXPECT_EQ(scharr_u8({rear.data(), w, h}, {fr.data(), w, h}, Axis::y, shift), Status::ok);
  auto m = std::make_unique<Matcher>();
  MatchParams mp;
  mp.window = window;
  mp.num_disparities = disparities;
  mp.lr_check = true;
  mp.lr_average = lr_average;
  mp.window_cols = window_cols;
  EXPECT_EQ(m->configure(mp, w, h), Status::ok);
  std::vector<disparity_q4> d(front.size());
  EXPECT_EQ(m->match({ff.data(), w, h}, {fr.data(), w, h}, {d.data(), w, h}), Status::ok);
  return d;
}

struct RangeFigures {
  std::size_t candidates = 0;  // mapped, with truth, not a matcher border
  std::size_t valid = 0;
  double mean_abs_pct = 0, max_abs_pct = 0, sigma_m = 0, mean_m = 0, disp_rms_px = 0, disp_mean_px = 0;
  double density() const { return candidates ? static_cast<double>(valid) / static_cast<double>(candidates) : 0.0; }
};

RangeFigures range_figures(const std::vector<disparity_q4>& d, const TruthMaps& t, const Table& table) {
  RangeFigures f;
  double s_pct = 0, s_e = 0, s_e2 = 0, s_d = 0, s_d2 = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (table.code[i] == remap_unmapped || !std::isfinite(t.range[i])) continue;
    if (d[i] == disparity_border) continue;
    ++f.candidates;
    if (!disparity_valid(d[i]) || d[i] == 0) continue;
    ++f.valid;
    const double dpx = disparity_to_px(d[i]);
    const double rho = t.k_m_px / dpx;
    const double truth = t.range[i];
    const double e = rho - truth;
    const double pct = 100.0 * std::fabs(e) / truth;
    s_pct += pct;
    f.max_abs_pct = std::max(f.max_abs_pct, pct);
    s_e += e;
    s_e2 += e * e;
    const double ed = dpx - static_cast<double>(t.disparity[i]);
    s_d += ed;
    s_d2 += ed * ed;
  }
  if (f.valid == 0) return f;
  const double n = static_cast<double>(f.valid);
  f.mean_abs_pct = s_pct / n;
  f.mean_m = s_e / n;
  f.sigma_m = std::sqrt(std::max(0.0, s_e2 / n - f.mean_m * f.mean_m));
  f.disp_mean_px = s_d / n;
  f.disp_rms_px = std::sqrt(s_d2 / n);
  return f;
}

// With BEELINE_RENDER_DUMP=DIR (and stb), writes images for a look, and
// prints the mean disparity error over bands of rows and columns.
void dump(const char* name, const std::vector<std::uint8_t>& img, int w, int h) {
#if BEELINE_HAVE_STB
  const char* dir = std::getenv("BEELINE_RENDER_DUMP");
  if (dir == nullptr) return;
  EXPECT_TRUE(io::write_png_grey(std::string(dir) + "/" + name + ".png", {img.data(), w, h}));
#else
  (void)name, (void)img, (void)w, (void)h;
#endif
}

void error_bands(const std::vector<disparity_q4>& d, const TruthMaps& t, int bands) {
  if (std::getenv("BEELINE_RENDER_DUMP") == nullptr) return;
  for (int axis = 0; axis < 2; ++axis) {
    const int extent = axis == 0 ? t.height : t.width;
    std::printf("%s bands:", axis == 0 ? "row" : "column");
    for (int bnd = 0; bnd < bands; ++bnd) {
      double s = 0, s2 = 0;
      int n = 0, cand = 0;
      for (int k = 0; k < t.height; ++k)
        for (int c = 0; c < t.width; ++c) {
          const int x = axis == 0 ? k : c;
          if (x * bands / extent != bnd) continue;
          const std::size_t i = static_cast<std::size_t>(k * t.width + c);
          if (!std::isfinite(t.disparity[i])) continue;
          ++cand;
          if (!disparity_valid(d[i])) continue;
          const double e = disparity_to_px(d[i]) - static_cast<double>(t.disparity[i]);
          s += e, s2 += e * e, ++n;
        }
      if (n) std::printf(" [%+.3f %.3f %d%%]", s / n, std::sqrt(s2 / n), 100 * n / std::max(cand, 1));
    }
    std::printf("\n");
  }
}

// ---------------------------------------------------------------- geometry

// Flat textured ground at a known pose: the truth disparity of every
// remapped pixel is K (n . f) / h (geometry.md, computed here from the
// pose), and the exact plane fit of the truth gives the pose back.
TEST(Render, FlatGroundTruthIsTheGeometryMdSurface) {
  TerrainParams tp;
  tp.hill_amplitude_m = 0;
  tp.ridge_height_m = 0;
  const TerrainScene ground(tp);
  RenderPose pose;
  pose.roll_rad = 7.0 * deg;
  pose.pitch_rad = -4.0 * deg;
  pose.height_m = 3.0;
  pose.x_m = 12.0;
  const RemapParams p;  // Table 1
  const double b = 0.2;
  TruthMaps t;
  ASSERT_TRUE(render_truth(ground, pose, p, b, t));
  const double K = b * p.height / p.r_max;
  EXPECT_NEAR(t.k_m_px, K, 1e-12);
  const double th = pose.pitch_rad, ph = pose.roll_rad, h = pose.height_m;
  const double n[3] = {-std::sin(th), std::cos(th) * std::sin(ph), std::cos(th) * std::cos(ph)};
  std::size_t hits = 0;
  for (int k = 0; k < p.height; ++k) {
    for (int c = 0; c < p.width; ++c) {
      const double psi = (p.psi_min_deg + (c + 0.5) * (p.psi_max_deg - p.psi_min_deg) / p.width) * deg;
      const double r = p.r_max * (k + 0.5) / p.height;
      const double f[3] = {r, std::sin(psi), std::cos(psi)};
      const double nf = n[0] * f[0] + n[1] * f[1] + n[2] * f[2];
      const float got = t.disparity[static_cast<std::size_t>(k * p.width + c)];
      // Rays that meet the ground within the scene's range (1500 m) hit it.
      const double len = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      if (nf > h * len / tp.max_range_m * 1.01) {
        ASSERT_TRUE(std::isfinite(got)) << c << "," << k;
        const double want = K * nf / h;
        EXPECT_NEAR(got, want, 1e-6 * std::max(1.0, want)) << c << "," << k;
        ++hits;
      } else if (nf <= 0) {
        EXPECT_TRUE(std::isnan(got)) << c << "," << k;
      }
    }
  }
  EXPECT_GT(hits, static_cast<std::size_t>(p.width * p.height / 2));
  for (const LocalPlane& lp : {t.scene_plane, t.fit_plane}) {
    ASSERT_TRUE(lp.valid);
    EXPECT_NEAR(lp.roll_rad, pose.roll_rad, 1e-9);
    EXPECT_NEAR(lp.pitch_rad, pose.pitch_rad, 1e-9);
    EXPECT_NEAR(lp.height_m, pose.height_m, 1e-9);
  }
}

// The rendered frames agree with that truth: remapped with the library's
// table (the same table for both cameras: same model and mounting, the rear
// camera only displaced along the axis), the rear view is the front view
// moved by K / rho towards larger rows, so the matcher finds the truth.
TEST(Render, FlatGroundFramesMatchTheirTruth) {
  TerrainParams tp;
  tp.hill_amplitude_m = 0;
  tp.ridge_height_m = 0;
  const TerrainScene ground(tp);
  RenderPose pose;
  pose.roll_rad = 5.0 * deg;
  pose.pitch_rad = 3.0 * deg;
  pose.height_m = 2.0;
  const RenderRig rig = default_rig(640, 480, 0.2);
  RemapParams p;
  p.width = 100;
  p.height = 144;
  const StereoRenderer renderer(rig, 2);
  std::vector<std::uint8_t> front, rear;
  ASSERT_TRUE(renderer.render(ground, pose, {}, front, rear));
  TruthMaps t;
  ASSERT_TRUE(render_truth(ground, pose, p, rig.baseline_m, t));
  const Table table = make_table(rig.front, p);
  const std::vector<std::uint8_t> fr = remap_frame(table, front);
  const std::vector<std::uint8_t> rr = remap_frame(table, rear);
  const std::vector<disparity_q4> d = match_pair(fr, rr, p.width, p.height, 16, 9, scharr_default_shift);
  const RangeFigures f = range_figures(d, t, table);
  dump("flat_front_raw", front, 640, 480);
  dump("flat_front", fr, p.width, p.height);
  dump("flat_rear", rr, p.width, p.height);
  error_bands(d, t, 8);
  // The near ground (truth above 2 px, within about 4 m): the geometry, not
  // the texture's fading with distance, dominates there.
  std::vector<double> err;
  double sum = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!disparity_valid(d[i]) || !(t.disparity[i] >= 2.0f) || table.code[i] == remap_unmapped) continue;
    const double e = disparity_to_px(d[i]) - static_cast<double>(t.disparity[i]);
    err.push_back(std::fabs(e));
    sum += e;
  }
  ASSERT_GT(err.size(), 2000u);
  std::nth_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2), err.end());
  const double median = err[err.size() / 2];
  const double mean = sum / static_cast<double>(err.size());
  std::printf("flat ground 640x480 -> %dx%d, h %.1f m, K %.3f m px: all: valid %zu of %zu, disparity rms %.3f px "
              "(mean %+.3f); truth >= 2 px: %zu px, median |e| %.3f px, mean %+.3f px\n",
              p.width, p.height, pose.height_m, t.k_m_px, f.valid, f.candidates, f.disp_rms_px, f.disp_mean_px,
              err.size(), median, mean);
  EXPECT_GT(f.density(), 0.85);
  EXPECT_LT(median, 0.08);
  EXPECT_LT(std::fabs(mean), 0.05);
}

// ---------------------------------------------------------------- arena

// The chapter's range test (section 3.3) end to end, at 1280 x 960:
// raw frames of the arena -> remap (one table, both cameras) -> Scharr ->
// SAD 9 x 9, bidirectional -> rho = K / D, against the rendered truth.
//
// System parameters for the arena (the chapter's range test did not use
// Table 1: its floor, 0.575 m from the axis, would give 29 px there):
//   remapped 200 x 96 px, psi in [-100, 100] deg, r_max = 1.2, b = 0.094 m,
//   so K = b H / r_max = 7.52 m px: 13.1 px on the floor below the axis,
//   5.7 px in the floor-wall corners; disparity range D = 16.
// r_max = 1.2 keeps the end walls out of view (the farthest radial distance,
// 1.31 m in the corners, times r_max is below the 1.6 m to the end wall), so
// as in the chapter's Fig. 8 the radial distance depends on the column only;
// 96 rows keep Table 1's row spacing (dr = 0.0125).
TEST(Render, ArenaEndToEndRadialAccuracy) {
  const ArenaScene arena;
  RenderPose pose;
  pose.height_m = 0.575;  // the axis at mid-height
  const double b = 0.094;
  const RenderRig rig = default_rig(1280, 960, b);
  RemapParams p;
  p.width = 200;
  p.height = 96;
  p.r_max = 1.2;
  p.max_taps_per_axis = 8;
  const auto t0 = std::chrono::steady_clock::now();
  const StereoRenderer renderer(rig, 2);
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> front, rear;
  ASSERT_TRUE(renderer.render(arena, pose, {}, front, rear));
  const auto t2 = std::chrono::steady_clock::now();
  TruthMaps t;
  ASSERT_TRUE(render_truth(arena, pose, p, b, t));
  EXPECT_NEAR(t.k_m_px, 7.52, 1e-9);
  // The floor is the ground: its exact fit is the pose.
  ASSERT_TRUE(t.fit_plane.valid);
  EXPECT_NEAR(t.fit_plane.height_m, 0.575, 1e-9);
  EXPECT_NEAR(t.fit_plane.roll_rad, 0.0, 1e-9);
  EXPECT_NEAR(t.fit_plane.pitch_rad, 0.0, 1e-9);
  const Table table = make_table(rig.front, p);
  const std::vector<std::uint8_t> fr = remap_frame(table, front);
  const std::vector<std::uint8_t> rr = remap_frame(table, rear);
  dump("arena_front_raw", front, rig.front.raw_width, rig.front.raw_height);
  dump("arena_front", fr, p.width, p.height);
  dump("arena_rear", rr, p.width, p.height);
  const std::vector<disparity_q4> d = match_pair(fr, rr, p.width, p.height, 16, 9, scharr_default_shift);
  const RangeFigures f = range_figures(d, t, table);
  error_bands(d, t, 8);
  using ms = std::chrono::duration<double, std::milli>;
  std::printf("arena %dx%d, r_max %.1f, b %.3f m, K %.3f m px, D 16, window 9: density %.1f %% (%zu of %zu), "
              "|radial error| mean %.2f %% max %.2f %%, sigma %.4f m (mean %+.4f m), disparity rms %.3f px "
              "(mean %+.3f); render: rays %.0f ms, pair %.0f ms\n",
              p.width, p.height, p.r_max, b, t.k_m_px, 100.0 * f.density(), f.valid, f.candidates, f.mean_abs_pct,
              f.max_abs_pct, f.sigma_m, f.mean_m, f.disp_rms_px, f.disp_mean_px, ms(t1 - t0).count(),
              ms(t2 - t1).count());
  // Measured: density 94.2 %, mean 0.91 %, max 6.2 %, sigma 0.012 m,
  // disparity rms 0.112 px. The square 9 x 9 window does not reach the
  // issue's goal (mean <= 0.6 %; the tall windows below do): the asserts
  // hold what is reached, with a small margin.
  EXPECT_GT(f.density(), 0.92);
  EXPECT_LT(f.mean_abs_pct, 1.0);
  EXPECT_LT(f.max_abs_pct, 8.0);
  EXPECT_LT(f.sigma_m, 0.015);
  EXPECT_LT(f.disp_rms_px, 0.13);
  EXPECT_LT(std::fabs(f.disp_mean_px), 0.03);

  // MatchParams::lr_average: each kept disparity averaged with the reverse
  // one where it lands. Measured: density 94.2 %, mean 0.77 %, max 5.7 %,
  // disparity rms 0.096 px; still above the 0.6 % goal.
  const std::vector<disparity_q4> da = match_pair(fr, rr, p.width, p.height, 16, 9, scharr_default_shift, true);
  const RangeFigures fa = range_figures(da, t, table);
  std::printf("arena, lr_average: density %.1f %%, |radial error| mean %.2f %% max %.2f %%, sigma %.4f m (mean %+.4f m), "
              "disparity rms %.3f px (mean %+.3f)\n",
              100.0 * fa.density(), fa.mean_abs_pct, fa.max_abs_pct, fa.sigma_m, fa.mean_m, fa.disp_rms_px,
              fa.disp_mean_px);
  EXPECT_NEAR(fa.density(), f.density(), 0.005);  // the same pixels are kept
  EXPECT_LT(fa.mean_abs_pct, 0.85);
  EXPECT_LT(fa.mean_abs_pct, f.mean_abs_pct - 0.08);
  EXPECT_LT(fa.disp_rms_px, 0.105);
  EXPECT_LT(std::fabs(fa.disp_mean_px), 0.02);

  // Tall, narrow windows (MatchParams::window_cols). Along a remapped column
  // the arena's radial distance is constant, but across the columns it
  // changes with the viewing angle: on the floor, D = K cos(psi) / h changes
  // by about 1 px over 9 columns at 30 degrees. A 9-wide window averages
  // those disparities with the texture's weights; 5 columns and 21 rows keep
  // as much texture (105 pixels) with less of that spread. The rows lost at
  // the top and bottom borders (10 instead of 4 each) leave fewer candidates.
  // Measured (21 x 5): density 92.9 %, mean 0.48 %, max 7.6 %, sigma 0.0064 m,
  // disparity rms 0.060 px; with lr_average 0.43 % and 0.051 px.
  std::printf("arena window shapes (rows x cols, lr_average): density, |radial error| mean, max, sigma, "
              "disparity rms, candidates\n");
  struct Shape {
    int rows, cols;
  };
  for (const Shape sh : {Shape{9, 9}, Shape{15, 7}, Shape{17, 7}, Shape{21, 7}, Shape{21, 5}, Shape{25, 5}})
    for (const bool avg : {false, true}) {
      const RangeFigures g = range_figures(
          match_pair(fr, rr, p.width, p.height, 16, sh.rows, scharr_default_shift, avg, sh.cols), t, table);
      std::printf("  %2d x %2d %-3s: %.1f %%, %.2f %%, %.2f %%, %.4f m, %.3f px, %zu\n", sh.rows, sh.cols,
                  avg ? "avg" : "", 100.0 * g.density(), g.mean_abs_pct, g.max_abs_pct, g.sigma_m, g.disp_rms_px,
                  g.candidates);
    }
  const RangeFigures tall = range_figures(match_pair(fr, rr, p.width, p.height, 16, 21, scharr_default_shift, false, 5),
                                          t, table);
  const RangeFigures tall_avg =
      range_figures(match_pair(fr, rr, p.width, p.height, 16, 21, scharr_default_shift, true, 5), t, table);
  // The goal, mean <= 0.6 %, and the chapter's sigma (0.035 m).
  for (const RangeFigures* g : {&tall, &tall_avg}) {
    EXPECT_GT(g->density(), 0.91);
    EXPECT_GT(g->candidates, 13000u);
    EXPECT_LT(g->mean_abs_pct, 0.6);
    EXPECT_LT(g->max_abs_pct, 9.0);
    EXPECT_LT(g->sigma_m, 0.0075);
    EXPECT_LT(g->disp_rms_px, 0.07);
    EXPECT_LT(std::fabs(g->disp_mean_px), 0.01);
  }
  EXPECT_LT(tall.mean_abs_pct, f.mean_abs_pct - 0.3);  // the shape, not chance
  EXPECT_LT(tall_avg.mean_abs_pct, tall.mean_abs_pct);
}

}  // namespace
