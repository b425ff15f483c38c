// Scharr: against a reference convolution written out here, against OpenCV,
// the 8-bit mapping, streaming by rows, and every bad input.
#include "beeline/filter/scharr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#ifdef BEELINE_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

using beeline::Axis;
using beeline::ImageView;
using beeline::Status;

// OpenCV's BORDER_REFLECT_101 (gfedcb|abcdefgh|gfedcba), written
// independently of the header; an extent of 1 maps everything to 0.
int reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

// A padded image: stride > width, with the padding filled with junk that a
// correct kernel never reads into its output.
struct Image {
  int width, height;
  std::ptrdiff_t stride;
  std::vector<std::uint8_t> px;
  ImageView<const std::uint8_t> view() const { return {px.data(), width, height, stride}; }
  int at(int x, int y) const { return px[static_cast<std::size_t>(y * stride + x)]; }
};

Image random_image(std::mt19937& rng, int w, int h, int pad) {
  Image im{w, h, w + pad, std::vector<std::uint8_t>(static_cast<std::size_t>((w + pad) * h))};
  std::uniform_int_distribution<int> v(0, 255);
  for (auto& p : im.px) p = static_cast<std::uint8_t>(v(rng));
  return im;
}

// Straightforward 2-D correlation with the 3x3 kernel of the given axis.
int reference(const Image& im, int x, int y, Axis axis) {
  static const int ky[3][3] = {{-3, -10, -3}, {0, 0, 0}, {3, 10, 3}};  // [row][col]
  int g = 0;
  for (int i = -1; i <= 1; ++i) {
    for (int j = -1; j <= 1; ++j) {
      const int k = axis == Axis::y ? ky[i + 1][j + 1] : ky[j + 1][i + 1];
      g += k * im.at(reflect101(x + j, im.width), reflect101(y + i, im.height));
    }
  }
  return g;
}

int reference_u8(int g, int shift) {
  const double scaled = shift == 0 ? g : std::floor((g + (shift > 0 ? (1 << (shift - 1)) : 0)) / double(1 << shift));
  const double v = 128.0 + scaled;
  return v < 0 ? 0 : (v > 255 ? 255 : static_cast<int>(v));
}

TEST(Scharr, MatchesReferenceOnRandomSizes) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> side(1, 41), pad(0, 7);
  std::vector<std::pair<int, int>> sizes = {{2, 2}, {2, 17}, {17, 2}, {3, 3}, {1, 1}, {1, 9}, {9, 1}, {2, 1}, {1, 2}};
  for (int i = 0; i < 60; ++i) sizes.emplace_back(side(rng), side(rng));
  for (auto [w, h] : sizes) {
    for (Axis axis : {Axis::x, Axis::y}) {
      const int p = pad(rng);
      const Image im = random_image(rng, w, h, p);
      const std::ptrdiff_t ds = w + 3;
      std::vector<std::int16_t> out(static_cast<std::size_t>(ds * h), 0x5555);
      ASSERT_EQ(beeline::scharr(im.view(), {out.data(), w, h, ds}, axis), Status::ok);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          ASSERT_EQ(out[static_cast<std::size_t>(y * ds + x)], reference(im, x, y, axis))
              << w << "x" << h << " stride " << im.stride << " axis " << (axis == Axis::x ? "x" : "y") << " at "
              << x << "," << y;
        }
        for (std::ptrdiff_t x = w; x < ds; ++x) ASSERT_EQ(out[static_cast<std::size_t>(y * ds + x)], 0x5555);
      }
    }
  }
}

TEST(Scharr, ExtremesAndSigns) {
  // A vertical ramp gives positive Axis::y gradients; a step of 255 gives the
  // largest magnitude, 16 * 255.
  std::vector<std::uint8_t> src(5 * 4, 0);
  for (int x = 0; x < 5; ++x) src[static_cast<std::size_t>(2 * 5 + x)] = src[static_cast<std::size_t>(3 * 5 + x)] = 255;
  std::vector<std::int16_t> gy(20), gx(20);
  ASSERT_EQ(beeline::scharr({src.data(), 5, 4}, {gy.data(), 5, 4}, Axis::y), Status::ok);
  ASSERT_EQ(beeline::scharr({src.data(), 5, 4}, {gx.data(), 5, 4}, Axis::x), Status::ok);
  for (int x = 0; x < 5; ++x) {
    EXPECT_EQ(gy[static_cast<std::size_t>(5 + x)], 16 * 255);  // row 1: below is 255, above is 0
    EXPECT_EQ(gy[static_cast<std::size_t>(10 + x)], 16 * 255);
    EXPECT_EQ(gy[static_cast<std::size_t>(x)], 0);       // row 0: reflect-101 makes above == below
    EXPECT_EQ(gy[static_cast<std::size_t>(15 + x)], 0);  // row 3 likewise
  }
  for (auto g : gx) EXPECT_EQ(g, 0);
}

TEST(Scharr, U8MatchesFormula) {
  std::mt19937 rng(99);
  const Image im = random_image(rng, 23, 19, 5);
  std::vector<std::int16_t> g(23 * 19);
  for (Axis axis : {Axis::x, Axis::y}) {
    ASSERT_EQ(beeline::scharr(im.view(), {g.data(), 23, 19}, axis), Status::ok);
    for (int shift = 0; shift <= 8; ++shift) {
      std::vector<std::uint8_t> out(static_cast<std::size_t>(30 * 19), 0xAB);
      ASSERT_EQ(beeline::scharr_u8(im.view(), {out.data(), 23, 19, 30}, axis, shift), Status::ok);
      for (int y = 0; y < 19; ++y) {
        for (int x = 0; x < 23; ++x) {
          ASSERT_EQ(out[static_cast<std::size_t>(y * 30 + x)], reference_u8(g[static_cast<std::size_t>(y * 23 + x)], shift))
              << "shift " << shift;
        }
        for (int x = 23; x < 30; ++x) ASSERT_EQ(out[static_cast<std::size_t>(y * 30 + x)], 0xAB);
      }
    }
  }
  // Every gradient value, through the public mapping: rounding half up, saturation.
  for (int shift = 0; shift <= 8; ++shift)
    for (int v = -4080; v <= 4080; ++v) ASSERT_EQ(beeline::scharr_to_u8(v, shift), reference_u8(v, shift)) << v;
  EXPECT_EQ(beeline::scharr_to_u8(-2, 2), 128);  // -0.5 rounds up
  EXPECT_EQ(beeline::scharr_to_u8(-3, 2), 127);
  EXPECT_EQ(beeline::scharr_to_u8(2, 2), 129);
  EXPECT_EQ(beeline::scharr_to_u8(-4080, 2), 0);
  EXPECT_EQ(beeline::scharr_to_u8(4080, 2), 255);
}

TEST(Scharr, RowBandsEqualWholeImage) {
  std::mt19937 rng(7);
  const Image im = random_image(rng, 31, 13, 2);
  std::vector<std::int16_t> whole(31 * 13), bands(31 * 13, 0);
  std::vector<std::uint8_t> whole8(31 * 13), bands8(31 * 13, 0);
  ASSERT_EQ(beeline::scharr(im.view(), {whole.data(), 31, 13}), Status::ok);
  ASSERT_EQ(beeline::scharr_u8(im.view(), {whole8.data(), 31, 13}), Status::ok);
  for (int b = 0; b < 13; b += 4) {
    const int e = b + 4 < 13 ? b + 4 : 13;
    ASSERT_EQ(beeline::scharr_rows(im.view(), {bands.data(), 31, 13}, b, e), Status::ok);
    ASSERT_EQ(beeline::scharr_u8_rows(im.view(), {bands8.data(), 31, 13}, b, e), Status::ok);
  }
  EXPECT_EQ(whole, bands);
  EXPECT_EQ(whole8, bands8);
  // An empty band is fine and writes nothing.
  EXPECT_EQ(beeline::scharr_rows(im.view(), {bands.data(), 31, 13}, 5, 5), Status::ok);

  // Streaming through a three-row ring, as firmware would: same result.
  std::uint8_t ring[3][31];
  std::vector<std::int16_t> streamed(31 * 13);
  auto load = [&](int y) {
    for (int x = 0; x < 31; ++x) ring[y % 3][x] = static_cast<std::uint8_t>(im.at(x, y));
  };
  load(0);
  load(1);
  for (int y = 0; y < 13; ++y) {
    if (y + 1 < 13) load(y + 1);
    const int above = y == 0 ? 1 : y - 1;
    const int below = y == 12 ? 11 : y + 1;
    beeline::scharr_row_s16(ring[above % 3], ring[y % 3], ring[below % 3], 31, Axis::y,
                            streamed.data() + static_cast<std::ptrdiff_t>(y) * 31);
  }
  EXPECT_EQ(whole, streamed);
}

TEST(Scharr, BadInputs) {
  std::uint8_t s[16] = {};
  std::int16_t d[16] = {};
  std::uint8_t d8[16] = {};
  const ImageView<const std::uint8_t> src(s, 4, 4);
  EXPECT_EQ(beeline::scharr({nullptr, 4, 4}, {d, 4, 4}), Status::null_buffer);
  EXPECT_EQ(beeline::scharr(src, {nullptr, 4, 4}), Status::null_buffer);
  EXPECT_EQ(beeline::scharr({s, 0, 4}, {d, 0, 4}), Status::zero_size);
  EXPECT_EQ(beeline::scharr({s, 4, -1}, {d, 4, -1}), Status::zero_size);
  EXPECT_EQ(beeline::scharr(src, {d, 4, 0}), Status::zero_size);
  EXPECT_EQ(beeline::scharr({s, 4, 4, 3}, {d, 4, 4}), Status::stride_too_small);
  EXPECT_EQ(beeline::scharr(src, {d, 4, 4, 2}), Status::stride_too_small);
  EXPECT_EQ(beeline::scharr(src, {d, 4, 3}), Status::size_mismatch);
  EXPECT_EQ(beeline::scharr(src, {d, 3, 4}), Status::size_mismatch);
  EXPECT_EQ(beeline::scharr(src, {d, 4, 4}, static_cast<Axis>(7)), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_rows(src, {d, 4, 4}, -1, 2), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_rows(src, {d, 4, 4}, 3, 2), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_rows(src, {d, 4, 4}, 0, 5), Status::bad_parameter);

  EXPECT_EQ(beeline::scharr_u8({nullptr, 4, 4}, {d8, 4, 4}), Status::null_buffer);
  EXPECT_EQ(beeline::scharr_u8(src, {nullptr, 4, 4}), Status::null_buffer);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 0, 0}), Status::zero_size);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 4, 4, 3}), Status::stride_too_small);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 2, 8}), Status::size_mismatch);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 4, 4}, Axis::y, -1), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 4, 4}, Axis::y, 9), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_u8(src, {d8, 4, 4}, static_cast<Axis>(2)), Status::bad_parameter);
  EXPECT_EQ(beeline::scharr_u8_rows(src, {d8, 4, 4}, 0, 5), Status::bad_parameter);
  // A failed call writes nothing.
  for (auto v : d) EXPECT_EQ(v, 0);
  for (auto v : d8) EXPECT_EQ(v, 0);
}

#ifdef BEELINE_HAVE_OPENCV
TEST(Scharr, BitExactWithOpenCV) {
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> side(1, 70), pad(0, 9);
  std::vector<std::pair<int, int>> sizes = {{1, 1}, {1, 2}, {2, 1}, {1, 13}, {13, 1}, {2, 2}, {2, 31}, {31, 2},
                                            {3, 3}, {200, 288}};
  for (int i = 0; i < 40; ++i) sizes.emplace_back(side(rng), side(rng));
  for (auto [w, h] : sizes) {
    const Image im = random_image(rng, w, h, pad(rng));
    // cv::Mat over the same padded buffer: OpenCV's step is in bytes.
    const cv::Mat src(h, w, CV_8UC1, const_cast<std::uint8_t*>(im.px.data()), static_cast<std::size_t>(im.stride));
    for (Axis axis : {Axis::x, Axis::y}) {
      cv::Mat expected;
      cv::Scharr(src, expected, CV_16S, axis == Axis::x ? 1 : 0, axis == Axis::y ? 1 : 0);
      std::vector<std::int16_t> out(static_cast<std::size_t>(w * h));
      ASSERT_EQ(beeline::scharr(im.view(), {out.data(), w, h}, axis), Status::ok);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          ASSERT_EQ(out[static_cast<std::size_t>(y * w + x)], expected.at<std::int16_t>(y, x))
              << w << "x" << h << " axis " << (axis == Axis::x ? "x" : "y") << " at " << x << "," << y;
    }
  }
}
#endif

}  // namespace
