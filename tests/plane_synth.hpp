// Synthetic disparity maps of known ground planes (tests and benchmarks).
// Straightforward double code from geometry.md, independent of the library's
// fixed-point tables: the exact rays f = [r_k, sin psi_c, cos psi_c], the
// world's down direction n = [-sin theta, cos theta sin phi, cos theta cos phi],
// and D = K (n . f) / h wherever n . f > 0 (pixels looking above the horizon
// get no disparity). Desktop only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "beeline/core/fixed_point.hpp"
#include "beeline/geometry/rays_generate.hpp"

namespace synth {

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;

struct Pose {
  double roll = 0;   // rad
  double pitch = 0;  // rad
  double height = 0; // m
};

struct Config {
  beeline::RayParams rays;        // Table 1
  double baseline_m = 0.2;
  double max_disparity_px = 15.5;  // the matcher's range (16 disparities): beyond it, no match
  double noise_px = 0.25;          // the chapter's measured disparity error
  double k() const { return baseline_m * rays.height / rays.r_max; }
};

inline void ray(const Config& cfg, int c, int k, double f[3]) {
  const beeline::RayParams& p = cfg.rays;
  const double dpsi = (p.psi_max_deg - p.psi_min_deg) / p.width * deg;
  const double psi = p.psi_min_deg * deg + (c + 0.5) * dpsi;
  f[0] = p.r_max * (k + 0.5) / p.height;
  f[1] = std::sin(psi);
  f[2] = std::cos(psi);
}

inline void down(const Pose& pose, double n[3]) {
  n[0] = -std::sin(pose.pitch);
  n[1] = std::cos(pose.pitch) * std::sin(pose.roll);
  n[2] = std::cos(pose.pitch) * std::cos(pose.roll);
}

// The true disparity of the plane at pixel (c, k), or a negative number where
// the ray misses the ground.
inline double plane_disparity(const Config& cfg, const Pose& pose, int c, int k) {
  double f[3], n[3];
  ray(cfg, c, k, f);
  down(pose, n);
  const double nf = n[0] * f[0] + n[1] * f[1] + n[2] * f[2];
  return nf > 0 ? cfg.k() * nf / pose.height : -1.0;
}

// Q4 map, row-major W x H. Pixels whose true disparity is outside
// (0, max_disparity_px) are invalid (sky, or nearer than the matcher's
// range). Noise is added to the true value, the result rounded to 1/16 px;
// a noisy value below zero becomes 0 (the matcher's smallest disparity).
inline void render(const Config& cfg, const Pose& pose, std::mt19937& gen, std::vector<beeline::disparity_q4>& out) {
  const int W = cfg.rays.width, H = cfg.rays.height;
  out.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(H), beeline::disparity_border);
  std::normal_distribution<double> noise(0.0, cfg.noise_px);
  for (int k = 0; k < H; ++k)
    for (int c = 0; c < W; ++c) {
      const double d = plane_disparity(cfg, pose, c, k);
      if (!(d > 0.0) || d >= cfg.max_disparity_px) continue;
      const double dn = std::max(0.0, d + (cfg.noise_px > 0 ? noise(gen) : 0.0));
      out[static_cast<std::size_t>(k * W + c)] = static_cast<beeline::disparity_q4>(std::lround(dn * beeline::disparity_one));
    }
}

// Replaces a block of the map by an obstacle nearer than the ground: in the
// block, each valid pixel's disparity is the ground's plus `offset_px`
// (the obstacle occludes the ground there); pixels that would exceed the
// matcher's range become invalid. The block (a column sector over a row band)
// grows until it holds at least `fraction` of the valid pixels. Returns the
// fraction reached.
inline double add_obstacle(const Config& cfg, std::mt19937& gen, double fraction, double offset_px,
                           std::vector<beeline::disparity_q4>& map) {
  const int W = cfg.rays.width, H = cfg.rays.height;
  std::uniform_int_distribution<int> col(0, W - 1);
  std::uniform_int_distribution<int> row(0, H / 2);
  const int c_mid = col(gen);
  int k0 = row(gen), k1 = std::min(H, k0 + H / 2);
  const int step = beeline::disparity_one;
  const auto off = static_cast<int>(std::lround(offset_px * step));
  const int max_q4 = static_cast<int>(cfg.max_disparity_px * step);
  const std::vector<beeline::disparity_q4> original = map;
  for (;;) {  // the row band first; the full height if the band cannot hold the fraction
    map = original;
    long valid = 0;
    for (auto d : map) valid += d >= 0;
    long outliers = 0;
    for (int half = 0; half <= W; ++half) {
      for (int side = -1; side <= 1; side += 2) {
        const int c = c_mid + side * half;
        if (c < 0 || c >= W || (half == 0 && side == 1)) continue;
        for (int k = k0; k < k1; ++k) {
          beeline::disparity_q4& d = map[static_cast<std::size_t>(k * W + c)];
          if (d < 0) continue;
          if (d + off >= max_q4) {  // nearer than the matcher's range: no match
            d = beeline::disparity_border;
            --valid;
            continue;
          }
          d = static_cast<beeline::disparity_q4>(d + off);
          ++outliers;
        }
      }
      if (valid > 0 && static_cast<double>(outliers) >= fraction * static_cast<double>(valid))
        return static_cast<double>(outliers) / static_cast<double>(valid);
    }
    if (k0 == 0 && k1 == H) return valid > 0 ? static_cast<double>(outliers) / static_cast<double>(valid) : 0.0;
    k0 = 0;
    k1 = H;
  }
}

// A random pose of the accuracy tests: roll within 30 deg, pitch within
// 20 deg, height uniform in [1.5, 30] m.
inline Pose random_pose(std::mt19937& gen) {
  std::uniform_real_distribution<double> roll(-30 * deg, 30 * deg), pitch(-20 * deg, 20 * deg), h(1.5, 30.0);
  Pose p;
  p.roll = roll(gen);
  p.pitch = pitch(gen);
  p.height = h(gen);
  return p;
}

}  // namespace synth
