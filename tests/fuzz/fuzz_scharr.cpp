// The Scharr kernels (int16 and 8-bit outputs, whole image and row bands)
// on arbitrary sizes, strides, axes, shifts and pixels, against a plain
// reference written here (reflect-101 borders, the 3 x 3 kernel in double).
// Every array is sized exactly, so ASan sees any read or write outside.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "fuzz_util.hpp"

using beeline::Axis;
using beeline::Status;

namespace {

int reflect(int i, int n) {
  if (n == 1) return 0;
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const int w = in.ConsumeIntegralInRange(1, 40);
  const int h = in.ConsumeIntegralInRange(1, 40);
  const int ss = w + in.ConsumeIntegralInRange(0, 4);
  const int ds = w + in.ConsumeIntegralInRange(0, 4);
  const Axis axis = in.ConsumeBool() ? Axis::x : Axis::y;
  const int shift = in.ConsumeIntegralInRange(-2, 10);
  const int r0 = in.ConsumeIntegralInRange(-1, h + 1);
  const int r1 = in.ConsumeIntegralInRange(-1, h + 1);
  const int pattern = in.ConsumeIntegralInRange(0, 3);
  std::vector<std::uint8_t> src(static_cast<std::size_t>(ss) * (h - 1) + w);
  for (std::size_t i = 0; i < src.size(); ++i) {
    switch (pattern) {
      case 0: src[i] = in.ConsumeIntegral<std::uint8_t>(); break;
      case 1: src[i] = ((i / ss) % 2) ? 255 : 0; break;  // rows alternate 0 / 255: the y extreme
      case 2: src[i] = ((i % ss) % 2) ? 255 : 0; break;  // columns alternate: the x extreme
      default: src[i] = in.ConsumeBool() ? 255 : 0; break;
    }
  }
  const beeline::ImageView<const std::uint8_t> sv(src.data(), w, h, ss);

  std::vector<std::int16_t> g(static_cast<std::size_t>(ds) * (h - 1) + w, 0x5A5A);
  std::vector<std::uint8_t> u(static_cast<std::size_t>(ds) * (h - 1) + w, 0xA5);
  const beeline::ImageView<std::int16_t> gv(g.data(), w, h, ds);
  const beeline::ImageView<std::uint8_t> uv(u.data(), w, h, ds);
  BEELINE_FUZZ_CHECK(beeline::scharr(sv, gv, axis) == Status::ok);
  const Status su = beeline::scharr_u8(sv, uv, axis, shift);
  BEELINE_FUZZ_CHECK(su == (shift >= 0 && shift <= 8 ? Status::ok : Status::bad_parameter));

  const double ky[3][3] = {{-3, -10, -3}, {0, 0, 0}, {3, 10, 3}};  // [row][col]
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double ref = 0;
      for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j) {
          const double kv = axis == Axis::y ? ky[i + 1][j + 1] : ky[j + 1][i + 1];
          ref += kv * src[static_cast<std::size_t>(reflect(y + i, h)) * ss + reflect(x + j, w)];
        }
      BEELINE_FUZZ_CHECK(std::fabs(ref) <= 16 * 255);
      BEELINE_FUZZ_CHECK(g[static_cast<std::size_t>(y) * ds + x] == ref);
      if (su == Status::ok) {
        double v = 128 + std::floor(ref / std::ldexp(1.0, shift) + 0.5);
        v = v < 0 ? 0 : (v > 255 ? 255 : v);
        BEELINE_FUZZ_CHECK(u[static_cast<std::size_t>(y) * ds + x] == v);
      }
    }
  }
  // Row bands: refused outside 0 <= r0 <= r1 <= h, otherwise the same rows.
  std::vector<std::int16_t> g2(g.size(), 0x5A5A);
  const Status sb = beeline::scharr_rows(sv, {g2.data(), w, h, ds}, r0, r1, axis);
  const bool band_ok = r0 >= 0 && r0 <= r1 && r1 <= h;
  BEELINE_FUZZ_CHECK(sb == (band_ok ? Status::ok : Status::bad_parameter));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::int16_t v = g2[static_cast<std::size_t>(y) * ds + x];
      BEELINE_FUZZ_CHECK(band_ok && y >= r0 && y < r1 ? v == g[static_cast<std::size_t>(y) * ds + x] : v == 0x5A5A);
    }
  // Mismatched and short views are refused.
  BEELINE_FUZZ_CHECK(beeline::scharr(sv, {g.data(), w, h, w - 1}, axis) == Status::stride_too_small);
  if (h > 1) BEELINE_FUZZ_CHECK(beeline::scharr(sv, {g.data(), w, h - 1, ds}, axis) == Status::size_mismatch);
  return 0;
}
