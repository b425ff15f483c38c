// Image files through stb: PNG round trips, PGM and PPM reading with the
// documented grey conversion, errors, and no partial output.
#ifdef BEELINE_HAVE_STB
#include "beeline/io/image_io.hpp"

#include <gtest/gtest.h>

#include "support/scratch_dir.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using beeline::io::load_grey;

class ImageIo : public beeline_test::ScratchDirTest {};

TEST_F(ImageIo, PngGreyRoundTripWithStride) {
  const int w = 13, h = 7, stride = 16;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(stride * h), 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) px[static_cast<std::size_t>(y * stride + x)] = static_cast<std::uint8_t>(x * 19 + y * 3);
  ASSERT_TRUE(beeline::io::write_png_grey(path("g.png"), {px.data(), w, h, stride}));
  const auto img = load_grey(path("g.png"));
  ASSERT_TRUE(img.ok()) << img.error;
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) EXPECT_EQ(img.view()(x, y), px[static_cast<std::size_t>(y * stride + x)]);
}

TEST_F(ImageIo, RgbPngBecomesRec601Grey) {
  const std::uint8_t rgb[] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 200, 90};
  ASSERT_TRUE(beeline::io::write_png_rgb(path("c.png"), rgb, 2, 2));
  const auto img = load_grey(path("c.png"));
  ASSERT_TRUE(img.ok()) << img.error;
  for (int i = 0; i < 4; ++i) {
    const int r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
    EXPECT_EQ(img.pixels[static_cast<std::size_t>(i)], (77 * r + 150 * g + 29 * b) >> 8) << i;
  }
}

TEST_F(ImageIo, ReadsPgmAndPpm) {
  write_raw("a.pgm", std::string("P5\n# a comment\n3 2\n255\n") + std::string("\x01\x02\x03\xfd\xfe\xff", 6));
  const auto pgm = load_grey(path("a.pgm"));
  ASSERT_TRUE(pgm.ok()) << pgm.error;
  EXPECT_EQ(pgm.width, 3);
  EXPECT_EQ(pgm.height, 2);
  EXPECT_EQ(pgm.pixels, (std::vector<std::uint8_t>{1, 2, 3, 253, 254, 255}));
  write_raw("a.ppm", std::string("P6\n2 1\n255\n") + std::string("\xff\x00\x00\x40\x80\xc0", 6));
  const auto ppm = load_grey(path("a.ppm"));
  ASSERT_TRUE(ppm.ok()) << ppm.error;
  EXPECT_EQ(ppm.pixels, (std::vector<std::uint8_t>{(77 * 255) >> 8, (77 * 0x40 + 150 * 0x80 + 29 * 0xc0) >> 8}));
}

TEST_F(ImageIo, Errors) {
  const auto missing = load_grey(path("missing.png"));
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.error.find("missing.png"), std::string::npos);
  EXPECT_TRUE(missing.pixels.empty());
  write_raw("junk.png", "this is not an image\n");
  EXPECT_FALSE(load_grey(path("junk.png")).ok());
  write_raw("cut.png", "\x89PNG\r\n\x1a\n\0\0");
  EXPECT_FALSE(load_grey(path("cut.png")).ok());

  const std::uint8_t px[4] = {};
  std::string error;
  const std::string nowhere = (dir_ / "no_such_folder" / "x.png").string();
  EXPECT_FALSE(beeline::io::write_png_grey(nowhere, {px, 2, 2}, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(fs::exists(nowhere));
  EXPECT_FALSE(beeline::io::write_png_grey(path("null.png"), {nullptr, 2, 2}, &error));
  EXPECT_FALSE(fs::exists(path("null.png")));
}

}  // namespace
#endif  // BEELINE_HAVE_STB
