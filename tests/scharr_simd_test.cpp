// The Scharr kernel's SIMD backends (filter/scharr_sse2.hpp,
// filter/scharr_neon.hpp) against the scalar specification
// (filter/scharr.hpp): every width 1 to 70 and 100 to 140 (the vector step
// and its remainders, and widths below one step), heights 1 to 4, both axes,
// int16 and every 8-bit shift 0 to 8, on random bytes, on the extremes (0
// and 255 checkerboards, which give |g| = 4080 and saturate every shift),
// padded strides, and the row kernel alone at every width with rows that end
// at the width (no byte past it is read: AddressSanitizer would say).
// Independently of the backends, the scalar kernel is checked against a
// direct double-precision convolution with reflect-101 borders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/sim/texture.hpp"  // SplitMix64

namespace {

using beeline::Axis;
using beeline::ImageView;
using beeline::Status;
namespace sb = beeline::scharr_backend;

enum class Content { random, checker, ramp };

std::vector<std::uint8_t> make(int w, int h, int stride, Content c, std::uint64_t seed) {
  std::vector<std::uint8_t> v(static_cast<std::size_t>(stride) * static_cast<std::size_t>(h), 0x5A);
  beeline::sim::SplitMix64 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t b = 0;
      switch (c) {
        case Content::random: b = static_cast<std::uint8_t>(rng.next() >> 56); break;
        case Content::checker: b = ((x + y) & 1) ? 255 : 0; break;
        case Content::ramp: b = static_cast<std::uint8_t>((x * 37 + y * 101) & 255); break;
      }
      v[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) + static_cast<std::size_t>(x)] = b;
    }
  return v;
}

template <typename Backend>
void check_backend() {
  long cases = 0;
  std::vector<int> widths;
  for (int w = 1; w <= 70; ++w) widths.push_back(w);
  for (int w = 100; w <= 140; ++w) widths.push_back(w);
  for (int w : widths)
    for (int h = 1; h <= 4; ++h)
      for (Content c : {Content::random, Content::checker, Content::ramp}) {
        const int stride = w + (w % 3);  // padded for two widths in three
        const std::vector<std::uint8_t> src = make(w, h, stride, c, static_cast<std::uint64_t>(w * 10 + h));
        const ImageView<const std::uint8_t> sv(src.data(), w, h, stride);
        for (Axis axis : {Axis::x, Axis::y}) {
          std::vector<std::int16_t> a(static_cast<std::size_t>(w * h), 7), b(static_cast<std::size_t>(w * h), -7);
          ASSERT_EQ(beeline::scharr<sb::Scalar>(sv, {a.data(), w, h}, axis), Status::ok);
          ASSERT_EQ(beeline::scharr<Backend>(sv, {b.data(), w, h}, axis), Status::ok);
          ASSERT_EQ(a, b) << "int16, width " << w << ", height " << h << ", axis " << (axis == Axis::x ? "x" : "y");
          for (int shift = 0; shift <= 8; ++shift) {
            std::vector<std::uint8_t> p(static_cast<std::size_t>(w * h), 1), q(static_cast<std::size_t>(w * h), 2);
            ASSERT_EQ(beeline::scharr_u8<sb::Scalar>(sv, {p.data(), w, h}, axis, shift), Status::ok);
            ASSERT_EQ(beeline::scharr_u8<Backend>(sv, {q.data(), w, h}, axis, shift), Status::ok);
            ASSERT_EQ(p, q) << "8-bit, shift " << shift << ", width " << w << ", height " << h;
            ++cases;
          }
        }
      }
  // The row kernel on rows allocated to exactly the width: the vector loop
  // must not read past the last byte (AddressSanitizer checks).
  for (int w = 1; w <= 70; ++w) {
    std::vector<std::unique_ptr<std::uint8_t[]>> rows;
    beeline::sim::SplitMix64 rng(static_cast<std::uint64_t>(w));
    for (int r = 0; r < 3; ++r) {
      rows.emplace_back(new std::uint8_t[static_cast<std::size_t>(w)]);
      for (int x = 0; x < w; ++x) rows.back()[x] = static_cast<std::uint8_t>(rng.next() >> 56);
    }
    std::unique_ptr<std::uint8_t[]> o1(new std::uint8_t[static_cast<std::size_t>(w)]);
    std::unique_ptr<std::uint8_t[]> o2(new std::uint8_t[static_cast<std::size_t>(w)]);
    for (Axis axis : {Axis::x, Axis::y}) {
      beeline::scharr_row_u8<sb::Scalar>(rows[0].get(), rows[1].get(), rows[2].get(), w, axis, 4, o1.get());
      beeline::scharr_row_u8<Backend>(rows[0].get(), rows[1].get(), rows[2].get(), w, axis, 4, o2.get());
      for (int x = 0; x < w; ++x) ASSERT_EQ(o1[x], o2[x]) << "row kernel, width " << w << ", column " << x;
    }
  }
  EXPECT_GT(cases, 10000);
}

// The specification itself, against a direct convolution in double with
// reflect-101 borders (an extent of 1 maps every neighbour to 0).
TEST(ScharrSimd, ScalarMatchesADirectConvolution) {
  const auto reflect = [](int i, int n) { return n == 1 ? 0 : (i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i)); };
  const double ky[3][3] = {{-3, -10, -3}, {0, 0, 0}, {3, 10, 3}};
  for (int w : {1, 2, 3, 9, 17, 33})
    for (int h : {1, 2, 5}) {
      const std::vector<std::uint8_t> src = make(w, h, w, Content::random, static_cast<std::uint64_t>(w + 100 * h));
      for (Axis axis : {Axis::x, Axis::y}) {
        std::vector<std::int16_t> g(static_cast<std::size_t>(w * h));
        ASSERT_EQ(beeline::scharr<sb::Scalar>({src.data(), w, h}, {g.data(), w, h}, axis), Status::ok);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            double s = 0;
            for (int j = -1; j <= 1; ++j)
              for (int i = -1; i <= 1; ++i) {
                const double k = axis == Axis::y ? ky[j + 1][i + 1] : ky[i + 1][j + 1];
                s += k * src[static_cast<std::size_t>(reflect(y + j, h) * w + reflect(x + i, w))];
              }
            ASSERT_EQ(g[static_cast<std::size_t>(y * w + x)], static_cast<std::int16_t>(s)) << w << "x" << h << " at " << x << "," << y;
          }
      }
    }
}

TEST(ScharrSimd, TheDefaultBackendIsTheBuildTarget) {
#if BEELINE_TARGET_AVX2 || BEELINE_TARGET_SSE2
  EXPECT_EQ(sb::Default::target, beeline::Target::sse2);
#elif BEELINE_TARGET_NEON
  EXPECT_EQ(sb::Default::target, beeline::Target::neon);
#else
  EXPECT_EQ(sb::Default::target, beeline::Target::scalar);
#endif
}

#if BEELINE_HAVE_X86_BACKENDS
TEST(ScharrSimd, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_backend<sb::Sse2>();
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
TEST(ScharrSimd, NeonMatchesScalar) { check_backend<sb::Neon>(); }
#endif

}  // namespace
