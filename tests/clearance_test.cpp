// Clearance: the collision-free cylinder from a robust maximum disparity, the
// profile over azimuth and the left/right balance for gorge following.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "plane_synth.hpp"

namespace {

using beeline::Clearance;
using beeline::disparity_q4;
using beeline::Status;
using synth::deg;

constexpr int W = 200, H = 288;

struct Fixture {
  beeline::RayTable<W, H> rays;
  beeline::Ranging<double> rng;
  synth::Config cfg;
  Fixture() {
    EXPECT_EQ(beeline::generate_ray_table(beeline::RayParams{}, rays), Status::ok);
    EXPECT_EQ(beeline::make_ranging(0.2, H, 3.5, rng), Status::ok);
    cfg.noise_px = 0;
  }
  std::vector<disparity_q4> level(double h) const {
    std::mt19937 gen(1);
    std::vector<disparity_q4> m;
    synth::render(cfg, {0, 0, h}, gen, m);
    return m;
  }
  beeline::ImageView<const disparity_q4> view(const std::vector<disparity_q4>& m) const { return {m.data(), W, H}; }
};

TEST(Clearance, CylinderFromARobustMaximum) {
  const Fixture f;
  std::vector<disparity_q4> m = f.level(2.0);
  Clearance<double> c;
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  ASSERT_TRUE(c.valid);
  // Straight down at level flight the ground is 2 m away (the nearest column is 0.5 deg off).
  EXPECT_NEAR(c.radius_m, 2.0, 0.01);
  // Seven mismatches at 15 px (1.1 m) do not move the default (8th largest) maximum...
  for (int i = 0; i < 7; ++i) m[static_cast<std::size_t>(1000 + 977 * i)] = 15 * 16;
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  EXPECT_NEAR(c.radius_m, 2.0, 0.01);
  // ... but the plain maximum (support 1) believes them.
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c, 1), Status::ok);
  EXPECT_NEAR(c.radius_m, f.rng.k_m_px / 15.0, 1e-9);
  // A real obstacle (a block of 30 pixels at 10 px) does.
  for (int k = 100; k < 106; ++k)
    for (int cc = 50; cc < 55; ++cc) m[static_cast<std::size_t>(k * W + cc)] = 10 * 16;
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  EXPECT_NEAR(c.radius_m, f.rng.k_m_px / 10.0, 1e-9);
}

TEST(Clearance, ValidityFlags) {
  const Fixture f;
  std::vector<disparity_q4> m(W * H, beeline::disparity_no_texture);
  Clearance<double> c;
  for (int i = 0; i < 7; ++i) m[static_cast<std::size_t>(i * 31)] = 40;
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  EXPECT_FALSE(c.valid);  // 7 valid pixels, support 8
  EXPECT_EQ(c.valid_pixels, 7);
  m[5000] = 40;
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  EXPECT_TRUE(c.valid);
  EXPECT_NEAR(c.radius_m, f.rng.k_m_px / 2.5, 1e-9);
  std::fill(m.begin(), m.end(), disparity_q4{0});
  ASSERT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c), Status::ok);
  EXPECT_FALSE(c.valid);
  EXPECT_TRUE(c.clear_to_infinity);
  EXPECT_TRUE(std::isinf(c.radius_m));
}

TEST(Clearance, ProfileOverAzimuth) {
  const Fixture f;
  const double h = 3.0;
  const std::vector<disparity_q4> m = f.level(h);
  Clearance<double> prof[W];
  ASSERT_EQ(beeline::clearance_profile(f.view(m), f.rng, W, prof, 1), Status::ok);
  for (int c = 0; c < W; ++c) {
    const double psi = (-100.0 + (c + 0.5)) * deg;
    if (std::cos(psi) > 0.1) {
      ASSERT_TRUE(prof[c].valid) << c;
      // At level flight the ground along azimuth psi is h / cos psi away (Q4 rounding: 1/32 px).
      const double d = f.rng.k_m_px * std::cos(psi) / h;
      EXPECT_NEAR(prof[c].radius_m, h / std::cos(psi), h / std::cos(psi) * (0.5 / 16) / (d - 0.5 / 16) + 1e-3) << c;
    } else if (std::cos(psi) <= 0) {
      EXPECT_FALSE(prof[c].valid) << c;  // above the horizon: no disparity at all
    }
  }
  // Sectors: the minimum over the sector's columns.
  Clearance<double> sec[8];
  ASSERT_EQ(beeline::clearance_profile(f.view(m), f.rng, 8, sec), Status::ok);
  for (int i = 0; i < 8; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (int c = i * 25; c < i * 25 + 25; ++c)
      if (prof[c].valid) best = std::min(best, prof[c].radius_m);
    if (sec[i].valid) {
      EXPECT_NEAR(sec[i].radius_m, best, 1e-9) << i;
    }
  }
}

TEST(Clearance, GorgeBalance) {
  const Fixture f;
  // Vertical walls 3 m to the left and 5 m to the right, the ground 20 m below;
  // each pixel sees the nearest surface.
  const double left = 3.0, right = 5.0, h = 20.0;
  std::vector<disparity_q4> m(W * H, beeline::disparity_border);
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W; ++c) {
      double fr[3];
      synth::ray(f.cfg, c, k, fr);
      double rho = fr[2] > 0 ? h / fr[2] : std::numeric_limits<double>::infinity();
      if (fr[1] < 0) rho = std::min(rho, -left / fr[1]);
      if (fr[1] > 0) rho = std::min(rho, right / fr[1]);
      if (std::isfinite(rho)) m[static_cast<std::size_t>(k * W + c)] = static_cast<disparity_q4>(std::lround(16 * f.rng.k_m_px / rho));
    }
  beeline::Balance<double> b;
  ASSERT_EQ(beeline::gorge_balance(f.view(m), f.rays, f.rng, b), Status::ok);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR(b.left.radius_m, left, 0.02);
  EXPECT_NEAR(b.right.radius_m, right, 0.05);
  EXPECT_NEAR(b.offset_m, 1.0, 0.03);  // the centreline is 1 m to the right: steer right
  // One wall missing: no balance.
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W / 2; ++c) m[static_cast<std::size_t>(k * W + c)] = beeline::disparity_no_texture;
  ASSERT_EQ(beeline::gorge_balance(f.view(m), f.rays, f.rng, b), Status::ok);
  EXPECT_FALSE(b.valid);
  EXPECT_FALSE(b.left.valid);
  EXPECT_TRUE(b.right.valid);
}

TEST(Clearance, BadParameters) {
  const Fixture f;
  const std::vector<disparity_q4> m = f.level(2.0);
  Clearance<double> c;
  EXPECT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c, 0), Status::bad_parameter);
  EXPECT_EQ(beeline::cylinder_clearance(f.view(m), f.rng, c, beeline::clearance_max_support + 1), Status::bad_parameter);
  EXPECT_EQ(beeline::cylinder_clearance(f.view(m), beeline::Ranging<double>{}, c), Status::not_configured);
  EXPECT_EQ(beeline::cylinder_clearance(beeline::ImageView<const disparity_q4>(nullptr, W, H), f.rng, c),
            Status::null_buffer);
  EXPECT_EQ(beeline::clearance_profile<double>(f.view(m), f.rng, 4, nullptr), Status::null_buffer);
  Clearance<double> prof[4];
  EXPECT_EQ(beeline::clearance_profile(f.view(m), f.rng, 0, prof), Status::bad_parameter);
  beeline::Balance<double> b;
  EXPECT_EQ(beeline::gorge_balance(f.view(m), f.rays, f.rng, b, std::numeric_limits<double>::quiet_NaN()),
            Status::non_finite);
  EXPECT_EQ(beeline::gorge_balance(f.view(m), f.rays, f.rng, b, 1.0), Status::bad_parameter);
}

}  // namespace
