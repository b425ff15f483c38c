// Every SIMD backend of the remap kernel against the scalar backend, the
// specification, on the same inputs: the same Status and the same output
// buffer, byte for byte (padding included, which neither may touch), on
// generated tables of many sizes (widths 1..70 and a few wide ones, not
// multiples of the vector lengths; 1 x 1; every code, so every tap count
// 1..64; unmapped pixels; codes in runs of every length and changing at every
// pixel), row strips through remap_rows, raw images from 2 x 2 to 1280 x 960
// with padded strides, raw sizes and strides at 2^15 - 1 and 2^15, the
// accumulator's worst case (all-255 raw, 64 taps),
// camera tables from generate.hpp, and corrupt tables (taps outside the raw
// image, weights above 128, bad codes, codes claiming the wrong number of
// taps, bad row spans, raw images under 2 x 2; weights above 128 on half
// the taps). Each backend runs where the
// CPU supports it (the x86 backends are compiled into every x86 build and
// chosen at run time by the CPU's features; the NEON backend into every
// AArch64 and ARMv7-A NEON build, run under qemu-user in CI; the Cortex-M
// DSP backend into every build for a core with the DSP extension, run on the
// Cortex-M7 board by tests/mcu). The default
// backend is also checked against a double-precision reference written here
// (and by remap_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "beeline/core/dispatch.hpp"
#include "beeline/core/target.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/remap/table.hpp"
#include "support/x86_dispatch.hpp"

namespace {

using beeline::ImageView;
using beeline::RemapTableView;
using beeline::RemapTap;
using beeline::Status;
namespace rb = beeline::remap_backend;

// A table and a raw image in vectors sized exactly (the last row of an image
// is `width` long, not `stride`), and an output buffer with padding.
struct Case {
  int raw_w = 2, raw_h = 2, raw_stride = 2;
  int w = 1, h = 1, out_stride = 1;
  std::vector<std::uint8_t> code;
  std::vector<std::uint32_t> rows;
  std::vector<RemapTap> taps;
  std::vector<std::uint8_t> raw;

  RemapTableView view() const {
    return {raw_w, raw_h, w, h, code.data(), rows.data(), taps.data()};
  }
  ImageView<const std::uint8_t> raw_view() const { return {raw.data(), raw_w, raw_h, raw_stride}; }
  std::size_t out_size() const { return static_cast<std::size_t>(out_stride) * static_cast<std::size_t>(h - 1) + w; }
  std::string describe() const {
    return "raw " + std::to_string(raw_w) + "x" + std::to_string(raw_h) + " stride " + std::to_string(raw_stride) +
           ", out " + std::to_string(w) + "x" + std::to_string(h) + " stride " + std::to_string(out_stride) + ", " +
           std::to_string(taps.size()) + " taps";
  }
};

enum class Codes { constant_rows, runs, per_pixel };
enum class Pixels { noise, white, black };

int pick(std::mt19937& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }

// A valid table: codes by `mode` (constant_rows: every mapped pixel `fixed`,
// or one random code per row when fixed < 0), a share of unmapped pixels,
// taps anywhere inside the raw image with weights 0..128 (often 0 and 128).
Case make_case(std::mt19937& rng, int w, int h, int raw_w, int raw_h, Codes mode, int fixed, int unmapped_percent,
               Pixels pixels = Pixels::noise, int raw_pad = -1, int out_pad = -1) {
  Case c;
  c.raw_w = raw_w;
  c.raw_h = raw_h;
  c.raw_stride = raw_w + (raw_pad >= 0 ? raw_pad : pick(rng, 0, 3) == 0 ? pick(rng, 1, 17) : 0);
  c.w = w;
  c.h = h;
  c.out_stride = w + (out_pad >= 0 ? out_pad : pick(rng, 0, 2) == 0 ? pick(rng, 1, 9) : 0);
  c.code.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int k = 0; k < h; ++k) {
    const int row_code = fixed >= 0 ? fixed : pick(rng, 0, 15);
    int run_left = 0, run_code = 0;
    for (int i = 0; i < w; ++i) {
      int cd = row_code;
      if (mode == Codes::runs) {
        if (run_left == 0) {
          run_left = pick(rng, 0, 3) == 0 ? pick(rng, 1, 40) : pick(rng, 1, 12);
          run_code = pick(rng, 0, 99) < unmapped_percent ? beeline::remap_unmapped : pick(rng, 0, 15);
        }
        --run_left;
        cd = run_code;
      } else if (mode == Codes::per_pixel) {
        cd = pick(rng, 0, 15);
      }
      if (mode != Codes::runs && pick(rng, 0, 99) < unmapped_percent) cd = beeline::remap_unmapped;
      c.code[static_cast<std::size_t>(k) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(cd);
    }
  }
  c.rows.assign(static_cast<std::size_t>(h) + 1, 0);
  for (int k = 0; k < h; ++k) {
    std::uint32_t n = 0;
    for (int i = 0; i < w; ++i)
      n += beeline::remap_code_taps(c.code[static_cast<std::size_t>(k) * static_cast<std::size_t>(w) + static_cast<std::size_t>(i)]);
    c.rows[static_cast<std::size_t>(k) + 1] = c.rows[static_cast<std::size_t>(k)] + n;
  }
  c.taps.resize(std::max<std::size_t>(c.rows.back(), 1));
  c.taps.resize(c.rows.back());
  const auto weight = [&]() {
    const int r = pick(rng, 0, 9);
    return static_cast<std::uint8_t>(r == 0 ? 0 : r == 1 ? 128 : pick(rng, 0, 128));
  };
  for (RemapTap& t : c.taps) {
    const int r = pick(rng, 0, 9);
    t.x = static_cast<std::uint16_t>(r == 0 ? 0 : r == 1 ? raw_w - 2 : pick(rng, 0, raw_w - 2));
    t.y = static_cast<std::uint16_t>(r == 2 ? 0 : r == 3 ? raw_h - 2 : pick(rng, 0, raw_h - 2));
    t.fx = weight();
    t.fy = weight();
  }
  c.raw.resize(static_cast<std::size_t>(c.raw_stride) * static_cast<std::size_t>(raw_h - 1) + raw_w);
  for (auto& p : c.raw)
    p = static_cast<std::uint8_t>(pixels == Pixels::white ? 255 : pixels == Pixels::black ? 0 : pick(rng, 0, 255));
  return c;
}

// One run of Backend over rows [b0, b1) (whole: remap()), into a buffer filled with 0xA5.
template <typename Backend>
Status run(const Case& c, std::vector<std::uint8_t>& out, int b0 = -2, int b1 = -2) {
  out.assign(c.out_size(), 0xA5);
  const ImageView<std::uint8_t> ov(out.data(), c.w, c.h, c.out_stride);
  if (b0 == -2) return beeline::remap<Backend>(c.view(), c.raw_view(), ov);
  return beeline::remap_rows<Backend>(c.view(), c.raw_view(), ov, b0, b1);
}

struct Tally {
  long cases = 0, pixels = 0, corrupt = 0;
};

// Backend against the scalar specification on one case: same Status, same bytes.
template <typename Backend>
void expect_same(const Case& c, const std::string& what, Tally& tally, int b0 = -2, int b1 = -2) {
  std::vector<std::uint8_t> want, got;
  const Status sw = run<rb::Scalar>(c, want, b0, b1);
  const Status sg = run<Backend>(c, got, b0, b1);
  ASSERT_EQ(sg, sw) << beeline::to_string(Backend::target) << " " << what << ": " << c.describe() << ", rows " << b0
                    << ".." << b1 << ": " << beeline::to_string(sg) << " against " << beeline::to_string(sw);
  for (std::size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(got[i], want[i]) << beeline::to_string(Backend::target) << " " << what << ": " << c.describe()
                               << ", rows " << b0 << ".." << b1 << ", status " << beeline::to_string(sw)
                               << ", pixel (" << i % static_cast<std::size_t>(c.out_stride) << ", "
                               << i / static_cast<std::size_t>(c.out_stride) << ")";
  ++tally.cases;
  tally.pixels += static_cast<long>(want.size());
  tally.corrupt += sw == Status::table_corrupt;
}

std::vector<int> widths() {
  std::vector<int> ws;
  for (int w = 1; w <= 70; ++w) ws.push_back(w);
  for (int w : {100, 127, 128, 129, 200, 257}) ws.push_back(w);
  return ws;
}

template <typename Backend>
void sizes_by_codes(std::mt19937& rng) {
  Tally tally;
  for (int w : widths())
    for (int cd = 0; cd <= 15; ++cd) {
      const int h = pick(rng, 1, 4);
      const Case c = make_case(rng, w, h, pick(rng, 2, 48), pick(rng, 2, 40), Codes::constant_rows, cd,
                               cd % 4 == 1 ? 5 : 0);
      expect_same<Backend>(c, "width " + std::to_string(w) + " code " + std::to_string(cd), tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  EXPECT_EQ(tally.corrupt, 0);
  EXPECT_EQ(tally.cases, static_cast<long>(widths().size()) * 16);
}

template <typename Backend>
void one_by_one(std::mt19937& rng) {
  Tally tally;
  for (int cd = 0; cd <= 16; ++cd) {
    const Case c = make_case(rng, 1, 1, 2, 2, Codes::constant_rows, cd == 16 ? beeline::remap_unmapped : cd, 0,
                             Pixels::noise, 0, 0);
    expect_same<Backend>(c, "1x1 code " + std::to_string(cd), tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

template <typename Backend>
void mixed_codes(std::mt19937& rng) {
  Tally tally;
  for (int i = 0; i < 300; ++i) {
    const Codes mode = i % 3 == 0 ? Codes::per_pixel : i % 3 == 1 ? Codes::runs : Codes::constant_rows;
    const int w = pick(rng, 0, 3) == 0 ? pick(rng, 100, 300) : pick(rng, 1, 60);
    const Case c = make_case(rng, w, pick(rng, 1, 6), pick(rng, 2, 90), pick(rng, 2, 70), mode, -1,
                             pick(rng, 0, 2) == 0 ? 0 : pick(rng, 1, 40),
                             i % 10 == 7 ? Pixels::white : i % 10 == 8 ? Pixels::black : Pixels::noise);
    expect_same<Backend>(c, "mixed " + std::to_string(i), tally);
    if (::testing::Test::HasFatalFailure()) return;
    // Strips of rows, and every single row.
    for (int j = 0; j < 3; ++j) {
      const int b0 = pick(rng, 0, c.h), b1 = pick(rng, b0, c.h);
      expect_same<Backend>(c, "mixed strip " + std::to_string(i), tally, b0, b1);
      if (::testing::Test::HasFatalFailure()) return;
    }
    for (int k = 0; k < c.h; ++k) {
      expect_same<Backend>(c, "mixed row " + std::to_string(i), tally, k, k + 1);
      if (::testing::Test::HasFatalFailure()) return;
    }
    if (i % 50 == 0) {  // bad row ranges
      expect_same<Backend>(c, "range", tally, -1, 1);
      expect_same<Backend>(c, "range", tally, 1, 0);
      expect_same<Backend>(c, "range", tally, 0, c.h + 1);
    }
  }
  EXPECT_EQ(tally.corrupt, 0);
}

// The largest sums (64 taps of 255 at every weight), big raw images, strides
// above 65535 (beyond the NEON offsets: handed back to the specification).
template <typename Backend>
void extremes(std::mt19937& rng) {
  Tally tally;
  for (int w : {8, 9, 31, 200}) {
    expect_same<Backend>(make_case(rng, w, 3, 5, 5, Codes::constant_rows, 15, 0, Pixels::white), "white 64 taps", tally);
    expect_same<Backend>(make_case(rng, w, 3, 1280, 960, Codes::runs, -1, 10), "1280x960", tally);
    expect_same<Backend>(make_case(rng, w, 2, 70000, 3, Codes::constant_rows, -1, 0, Pixels::noise, 5),
                         "70000 wide", tally);
    expect_same<Backend>(make_case(rng, w, 2, 9, 4, Codes::constant_rows, -1, 0, Pixels::noise, 70000),
                         "stride 70009", tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// Raw images at the DSP backend's limits (sizes and stride below 2^15: the
// offset's signed 16-bit halves) and just past them (handed back).
template <typename Backend>
void near_limits(std::mt19937& rng) {
  Tally tally;
  for (int w : {1, 7, 40}) {
    expect_same<Backend>(make_case(rng, w, 2, 32767, 3, Codes::constant_rows, -1, 0, Pixels::noise, 0),
                         "32767 wide", tally);
    expect_same<Backend>(make_case(rng, w, 2, 32766, 3, Codes::constant_rows, -1, 0, Pixels::noise, 1),
                         "stride 32767", tally);
    expect_same<Backend>(make_case(rng, w, 2, 32767, 3, Codes::constant_rows, -1, 0, Pixels::noise, 1),
                         "stride 32768", tally);
    expect_same<Backend>(make_case(rng, w, 2, 3, 32767, Codes::runs, -1, 0, Pixels::noise, 0), "32767 high", tally);
    expect_same<Backend>(make_case(rng, w, 2, 3, 32768, Codes::runs, -1, 0, Pixels::noise, 0), "32768 high", tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_EQ(tally.corrupt, 0);
}

// Weights above 128 on half the taps: fx only, fy only, or either. The
// specification computes them modulo 2^32 and a backend must hand the row
// back to it. A backend that took them would be off by a few units of the
// Q14 sum per tap, which shows only in the rounding of some pixels, and only
// if nothing else in the row sends it back: hence many pixels, and one kind
// of weight per table.
template <typename Backend>
void heavy_weights(std::mt19937& rng) {
  Tally tally;
  for (int i = 0; i < 60; ++i) {
    Case c = make_case(rng, pick(rng, 1, 3) == 1 ? pick(rng, 1, 30) : pick(rng, 30, 220), pick(rng, 1, 6),
                       pick(rng, 2, 60), pick(rng, 2, 50), i % 2 ? Codes::runs : Codes::constant_rows, -1, 5);
    const int kind = i % 3;  // fx, fy, either
    for (RemapTap& t : c.taps) {
      if (pick(rng, 0, 1)) continue;
      const bool fx = kind == 0 || (kind == 2 && pick(rng, 0, 1));
      (fx ? t.fx : t.fy) = static_cast<std::uint8_t>(pick(rng, 129, 255));
    }
    expect_same<Backend>(c, "heavy weights " + std::to_string(i), tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_EQ(tally.corrupt, 0);
}

// Tables from the camera model (generate.hpp), as a user makes them.
template <typename Backend>
void camera_tables(std::mt19937& rng) {
  Tally tally;
  beeline::RemapCamera cam;
  cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(300, 300, 639.5, 479.5, 0.02, -0.004, 0.0005, 0.0);
  cam.raw_width = 1280;
  cam.raw_height = 960;
  for (int m : {1, 2, 4, 8}) {
    for (int mount = 0; mount < 2; ++mount) {
      cam.R_body_cam = mount == 0 ? beeline::mounting_upright() : beeline::mounting_upside_down();
      beeline::RemapParams p;
      p.max_taps_per_axis = m;
      p.width = m == 8 ? 61 : 200;
      p.height = m == 8 ? 50 : 288;
      std::size_t n = 0;
      ASSERT_EQ(beeline::remap_table_tap_count(cam, p, n), Status::ok);
      Case c;
      c.raw_w = cam.raw_width;
      c.raw_h = cam.raw_height;
      c.raw_stride = c.raw_w + 8 * mount;
      c.w = p.width;
      c.h = p.height;
      c.out_stride = c.w;
      c.code.resize(static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h));
      c.rows.resize(static_cast<std::size_t>(c.h) + 1);
      c.taps.resize(n);
      const beeline::RemapTableBuffer buf{c.code.data(), c.code.size(), c.rows.data(),
                                          c.rows.size(), c.taps.data(), c.taps.size()};
      RemapTableView v;
      ASSERT_EQ(beeline::generate_remap_table(cam, p, buf, v), Status::ok);
      c.raw.resize(static_cast<std::size_t>(c.raw_stride) * static_cast<std::size_t>(c.raw_h - 1) + c.raw_w);
      for (auto& px : c.raw) px = static_cast<std::uint8_t>(pick(rng, 0, 255));
      expect_same<Backend>(c, "camera table, up to " + std::to_string(m) + " taps per axis", tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// One corruption of a valid table; the same Status and bytes as the specification.
template <typename Backend>
void corrupt_tables(std::mt19937& rng) {
  Tally tally;
  long expected_corrupt = 0;
  for (int i = 0; i < 700; ++i) {
    const int kind = i % 9;
    Case c = make_case(rng, pick(rng, 1, 3) == 1 ? pick(rng, 1, 30) : pick(rng, 30, 220), pick(rng, 1, 5),
                       pick(rng, 2, 60), pick(rng, 2, 50), i % 2 ? Codes::runs : Codes::constant_rows, -1,
                       pick(rng, 0, 1) ? 0 : 10);
    const auto ntaps = static_cast<int>(c.taps.size());
    const auto npx = static_cast<int>(c.code.size());
    bool corrupt = true;  // whether the specification must report table_corrupt
    switch (kind) {
      case 0:  // a tap past the last column
        if (ntaps == 0) continue;
        c.taps[static_cast<std::size_t>(pick(rng, 0, ntaps - 1))].x =
            static_cast<std::uint16_t>(pick(rng, 0, 1) ? c.raw_w - 1 : pick(rng, c.raw_w - 1, 65535));
        break;
      case 1:  // a tap past the last row
        if (ntaps == 0) continue;
        c.taps[static_cast<std::size_t>(pick(rng, 0, ntaps - 1))].y =
            static_cast<std::uint16_t>(pick(rng, 0, 1) ? c.raw_h - 1 : pick(rng, c.raw_h - 1, 65535));
        break;
      case 2: {  // weights above 128: not caught by the kernel, computed (modulo 2^32) as the specification does
        if (ntaps == 0) continue;
        for (int j = pick(rng, 1, 4); j > 0; --j) {
          RemapTap& t = c.taps[static_cast<std::size_t>(pick(rng, 0, ntaps - 1))];
          (pick(rng, 0, 1) ? t.fx : t.fy) = static_cast<std::uint8_t>(pick(rng, 129, 255));
        }
        corrupt = false;
        break;
      }
      case 3:  // not a code
        c.code[static_cast<std::size_t>(pick(rng, 0, npx - 1))] = static_cast<std::uint8_t>(pick(rng, 0x10, 0xFE));
        break;
      case 4: {  // a valid code claiming other taps than the row's span
        std::uint8_t& cd = c.code[static_cast<std::size_t>(pick(rng, 0, npx - 1))];
        const std::uint8_t was = cd;
        do cd = static_cast<std::uint8_t>(pick(rng, 0, 16) == 16 ? beeline::remap_unmapped : pick(rng, 0, 15));
        while (beeline::remap_code_taps(cd) == beeline::remap_code_taps(was));
        break;
      }
      case 5: {  // a row start moved (decreasing, short, or past the end)
        const int k = pick(rng, 1, c.h);
        const int delta = pick(rng, 0, 1) ? pick(rng, 1, 70) : -pick(rng, 1, 70);
        const auto moved = static_cast<std::int64_t>(c.rows[static_cast<std::size_t>(k)]) + delta;
        if (moved < 0 || (k == c.h && moved > static_cast<std::int64_t>(c.taps.size()))) continue;
        c.rows[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(moved);
        break;
      }
      case 6: {  // the total short, with the last row's tap array cut to it
        if (c.rows[static_cast<std::size_t>(c.h)] == 0) continue;
        c.rows[static_cast<std::size_t>(c.h)] -= static_cast<std::uint32_t>(pick(rng, 1, 3));
        if (c.rows[static_cast<std::size_t>(c.h)] > c.taps.size()) continue;
        c.taps.resize(std::max<std::size_t>(c.rows[static_cast<std::size_t>(c.h)], 1));
        break;
      }
      case 7: {  // a raw image under 2 x 2
        const bool narrow = pick(rng, 0, 1) != 0;
        c.raw_w = narrow ? 1 : c.raw_w;
        c.raw_h = narrow ? c.raw_h : 1;
        c.raw_stride = c.raw_w;
        c.raw.assign(static_cast<std::size_t>(c.raw_w) * static_cast<std::size_t>(c.raw_h), 7);
        corrupt = ntaps > 0;
        break;
      }
      default: {  // several taps outside, anywhere
        if (ntaps == 0) continue;
        for (int j = pick(rng, 2, 6); j > 0; --j) {
          RemapTap& t = c.taps[static_cast<std::size_t>(pick(rng, 0, ntaps - 1))];
          (pick(rng, 0, 1) ? t.x : t.y) = static_cast<std::uint16_t>(pick(rng, 1000, 65535));
        }
        break;
      }
    }
    expected_corrupt += corrupt && kind != 4 && kind != 5;  // 4 and 5 may cancel out across rows
    expect_same<Backend>(c, "corruption " + std::to_string(kind) + " case " + std::to_string(i), tally);
    if (::testing::Test::HasFatalFailure()) return;
    const int b0 = pick(rng, 0, c.h), b1 = pick(rng, b0, c.h);
    expect_same<Backend>(c, "corruption " + std::to_string(kind) + " strip", tally, b0, b1);
    if (::testing::Test::HasFatalFailure()) return;
  }
  // The comparison covered the failures, not only tables the specification accepts.
  EXPECT_GE(tally.corrupt, expected_corrupt);
  EXPECT_GT(expected_corrupt, 300);
}

template <typename Backend>
void check_backend() {
  std::mt19937 rng(2025);
  {
    SCOPED_TRACE("widths x codes");
    sizes_by_codes<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("1 x 1");
    one_by_one<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("mixed codes, strips");
    mixed_codes<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("extremes");
    extremes<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("camera tables");
    camera_tables<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("corrupt tables");
    corrupt_tables<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("near the 16-bit limits");
    near_limits<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("weights above 128");
    heavy_weights<Backend>(rng);
  }
}

TEST(RemapSimd, DefaultBackendIsTheBuildTarget) {
#if BEELINE_TARGET_AVX2
  EXPECT_EQ(rb::Default::target, beeline::Target::avx2);
#elif BEELINE_X86_DISPATCH
  EXPECT_EQ(rb::Default::target, beeline::Target::x86_dispatch);
#elif BEELINE_TARGET_SSE2
  EXPECT_EQ(rb::Default::target, beeline::Target::sse2);
#elif BEELINE_TARGET_NEON
  EXPECT_EQ(rb::Default::target, beeline::Target::neon);
#elif BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
  EXPECT_EQ(rb::Default::target, beeline::Target::dsp);
#else
  EXPECT_EQ(rb::Default::target, beeline::Target::scalar);
#endif
  std::printf("build target %s, default remap backend %s\n", beeline::to_string(beeline::build_target),
              beeline::to_string(rb::Default::target));
}

// The default backend against a double-precision reference written here: per
// pixel the mean of its taps' bilinear values, rounded half up (exact in
// double: multiples of 2^-14 below 2^14).
TEST(RemapSimd, DefaultBackendMatchesDoubleReference) {
  std::mt19937 rng(77);
  long checked = 0;
  for (int i = 0; i < 200; ++i) {
    const Case c = make_case(rng, pick(rng, 1, 120), pick(rng, 1, 5), pick(rng, 2, 50), pick(rng, 2, 50),
                             i % 2 ? Codes::runs : Codes::constant_rows, -1, 10);
    std::vector<std::uint8_t> out;
    ASSERT_EQ(run<rb::Default>(c, out), Status::ok);
    std::size_t tap = 0;
    for (int k = 0; k < c.h; ++k)
      for (int x = 0; x < c.w; ++x) {
        const std::uint8_t cd = c.code[static_cast<std::size_t>(k) * static_cast<std::size_t>(c.w) + static_cast<std::size_t>(x)];
        double expect = 0;
        if (cd != beeline::remap_unmapped) {
          const int n = 1 << ((cd & 3) + ((cd >> 2) & 3));
          double sum = 0;
          for (int j = 0; j < n; ++j, ++tap) {
            const RemapTap& t = c.taps[tap];
            const double fx = t.fx / 128.0, fy = t.fy / 128.0;
            const auto px = [&](int dx, int dy) {
              return double(c.raw[static_cast<std::size_t>(t.y + dy) * static_cast<std::size_t>(c.raw_stride) +
                                  static_cast<std::size_t>(t.x + dx)]);
            };
            sum += px(0, 0) * (1 - fx) * (1 - fy) + px(1, 0) * fx * (1 - fy) + px(0, 1) * (1 - fx) * fy +
                   px(1, 1) * fx * fy;
          }
          expect = std::floor(sum / n + 0.5);
        }
        ASSERT_EQ(out[static_cast<std::size_t>(k) * static_cast<std::size_t>(c.out_stride) + static_cast<std::size_t>(x)],
                  expect)
            << "case " << i << " pixel (" << x << ", " << k << ") " << c.describe();
        ++checked;
      }
  }
  EXPECT_GT(checked, 10000);
}

// The scalar backend against itself: the harness is deterministic (a sanity
// check of the comparison).
TEST(RemapSimd, ScalarIsDeterministic) { check_backend<rb::Scalar>(); }

#if BEELINE_HAVE_X86_BACKENDS
TEST(RemapSimd, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_backend<rb::Sse2>();
}

TEST(RemapSimd, Avx2MatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  check_backend<rb::Avx2>();
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
// Every NEON build targets a CPU with NEON: no run-time check.
TEST(RemapSimd, NeonMatchesScalar) { check_backend<rb::Neon>(); }
#endif

#if BEELINE_HAVE_DSP_BACKEND
// The Cortex-M DSP backend: run on the Cortex-M7 board (tests/mcu), and on
// ARMv7-A, which has the same SIMD32 instructions.
TEST(RemapSimd, DspMatchesScalar) { check_backend<rb::Dsp>(); }
#endif

// ---- Packed tables (remap/packed_table.hpp, remap_packed in remap.hpp) ----
// Every backend's remap_packed against the table's specification, remap<Scalar>
// on the table the packed one was made from: the same bytes, padding
// included. Corrupt packed tables: each backend against the scalar packed
// kernel, the same Status and bytes. The arrays are sized exactly, so a read
// past them shows under AddressSanitizer.

struct Packed {
  std::vector<std::uint8_t> log2, mask;
  std::vector<std::uint32_t> rows, offset;
  std::vector<std::uint16_t> weight;
  beeline::PackedRemapTableView view;
};

Status pack(const Case& c, Packed& p, std::ptrdiff_t stride = -1, std::size_t vectors_short = 0) {
  const std::size_t nv = beeline::remap_packed_vectors(c.view());
  const std::size_t groups =
      static_cast<std::size_t>(beeline::remap_packed_groups_per_row(c.w)) * static_cast<std::size_t>(c.h);
  const std::size_t cap = nv - std::min(nv, vectors_short);
  p.log2.assign(groups, 0xEE);
  p.mask.assign(groups, 0xEE);
  p.rows.assign(static_cast<std::size_t>(c.h) + 1, 0xEEEEEEEEu);
  p.offset.assign(std::max<std::size_t>(cap * beeline::remap_packed_lanes, 1), 0xEEEEEEEEu);
  p.weight.assign(std::max<std::size_t>(cap * beeline::remap_packed_lanes, 1), 0xEEEE);
  const beeline::PackedRemapMemory m{p.log2.data(), p.mask.data(),   groups, p.rows.data(), p.rows.size(),
                                     p.offset.data(), p.weight.data(), cap};
  return beeline::pack_remap_table(c.view(), stride >= 0 ? stride : c.raw_stride, m, &p.view);
}

template <typename Backend>
Status run_packed(const Case& c, const beeline::PackedRemapTableView& t, std::vector<std::uint8_t>& out,
                  int b0 = -2, int b1 = -2, std::ptrdiff_t raw_stride = -1) {
  out.assign(c.out_size(), 0xA5);
  const ImageView<std::uint8_t> ov(out.data(), c.w, c.h, c.out_stride);
  ImageView<const std::uint8_t> rv = c.raw_view();
  if (raw_stride >= 0) rv.stride = raw_stride;
  if (b0 == -2) return beeline::remap_packed<Backend>(t, rv, ov);
  return beeline::remap_packed_rows<Backend>(t, rv, ov, b0, b1);
}

// Packed with Backend against the table with the specification.
template <typename Backend>
void expect_packed_same(const Case& c, const std::string& what, Tally& tally, int b0 = -2, int b1 = -2) {
  Packed p;
  ASSERT_EQ(pack(c, p), Status::ok) << what << ": " << c.describe();
  ASSERT_EQ(beeline::validate_packed_remap_table(p.view), Status::ok) << what << ": " << c.describe();
  std::vector<std::uint8_t> want, got;
  const Status sw = run<rb::Scalar>(c, want, b0, b1);
  const Status sg = run_packed<Backend>(c, p.view, got, b0, b1);
  ASSERT_EQ(sg, sw) << beeline::to_string(Backend::target) << " packed " << what << ": " << c.describe();
  for (std::size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(got[i], want[i]) << beeline::to_string(Backend::target) << " packed " << what << ": " << c.describe()
                               << ", rows " << b0 << ".." << b1 << ", pixel ("
                               << i % static_cast<std::size_t>(c.out_stride) << ", "
                               << i / static_cast<std::size_t>(c.out_stride) << ")";
  ++tally.cases;
  tally.pixels += static_cast<long>(want.size());
}

template <typename Backend>
void packed_valid(std::mt19937& rng) {
  Tally tally;
  for (int w : widths())
    for (int cd = 0; cd <= 15; ++cd) {
      const Case c = make_case(rng, w, pick(rng, 1, 4), pick(rng, 2, 48), pick(rng, 2, 40), Codes::constant_rows, cd,
                               cd % 4 == 1 ? 5 : 0);
      expect_packed_same<Backend>(c, "width " + std::to_string(w) + " code " + std::to_string(cd), tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  for (int cd = 0; cd <= 16; ++cd) {
    const Case c = make_case(rng, 1, 1, 2, 2, Codes::constant_rows, cd == 16 ? beeline::remap_unmapped : cd, 0,
                             Pixels::noise, 0, 0);
    expect_packed_same<Backend>(c, "1x1 code " + std::to_string(cd), tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
  // Codes changing in runs and at every pixel: groups whose lanes take
  // different tap counts, and unmapped lanes in mapped groups.
  for (int i = 0; i < 240; ++i) {
    const Codes mode = i % 3 == 0 ? Codes::per_pixel : i % 3 == 1 ? Codes::runs : Codes::constant_rows;
    const int w = pick(rng, 0, 3) == 0 ? pick(rng, 100, 300) : pick(rng, 1, 60);
    const Case c = make_case(rng, w, pick(rng, 1, 6), pick(rng, 2, 90), pick(rng, 2, 70), mode, -1,
                             pick(rng, 0, 2) == 0 ? 0 : pick(rng, 1, 60),
                             i % 10 == 7 ? Pixels::white : i % 10 == 8 ? Pixels::black : Pixels::noise);
    expect_packed_same<Backend>(c, "mixed " + std::to_string(i), tally);
    if (::testing::Test::HasFatalFailure()) return;
    const int b0 = pick(rng, 0, c.h), b1 = pick(rng, b0, c.h);
    expect_packed_same<Backend>(c, "mixed strip " + std::to_string(i), tally, b0, b1);
    if (::testing::Test::HasFatalFailure()) return;
  }
  for (int w : {8, 9, 31, 200}) {
    expect_packed_same<Backend>(make_case(rng, w, 3, 5, 5, Codes::constant_rows, 15, 0, Pixels::white),
                                "white 64 taps", tally);
    expect_packed_same<Backend>(make_case(rng, w, 3, 5, 5, Codes::per_pixel, -1, 0, Pixels::white),
                                "white, every code", tally);
    expect_packed_same<Backend>(make_case(rng, w, 3, 1280, 960, Codes::runs, -1, 10), "1280x960", tally);
    expect_packed_same<Backend>(make_case(rng, w, 2, 70000, 3, Codes::constant_rows, -1, 0, Pixels::noise, 5),
                                "70000 wide", tally);
    expect_packed_same<Backend>(make_case(rng, w, 2, 9, 4, Codes::constant_rows, -1, 0, Pixels::noise, 70000),
                                "stride 70009", tally);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(tally.pixels, 200000);
}

// A camera table as a user makes it, up to 4 taps per axis, packed.
template <typename Backend>
void packed_camera(std::mt19937& rng) {
  beeline::RemapCamera cam;
  cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(300, 300, 639.5, 479.5, 0.02, -0.004, 0.0005, 0.0);
  cam.raw_width = 1280;
  cam.raw_height = 960;
  beeline::RemapParams prm;
  prm.max_taps_per_axis = 4;
  prm.width = 200;
  prm.height = 288;
  std::size_t n = 0;
  ASSERT_EQ(beeline::remap_table_tap_count(cam, prm, n), Status::ok);
  Case c;
  c.raw_w = cam.raw_width;
  c.raw_h = cam.raw_height;
  c.raw_stride = c.raw_w + 24;
  c.w = prm.width;
  c.h = prm.height;
  c.out_stride = c.w + 3;
  c.code.resize(static_cast<std::size_t>(c.w) * static_cast<std::size_t>(c.h));
  c.rows.resize(static_cast<std::size_t>(c.h) + 1);
  c.taps.resize(n);
  const beeline::RemapTableBuffer buf{c.code.data(), c.code.size(), c.rows.data(), c.rows.size(), c.taps.data(),
                                      c.taps.size()};
  RemapTableView v;
  ASSERT_EQ(beeline::generate_remap_table(cam, prm, buf, v), Status::ok);
  c.raw.resize(static_cast<std::size_t>(c.raw_stride) * static_cast<std::size_t>(c.raw_h - 1) + c.raw_w);
  for (auto& px : c.raw) px = static_cast<std::uint8_t>(pick(rng, 0, 255));
  Tally tally;
  expect_packed_same<Backend>(c, "camera table", tally);
  // The padding the lanes add on a generated table (one code per row but for
  // the unmapped pixels) is small: say what it is.
  const std::size_t lanes = beeline::remap_packed_vectors(c.view()) * beeline::remap_packed_lanes;
  EXPECT_LT(static_cast<double>(lanes), 1.3 * static_cast<double>(n));
  std::printf("camera table: %zu taps, %zu packed tap lanes (%.3f)\n", n, lanes,
              static_cast<double>(lanes) / static_cast<double>(n));
}

// One corruption of a packed table: Backend against the scalar packed kernel.
template <typename Backend>
void packed_corrupt(std::mt19937& rng) {
  long corrupt = 0, cases = 0;
  for (int i = 0; i < 600; ++i) {
    const int kind = i % 8;
    const Case c = make_case(rng, pick(rng, 1, 3) == 1 ? pick(rng, 1, 30) : pick(rng, 30, 220), pick(rng, 1, 5),
                             pick(rng, 2, 60), pick(rng, 2, 50), i % 2 ? Codes::runs : Codes::constant_rows, -1,
                             pick(rng, 0, 1) ? 0 : 10);
    Packed p;
    ASSERT_EQ(pack(c, p), Status::ok);
    const std::size_t lanes = p.view.vectors() * beeline::remap_packed_lanes;
    const std::size_t groups = p.log2.size();
    const auto omax = static_cast<std::uint32_t>(p.view.max_offset());
    std::ptrdiff_t stride = -1;
    Status expect = Status::table_corrupt;
    switch (kind) {
      case 0:  // an offset past the last legal one, by a little or a lot
        if (lanes == 0) continue;
        p.offset[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(lanes) - 1))] =
            pick(rng, 0, 2) == 0 ? omax + 1 : pick(rng, 0, 1) ? 0xFFFFFFFFu : 0x80000000u + omax;
        break;
      case 1:  // several
        if (lanes == 0) continue;
        for (int j = pick(rng, 2, 6); j > 0; --j)
          p.offset[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(lanes) - 1))] =
              omax + static_cast<std::uint32_t>(pick(rng, 1, 1 << 20));
        break;
      case 2:  // weights above 128: computed modulo 2^32 as the specification does
        if (lanes == 0) continue;
        for (int j = pick(rng, 1, 4); j > 0; --j) {
          std::uint16_t& w = p.weight[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(lanes) - 1))];
          w = static_cast<std::uint16_t>(pick(rng, 0, 1) ? (w & 0xFF00) | pick(rng, 129, 255)
                                                         : (w & 0x00FF) | (pick(rng, 129, 255) << 8));
        }
        expect = Status::ok;
        break;
      case 3:  // not a group code
        p.log2[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(groups) - 1))] =
            static_cast<std::uint8_t>(pick(rng, 7, 0xFE));
        break;
      case 4: {  // a group claiming other tap vectors than the row's span
        std::uint8_t& l = p.log2[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(groups) - 1))];
        const std::uint8_t was = l;
        do l = static_cast<std::uint8_t>(pick(rng, 0, 7) == 7 ? beeline::remap_packed_empty : pick(rng, 0, 6));
        while (l == was);
        expect = Status::ok;  // may cancel out across rows, or land on an empty group's zeros
        break;
      }
      case 5: {  // a row start moved
        const int k = pick(rng, 1, c.h);
        const int delta = pick(rng, 0, 1) ? pick(rng, 1, 9) : -pick(rng, 1, 9);
        const auto moved = static_cast<std::int64_t>(p.rows[static_cast<std::size_t>(k)]) + delta;
        if (moved < 0 || moved > static_cast<std::int64_t>(p.view.vectors())) continue;
        p.rows[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(moved);
        expect = Status::ok;
        break;
      }
      case 6:  // a raw view of another stride
        stride = c.raw_stride + pick(rng, 1, 5);
        expect = Status::table_mismatch;
        break;
      default:  // lane masks changed: other pixels written as zeros
        for (int j = pick(rng, 1, 5); j > 0; --j)
          p.mask[static_cast<std::size_t>(pick(rng, 0, static_cast<int>(groups) - 1))] =
              static_cast<std::uint8_t>(pick(rng, 0, 255));
        expect = Status::ok;
        break;
    }
    if (stride >= 0) {  // the raw image must hold the longer rows
      Case big = c;
      big.raw_stride = static_cast<int>(stride);
      big.raw.resize(static_cast<std::size_t>(stride) * static_cast<std::size_t>(c.raw_h - 1) + c.raw_w);
      std::vector<std::uint8_t> got;
      EXPECT_EQ(run_packed<Backend>(big, p.view, got), Status::table_mismatch);
      EXPECT_TRUE(std::all_of(got.begin(), got.end(), [](std::uint8_t b) { return b == 0xA5; }));
      ++cases;
      continue;
    }
    std::vector<std::uint8_t> want, got;
    const Status sw = run_packed<rb::Scalar>(c, p.view, want);
    const Status sg = run_packed<Backend>(c, p.view, got);
    ASSERT_EQ(sg, sw) << "packed corruption " << kind << " case " << i << ": " << c.describe();
    if (expect == Status::table_corrupt) {
      EXPECT_EQ(sw, Status::table_corrupt) << "kind " << kind << " case " << i;
    }
    ASSERT_EQ(got, want) << "packed corruption " << kind << " case " << i << ": " << c.describe();
    if (kind != 7) {  // any mask makes a table
      EXPECT_NE(beeline::validate_packed_remap_table(p.view), Status::ok) << "kind " << kind;
    }
    corrupt += sw == Status::table_corrupt;
    ++cases;
    const int b0 = pick(rng, 0, c.h), b1 = pick(rng, b0, c.h);
    ASSERT_EQ(run_packed<Backend>(c, p.view, got, b0, b1), run_packed<rb::Scalar>(c, p.view, want, b0, b1));
    ASSERT_EQ(got, want) << "packed corruption strip " << kind << " case " << i;
  }
  EXPECT_GT(corrupt, 250);
  EXPECT_GT(cases, 500);
}

template <typename Backend>
void check_packed() {
  std::mt19937 rng(4242);
  {
    SCOPED_TRACE("packed, valid tables");
    packed_valid<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("packed, camera table");
    packed_camera<Backend>(rng);
  }
  if (::testing::Test::HasFatalFailure()) return;
  {
    SCOPED_TRACE("packed, corrupt tables");
    packed_corrupt<Backend>(rng);
  }
}

// The scalar packed kernel against the table's specification: the packing
// (lane padding, repeated taps, masks) is exact.
TEST(RemapPacked, ScalarMatchesTableSpecification) { check_packed<rb::Scalar>(); }

#if BEELINE_HAVE_X86_BACKENDS
TEST(RemapPacked, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_packed<rb::Sse2>();
}
TEST(RemapPacked, Avx2MatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  check_packed<rb::Avx2>();
}

// The run-time dispatch over two backends that count their rows: with the
// choice fixed only the chosen one runs, for tables and packed tables, and
// the images equal the specification's; the automatic choice follows the CPU.
template <typename Base, int Id>
struct CountingBackend : Base {
  static inline long rows = 0;
  static bool row(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                  int k) noexcept {
    ++rows;
    return Base::row(t, raw, dst, k);
  }
  static bool packed_row(const beeline::PackedRemapTableView& t, const std::uint8_t* raw, std::uint8_t* dst,
                         int k) noexcept {
    ++rows;
    return Base::packed_row(t, raw, dst, k);
  }
};

TEST(RemapSimd, X86DispatchRunsTheChosenBackend) {
  using Wide = CountingBackend<rb::Avx2, 0>;
  using Narrow = CountingBackend<rb::Sse2, 1>;
  using Dispatch = rb::X86DispatchOf<Wide, Narrow>;
  std::mt19937 rng(41);
  const Case c = make_case(rng, 90, 30, 64, 48, Codes::runs, -1, 10);
  Packed p;
  ASSERT_EQ(pack(c, p), Status::ok);
  std::vector<std::uint8_t> want, got;
  ASSERT_EQ(run<rb::Scalar>(c, want), Status::ok);
  beeline_test::for_each_dispatch_choice([&](bool wide) {
    Wide::rows = Narrow::rows = 0;
    ASSERT_EQ(run<Dispatch>(c, got), Status::ok);
    EXPECT_TRUE(got == want) << "table: the images differ";
    ASSERT_EQ(run_packed<Dispatch>(c, p.view, got), Status::ok);
    EXPECT_TRUE(got == want) << "packed: the images differ";
    EXPECT_EQ(wide ? Narrow::rows : Wide::rows, 0) << "the other backend ran";
    EXPECT_EQ(wide ? Wide::rows : Narrow::rows, 2 * c.h);
  });
}

// The default dispatch over the real backends, each choice, on the table
// and packed suites of the SSE2 and AVX2 tests.
TEST(RemapSimd, X86DispatchMatchesScalar) {
  beeline_test::for_each_fixed_choice([] {
    check_backend<rb::X86Dispatch>();
    check_packed<rb::X86Dispatch>();
  });
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
TEST(RemapPacked, NeonMatchesScalar) { check_packed<rb::Neon>(); }
#endif

// pack_remap_table's and the kernel's refusals.
TEST(RemapPacked, BadInputIsReported) {
  std::mt19937 rng(9);
  const Case c = make_case(rng, 37, 5, 40, 30, Codes::runs, -1, 10);
  Packed p;
  EXPECT_EQ(pack(c, p, c.raw_w - 1), Status::stride_too_small);
  EXPECT_EQ(pack(c, p, -1, 1), Status::table_capacity);
  // Offsets past 2^31 - 1 (a stride that fits a 32-bit ptrdiff_t).
  EXPECT_EQ(pack(c, p, std::ptrdiff_t{0x7FFFFFFF} / (c.raw_h - 1) + 1), Status::too_large);
  EXPECT_EQ(pack(c, p, (std::ptrdiff_t{0x7FFFFFFF} - c.raw_w) / (c.raw_h - 1)), Status::ok);
  Case bad = c;
  bad.code[3] = 0x20;
  EXPECT_EQ(pack(bad, p), Status::table_corrupt);
  ASSERT_EQ(pack(c, p), Status::ok);
  const beeline::PackedRemapMemory none{};
  beeline::PackedRemapTableView v;
  EXPECT_EQ(beeline::pack_remap_table(c.view(), c.raw_stride, none, &v), Status::null_buffer);
  Packed q;
  ASSERT_EQ(pack(c, q), Status::ok);
  const beeline::PackedRemapMemory m{q.log2.data(), q.mask.data(),   q.log2.size(), q.rows.data(), q.rows.size() - 1,
                                     q.offset.data(), q.weight.data(), q.view.vectors()};
  EXPECT_EQ(beeline::pack_remap_table(c.view(), c.raw_stride, m, &v), Status::table_capacity);
  EXPECT_EQ(beeline::pack_remap_table(c.view(), c.raw_stride, m, nullptr), Status::null_buffer);

  std::vector<std::uint8_t> out;
  EXPECT_EQ(run_packed<rb::Default>(c, p.view, out, 0, c.h + 1), Status::bad_parameter);
  EXPECT_EQ(run_packed<rb::Default>(c, p.view, out, 2, 1), Status::bad_parameter);
  beeline::PackedRemapTableView nul = p.view;
  nul.offset = nullptr;
  EXPECT_EQ(run_packed<rb::Default>(c, nul, out), Status::null_buffer);
  EXPECT_EQ(beeline::validate_packed_remap_table(nul), Status::null_buffer);
  Case small = c;
  small.w = c.w - 1;  // the output of another size
  small.out_stride = small.w;
  EXPECT_EQ(run_packed<rb::Default>(small, p.view, out), Status::table_mismatch);
  EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](std::uint8_t b) { return b == 0xA5; }));
  EXPECT_EQ(beeline::validate_packed_remap_table(p.view, p.view.vectors() - 1), Status::too_large);
  p.rows[0] = 1;
  EXPECT_EQ(beeline::validate_packed_remap_table(p.view), Status::table_corrupt);
}

}  // namespace
