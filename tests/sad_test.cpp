// The SAD matcher against a brute-force reference written here from
// geometry.md: a full cost volume, winner-take-all, the equiangular fit in
// double precision, and the reverse disparities found by matching rear pixels
// against front pixels directly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/sim/texture.hpp"
#include "beeline/stereo/sad.hpp"

namespace {

using beeline::disparity_q4;
using beeline::ImageView;
using beeline::MatchParams;
using beeline::Status;

struct Gray {
  int w = 0, h = 0;
  std::vector<std::uint8_t> px;
  Gray(int width, int height) : w(width), h(height), px(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {}
  std::uint8_t& at(int x, int y) { return px[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]; }
  int at(int x, int y) const { return px[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]; }
  ImageView<const std::uint8_t> view() const { return {px.data(), w, h}; }
};

// Front-referenced window cost, rows k - r .. k + r and columns c - rc ..
// c + rc; -1 where the rear window leaves the image.
int window_cost(const Gray& f, const Gray& b, int c, int k, int d, int r, int rc) {
  if (k + r + d > f.h - 1) return -1;
  int s = 0;
  for (int i = -r; i <= r; ++i)
    for (int j = -rc; j <= rc; ++j) s += std::abs(f.at(c + j, k + i) - b.at(c + j, k + i + d));
  return s;
}

int round_q4(double cm, double c0, double cp) {
  const double den = 2.0 * (std::max(cm, cp) - c0);
  if (den <= 0.0) return 0;
  return static_cast<int>(std::round(16.0 * (cm - cp) / den));  // half away from zero
}

// The whole reference matcher: returns the Q4 disparity map with the same
// invalid codes.
std::vector<int> reference_match(const Gray& f, const Gray& b, const MatchParams& p) {
  const int w = f.w, h = f.h, n = p.num_disparities;
  const int r = p.window / 2;                                        // rows
  const int rc = (p.window_cols == 0 ? p.window : p.window_cols) / 2;  // columns
  std::vector<int> out(static_cast<std::size_t>(w * h), beeline::disparity_border);
  auto idx = [w](int c, int k) { return static_cast<std::size_t>(k * w + c); };
  // Forward.
  for (int k = r; k <= h - 1 - r; ++k) {
    for (int c = rc; c <= w - 1 - rc; ++c) {
      std::vector<int> cost;
      for (int d = 0; d < n; ++d) {
        const int v = window_cost(f, b, c, k, d, r, rc);
        if (v < 0) break;
        cost.push_back(v);
      }
      const int nd = static_cast<int>(cost.size());
      int best = 0;
      for (int d = 1; d < nd; ++d)
        if (cost[static_cast<std::size_t>(d)] < cost[static_cast<std::size_t>(best)]) best = d;
      const int c0 = cost[static_cast<std::size_t>(best)];
      if (nd < n && best == nd - 1) continue;  // minimum at the cut of a truncated search: border
      if (p.texture_threshold > 0) {
        int t = 0;
        for (int i = -r; i <= r; ++i)
          for (int j = -rc; j <= rc; ++j) t += std::abs(f.at(c + j, k + i) - 128);
        if (t < p.texture_threshold) {
          out[idx(c, k)] = beeline::disparity_no_texture;
          continue;
        }
      }
      if (p.uniqueness_percent > 0) {
        bool unique = true;
        for (int d = 0; d < nd; ++d)
          if (std::abs(d - best) > 1 && 100 * cost[static_cast<std::size_t>(d)] <= c0 * (100 + p.uniqueness_percent))
            unique = false;
        if (!unique) {
          out[idx(c, k)] = beeline::disparity_not_unique;
          continue;
        }
      }
      int q = 0;
      if (best > 0 && best < nd - 1)
        q = round_q4(cost[static_cast<std::size_t>(best - 1)], c0, cost[static_cast<std::size_t>(best + 1)]);
      out[idx(c, k)] = 16 * best + q;
    }
  }
  if (!p.lr_check) return out;
  // Reverse: rear pixel (c, k') against front pixels (c, k' - d).
  std::vector<int> rear(static_cast<std::size_t>(w * h), -1);
  for (int kr = r; kr <= h - 1 - r; ++kr) {
    for (int c = rc; c <= w - 1 - rc; ++c) {
      std::vector<int> cost;
      for (int d = 0; d < n && kr - d >= r; ++d) cost.push_back(window_cost(f, b, c, kr - d, d, r, rc));
      const int nd = static_cast<int>(cost.size());
      int best = 0;
      for (int d = 1; d < nd; ++d)
        if (cost[static_cast<std::size_t>(d)] < cost[static_cast<std::size_t>(best)]) best = d;
      if (nd < n && best == nd - 1) continue;  // out of reach: stays invalid
      int q = 0;
      if (best > 0 && best < nd - 1)
        q = round_q4(cost[static_cast<std::size_t>(best - 1)], cost[static_cast<std::size_t>(best)],
                     cost[static_cast<std::size_t>(best + 1)]);
      rear[idx(c, kr)] = 16 * best + q;
    }
  }
  for (int k = 0; k < h; ++k) {
    for (int c = 0; c < w; ++c) {
      const int v = out[idx(c, k)];
      if (v < 0) continue;
      const int kr = k + static_cast<int>(std::floor(v / 16.0 + 0.5));
      const int rv = rear[idx(c, kr)];
      if (rv < 0 || std::abs(v - rv) > p.lr_tolerance_q4) {
        out[idx(c, k)] = beeline::disparity_lr_mismatch;
        continue;
      }
      if (!p.lr_average) continue;
      // The mean of the forward disparity and the reverse one at the rear
      // position it lands on, k + v / 16, linear between the rear rows about
      // it, rounded to the nearest 1/16 (halves up); kept as is where either
      // rear row has no estimate within the tolerance of the forward one.
      const double land = k + v / 16.0;
      const int k0 = static_cast<int>(std::floor(land));
      const double a = land - k0;
      const int r0 = rear[idx(c, k0)];
      const int r1 = a > 0.0 ? rear[idx(c, k0 + 1)] : 0;
      if (r0 < 0 || r1 < 0 || std::abs(v - r0) > p.lr_tolerance_q4 || (a > 0.0 && std::abs(v - r1) > p.lr_tolerance_q4))
        continue;
      const double reverse = (1.0 - a) * r0 + a * r1;
      out[idx(c, k)] = static_cast<int>(std::floor(0.5 * (v + reverse) + 0.5));
    }
  }
  return out;
}

using Matcher = beeline::SadMatcher<160, 64>;

std::vector<int> run_matcher(const Gray& f, const Gray& b, const MatchParams& p, Status* status = nullptr) {
  static auto m = std::make_unique<Matcher>();
  std::vector<disparity_q4> d(static_cast<std::size_t>(f.w * f.h), 12345);
  Status s = m->configure(p, f.w, f.h);
  if (s == Status::ok) s = m->match(f.view(), b.view(), {d.data(), f.w, f.h});
  if (status) *status = s;
  return {d.begin(), d.end()};
}

// A rear image made of the front shifted by an integer disparity field plus
// noise, so that matches exist but are imperfect.
void make_pair(std::mt19937& rng, int w, int h, int max_d, int noise, Gray& f, Gray& b) {
  std::uniform_int_distribution<int> pix(0, 255), nz(-noise, noise), dd(0, max_d);
  for (auto& v : f.px) v = static_cast<std::uint8_t>(pix(rng));
  const int d0 = dd(rng), d1 = dd(rng);
  for (int k = 0; k < h; ++k)
    for (int c = 0; c < w; ++c) {
      const int d = c < w / 2 ? d0 : d1;
      const int src = k - d;
      const int v = (src >= 0 ? f.at(c, src) : pix(rng)) + nz(rng);
      b.at(c, k) = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
}

TEST(SadMatcher, MatchesBruteForceReferenceOnRandomPairs) {
  std::mt19937 rng(7);
  int compared = 0, valid = 0;
  for (int trial = 0; trial < 60; ++trial) {
    MatchParams p;
    p.window = 3 + 2 * std::uniform_int_distribution<int>(0, 6)(rng);
    if (trial % 3 == 1) {  // a rectangular window: up to 31 rows, 3..15 columns, at most 225 pixels
      p.window_cols = 3 + 2 * std::uniform_int_distribution<int>(0, 6)(rng);
      p.window = 3 + 2 * std::uniform_int_distribution<int>(0, (225 / p.window_cols - 3) / 2 < 14 ? (225 / p.window_cols - 3) / 2 : 14)(rng);
    }
    const int w = std::uniform_int_distribution<int>(p.cols(), 70)(rng);
    const int h = std::uniform_int_distribution<int>(p.window + 2, 90)(rng);
    p.num_disparities = std::uniform_int_distribution<int>(1, std::min(40, h - 1))(rng);
    p.lr_check = trial % 4 != 0;
    p.lr_tolerance_q4 = std::uniform_int_distribution<int>(0, 24)(rng);
    p.lr_average = p.lr_check && trial % 2 == 1;
    p.uniqueness_percent = trial % 3 == 0 ? std::uniform_int_distribution<int>(1, 30)(rng) : 0;
    p.texture_threshold = trial % 5 == 0 ? std::uniform_int_distribution<int>(1, 60 * p.window * p.cols())(rng) : 0;
    Gray f(w, h), b(w, h);
    // Low noise or smooth images make ties and flat minima, which the fit must handle.
    make_pair(rng, w, h, p.num_disparities - 1, trial % 2 ? 8 : 40, f, b);
    if (trial % 7 == 0)
      for (auto& v : f.px) v = static_cast<std::uint8_t>(v / 64 * 64);
    Status s;
    const auto got = run_matcher(f, b, p, &s);
    ASSERT_EQ(s, Status::ok) << beeline::to_string(s);
    const auto want = reference_match(f, b, p);
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i], want[i]) << "trial " << trial << " pixel (" << i % static_cast<std::size_t>(w) << ", "
                                 << i / static_cast<std::size_t>(w) << ") w=" << w << " h=" << h
                                 << " window=" << p.window << "x" << p.cols() << " D=" << p.num_disparities;
      valid += want[i] >= 0;
    }
    compared += static_cast<int>(got.size());
  }
  EXPECT_GT(valid, compared / 10);  // the comparison covered many valid matches
}

TEST(SadMatcher, RecoversIntegerShift) {
  std::mt19937 rng(3);
  Gray f(64, 80), b(64, 80);
  for (auto& v : f.px) v = static_cast<std::uint8_t>(rng() & 0xFF);
  for (int k = 0; k < 80; ++k)
    for (int c = 0; c < 64; ++c) b.at(c, k) = f.at(c, std::max(0, k - 5));
  MatchParams p;
  p.window = 7;
  p.num_disparities = 12;
  const auto d = run_matcher(f, b, p);
  int valid = 0;
  // Rows whose search reaches past d = 5 (a minimum at the last reachable d is dropped).
  for (int k = 3 + 5; k < 80 - 3 - 6; ++k)
    for (int c = 3; c < 61; ++c) {
      const int v = d[static_cast<std::size_t>(k * 64 + c)];
      // The integer disparity is exact; the V fit may move it by a sixteenth or two
      // because the costs either side of a perfect match differ by chance.
      ASSERT_LE(std::abs(v - 5 * 16), 2) << c << "," << k;
      ++valid;
    }
  EXPECT_GT(valid, 3000);
}

// An occluded band: the rear view of rows there shows content the front view
// does not have, so forward matches there are wrong and the reverse check
// must drop most of them.
TEST(SadMatcher, BidirectionalCheckDropsOcclusions) {
  std::mt19937 rng(11);
  const int w = 80, h = 120, shift = 6;
  Gray f(w, h), b(w, h);
  for (auto& v : f.px) v = static_cast<std::uint8_t>(rng() & 0xFF);
  for (int k = 0; k < h; ++k)
    for (int c = 0; c < w; ++c) b.at(c, k) = f.at(c, std::max(0, k - shift));
  // Front rows 50..59 are replaced by new content: they have no true match.
  for (int k = 50; k < 60; ++k)
    for (int c = 0; c < w; ++c) f.at(c, k) = static_cast<std::uint8_t>(rng() & 0xFF);
  MatchParams p;
  p.window = 5;
  p.num_disparities = 16;
  p.lr_check = false;
  const auto one_way = run_matcher(f, b, p);
  p.lr_check = true;
  const auto two_way = run_matcher(f, b, p);
  int wrong_one = 0, wrong_two = 0, right_two = 0;
  for (int k = 2; k < h - 2; ++k)
    for (int c = 2; c < w - 2; ++c) {
      const auto i = static_cast<std::size_t>(k * w + c);
      const bool occluded = k >= 48 && k < 62;
      if (occluded) {
        wrong_one += one_way[i] >= 0 && std::abs(one_way[i] - shift * 16) > 16;
        wrong_two += two_way[i] >= 0 && std::abs(two_way[i] - shift * 16) > 16;
      } else if (k + shift < h - 2) {
        right_two += std::abs(two_way[i] - shift * 16) <= 4;
      }
    }
  EXPECT_GT(wrong_one, 300);
  EXPECT_LT(wrong_two, wrong_one / 5);
  EXPECT_GT(right_two, 6000);
}

// A band-limited texture and a copy moved by a known sub-pixel amount along
// the rows, through the pipeline's Scharr prefilter: the RMS error of the
// kept disparities must be under 0.1 px at every shift.
TEST(SadMatcher, RecoversSubpixelShiftOfTexture) {
  const int w = 200, h = 288;
  MatchParams p;  // the reference configuration: 9 x 9, D = 16, bidirectional check
  auto m = std::make_unique<beeline::SadMatcher<w, 16>>();
  ASSERT_EQ(m->configure(p, w, h), Status::ok);
  // Disparities under 1 px are not fitted: d = 0 has no lower neighbour.
  for (double shift : {1.5, 2.25, 3.7, 4.5, 6.55, 7.5, 9.1, 12.45}) {
    const auto f = beeline::sim::render_texture(42, w, h, 0.0, 0.0);
    const auto b = beeline::sim::render_texture(42, w, h, 0.0, shift);
    std::vector<std::uint8_t> fg(f.size()), bg(b.size());
    ASSERT_EQ(beeline::scharr_u8({f.data(), w, h}, {fg.data(), w, h}, beeline::Axis::y), Status::ok);  // the default prefilter
    ASSERT_EQ(beeline::scharr_u8({b.data(), w, h}, {bg.data(), w, h}, beeline::Axis::y), Status::ok);  // the default prefilter
    std::vector<disparity_q4> d(f.size());
    ASSERT_EQ(m->match({fg.data(), w, h}, {bg.data(), w, h}, {d.data(), w, h}), Status::ok);
    double se = 0.0, bias = 0.0;
    int n = 0, possible = 0;
    // Rows whose rear window (and the Scharr border) lies inside the image.
    for (int k = 5; k + static_cast<int>(shift) + 6 < h; ++k)
      for (int c = 5; c < w - 5; ++c) {
        ++possible;
        const int v = d[static_cast<std::size_t>(k * w + c)];
        if (v < 0) continue;
        const double e = beeline::disparity_to_px(static_cast<disparity_q4>(v)) - shift;
        se += e * e;
        bias += e;
        ++n;
      }
    const double rms = std::sqrt(se / n);
    RecordProperty("rms_px_at_" + std::to_string(static_cast<int>(shift * 100)), std::to_string(rms));
    std::printf("shift %.2f px: rms %.4f px, bias %+.4f px, density %.1f %%\n", shift, rms, bias / n, 100.0 * n / possible);
    EXPECT_LT(rms, 0.1) << "shift " << shift;
    EXPECT_GT(n, possible * 9 / 10) << "shift " << shift;
  }
}

TEST(SadMatcher, SubpixelFitIsEquiangular) {
  // Costs 20, 8, 16: delta = (20 - 16) / (2 (20 - 8)) = 1/6 px -> 3/16 (2.67 rounds to 3).
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(20, 8, 16), 3);
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(16, 8, 20), -3);
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(30, 0, 0), 8);  // V at the neighbour: +1/2
  EXPECT_EQ(beeline::sad_detail::subpixel_q4(5, 5, 5), 0);   // flat
  // Every reachable input agrees with the double formula, rounded half away from zero.
  for (int c0 = 0; c0 < 40; ++c0)
    for (int cm = c0; cm < 60; ++cm)
      for (int cp = c0; cp < 60; ++cp)
        ASSERT_EQ(beeline::sad_detail::subpixel_q4(cm, c0, cp), round_q4(cm, c0, cp)) << cm << " " << c0 << " " << cp;
}

TEST(SadMatcher, RejectsBadConfiguration) {
  auto m = std::make_unique<Matcher>();
  MatchParams p;
  EXPECT_EQ(m->configure(p, 0, 50), Status::zero_size);
  EXPECT_EQ(m->configure(p, 50, -1), Status::zero_size);
  EXPECT_EQ(m->configure(p, 161, 50), Status::too_large);
  p.window = 8;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p.window = 1;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p.window = 17;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p.window = 15;
  EXPECT_EQ(m->configure(p, 14, 50), Status::window_too_large);
  EXPECT_EQ(m->configure(p, 50, 14), Status::window_too_large);
  // Rectangular windows: rows 3..31, columns 3..15, at most 225 pixels.
  p.window = 31;
  p.window_cols = 7;
  EXPECT_EQ(m->configure(p, 50, 50), Status::ok);
  EXPECT_EQ(m->configure(p, 6, 50), Status::window_too_large);   // 7 columns
  EXPECT_EQ(m->configure(p, 50, 30), Status::window_too_large);  // 31 rows
  EXPECT_EQ(m->configure(p, 7, 31), Status::ok);
  p.window_cols = 9;  // 279 pixels
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p.window = 33;
  p.window_cols = 3;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p.window = 9;
  for (int bad : {-1, 1, 2, 4, 17})
    EXPECT_EQ((p.window_cols = bad, m->configure(p, 50, 50)), Status::bad_window) << bad;
  p.window = 17;
  p.window_cols = 0;  // square 17 x 17: 289 pixels
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_window);
  p = MatchParams{};
  p.num_disparities = 0;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_disparity_range);
  p.num_disparities = 65;
  EXPECT_EQ(m->configure(p, 100, 100), Status::bad_disparity_range);
  p.num_disparities = 20;
  EXPECT_EQ(m->configure(p, 50, 20), Status::bad_disparity_range);  // range at least the image extent
  p = MatchParams{};
  p.lr_tolerance_q4 = -1;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_parameter);
  p = MatchParams{};
  p.texture_threshold = -3;
  EXPECT_EQ(m->configure(p, 50, 50), Status::bad_parameter);
}

TEST(SadMatcher, RejectsBadImages) {
  auto m = std::make_unique<Matcher>();
  std::vector<std::uint8_t> a(50 * 40), b(50 * 40);
  std::vector<disparity_q4> d(50 * 40, 777);
  const ImageView<const std::uint8_t> fa(a.data(), 50, 40), fb(b.data(), 50, 40);
  const ImageView<disparity_q4> out(d.data(), 50, 40);
  EXPECT_EQ(m->match(fa, fb, out), Status::not_configured);
  ASSERT_EQ(m->configure(MatchParams{}, 50, 40), Status::ok);
  EXPECT_EQ(m->match({nullptr, 50, 40}, fb, out), Status::null_buffer);
  EXPECT_EQ(m->match(fa, {nullptr, 50, 40}, out), Status::null_buffer);
  EXPECT_EQ(m->match(fa, fb, {nullptr, 50, 40}), Status::null_buffer);
  EXPECT_EQ(m->match({a.data(), 0, 40}, fb, out), Status::zero_size);
  EXPECT_EQ(m->match({a.data(), 50, 40, 49}, fb, out), Status::stride_too_small);
  EXPECT_EQ(m->match({a.data(), 50, 39}, fb, out), Status::size_mismatch);
  EXPECT_EQ(m->match(fa, fb, {d.data(), 49, 40}), Status::size_mismatch);
  // Consistent sizes that differ from the configured ones.
  EXPECT_EQ(m->match({a.data(), 40, 40}, {b.data(), 40, 40}, {d.data(), 40, 40}), Status::size_mismatch);
  // Nothing was written by the failed calls.
  for (auto v : d) ASSERT_EQ(v, 777);
  // A failed configure leaves the matcher unusable rather than half-configured.
  MatchParams bad;
  bad.window = 4;
  EXPECT_EQ(m->configure(bad, 50, 40), Status::bad_window);
  EXPECT_EQ(m->match(fa, fb, out), Status::not_configured);
}

TEST(SadMatcher, HonoursStrides) {
  std::mt19937 rng(5);
  const int w = 40, h = 50, stride = 57;
  Gray f(w, h), b(w, h);
  make_pair(rng, w, h, 7, 10, f, b);
  std::vector<std::uint8_t> fs(static_cast<std::size_t>(stride * h), 0), bs(fs.size(), 0);
  std::vector<disparity_q4> ds(fs.size(), 999);
  for (int k = 0; k < h; ++k)
    for (int c = 0; c < w; ++c) {
      fs[static_cast<std::size_t>(k * stride + c)] = f.px[static_cast<std::size_t>(k * w + c)];
      bs[static_cast<std::size_t>(k * stride + c)] = b.px[static_cast<std::size_t>(k * w + c)];
    }
  MatchParams p;
  p.window = 5;
  p.num_disparities = 8;
  auto m = std::make_unique<Matcher>();
  ASSERT_EQ(m->configure(p, w, h), Status::ok);
  ASSERT_EQ(m->match({fs.data(), w, h, stride}, {bs.data(), w, h, stride}, {ds.data(), w, h, stride}), Status::ok);
  const auto want = reference_match(f, b, p);
  for (int k = 0; k < h; ++k)
    for (int c = 0; c < stride; ++c) {
      const int v = ds[static_cast<std::size_t>(k * stride + c)];
      if (c < w)
        ASSERT_EQ(v, want[static_cast<std::size_t>(k * w + c)]);
      else
        ASSERT_EQ(v, 999);  // padding untouched
    }
}

template <typename Matcher>
void expect_working_bytes(std::size_t stated) {
  EXPECT_EQ(Matcher::working_bytes, stated);
  // The object is its working memory plus a few words of configuration.
  EXPECT_GE(sizeof(Matcher), Matcher::working_bytes);
  EXPECT_LE(sizeof(Matcher), Matcher::working_bytes + 128);
}

// sad.hpp's figures at the reference configuration: 16 W D + 7 W with the
// fold, 2 W D (D + 2) + 14 W with the ring of cost planes.
TEST(SadMatcher, WorkingMemoryIsAsStated) {
  expect_working_bytes<beeline::SadMatcher<200, 16, beeline::sad_backend::Scalar>>(52600u);
  expect_working_bytes<beeline::SadMatcher<200, 16, beeline::sad_backend::ScalarCostRing>>(118000u);
  using Default = beeline::SadMatcher<200, 16>;
  expect_working_bytes<Default>(Default::cost_ring ? 118000u : 52600u);
#if BEELINE_HAVE_DSP_BACKEND
  expect_working_bytes<beeline::SadMatcher<200, 16, beeline::sad_backend::Dsp>>(52600u);
  expect_working_bytes<beeline::SadMatcher<200, 16, beeline::sad_backend::DspCostRing>>(118000u);
#endif
}

}  // namespace
