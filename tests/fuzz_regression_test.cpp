// Regression tests for the bugs the fuzzers found (tests/fuzz), one each,
// with the input that found it (its corpus copy: tests/fuzz/corpus/*/regress_*).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/ranging.hpp"

#ifdef BEELINE_HAVE_STB
#include "beeline/io/image_io.hpp"
#include "support/scratch_dir.hpp"
#endif

namespace {

using beeline::Status;

#ifdef BEELINE_HAVE_STB
class FuzzRegressionImage : public beeline_test::ScratchDirTest {};

// fuzz_image_io: a PGM whose height reads as 0 ("1522\n\n\0"): stb returns a
// buffer and a 1522 x 0 size, which load_grey used to report as an image.
TEST_F(FuzzRegressionImage, PgmOfZeroHeightIsAnError) {
  const std::string bytes("P5\n# a comment\n 1522\n\n\0\x05\n\x0f", 26);
  const auto img = beeline::io::load_grey(write_raw("zero.pgm", bytes));
  EXPECT_FALSE(img.ok());
  EXPECT_NE(img.error.find("zero width or height"), std::string::npos) << img.error;
  EXPECT_EQ(img.width, 0);
  EXPECT_TRUE(img.pixels.empty());
}

// fuzz_image_io: a 16-bit colour PPM (maxval > 255). stb v2.27 made it grey
// through its 8-bit path, then read past its buffer (heap overflow under ASan).
// Now it reads as the luma, (77 R + 150 G + 29 B) >> 8, of its three channels,
// each 8-bit as the same samples in a 16-bit PGM read (stb v2.27 reads 16-bit
// PNM samples in the host's byte order: on x86 it keeps the file's second byte).
TEST_F(FuzzRegressionImage, SixteenBitColourPpmReadsAsLumaOfItsChannels) {
  const std::uint8_t rgb16[2][2][6] = {{{0xFF, 0x00, 0x00, 0x00, 0xFF, 0x00}, {0x00, 0xFF, 0x01, 0x00, 0x0A, 0xFF}},
                                       {{0x00, 0x00, 0x00, 0xFF, 0x00, 0x00}, {0xFF, 0x01, 0x00, 0xFF, 0xFF, 0xFF}}};
  std::string ppm = "P6 2 2 2556 ";
  std::string pgm[3] = {"P5 2 2 2556 ", "P5 2 2 2556 ", "P5 2 2 2556 "};
  for (const auto& row : rgb16)
    for (const auto& px : row) {
      ppm.append(reinterpret_cast<const char*>(px), 6);
      for (int ch = 0; ch < 3; ++ch) pgm[ch].append(reinterpret_cast<const char*>(px + 2 * ch), 2);
    }
  const auto img = beeline::io::load_grey(write_raw("wide.ppm", ppm));
  ASSERT_TRUE(img.ok()) << img.error;
  ASSERT_EQ(img.width, 2);
  ASSERT_EQ(img.height, 2);
  const auto r = beeline::io::load_grey(write_raw("r.pgm", pgm[0]));
  const auto g = beeline::io::load_grey(write_raw("g.pgm", pgm[1]));
  const auto b = beeline::io::load_grey(write_raw("b.pgm", pgm[2]));
  ASSERT_TRUE(r.ok() && g.ok() && b.ok());
  int nonzero = 0;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      const int expect = (77 * r.view()(x, y) + 150 * g.view()(x, y) + 29 * b.view()(x, y)) >> 8;
      EXPECT_EQ(img.view()(x, y), expect) << x << "," << y;
      nonzero += expect != 0;
    }
  EXPECT_GT(nonzero, 1);  // the check sees real values
}
// fuzz_image_io: PNM header numbers beyond int. stb v2.27 accumulates them
// in an int without a check (signed overflow, UBSan in the fuzz build); they
// are refused before stb reads them. Numbers that fit still read.
TEST_F(FuzzRegressionImage, PnmHeaderNumberBeyondIntIsRefused) {
  for (const char* header : {"P6  22 11111111111111111111120 255\n", "P5 2147483648 1 255\n", "P5 # c\n 4 1 99999999999\n"}) {
    const auto img = beeline::io::load_grey(write_raw("big.ppm", std::string(header) + std::string(16, '\x7f')));
    ASSERT_FALSE(img.ok()) << header;
    EXPECT_NE(img.error.find("PNM header: a number above 2147483647"), std::string::npos) << img.error;
  }
  const auto ok = beeline::io::load_grey(write_raw("ok.pgm", std::string("P5\n# 99999999999 in a comment\n4 1 255\n") + "abcd"));
  ASSERT_TRUE(ok.ok()) << ok.error;
  EXPECT_EQ(ok.width, 4);
  EXPECT_EQ(ok.pixels[3], 'd');
}

// fuzz_image_io: a broken PNG (two IHDR chunks) whose stb failure reason
// ended up in the error with a line break; errors are one printable line.
TEST_F(FuzzRegressionImage, UnreadablePngErrorIsOnePrintableLine) {
  static const char png[] = "\x89""PNG\x0d""\x0a""\x1a""\x0a""\x00""\x00""\x00""\x0d""IHDR\x00""\x00""\x00""\x01""\x00""\x00""\x00""\x02""\x08""\x06""\x00""\x00""\x00""\x99""\x81""\xb6""NG\x0d""\x0a""\x1a""\x0a""\x00""\x00""\x00""\x0d""IHDR\x00""\x00""\x00""\x01""\xf5""\xfb""\xcf""_\x00""\x0a""\x1e""\x03""\xf9""#6+\x9d""\x00""\x00""\x00""\x00""IEND\xae""B`\x82""";
  const auto img = beeline::io::load_grey(write_raw("broken.png", std::string(png, sizeof png - 1)));
  ASSERT_FALSE(img.ok());
  for (char c : img.error) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << img.error;
}

// fuzz_image_io: a PNG whose first IDAT chunk is empty. stb v2.27 copied it
// with memcpy into a buffer that was still a null pointer (undefined
// behaviour, UBSan in the fuzz build). Empty IDAT chunks before the data are
// now dropped before stb decodes: the image reads as without them.
TEST_F(FuzzRegressionImage, PngWithEmptyFirstIdatReadsAsWithout) {
  const int w = 5, h = 3;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w * h));
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(17 * i + 3);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(beeline::io::detail::encode_png(px.data(), w, h, 1, w, png));
  // After the signature (8) and IHDR (4 + 4 + 13 + 4): two empty IDAT chunks (CRC-32 of "IDAT": 0x35AF061E).
  const std::uint8_t empty_idat[12] = {0, 0, 0, 0, 'I', 'D', 'A', 'T', 0x35, 0xAF, 0x06, 0x1E};
  std::string bytes(png.begin(), png.begin() + 33);
  for (int k = 0; k < 2; ++k) bytes.append(reinterpret_cast<const char*>(empty_idat), 12);
  bytes.append(png.begin() + 33, png.end());
  ASSERT_EQ(bytes.substr(37, 4), "IDAT");
  const auto img = beeline::io::load_grey(write_raw("empty_idat.png", bytes));
  ASSERT_TRUE(img.ok()) << img.error;
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  EXPECT_EQ(img.pixels, px);
  // Only empty IDAT chunks: no data, an error (and no undefined behaviour).
  std::string none(png.begin(), png.begin() + 33);
  none.append(reinterpret_cast<const char*>(empty_idat), 12);
  none.append("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  EXPECT_FALSE(beeline::io::load_grey(write_raw("no_data.png", none)).ok());
  // The input the fuzzer found (its corpus copy: regress_png_empty_idat): a clean error.
  static const unsigned char found[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
      0x20, 0x03, 0x00, 0x00, 0x00, 0x02, 0x08, 0x00, 0x00, 0x00, 0x00, 0xb8, 0x1f, 0x30, 0xc6, 0x00, 0x00, 0x00,
      0x00, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x68, 0xf8, 0xa3, 0xc0, 0x25, 0x22, 0x07, 0x00, 0x08,
      0x67, 0x01, 0xbc, 0x9c, 0x67, 0x35, 0xa0, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60,
      0x82};
  const auto bad = beeline::io::load_grey(write_raw("found.png", std::string(reinterpret_cast<const char*>(found), sizeof found)));
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.error.find('\n'), std::string::npos) << bad.error;
}

// fuzz_image_io: a 31-byte run-length TGA declaring 29806 x 12554 pixels
// (input regress_tga_huge) kept stb's decoder busy past the fuzzer's 10 s.
// Images of more than max_image_pixels are refused from their header; a
// small TGA still reads.
TEST_F(FuzzRegressionImage, ImageBeyondMaxPixelsIsRefusedFromItsHeader) {
  // An 8-bit grey TGA (type 3, uncompressed, top-left origin): 18-byte header, then the pixels.
  const auto tga = [](int w, int h, const std::string& pixels) {
    std::string t(18, '\0');
    t[2] = 3;
    t[12] = static_cast<char>(w & 0xFF), t[13] = static_cast<char>(w >> 8);
    t[14] = static_cast<char>(h & 0xFF), t[15] = static_cast<char>(h >> 8);
    t[16] = 8;
    t[17] = 0x20;
    return t + pixels;
  };
  const auto small = beeline::io::load_grey(write_raw("small.tga", tga(3, 2, "abcdef")));
  ASSERT_TRUE(small.ok()) << small.error;
  EXPECT_EQ(small.width, 3);
  EXPECT_EQ(small.height, 2);
  EXPECT_EQ(std::string(small.pixels.begin(), small.pixels.end()), "abcdef");
  // 8192 x 4096 is the limit itself; one row more is refused before any pixel is read.
  static_assert(beeline::io::max_image_pixels == 8192LL * 4096LL, "the limit the test names");
  const auto big = beeline::io::load_grey(write_raw("big.tga", tga(8192, 4097, "xyz")));
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error.find("8192 x 4097 pixels: more than 33554432"), std::string::npos) << big.error;
  std::string found(31, '\0');
  const unsigned char bytes[31] = {0x27, 0x00, 0x0a, 0x23, 0x1a, 0x61, 0xcb, 0x63, 0x6f, 0x6d, 0x6d,
                                   0x65, 0x6e, 0x74, 0x0a, 0x31, 0x20, 0x32, 0x0a, 0x31, 0x0a, 0x23,
                                   0x1a, 0x61, 0xcb, 0x63, 0x6f, 0x61, 0xcb, 0x0a, 0x0f};
  for (int i = 0; i < 31; ++i) found[static_cast<std::size_t>(i)] = static_cast<char>(bytes[i]);
  const auto huge = beeline::io::load_grey(write_raw("found.tga", found));
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error.find("29806 x 12554 pixels"), std::string::npos) << huge.error;
}

#endif

// fuzz_plane_fit: a ray table out of its format (set by hand or read from
// flash without check_ray_table) was used as it was: a width beyond the
// capacity read past the arrays, and r_q14 >= 2^17 could overflow the int64
// sums. Every fit (and the gorge balance) now checks the table.
TEST(FuzzRegression, RayTableOutOfFormatIsRefusedByEveryFit) {
  constexpr int W = 8, H = 8;
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(W + 2) * H, 32);
  beeline::Ranging<double> rng;
  ASSERT_EQ(beeline::make_ranging(0.2, H, 3.5, rng), Status::ok);
  const auto all_refuse = [&](const beeline::RayTable<W, H>& rays, int w, Status expect) {
    const beeline::ImageView<const beeline::disparity_q4> dv(disp.data(), w, H);
    beeline::PlaneSums sums;
    EXPECT_EQ(beeline::accumulate_plane_sums(dv, rays, sums), expect);
    beeline::PlaneEstimate<double> e;
    EXPECT_EQ(beeline::fit_plane(dv, rays, 1.0, e), expect);
    EXPECT_EQ(beeline::fit_plane_guarded(dv, rays, 1.0, beeline::PlaneFitParams{}, e), expect);
    EXPECT_EQ(beeline::fit_plane_3d(dv, rays, rng, e), expect);
    beeline::RansacResult<double> rr;
    EXPECT_EQ(beeline::fit_plane_ransac(dv, rays, 1.0, beeline::RansacParams{}, rr), expect);
    beeline::Balance<double> bal;
    EXPECT_EQ(beeline::gorge_balance(dv, rays, rng, bal), expect);
  };
  beeline::RayTable<W, H> rays;
  rays.width = W;
  rays.height = H;
  for (int c = 0; c < W; ++c) rays.sin_q14[c] = static_cast<std::int16_t>(c * 2000 - 8000), rays.cos_q14[c] = 9000;
  for (int k = 0; k < H; ++k) rays.r_q14[k] = 1000 * (k + 1);
  {
    beeline::PlaneSums sums;
    ASSERT_EQ(beeline::accumulate_plane_sums({disp.data(), W, H}, rays, sums), Status::ok);  // in format
  }
  beeline::RayTable<W, H> wide = rays;
  wide.width = W + 2;  // beyond the capacity: the disparity map agrees, the arrays do not
  all_refuse(wide, W + 2, Status::too_large);
  beeline::RayTable<W, H> far = rays;
  far.r_q14[3] = beeline::ray_r_limit_q14;  // r = 8: outside the bounds' r < 8
  all_refuse(far, W, Status::table_corrupt);
  beeline::RayTable<W, H> steep = rays;
  steep.sin_q14[5] = -beeline::ray_one - 1;  // |sin| > 1
  all_refuse(steep, W, Status::table_corrupt);
}

}  // namespace
