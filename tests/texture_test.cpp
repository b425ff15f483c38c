// The procedural texture: a fully specified PRNG, exact shifts, and a grey
// level distribution that fills 0..255 without much clipping.
#include "beeline/sim/texture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace {

using beeline::sim::render_texture;

TEST(Texture, SplitMix64ReferenceOutputs) {
  // The published reference sequence for seed 0.
  beeline::sim::SplitMix64 rng(0);
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(rng.next(), 0x06C45D188009454Full);
  beeline::sim::SplitMix64 u(42);
  for (int i = 0; i < 1000; ++i) {
    const double v = u.uniform();
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 1.0);
  }
}

TEST(Texture, DeterministicAndSeeded) {
  EXPECT_EQ(render_texture(5, 40, 30), render_texture(5, 40, 30));
  EXPECT_NE(render_texture(5, 40, 30), render_texture(6, 40, 30));
  EXPECT_TRUE(render_texture(5, 0, 30).empty());
  EXPECT_TRUE(render_texture(5, 30, -1).empty());
}

TEST(Texture, IntegerShiftIsExact) {
  // rear(x, y) = front(x, y - d): front row k is rear row k + d, exactly.
  const int w = 37, h = 50, d = 3;
  const auto front = render_texture(9, w, h);
  const auto rear = render_texture(9, w, h, 0.0, d);
  const auto right = render_texture(9, w, h, -2.0, 0.0);  // right(x, y) = left(x + 2, y)
  for (int k = 0; k + d < h; ++k)
    for (int c = 0; c < w; ++c)
      ASSERT_EQ(front[static_cast<std::size_t>(k * w + c)], rear[static_cast<std::size_t>((k + d) * w + c)]);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x + 2 < w; ++x)
      ASSERT_EQ(right[static_cast<std::size_t>(y * w + x)], front[static_cast<std::size_t>(y * w + x + 2)]);
}

TEST(Texture, SubPixelShiftSamplesTheContinuousFunction) {
  const beeline::sim::Texture t(3);
  const auto img = render_texture(3, 20, 20, 0.25, -0.75);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x)
      ASSERT_EQ(img[static_cast<std::size_t>(y * 20 + x)], beeline::sim::texture_pixel(t(x - 0.25, y + 0.75)));
  // A half-pixel shift lies between the neighbours: the texture is smooth at
  // the pixel scale (shortest wavelength 3 px), so it changes by far less than
  // its whole range.
  double diff = 0.0;
  for (int y = 0; y < 200; ++y) diff += std::fabs(t(10.0, y + 0.5) - 0.5 * (t(10.0, y) + t(10.0, y + 1.0)));
  EXPECT_LT(diff / 200.0, 25.0);
}

TEST(Texture, FillsTheGreyRange) {
  for (std::uint64_t seed : {1ull, 2ull, 77ull}) {
    const auto img = render_texture(seed, 200, 288);
    double sum = 0.0, sum2 = 0.0;
    std::size_t clipped = 0;
    for (auto p : img) {
      sum += p;
      sum2 += double(p) * p;
      clipped += (p == 0 || p == 255) ? 1u : 0u;
    }
    const double n = static_cast<double>(img.size());
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 127.5, 15.0) << seed;
    EXPECT_GT(sd, 30.0) << seed;
    EXPECT_LT(sd, 60.0) << seed;
    EXPECT_LT(static_cast<double>(clipped) / n, 0.02) << seed;
    EXPECT_LT(*std::min_element(img.begin(), img.end()), 20) << seed;
    EXPECT_GT(*std::max_element(img.begin(), img.end()), 235) << seed;
  }
}

}  // namespace
