// Regression guard for the matcher's accuracy on real pairs: Middlebury
// tsukuba, venus, teddy, cones (and KITTI 2012 frame 70 at half resolution),
// window 9, through exactly the `beeline match --axis x` pipeline
// (stereo_eval.hpp). Each figure must stay no worse than the value measured
// when the test was written, plus a small margin. The data are read from
// BEELINE_DATA_DIR (compile definition; the environment variable of the same
// name overrides it); they are never copied into the repository.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stereo_eval.hpp"

namespace {

#ifndef BEELINE_DATA_DIR
#define BEELINE_DATA_DIR ""
#endif

std::string data_dir() {
  const char* env = std::getenv("BEELINE_DATA_DIR");
  return (env && *env) ? std::string(env) : std::string(BEELINE_DATA_DIR);
}

constexpr int window = 9;
constexpr double margin_pp = 1.0;    // percentage points, bad rates and density
constexpr double margin_rms = 0.10;  // px

// Measured with this pipeline (window 9, d range from the data README, the
// default Scharr prefilter, minima at a truncated search dropped) when the
// test was written; bad-1.0 in %, on the pixels with an estimate.
struct Baseline {
  const char* set;
  double bad_nonocc, bad_all, bad_disc, rms_nonocc;  // no LR check
  double lr_density, lr_bad_nonocc;                  // LR check, tolerance 1 px, over nonocc
};
constexpr Baseline baselines[] = {
    {"tsukuba", 10.80, 12.62, 30.44, 1.70, 93.44, 6.48},
    {"venus", 6.69, 8.07, 42.77, 1.82, 94.78, 3.36},
    {"teddy", 15.72, 22.43, 40.75, 5.87, 87.23, 9.27},
    {"cones", 11.46, 19.63, 33.80, 5.38, 87.76, 4.78},
};

// Test names and failure messages show the set, not the struct's bytes.
void PrintTo(const Baseline& b, std::ostream* os) { *os << b.set; }

struct SetResult {
  std::string error;
  beeline_eval::Scores plain, lr;
};

// Each set is loaded and matched once, for all the tests that read it.
const SetResult& result(const std::string& name) {
  static std::map<std::string, SetResult> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  SetResult& r = cache[name];
  const beeline_eval::SetInfo* info = beeline_eval::find_set(name);
  if (!info) {
    r.error = "unknown set " + name;
    return r;
  }
  const beeline_eval::Dataset ds = beeline_eval::load_middlebury(data_dir(), *info);
  if (!ds.ok()) {
    r.error = ds.error;
    return r;
  }
  const beeline_eval::RunResult plain = beeline_eval::run_beeline(ds, window, false);
  const beeline_eval::RunResult lr = beeline_eval::run_beeline(ds, window, true);
  if (plain.status != beeline::Status::ok || lr.status != beeline::Status::ok) {
    r.error = std::string("matcher: ") + beeline::to_string(plain.status) + " / " + beeline::to_string(lr.status);
    return r;
  }
  r.plain = beeline_eval::score(plain.disparity, ds);
  r.lr = beeline_eval::score(lr.disparity, ds);
  const beeline_eval::Score& a = r.plain.region[beeline_eval::nonocc];
  const beeline_eval::Score& b = r.lr.region[beeline_eval::nonocc];
  std::printf("[ measured ] %s: no LR bad-1 nonocc %.2f all %.2f disc %.2f rms %.2f density %.2f; "
              "LR density %.2f bad-1 kept %.2f rms %.2f\n",
              name.c_str(), a.bad_kept(), r.plain.region[beeline_eval::all].bad_kept(),
              r.plain.region[beeline_eval::disc].bad_kept(), a.rms(), a.density(), b.density(), b.bad_kept(), b.rms());
  return r;
}

class Middlebury : public ::testing::TestWithParam<Baseline> {};

TEST_P(Middlebury, NoWorseThanBaselineWithoutCheck) {
  const Baseline& base = GetParam();
  const SetResult& r = result(base.set);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_LE(r.plain.region[beeline_eval::nonocc].bad_kept(), base.bad_nonocc + margin_pp);
  EXPECT_LE(r.plain.region[beeline_eval::all].bad_kept(), base.bad_all + margin_pp);
  EXPECT_LE(r.plain.region[beeline_eval::disc].bad_kept(), base.bad_disc + margin_pp);
  EXPECT_LE(r.plain.region[beeline_eval::nonocc].rms(), base.rms_nonocc + margin_rms);
}

TEST_P(Middlebury, NoWorseThanBaselineWithCheck) {
  const Baseline& base = GetParam();
  const SetResult& r = result(base.set);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_GE(r.lr.region[beeline_eval::nonocc].density(), base.lr_density - margin_pp);
  EXPECT_LE(r.lr.region[beeline_eval::nonocc].bad_kept(), base.lr_bad_nonocc + margin_pp);
}

// The check removes pixels, and the ones it removes are mostly wrong.
TEST_P(Middlebury, CheckTradesDensityForAccuracy) {
  const SetResult& r = result(GetParam().set);
  ASSERT_TRUE(r.error.empty()) << r.error;
  for (int g = 0; g < beeline_eval::region_count; ++g) {
    SCOPED_TRACE(beeline_eval::region_name(g));
    const beeline_eval::Score& a = r.plain.region[g];
    const beeline_eval::Score& b = r.lr.region[g];
    EXPECT_GT(a.scored, 0u);
    EXPECT_EQ(a.scored, b.scored);
    EXPECT_LT(b.density(), a.density());
    EXPECT_LT(b.bad_kept(), a.bad_kept());
    EXPECT_LT(b.rms(), a.rms());
    // Every pixel the check keeps had the same estimate without it.
    EXPECT_LE(b.valid, a.valid);
  }
  // Outside the 4-px window border, the plain matcher gives every pixel an estimate.
  EXPECT_GT(r.plain.region[beeline_eval::nonocc].density(), 95.0);
}

INSTANTIATE_TEST_SUITE_P(Window9, Middlebury, ::testing::ValuesIn(baselines),
                         [](const ::testing::TestParamInfo<Baseline>& p) { return std::string(p.param.set); });

// The axis-x frame (transpose + mirror) and back, on a synthetic pair with a
// known integer shift: right(x, y) = left(x + s, y), so left x matches right
// x - s. Guards the sign and the orientation of the mapping the scores rely on.
TEST(MatchingFrame, KnownShiftComesBackInTheLeftFrame) {
  constexpr int w = 96, h = 40, s = 7, n = 16;
  std::vector<std::uint8_t> texture(static_cast<std::size_t>(w + s) * h);
  std::uint32_t state = 12345u;
  for (auto& v : texture) {
    state = state * 1664525u + 1013904223u;
    v = static_cast<std::uint8_t>(state >> 24);
  }
  std::vector<std::uint8_t> left(static_cast<std::size_t>(w) * h), right(left.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t t = static_cast<std::size_t>(y) * (w + s);
      left[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] = texture[t + static_cast<std::size_t>(x)];
      right[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)] = texture[t + static_cast<std::size_t>(x + s)];
    }
  }
  // left(x) = T(x), right(x) = T(x + s): left x matches right x - s.
  const beeline_eval::RunResult r =
      beeline_eval::run_beeline({left.data(), w, h}, {right.data(), w, h}, n, window, true);
  ASSERT_EQ(r.status, beeline::Status::ok);
  ASSERT_EQ(r.disparity.size(), left.size());
  int checked = 0;
  for (int y = window / 2; y < h - window / 2; ++y) {
    for (int x = n + window; x < w - window; ++x) {
      const float d = r.disparity[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)];
      ASSERT_TRUE(std::isfinite(d)) << "x " << x << " y " << y;
      EXPECT_NEAR(d, static_cast<float>(s), 0.25f) << "x " << x << " y " << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// KITTI 2012 frame 70, matched at half resolution (the full range, 0..255
// px, exceeds the matcher's 64 disparities; at half resolution d 0..63
// covers the whole disp_noc range). Out-Noc = % of disp_noc pixels with an
// error above 3 px (full-resolution px), on the pixels with an estimate.
TEST(Kitti2012, HalfResolutionOutNocIsSane) {
  const beeline_eval::Kitti k = beeline_eval::load_kitti(data_dir());
  ASSERT_TRUE(k.ok()) << k.error;
  ASSERT_EQ(k.width, 1241);
  ASSERT_EQ(k.height, 376);
  const beeline_eval::RunResult plain = beeline_eval::run_beeline_kitti_half(k, window, false);
  const beeline_eval::RunResult lr = beeline_eval::run_beeline_kitti_half(k, window, true);
  ASSERT_EQ(plain.status, beeline::Status::ok);
  ASSERT_EQ(lr.status, beeline::Status::ok);
  const beeline_eval::KittiScores a = beeline_eval::score_kitti(plain.disparity, k);
  const beeline_eval::KittiScores b = beeline_eval::score_kitti(lr.disparity, k);
  std::printf("[ measured ] kitti half-res: no LR density %.2f Out-Noc %.2f Out-All %.2f; "
              "LR density %.2f Out-Noc %.2f Out-All %.2f\n",
              a.noc.density(), a.noc.bad_kept(), a.occ.bad_kept(), b.noc.density(), b.noc.bad_kept(),
              b.occ.bad_kept());
  EXPECT_GT(a.noc.scored, 100000u);  // 28.8 % of 1241 x 376 px have GT
  // Measured: no LR 14.79 % (density 97.77 %), LR 5.98 % (density 84.47 %).
  EXPECT_LE(a.noc.bad_kept(), 14.79 + margin_pp);
  EXPECT_GE(b.noc.density(), 84.47 - margin_pp);
  EXPECT_LE(b.noc.bad_kept(), 5.98 + margin_pp);
  EXPECT_LT(b.noc.density(), a.noc.density());
  EXPECT_LT(b.noc.bad_kept(), a.noc.bad_kept());
}

}  // namespace
