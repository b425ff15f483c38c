// Ranging, rays, the disparity-space plane fit, the 3D fit and RANSAC:
// exactness on noise-free planes, accuracy over random poses at the
// reference configuration (chapter Table 1) with the chapter's 0.25 px
// disparity noise, robustness to a 30 % obstacle, and every bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "beeline/geometry/mat3.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "plane_synth.hpp"

namespace {

using beeline::disparity_q4;
using beeline::ImageView;
using beeline::Status;
using synth::deg;

constexpr int W = 200, H = 288;
using Rays = beeline::RayTable<W, H>;

const Rays& rays() {
  static Rays t;
  static const Status s = beeline::generate_ray_table(beeline::RayParams{}, t);
  EXPECT_EQ(s, Status::ok);
  return t;
}

ImageView<const disparity_q4> view(const std::vector<disparity_q4>& m) { return {m.data(), W, H}; }

// The angle error, wrapped to (-pi, pi].
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

struct Errors {
  double roll2 = 0, pitch2 = 0, h2 = 0;
  int n = 0, failed = 0;
  template <typename T>
  void add(Status s, const beeline::PlaneEstimate<T>& e, const synth::Pose& p) {
    if (s != Status::ok) {
      ++failed;
      return;
    }
    const double dr = wrap(static_cast<double>(e.roll_rad) - p.roll) / deg;
    const double dp = wrap(static_cast<double>(e.pitch_rad) - p.pitch) / deg;
    const double dh = 100.0 * (static_cast<double>(e.height_m) - p.height) / p.height;
    roll2 += dr * dr;
    pitch2 += dp * dp;
    h2 += dh * dh;
    ++n;
  }
  double roll() const { return std::sqrt(roll2 / n); }
  double pitch() const { return std::sqrt(pitch2 / n); }
  double height() const { return std::sqrt(h2 / n); }
  void print(const char* what) const {
    std::printf("  %-34s RMS roll %.4f deg, pitch %.4f deg, height %.3f %%  (%d poses, %d failed)\n", what, roll(),
                pitch(), height(), n, failed);
  }
};

// ---------------------------------------------------------------- rays and ranging

TEST(Rays, TableMatchesGeometryMd) {
  const Rays& t = rays();
  ASSERT_EQ(t.width, W);
  ASSERT_EQ(t.height, H);
  EXPECT_EQ(beeline::check_ray_table(t), Status::ok);
  synth::Config cfg;
  for (int c : {0, 57, 100, 199})
    for (int k : {0, 143, 287}) {
      double f[3];
      synth::ray(cfg, c, k, f);
      double g[3];
      t.ray<double>(c, k, g);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], f[i], 0.5 / beeline::ray_one + 1e-12) << c << " " << k;
    }
  // Column 0 looks 99.5 deg left of straight down, the last row r = 3.5 (287.5 / 288).
  EXPECT_NEAR(t.sin_psi<double>(0), std::sin(-99.5 * deg), 1e-4);
  EXPECT_NEAR(t.r<double>(H - 1), 3.5 * 287.5 / 288, 1e-4);
}

TEST(Rays, BadParameters) {
  Rays t;
  beeline::RayParams p;
  p.r_max = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::non_finite);
  p = {};
  p.psi_min_deg = std::numeric_limits<double>::infinity();
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::non_finite);
  p = {};
  p.r_max = 8.0;
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::bad_parameter);
  p = {};
  p.psi_max_deg = p.psi_min_deg;
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::bad_parameter);
  p = {};
  p.width = W + 1;
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::too_large);
  p = {};
  p.height = 0;
  EXPECT_EQ(beeline::generate_ray_table(p, t), Status::zero_size);
  EXPECT_EQ(beeline::check_ray_table(t), Status::zero_size);  // untouched by the failures
  Rays bad = rays();
  bad.r_q14[3] = beeline::ray_r_limit_q14;
  EXPECT_EQ(beeline::check_ray_table(bad), Status::table_corrupt);
}

TEST(Ranging, SystemConstantAndDistances) {
  beeline::Ranging<double> r;
  ASSERT_EQ(beeline::make_ranging(0.2, 288, 3.5, r), Status::ok);
  EXPECT_NEAR(r.k_m_px, 16.457142857, 1e-8);  // geometry.md: K = 16457 mm px
  EXPECT_EQ(r.k_mm_q4, 263314u);
  // 11 px at 1.5 m; 1 px at 16.457 m.
  EXPECT_NEAR(r.radial_m(static_cast<disparity_q4>(16 * 11)), 16.457142857 / 11, 1e-9);
  EXPECT_EQ(r.radial_mm(16), 16457u);
  EXPECT_EQ(r.radial_mm(16 * 11), 1496u);
  EXPECT_EQ(r.radial_mm(0), beeline::radial_mm_infinite);
  EXPECT_EQ(r.radial_mm(beeline::disparity_lr_mismatch), beeline::radial_mm_invalid);
  EXPECT_TRUE(std::isinf(r.radial_m(0)));
  EXPECT_TRUE(std::isnan(r.radial_m(-1)));
  // The integer path agrees with the float one to the rounding.
  for (int d = 1; d < 32767; d += 37) {
    const double mm = 1000.0 * r.radial_m(static_cast<disparity_q4>(d));
    EXPECT_NEAR(static_cast<double>(r.radial_mm(static_cast<disparity_q4>(d))), mm, 0.5 + 1e-3 * mm / 16457.0) << d;
  }
  // Reprojection: P = (K / D) f.
  double P[3];
  ASSERT_TRUE(beeline::reproject(static_cast<disparity_q4>(16 * 4), 100, 10, rays(), r, P));
  double f[3];
  rays().ray<double>(100, 10, f);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(P[i], r.k_m_px / 4.0 * f[i], 1e-12);
  EXPECT_FALSE(beeline::reproject(static_cast<disparity_q4>(0), 100, 10, rays(), r, P));
  EXPECT_FALSE(beeline::reproject(static_cast<disparity_q4>(-2), 100, 10, rays(), r, P));
}

TEST(Ranging, BadParameters) {
  beeline::Ranging<float> r;
  EXPECT_EQ(beeline::make_ranging(std::numeric_limits<float>::quiet_NaN(), 288, 3.5f, r), Status::non_finite);
  EXPECT_EQ(beeline::make_ranging(0.2f, 288, std::numeric_limits<float>::infinity(), r), Status::non_finite);
  EXPECT_EQ(beeline::make_ranging(-0.2f, 288, 3.5f, r), Status::bad_parameter);
  EXPECT_EQ(beeline::make_ranging(0.2f, 0, 3.5f, r), Status::zero_size);
  EXPECT_EQ(beeline::make_ranging(1e6f, 288, 3.5f, r), Status::too_large);
  ASSERT_EQ(beeline::make_ranging(0.2f, 288, 3.5f, r), Status::ok);
  EXPECT_NEAR(r.k_m_px, 16.457143f, 1e-5f);
}

TEST(Ranging, QuantizeFloatMaps) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float in[6] = {0.0f, 1.03f, nan, -0.5f, 15.9375f, 2.5f};
  disparity_q4 out[6];
  ASSERT_EQ(beeline::quantize_disparities({in, 6, 1}, {out, 6, 1}), Status::ok);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[1], 16);  // 16.48 -> 16
  EXPECT_LT(out[2], 0);
  EXPECT_LT(out[3], 0);
  EXPECT_EQ(out[4], 255);
  EXPECT_EQ(out[5], 40);
  in[2] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(beeline::quantize_disparities({in, 6, 1}, {out, 6, 1}), Status::non_finite);
  in[2] = 5000.0f;
  EXPECT_EQ(beeline::quantize_disparities({in, 6, 1}, {out, 6, 1}), Status::too_large);
  EXPECT_EQ(beeline::quantize_disparities({in, 6, 1}, {out, 3, 2}), Status::size_mismatch);
}

// ---------------------------------------------------------------- 3 x 3 algebra

TEST(Mat3, SolvesAndDecomposes) {
  const double A[3][3] = {{4, 1, 0.5}, {1, 3, 0.2}, {0.5, 0.2, 2}};
  const double b[3] = {1, 2, 3};
  double x[3];
  ASSERT_TRUE(beeline::mat3::solve_spd(A, b, x, 1e-9));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(A[i][0] * x[0] + A[i][1] * x[1] + A[i][2] * x[2], b[i], 1e-12);
  double y[3];
  ASSERT_TRUE(beeline::mat3::solve_general(A, b, y, 1e-9));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[i], x[i], 1e-12);
  const double S[3][3] = {{1, 2, 0}, {2, 4, 0}, {0, 0, 1}};  // rank 2
  EXPECT_FALSE(beeline::mat3::solve_spd(S, b, x, 1e-9));
  EXPECT_FALSE(beeline::mat3::solve_general(S, b, x, 1e-9));
  double ev[3], V[3][3];
  beeline::mat3::symmetric_eigen(A, ev, V);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(A[i][0] * V[0][j] + A[i][1] * V[1][j] + A[i][2] * V[2][j], ev[j] * V[i][j], 1e-12);
  EXPECT_NEAR(ev[0] + ev[1] + ev[2], 9.0, 1e-12);
}

// ---------------------------------------------------------------- exactness

template <typename T>
void expect_exact_fit(const synth::Pose& pose) {
  synth::Config cfg;
  cfg.noise_px = 0;
  std::mt19937 gen(1);
  std::vector<disparity_q4> map;
  synth::render(cfg, pose, gen, map);
  beeline::PlaneEstimate<T> e;
  ASSERT_EQ(beeline::fit_plane(view(map), rays(), static_cast<T>(cfg.k()), e), Status::ok);
  // Only the Q4 rounding of the disparities (1/16 px, a tenth of the disparity
  // at 30 m) and the Q14 rays remain.
  EXPECT_NEAR(static_cast<double>(e.roll_rad), pose.roll, 0.05 * deg);
  EXPECT_NEAR(static_cast<double>(e.pitch_rad), pose.pitch, 0.05 * deg);
  EXPECT_NEAR(static_cast<double>(e.height_m), pose.height, 1e-3 * pose.height);
  EXPECT_LT(static_cast<double>(e.residual_px), 0.02);  // 1/16 px uniform rounding: 0.018 px RMS
  EXPECT_GT(e.points, 10000);
}

TEST(PlaneFit, ExactOnNoiseFreePlanes) {
  // Not exactly level: at pitch 0 the disparity is constant along each column,
  // so the Q4 rounding error is the same along a column and does not average.
  for (const synth::Pose& p : {synth::Pose{0, 2 * deg, 1.5}, synth::Pose{25 * deg, -15 * deg, 4.0},
                               synth::Pose{-28 * deg, 18 * deg, 12.0}, synth::Pose{5 * deg, 3 * deg, 30.0}}) {
    expect_exact_fit<double>(p);
    expect_exact_fit<float>(p);
  }
}

TEST(PlaneFit, ClosedFormIsTheLeastSquaresMinimum) {
  // Perturbing the solution in any direction increases the objective.
  synth::Config cfg;
  std::mt19937 gen(7);
  std::vector<disparity_q4> map;
  synth::render(cfg, {10 * deg, -5 * deg, 6.0}, gen, map);
  beeline::PlaneEstimate<double> e;
  ASSERT_EQ(beeline::fit_plane(view(map), rays(), cfg.k(), e), Status::ok);
  const double f0 = beeline::plane_objective(view(map), rays(), e.q);
  // The residual from the sums equals the direct one.
  EXPECT_NEAR(e.residual_px, std::sqrt(f0 / e.points), 1e-9);
  for (int i = 0; i < 3; ++i)
    for (double s : {-1e-4, 1e-4}) {
      double q[3] = {e.q[0], e.q[1], e.q[2]};
      q[i] += s;
      EXPECT_GT(beeline::plane_objective(view(map), rays(), q), f0);
    }
}

TEST(PlaneFit, PointListGivesTheSameIntegerSums) {
  synth::Config cfg;
  std::mt19937 gen(11);
  std::vector<disparity_q4> map;
  synth::render(cfg, {-7 * deg, 9 * deg, 2.5}, gen, map);
  beeline::PlaneSums a, b;
  ASSERT_EQ(beeline::accumulate_plane_sums(view(map), rays(), a), Status::ok);
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W; ++c) {
      const disparity_q4 d = map[static_cast<std::size_t>(k * W + c)];
      EXPECT_EQ(beeline::add_plane_point(b, rays(), c, k, d), d >= 0);
    }
  EXPECT_EQ(a.n, b.n);
  EXPECT_EQ(a.d_sum, b.d_sum);
  EXPECT_EQ(a.dd, b.dd);
  EXPECT_EQ(a.a_rr, b.a_rr);
  EXPECT_EQ(a.a_rs, b.a_rs);
  EXPECT_EQ(a.a_rc, b.a_rc);
  EXPECT_EQ(a.a_ss, b.a_ss);
  EXPECT_EQ(a.a_sc, b.a_sc);
  EXPECT_EQ(a.a_cc, b.a_cc);
  EXPECT_EQ(a.b_r, b.b_r);
  EXPECT_EQ(a.b_s, b.b_s);
  EXPECT_EQ(a.b_c, b.b_c);
  EXPECT_FALSE(beeline::add_plane_point(b, rays(), W, 0, disparity_q4{16}));
}

// ---------------------------------------------------------------- accuracy

struct Figures {
  Errors ds_double, ds_float, ds_one_pass, fit3d, ransac_double, ransac_float, ransac_irls, ds_outliers;
  double min_fraction = 1.0;
};

const Figures& figures() {
  static const Figures f = [] {
    Figures r;
    synth::Config cfg;
    std::mt19937 gen(20260101);
    beeline::Ranging<double> rng_d;
    EXPECT_EQ(beeline::make_ranging(0.2, H, 3.5, rng_d), Status::ok);
    const auto kf = static_cast<float>(cfg.k());
    beeline::RansacParams rp;
    std::vector<disparity_q4> map, obst;
    constexpr int poses = 240;
    for (int i = 0; i < poses; ++i) {
      const synth::Pose pose = synth::random_pose(gen);
      synth::render(cfg, pose, gen, map);
      beeline::PlaneEstimate<double> ed;
      beeline::PlaneEstimate<float> ef;
      const beeline::PlaneFitParams fp;
      r.ds_double.add(beeline::fit_plane_guarded(view(map), rays(), cfg.k(), fp, ed), ed, pose);
      r.ds_float.add(beeline::fit_plane_guarded(view(map), rays(), kf, fp, ef), ef, pose);
      beeline::PlaneEstimate<double> e1;
      r.ds_one_pass.add(beeline::fit_plane(view(map), rays(), cfg.k(), e1), e1, pose);
      beeline::PlaneEstimate<double> e3;
      r.fit3d.add(beeline::fit_plane_3d(view(map), rays(), rng_d, e3), e3, pose);

      obst = map;
      std::uniform_real_distribution<double> offset(2.0, 6.0);
      const double frac = synth::add_obstacle(cfg, gen, 0.30, offset(gen), obst);
      r.min_fraction = std::min(r.min_fraction, frac);
      rp.seed = static_cast<std::uint64_t>(i) + 1;
      beeline::RansacResult<double> rd;
      beeline::RansacResult<float> rf;
      r.ransac_double.add(beeline::fit_plane_ransac(view(obst), rays(), cfg.k(), rp, rd), rd.plane, pose);
      r.ransac_float.add(beeline::fit_plane_ransac(view(obst), rays(), kf, rp, rf), rf.plane, pose);
      beeline::RansacParams ri = rp;
      ri.irls_iterations = 2;
      r.ransac_irls.add(beeline::fit_plane_ransac(view(obst), rays(), cfg.k(), ri, rd), rd.plane, pose);
      beeline::PlaneEstimate<double> eo;
      r.ds_outliers.add(beeline::fit_plane(view(obst), rays(), cfg.k(), eo), eo, pose);
    }
    std::printf("Accuracy over %d random poses (roll within 30 deg, pitch within 20 deg, height 1.5 to 30 m), "
                "noise 0.25 px, Table 1 configuration:\n",
                poses);
    r.ds_double.print("disparity space, guarded, double");
    r.ds_float.print("disparity space, guarded, float");
    r.ds_one_pass.print("disparity space, one pass, double");
    r.fit3d.print("3D total least squares, double");
    std::printf("  with an obstacle block (>= %.1f %% of the valid pixels, 2 to 6 px nearer than the ground):\n",
                100.0 * r.min_fraction);
    r.ransac_double.print("RANSAC + refit, double");
    r.ransac_float.print("RANSAC + refit, float");
    r.ransac_irls.print("RANSAC + refit + 2 IRLS, double");
    r.ds_outliers.print("closed form without RANSAC, double");
    return r;
  }();
  return f;
}

// One test, so that ctest (a process per test) computes the figures once.
TEST(PlaneFitAccuracy, RandomPosesAtTheReferenceConfiguration) {
  const Figures& f = figures();
  // The disparity-space fit meets the budget, in double and in float.
  for (const Errors* e : {&f.ds_double, &f.ds_float}) {
    EXPECT_EQ(e->failed, 0);
    EXPECT_LE(e->roll(), 0.5);
    EXPECT_LE(e->pitch(), 0.25);
    EXPECT_LE(e->height(), 1.0);
  }
  // Float and double agree (the integer sums are the same; only the solve differs).
  EXPECT_NEAR(f.ds_float.roll(), f.ds_double.roll(), 0.01);
  EXPECT_NEAR(f.ds_float.height(), f.ds_double.height(), 0.01);

  // The disparity-space fit beats the 3D fit, measured side by side.
  EXPECT_EQ(f.fit3d.failed, 0);
  EXPECT_LT(f.ds_double.roll(), f.fit3d.roll());
  EXPECT_LT(f.ds_double.pitch(), f.fit3d.pitch());
  EXPECT_LT(f.ds_double.height(), f.fit3d.height());
  EXPECT_LT(f.ds_one_pass.roll(), f.fit3d.roll());
  EXPECT_LT(f.ds_one_pass.pitch(), f.fit3d.pitch());
  EXPECT_LT(f.ds_one_pass.height(), f.fit3d.height());

  // RANSAC with a 30 % obstacle stays within twice the outlier-free RMS.
  EXPECT_GE(f.min_fraction, 0.30);
  for (const Errors* e : {&f.ransac_double, &f.ransac_float, &f.ransac_irls}) {
    EXPECT_EQ(e->failed, 0);
    EXPECT_LE(e->roll(), 2.0 * f.ds_double.roll());
    EXPECT_LE(e->pitch(), 2.0 * f.ds_double.pitch());
    EXPECT_LE(e->height(), 2.0 * f.ds_double.height());
  }
  // The test has teeth: without RANSAC the obstacle ruins the fit.
  EXPECT_GT(f.ds_outliers.height(), 4.0 * f.ds_double.height());
}

// ---------------------------------------------------------------- RANSAC behaviour

TEST(Ransac, DeterministicSeededAndTerminatesEarly) {
  synth::Config cfg;
  std::mt19937 gen(3);
  std::vector<disparity_q4> map;
  synth::render(cfg, {12 * deg, 8 * deg, 3.0}, gen, map);
  beeline::RansacParams p;
  p.seed = 42;
  beeline::RansacResult<double> a, b, c;
  ASSERT_EQ(beeline::fit_plane_ransac(view(map), rays(), cfg.k(), p, a), Status::ok);
  ASSERT_EQ(beeline::fit_plane_ransac(view(map), rays(), cfg.k(), p, b), Status::ok);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.plane.height_m, b.plane.height_m);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_LT(a.iterations, p.max_iterations);  // clean data: the confidence bound stops it early
  EXPECT_GE(a.iterations, p.min_iterations);
  EXPECT_GT(a.inliers, a.valid * 99 / 100);
  p.seed = 43;
  ASSERT_EQ(beeline::fit_plane_ransac(view(map), rays(), cfg.k(), p, c), Status::ok);
  EXPECT_NEAR(c.plane.height_m, a.plane.height_m, 1e-3 * a.plane.height_m);
  // IRLS refinement keeps the answer on clean data.
  p.irls_iterations = 3;
  beeline::RansacResult<float> d;
  ASSERT_EQ(beeline::fit_plane_ransac(view(map), rays(), static_cast<float>(cfg.k()), p, d), Status::ok);
  EXPECT_NEAR(static_cast<double>(d.plane.height_m), 3.0, 0.03);
  EXPECT_NEAR(static_cast<double>(d.plane.roll_rad), 12 * deg, 0.3 * deg);
}

TEST(Ransac, BadParameters) {
  synth::Config cfg;
  std::mt19937 gen(3);
  std::vector<disparity_q4> map;
  synth::render(cfg, {0, 0, 3.0}, gen, map);
  beeline::RansacResult<float> r;
  beeline::RansacParams p;
  p.threshold_px = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(beeline::fit_plane_ransac(view(map), rays(), 16.0f, p, r), Status::non_finite);
  p = {};
  p.confidence = 1.0f;
  EXPECT_EQ(beeline::fit_plane_ransac(view(map), rays(), 16.0f, p, r), Status::bad_parameter);
  p = {};
  p.min_iterations = p.max_iterations + 1;
  EXPECT_EQ(beeline::fit_plane_ransac(view(map), rays(), 16.0f, p, r), Status::bad_parameter);
  p = {};
  EXPECT_EQ(beeline::fit_plane_ransac(view(map), rays(), std::numeric_limits<float>::infinity(), p, r),
            Status::non_finite);
}

// ---------------------------------------------------------------- bad input

struct BadMaps {
  std::vector<disparity_q4> none = std::vector<disparity_q4>(W * H, beeline::disparity_no_texture);
  std::vector<disparity_q4> two = none, column = none, zeros = none, row = none;
  BadMaps() {
    two[5] = 30;
    two[W * 7 + 90] = 40;
    for (int k = 0; k < H; ++k) column[static_cast<std::size_t>(k) * W + 77] = static_cast<disparity_q4>(20 + k % 7);
    for (int i = 0; i < W * H; i += 3) zeros[static_cast<std::size_t>(i)] = 0;
    for (int c = 0; c < W; ++c) row[static_cast<std::size_t>(100 * W + c)] = 64;
  }
};

template <typename T>
void expect_bad_inputs() {
  const BadMaps m;
  const T k = T(16.457f);
  beeline::PlaneEstimate<T> e;
  beeline::RansacResult<T> r;
  beeline::Ranging<T> rng;
  ASSERT_EQ(beeline::make_ranging(T(0.2f), H, T(3.5f), rng), Status::ok);
  const beeline::RansacParams p;
  // Fewer than 3 valid disparities.
  EXPECT_EQ(beeline::fit_plane(view(m.none), rays(), k, e), Status::too_few_points);
  EXPECT_EQ(beeline::fit_plane(view(m.two), rays(), k, e), Status::too_few_points);
  EXPECT_EQ(beeline::fit_plane_3d(view(m.two), rays(), rng, e), Status::too_few_points);
  EXPECT_EQ(beeline::fit_plane_ransac(view(m.two), rays(), k, p, r), Status::too_few_points);
  // All points in one column: the rays span a plane only.
  EXPECT_EQ(beeline::fit_plane(view(m.column), rays(), k, e), Status::degenerate_support);
  EXPECT_EQ(beeline::fit_plane_3d(view(m.column), rays(), rng, e), Status::degenerate_support);
  const Status rs = beeline::fit_plane_ransac(view(m.column), rays(), k, p, r);
  EXPECT_TRUE(rs == Status::degenerate_support || rs == Status::no_solution) << beeline::to_string(rs);
  // One row is not degenerate: its rays go round the axis.
  EXPECT_EQ(beeline::fit_plane(view(m.row), rays(), k, e), Status::ok);
  // All-zero disparities: a plane at infinity, no height.
  EXPECT_EQ(beeline::fit_plane(view(m.zeros), rays(), k, e), Status::plane_at_infinity);
  EXPECT_EQ(beeline::fit_plane_3d(view(m.zeros), rays(), rng, e), Status::plane_at_infinity);
  EXPECT_EQ(beeline::fit_plane_ransac(view(m.zeros), rays(), k, p, r), Status::plane_at_infinity);
  // Non-finite float inputs.
  EXPECT_EQ(beeline::fit_plane(view(m.row), rays(), std::numeric_limits<T>::quiet_NaN(), e), Status::non_finite);
  beeline::Point3<T> pts[4] = {{T(1), T(0), T(2)}, {T(0), T(1), T(2)}, {T(1), T(1), T(2)}, {T(2), T(0), T(2)}};
  beeline::Plane3d<T> pl;
  ASSERT_EQ(beeline::fit_plane_3d(pts, 4, pl), Status::ok);
  EXPECT_NEAR(static_cast<double>(pl.height_m), 2.0, 1e-5);
  EXPECT_NEAR(static_cast<double>(pl.normal[2]), 1.0, 1e-5);
  pts[2].y = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(beeline::fit_plane_3d(pts, 4, pl), Status::non_finite);
  pts[2].y = std::numeric_limits<T>::infinity();
  EXPECT_EQ(beeline::fit_plane_3d(pts, 4, pl), Status::non_finite);
  EXPECT_EQ(beeline::fit_plane_3d(pts, 2, pl), Status::too_few_points);
  // Views and tables.
  EXPECT_EQ(beeline::fit_plane(ImageView<const disparity_q4>(nullptr, W, H), rays(), k, e), Status::null_buffer);
  EXPECT_EQ(beeline::fit_plane(ImageView<const disparity_q4>(m.row.data(), W - 1, H), rays(), k, e),
            Status::size_mismatch);
  const Rays empty;
  EXPECT_EQ(beeline::fit_plane(view(m.row), empty, k, e), Status::not_configured);
}

TEST(PlaneFit, BadInputsHaveClearStatuses) {
  expect_bad_inputs<double>();
  expect_bad_inputs<float>();
}

}  // namespace
