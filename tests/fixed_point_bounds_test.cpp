// Fixed-point bounds: for every integer kernel, the input that drives each
// accumulator to its largest magnitude, the bound that input reaches, and a
// test that runs it and compares the result with plain double-precision code
// written here (not the kernel's own output). The bounds table is in the
// README ("Fixed-point bounds"); the kernels' static_asserts and configure()
// checks are what makes every legal configuration stay within them.
//
// Kernel    accumulator               worst case                                  bound             type
// remap     tap product (Q14)         raw 255, fx = fy = 0 or 128                 255 * 2^14        uint32
// remap     pixel sum + rounding      64 taps (8 x 8) of the above                64 * 255 * 2^14 + 2^19 < 2^28   uint32
// scharr    gradient g                rows 0 | x | 255 (or columns)               |g| <= 16 * 255 = 4080         int16 / int
// scharr    8-bit g / 2^s + 128       g = +-4080, s = 0..8                        saturates to 0..255            int
// sad       column sum                window 31 rows, all-0 front vs all-255 rear 31 * 255 = 7905                uint16
// sad       window cost               same                                        225 * 255 = 57375 < 0xFFFF     uint16
// sad       texture sum               all-0 front: |0 - 128| per pixel            225 * 128 = 28800              uint16
// sad       uniqueness c0 (100 + p)   cost 57375, p = 1000                        63,112,500 < 2^31              long
// sad       sub-pixel 32 a + den2     c- = 57375, c0 = 0, c+ = 0                  1,950,750 < 2^23               int
// sad       Q4 disparity              d = 63 (D = 64), +1/2                       63 * 16 + 8 = 1016             int16
// plane     per-row S, C              4096 columns of |s| = 2^14                  2^26                           int32
// plane     per-row Dk                4096 columns of d = 32767                   < 2^27                         int32
// plane     per-pixel products        d s, d c, d d, s s                          < 2^30                         int32
// plane     a_rr = sum r^2            4096 x 4096 pixels, r = 2^17 - 1            < 2^58                         int64
// plane     b_r = sum r d             same, d = 32767                             < 2^56                         int64
// plane     dd = sum d^2              same                                        < 2^54                         int64
// ransac    MSAC cost                 4096 x 4096 outliers, t = 1024 px (Q4 2^14) 2^24 * 2^28 = 2^52            int64
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <random>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "beeline/stereo/sad.hpp"

namespace {

using beeline::Status;
__extension__ typedef __int128 i128;  // exact references for the 64-bit sums

// ---- remap: Q7 weights, 64 taps ------------------------------------------------

// The largest pixel sum: 64 taps, each 255 * 128 * 128, plus the rounding term.
static_assert(64ull * 255 * 128 * 128 + (1ull << 19) < (1ull << 32), "remap pixel sum fits uint32");

// A table of w x h pixels of 64 taps each (codes remap_code(3, 3)), weights
// cycling through the extremes, reading a raw image of raw_w x raw_h.
struct Table64 {
  std::vector<std::uint8_t> code;
  std::vector<std::uint32_t> rows;
  std::vector<beeline::RemapTap> taps;
  beeline::RemapTableView view;
};

Table64 table64(int w, int h, int raw_w, int raw_h) {
  Table64 t;
  t.code.assign(static_cast<std::size_t>(w * h), beeline::remap_code(3, 3));
  const std::uint8_t weights[] = {0, 128, 64, 1, 127, 128, 0, 96};
  for (int k = 0; k <= h; ++k) t.rows.push_back(static_cast<std::uint32_t>(k * w * 64));
  for (int i = 0; i < w * h * 64; ++i) {
    beeline::RemapTap tap;
    tap.x = static_cast<std::uint16_t>((i * 7) % (raw_w - 1));
    tap.y = static_cast<std::uint16_t>((i * 3) % (raw_h - 1));
    tap.fx = weights[i % 8];
    tap.fy = weights[(i / 8) % 8];
    t.taps.push_back(tap);
  }
  t.view = {raw_w, raw_h, w, h, t.code.data(), t.rows.data(), t.taps.data()};
  return t;
}

// Double reference: the mean of the taps' bilinear values, rounded half up.
std::vector<double> remap_reference(const Table64& t, const std::vector<std::uint8_t>& raw) {
  std::vector<double> out;
  std::size_t p = 0;
  for (int i = 0; i < t.view.width * t.view.height; ++i) {
    double sum = 0;
    for (int j = 0; j < 64; ++j, ++p) {
      const beeline::RemapTap& tap = t.taps[p];
      const double fx = tap.fx / 128.0, fy = tap.fy / 128.0;
      const auto px = [&](int dx, int dy) {
        return static_cast<double>(raw[static_cast<std::size_t>((tap.y + dy) * t.view.raw_width + tap.x + dx)]);
      };
      sum += px(0, 0) * (1 - fx) * (1 - fy) + px(1, 0) * fx * (1 - fy) + px(0, 1) * (1 - fx) * fy + px(1, 1) * fx * fy;
    }
    out.push_back(std::floor(sum / 64 + 0.5));
  }
  return out;
}

TEST(FixedPointBounds, RemapSixtyFourTapsOfWhiteAtExtremeWeights) {
  const int w = 6, h = 4, raw_w = 9, raw_h = 7;
  const Table64 t = table64(w, h, raw_w, raw_h);
  ASSERT_EQ(beeline::validate_remap_table(t.view), Status::ok);
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(raw_w * raw_h), 255);  // every tap at 255 * 2^14
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w * h), 0);
  ASSERT_EQ(beeline::remap(t.view, {raw.data(), raw_w, raw_h}, {out.data(), w, h}), Status::ok);
  const std::vector<double> ref = remap_reference(t, raw);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(ref[i], 255.0);
    EXPECT_EQ(out[i], ref[i]) << i;
  }
  // Black and white alternating: sums between the extremes, against the reference.
  for (int i = 0; i < raw_w * raw_h; ++i) raw[static_cast<std::size_t>(i)] = (i % 2) ? 255 : 0;
  ASSERT_EQ(beeline::remap(t.view, {raw.data(), raw_w, raw_h}, {out.data(), w, h}), Status::ok);
  const std::vector<double> ref2 = remap_reference(t, raw);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], ref2[i]) << i;
}

// ---- Scharr: |g| <= 16 * 255 ---------------------------------------------------

static_assert(16 * 255 <= 32767, "Scharr gradient fits int16");

TEST(FixedPointBounds, ScharrStepFromBlackToWhiteAtEveryShift) {
  for (const beeline::Axis axis : {beeline::Axis::y, beeline::Axis::x}) {
    for (const int sign : {1, -1}) {
      // 3 x 3: rows (or columns) 0, 77, 255; the centre pixel's gradient is +-4080.
      std::uint8_t src[9];
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
          const int i = axis == beeline::Axis::y ? y : x;
          const int lo = sign > 0 ? 0 : 255, hi = 255 - lo;
          src[y * 3 + x] = static_cast<std::uint8_t>(i == 0 ? lo : (i == 2 ? hi : 77));
        }
      double ref = 0;  // the kernel, in double: [3 10 3] across, [-1 0 1] along
      const double across[3] = {3, 10, 3};
      for (int j = 0; j < 3; ++j) {
        const int a = axis == beeline::Axis::y ? 0 * 3 + j : j * 3 + 0;
        const int b = axis == beeline::Axis::y ? 2 * 3 + j : j * 3 + 2;
        ref += across[j] * (static_cast<double>(src[b]) - static_cast<double>(src[a]));
      }
      EXPECT_EQ(std::fabs(ref), 16.0 * 255.0);
      std::int16_t g[9];
      ASSERT_EQ(beeline::scharr({src, 3, 3}, {g, 3, 3}, axis), Status::ok);
      EXPECT_EQ(g[4], ref);
      for (int shift = 0; shift <= 8; ++shift) {
        std::uint8_t u[9];
        ASSERT_EQ(beeline::scharr_u8({src, 3, 3}, {u, 3, 3}, axis, shift), Status::ok);
        const double v = std::min(255.0, std::max(0.0, 128.0 + std::floor(ref / std::ldexp(1.0, shift) + 0.5)));
        EXPECT_EQ(u[4], v) << "shift " << shift;
      }
    }
  }
}

// ---- SAD: window 15, 64 disparities -------------------------------------------

static_assert(beeline::sad_max_window_area == 225, "the largest window, square or not");
static_assert(beeline::sad_max_window_area * 255 < beeline::sad_detail::cost_none,
              "window cost below the no-match marker");
static_assert(beeline::sad_max_window_area * 128 <= 65535, "texture sum fits uint16");
static_assert(beeline::sad_max_window_rows * 255 <= 65535, "column sum fits uint16");
static_assert(57375L * 1100L <= 2147483647L, "uniqueness product fits a 32-bit long");
static_assert(63 * 16 + 8 <= 32767, "largest Q4 disparity fits int16");

// Equiangular fit in double: delta = (c- - c+) / (2 (max - c0)), 1/16 px,
// half away from zero.
int subpixel_reference(double cm, double c0, double cp) {
  const double den = 2.0 * (std::max(cm, cp) - c0);
  if (den <= 0) return 0;
  const double q = 16.0 * (cm - cp) / den;
  return static_cast<int>(q >= 0 ? std::floor(q + 0.5) : -std::floor(-q + 0.5));
}

TEST(FixedPointBounds, SubpixelFitAtTheCostExtremes) {
  const int edge[] = {0, 1, 2, 3825, 28687, 28688, 57373, 57374, 57375};
  for (const int c0 : edge)
    for (const int cm : edge)
      for (const int cp : edge) {
        if (cm < c0 || cp < c0) continue;  // the minimum is never above its neighbours
        EXPECT_EQ(beeline::sad_detail::subpixel_q4(cm, c0, cp), subpixel_reference(cm, c0, cp))
            << cm << " " << c0 << " " << cp;
      }
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(57375, 0, 0), 8);
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(0, 0, 57375), -8);
}

struct SadRef {
  int window, n, texture, uniq, cols = 0;  // cols 0: square
};

// Forward disparities (no bidirectional check), brute force in double.
std::vector<int> sad_reference(const std::vector<std::uint8_t>& f, const std::vector<std::uint8_t>& b, int w, int h,
                               const SadRef& p, double* max_cost) {
  std::vector<int> out(static_cast<std::size_t>(w * h), beeline::disparity_border);
  const int r = p.window / 2, rc = (p.cols ? p.cols : p.window) / 2;
  for (int k = r; k <= h - 1 - r; ++k)
    for (int c = rc; c <= w - 1 - rc; ++c) {
      const int nd = std::min(p.n, h - r - k);
      std::vector<double> cost(static_cast<std::size_t>(nd));
      double tex = 0;
      for (int i = -r; i <= r; ++i)
        for (int j = -rc; j <= rc; ++j) tex += std::fabs(f[static_cast<std::size_t>((k + i) * w + c + j)] - 128.0);
      for (int d = 0; d < nd; ++d) {
        double s = 0;
        for (int i = -r; i <= r; ++i)
          for (int j = -rc; j <= rc; ++j)
            s += std::fabs(static_cast<double>(f[static_cast<std::size_t>((k + i) * w + c + j)]) -
                           b[static_cast<std::size_t>((k + i + d) * w + c + j)]);
        cost[static_cast<std::size_t>(d)] = s;
        *max_cost = std::max(*max_cost, s);
      }
      int best = 0;
      for (int d = 1; d < nd; ++d)
        if (cost[static_cast<std::size_t>(d)] < cost[static_cast<std::size_t>(best)]) best = d;
      int& o = out[static_cast<std::size_t>(k * w + c)];
      if (best == nd - 1 && nd < p.n) continue;  // border
      if (p.texture > 0 && tex < p.texture) {
        o = beeline::disparity_no_texture;
        continue;
      }
      const double c0 = cost[static_cast<std::size_t>(best)];
      bool unique = true;
      for (int d = 0; d < nd && p.uniq > 0; ++d)
        if (std::abs(d - best) > 1 && cost[static_cast<std::size_t>(d)] <= c0 * (1.0 + p.uniq / 100.0)) unique = false;
      if (!unique) {
        o = beeline::disparity_not_unique;
        continue;
      }
      int q = 0;
      if (best > 0 && best < nd - 1)
        q = subpixel_reference(cost[static_cast<std::size_t>(best - 1)], c0, cost[static_cast<std::size_t>(best + 1)]);
      o = best * 16 + q;
    }
  return out;
}

template <typename Backend>
void sad_worst_case(const std::vector<std::uint8_t>& f, const std::vector<std::uint8_t>& b, int w, int h,
                    const SadRef& p, double expect_max_cost) {
  static auto m = std::make_unique<beeline::SadMatcher<40, 64, Backend>>();
  beeline::MatchParams mp;
  mp.window = p.window;
  mp.window_cols = p.cols;
  mp.num_disparities = p.n;
  mp.lr_check = false;
  mp.texture_threshold = p.texture;
  mp.uniqueness_percent = p.uniq;
  ASSERT_EQ(m->configure(mp, w, h), Status::ok);
  std::vector<beeline::disparity_q4> out(static_cast<std::size_t>(w * h));
  ASSERT_EQ(m->match({f.data(), w, h}, {b.data(), w, h}, {out.data(), w, h}), Status::ok);
  double max_cost = 0;
  const std::vector<int> ref = sad_reference(f, b, w, h, p, &max_cost);
  EXPECT_EQ(max_cost, expect_max_cost);
  int mismatches = 0;
  for (std::size_t i = 0; i < out.size(); ++i) mismatches += out[i] != ref[i];
  EXPECT_EQ(mismatches, 0) << "window " << p.window << "x" << p.cols << " D " << p.n << " texture " << p.texture << " uniq " << p.uniq;
}

template <typename Backend>
void sad_worst_cases() {
  const int w = 40, h = 96;  // D = 64 < h, window 15 <= w
  const std::size_t n = static_cast<std::size_t>(w * h);
  const std::vector<std::uint8_t> black(n, 0), white(n, 255);
  const double max_cost = 225.0 * 255.0;
  // Every cost at 57375: all ties, d = 0 wins; texture 28800 passes, 28801 fails;
  // uniqueness at 1000 % multiplies the largest cost.
  sad_worst_case<Backend>(black, white, w, h, {15, 64, 0, 0}, max_cost);
  sad_worst_case<Backend>(white, black, w, h, {15, 64, 0, 0}, max_cost);
  sad_worst_case<Backend>(black, white, w, h, {15, 64, 28800, 0}, max_cost);
  sad_worst_case<Backend>(black, white, w, h, {15, 64, 28801, 0}, max_cost);
  sad_worst_case<Backend>(black, white, w, h, {15, 64, 0, 1000}, max_cost);
  // The tallest windows: 31 x 7 (the largest column sums, 31 * 255) and 25 x 9 (225 pixels).
  sad_worst_case<Backend>(white, black, w, h, {31, 64, 0, 1000, 7}, 217.0 * 255.0);
  sad_worst_case<Backend>(black, white, w, h, {25, 64, 28800, 0, 9}, max_cost);
  // Binary 0 / 255 texture, the rear shifted by 37 rows: costs near the
  // maximum everywhere except at the match.
  std::mt19937 rng(7);
  std::vector<std::uint8_t> f(n), b(n);
  for (auto& v : f) v = (rng() & 1) ? 255 : 0;
  for (int k = 0; k < h; ++k)
    for (int c = 0; c < w; ++c)
      b[static_cast<std::size_t>(k * w + c)] = k >= 37 ? f[static_cast<std::size_t>((k - 37) * w + c)]
                                                       : static_cast<std::uint8_t>((rng() & 1) ? 255 : 0);
  double mc = 0;
  (void)sad_reference(f, b, w, h, {15, 64, 0, 0}, &mc);
  EXPECT_GT(mc, 0.6 * max_cost);  // half the pixels differ by 255 off the match; the worst windows more
  sad_worst_case<Backend>(f, b, w, h, {15, 64, 0, 0}, mc);
  sad_worst_case<Backend>(f, b, w, h, {15, 64, 0, 1000}, mc);
}

TEST(FixedPointBounds, SadLargestWindowAndRangeScalar) { sad_worst_cases<beeline::sad_backend::Scalar>(); }
TEST(FixedPointBounds, SadLargestWindowAndRangeDefaultBackend) { sad_worst_cases<beeline::sad_backend::Default>(); }

// ---- plane fit: the largest image the types allow --------------------------------

constexpr int big = 4096;  // RayTable's static_assert: MaxW, MaxH <= 4096

template <typename Check>
void big_map(std::int32_t r, std::int16_t s, std::int16_t c, std::int16_t d, Check check) {
  static auto rays = std::make_unique<beeline::RayTable<big, big>>();
  rays->width = big;
  rays->height = big;
  for (int k = 0; k < big; ++k) rays->r_q14[k] = r;
  for (int i = 0; i < big; ++i) rays->sin_q14[i] = s, rays->cos_q14[i] = c;
  ASSERT_EQ(beeline::check_ray_table(*rays), Status::ok);
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(big) * big, d);
  check(*rays, beeline::ImageView<const beeline::disparity_q4>(disp.data(), big, big));
}

void expect_exact(std::int64_t got, i128 exact, double approx, const char* name) {
  EXPECT_TRUE(static_cast<i128>(got) == exact) << name << " = " << got;
  EXPECT_NEAR(static_cast<double>(got), approx, std::fabs(approx) * 1e-15) << name;
  EXPECT_LT(std::fabs(approx), 9.223372036854775807e18) << name;
}

TEST(FixedPointBounds, PlaneSumsAtTheLargestImage) {
  const std::int32_t r = (1 << 17) - 1;
  for (const int sign : {1, -1}) {
    const auto s = static_cast<std::int16_t>(sign * 16384), c = static_cast<std::int16_t>(-sign * 16384);
    const std::int16_t d = 32767;
    big_map(r, s, c, d, [&](const beeline::RayTable<big, big>& rays, beeline::ImageView<const beeline::disparity_q4> dv) {
      beeline::PlaneSums sums;
      ASSERT_EQ(beeline::accumulate_plane_sums(dv, rays, sums), Status::ok);
      const double n = double(big) * big;  // 2^24 points, every ray and disparity at its extreme
      const i128 N = i128(big) * big;
      EXPECT_EQ(sums.n, std::int64_t{1} << 24);
      expect_exact(sums.d_sum, N * d, n * d, "d_sum");
      expect_exact(sums.dd, N * d * d, n * d * d, "dd");
      expect_exact(sums.a_rr, N * r * r, n * r * r, "a_rr");
      expect_exact(sums.a_rs, N * r * s, n * r * s, "a_rs");
      expect_exact(sums.a_rc, N * r * c, n * r * c, "a_rc");
      expect_exact(sums.a_ss, N * s * s, n * s * s, "a_ss");
      expect_exact(sums.a_sc, N * s * c, n * s * c, "a_sc");
      expect_exact(sums.a_cc, N * c * c, n * c * c, "a_cc");
      expect_exact(sums.b_r, N * r * d, n * r * d, "b_r");
      expect_exact(sums.b_s, N * s * d, n * s * d, "b_s");
      expect_exact(sums.b_c, N * c * d, n * c * d, "b_c");
      EXPECT_LT(n * r * r, std::ldexp(1.0, 58));
    });
  }
}

TEST(FixedPointBounds, RansacScoreAtTheLargestImageAndThreshold) {
  const std::int32_t thr = 1024 * 16;  // check_ransac_params: threshold_px <= 1024
  big_map(1 << 16, 0, 16384, 32767, [&](const beeline::RayTable<big, big>&, beeline::ImageView<const beeline::disparity_q4> dv) {
    std::vector<std::int32_t> row(big, -(1 << 20)), col(big, -(1 << 20));  // the clamped prediction extremes
    const auto all_out = beeline::ransac_detail::score(dv, row.data(), col.data(), thr, 1);
    EXPECT_EQ(all_out.inliers, 0);
    EXPECT_EQ(static_cast<double>(all_out.cost), double(big) * big * double(thr) * thr);  // 2^52
    std::fill(row.begin(), row.end(), 32767 - thr);
    std::fill(col.begin(), col.end(), 0);
    const auto all_in = beeline::ransac_detail::score(dv, row.data(), col.data(), thr, 1);  // e = t exactly
    EXPECT_EQ(all_in.inliers, big * big);
    EXPECT_EQ(static_cast<double>(all_in.cost), double(big) * big * double(thr) * thr);
  });
  EXPECT_EQ(beeline::plane_detail::to_q4_clamped(1e30), 1 << 20);
  EXPECT_EQ(beeline::plane_detail::to_q4_clamped(-1e30), -(1 << 20));
}

}  // namespace
