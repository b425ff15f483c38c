// PFM: exact bytes, bottom-to-top rows, round trips with NaN and inf, both
// byte orders on reading, every malformed file, and no partial output.
#include "beeline/io/pfm.hpp"

#include <gtest/gtest.h>

#include "support/scratch_dir.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using beeline::io::read_pfm;
using beeline::io::write_pfm;

class Pfm : public beeline_test::ScratchDirTest {};

std::string le_float(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, 4);
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((b >> (8 * i)) & 0xFF);
  return s;
}

TEST_F(Pfm, ExactBytesBottomRowFirst) {
  const float px[] = {1.0f, 2.0f, 3.0f,   // top row
                      4.0f, 5.0f, 6.0f};  // bottom row
  ASSERT_TRUE(write_pfm(path("a.pfm"), 3, 2, px));
  const std::string expected = "Pf\n3 2\n-1\n" + le_float(4) + le_float(5) + le_float(6) + le_float(1) +
                               le_float(2) + le_float(3);
  EXPECT_EQ(read_raw("a.pfm"), expected);
  EXPECT_EQ(files(), 1u);  // no temporary file left behind
}

TEST_F(Pfm, RoundTripWithSpecialValuesAndStride) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const int w = 7, h = 5, stride = 9;
  std::vector<float> px(static_cast<std::size_t>(stride * h), -99.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) px[static_cast<std::size_t>(y * stride + x)] = 0.0625f * static_cast<float>(x * 10 + y) - 1.0f;
  px[0] = nan;
  px[3] = inf;
  px[static_cast<std::size_t>(stride + 1)] = -inf;
  px[static_cast<std::size_t>(2 * stride + 2)] = std::numeric_limits<float>::denorm_min();
  ASSERT_TRUE(write_pfm(path("b.pfm"), beeline::ImageView<const float>(px.data(), w, h, stride)));
  const beeline::io::PfmImage img = read_pfm(path("b.pfm"));
  ASSERT_TRUE(img.ok()) << img.error;
  ASSERT_EQ(img.width, w);
  ASSERT_EQ(img.height, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float e = px[static_cast<std::size_t>(y * stride + x)], v = img.at(x, y);
      if (std::isnan(e))
        EXPECT_TRUE(std::isnan(v));
      else
        EXPECT_EQ(std::memcmp(&e, &v, 4), 0) << x << "," << y;
    }
  }
}

TEST_F(Pfm, ReadsBigEndianAndLooseWhitespace) {
  std::string be;
  for (float v : {1.5f, -2.0f}) {
    const std::string le = le_float(v);
    be += std::string(le.rbegin(), le.rend());
  }
  write_raw("be.pfm", "Pf\n2  1\n1.0\n" + be);
  const auto img = read_pfm(path("be.pfm"));
  ASSERT_TRUE(img.ok()) << img.error;
  EXPECT_EQ(img.at(0, 0), 1.5f);
  EXPECT_EQ(img.at(1, 0), -2.0f);
  write_raw("le.pfm", "Pf 1 2 -0.5\n" + le_float(7) + le_float(8));  // bottom row (8) first in the file
  const auto img2 = read_pfm(path("le.pfm"));
  ASSERT_TRUE(img2.ok()) << img2.error;
  EXPECT_EQ(img2.at(0, 0), 8.0f);
  EXPECT_EQ(img2.at(0, 1), 7.0f);
}

TEST_F(Pfm, MalformedFiles) {
  const std::string four = le_float(1) + le_float(2) + le_float(3) + le_float(4);
  EXPECT_FALSE(read_pfm(path("missing.pfm")).ok());
  const struct {
    const char* name;
    std::string bytes;
  } cases[] = {
      {"empty", ""},
      {"magic", "P5\n2 2\n255\n" + four},
      {"colour", "PF\n2 2\n-1\n" + four + four + four},
      {"width", "Pf\n-2 2\n-1\n" + four},
      {"zero", "Pf\n0 2\n-1\n"},
      {"letters", "Pf\n2x 2\n-1\n" + four},
      {"scale0", "Pf\n2 2\n0\n" + four},
      {"scale", "Pf\n2 2\nabc\n" + four},
      {"header", "Pf\n2 2\n-1"},
      {"short", "Pf\n2 2\n-1\n" + four.substr(0, 15)},
      {"long", "Pf\n2 2\n-1\n" + four + "x"},
  };
  for (const auto& c : cases) {
    write_raw(c.name, c.bytes);
    const auto img = read_pfm(path(c.name));
    EXPECT_FALSE(img.ok()) << c.name;
    EXPECT_NE(img.error.find(path(c.name)), std::string::npos) << img.error;
    EXPECT_EQ(img.error.find('\n'), std::string::npos);
    EXPECT_TRUE(img.pixels.empty());
  }
}

TEST_F(Pfm, FailedWriteLeavesNoFile) {
  const float px[4] = {};
  std::string error;
  const std::string missing = (dir_ / "no_such_folder" / "x.pfm").string();
  EXPECT_FALSE(write_pfm(missing, 2, 2, px, &error));
  EXPECT_FALSE(error.empty());
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_FALSE(write_pfm(path("null.pfm"), 2, 2, nullptr, &error));
  EXPECT_FALSE(write_pfm(path("zero.pfm"), 0, 2, px, &error));
  EXPECT_EQ(files(), 0u);
}

TEST_F(Pfm, OverwritesAtomically) {
  const float a[1] = {1.0f}, b[4] = {2.0f, 3.0f, 4.0f, 5.0f};
  ASSERT_TRUE(write_pfm(path("o.pfm"), 1, 1, a));
  ASSERT_TRUE(write_pfm(path("o.pfm"), 2, 2, b));
  const auto img = read_pfm(path("o.pfm"));
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img.width, 2);
  EXPECT_EQ(img.at(1, 1), 5.0f);
  EXPECT_EQ(files(), 1u);
}

TEST_F(Pfm, StageThenCommit) {
  // Staged files are invisible under the final name until committed.
  std::string tmp, error;
  ASSERT_TRUE(beeline::io::stage_file(path("s.bin"), "abc", 3, tmp, &error)) << error;
  EXPECT_FALSE(fs::exists(path("s.bin")));
  EXPECT_TRUE(fs::exists(tmp));
  EXPECT_EQ(fs::path(tmp).parent_path(), dir_);
  ASSERT_TRUE(beeline::io::commit_file(tmp, path("s.bin"), &error)) << error;
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(read_raw("s.bin"), "abc");
  // A commit that cannot happen removes the staged file.
  ASSERT_TRUE(beeline::io::stage_file(path("t.bin"), "x", 1, tmp, &error));
  EXPECT_FALSE(beeline::io::commit_file(tmp, (dir_ / "none" / "t.bin").string(), &error));
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(files(), 1u);
}

}  // namespace
