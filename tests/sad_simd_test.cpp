// Every SIMD backend of the SAD matcher against the scalar backend, the
// specification, on the same inputs: bit-exact disparity maps for every window
// 3..15, widths that are not multiples of the vector lengths (3..70 and 200),
// disparity ranges 1..64 and every option (bidirectional check, uniqueness,
// texture). Each backend runs where the CPU supports it (the x86 backends are
// compiled into every x86 build and chosen at run time by the CPU's features;
// the NEON backend into every AArch64 and ARMv7-A NEON build, run under
// qemu-user in CI; the default backend of this build is checked against the
// brute-force reference by sad_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <memory>
#include <random>
#include <vector>

#include "beeline/core/dispatch.hpp"
#include "beeline/core/target.hpp"
#include "beeline/stereo/sad.hpp"

namespace {

using beeline::disparity_q4;
using beeline::ImageView;
using beeline::MatchParams;
using beeline::Status;
namespace be = beeline::sad_backend;

constexpr int max_w = 200;
constexpr int max_d = 64;

struct Pair {
  int w = 0, h = 0;
  std::vector<std::uint8_t> f, b;
};

// Image kinds, chosen to reach ties, flat minima and costs above 32767 (the
// sign bit of a 16-bit lane).
enum class Kind { noisy_shift, quantised, binary_inverted, constant };

Pair make_pair(std::mt19937& rng, int w, int h, int max_shift, Kind kind) {
  Pair p;
  p.w = w;
  p.h = h;
  const auto npx = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  p.f.resize(npx);
  p.b.resize(npx);
  std::uniform_int_distribution<int> pix(0, 255), nz(-12, 12), dd(0, std::max(0, max_shift));
  const int d0 = dd(rng), d1 = dd(rng);
  for (auto& v : p.f) v = static_cast<std::uint8_t>(pix(rng));
  auto at = [&](std::vector<std::uint8_t>& img, int c, int k) -> std::uint8_t& {
    return img[static_cast<std::size_t>(k) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c)];
  };
  switch (kind) {
    case Kind::noisy_shift:
    case Kind::quantised:
      for (int k = 0; k < h; ++k)
        for (int c = 0; c < w; ++c) {
          const int src = k - (c < w / 2 ? d0 : d1);
          const int v = (src >= 0 ? at(p.f, c, src) : pix(rng)) + nz(rng);
          at(p.b, c, k) = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
        }
      if (kind == Kind::quantised) {
        for (auto& v : p.f) v = static_cast<std::uint8_t>(v / 64 * 64);
        for (auto& v : p.b) v = static_cast<std::uint8_t>(v / 64 * 64);
      }
      break;
    case Kind::binary_inverted:
      // Mostly opposite values: window costs near 225 * 255, above 32767.
      for (auto& v : p.f) v = (pix(rng) & 1) ? 255 : 0;
      for (std::size_t i = 0; i < npx; ++i)
        p.b[i] = static_cast<std::uint8_t>(pix(rng) < 16 ? p.f[i] : 255 - p.f[i]);
      break;
    case Kind::constant:
      std::fill(p.f.begin(), p.f.end(), static_cast<std::uint8_t>(pix(rng)));
      std::fill(p.b.begin(), p.b.end(), static_cast<std::uint8_t>(pix(rng)));
      break;
  }
  return p;
}

template <typename Backend>
std::vector<disparity_q4> run(beeline::SadMatcher<max_w, max_d, Backend>& m, const Pair& p, const MatchParams& mp) {
  std::vector<disparity_q4> d(p.f.size(), 12345);
  Status s = m.configure(mp, p.w, p.h);
  EXPECT_EQ(s, Status::ok) << beeline::to_string(s);
  if (s == Status::ok) s = m.match({p.f.data(), p.w, p.h}, {p.b.data(), p.w, p.h}, {d.data(), p.w, p.h});
  EXPECT_EQ(s, Status::ok) << beeline::to_string(s);
  return d;
}

struct Case {
  int w, h;
  MatchParams p;
  Kind kind;
};

Case random_case(std::mt19937& rng, int w, int window, int num_disp, int i, int window_cols = 0) {
  Case c{};
  c.w = w;
  c.p.window = window;
  c.p.window_cols = window_cols;
  const int min_h = std::max(window, num_disp + 1);
  c.h = std::uniform_int_distribution<int>(min_h, std::max(min_h, 100))(rng);
  c.p.num_disparities = num_disp;
  c.p.lr_check = i % 4 != 3;
  c.p.lr_tolerance_q4 = std::uniform_int_distribution<int>(0, 24)(rng);
  c.p.lr_average = i % 2 == 0;
  c.p.uniqueness_percent = i % 3 == 0 ? std::uniform_int_distribution<int>(1, 30)(rng) : 0;
  c.p.texture_threshold = i % 5 == 1 ? std::uniform_int_distribution<int>(1, 60 * window * c.p.cols())(rng) : 0;
  const Kind kinds[] = {Kind::noisy_shift, Kind::noisy_shift, Kind::quantised, Kind::binary_inverted, Kind::noisy_shift,
                        Kind::quantised, Kind::constant};
  c.kind = kinds[i % 7];
  return c;
}

// Runs the cases through the scalar backend and Backend; the maps must be equal.
template <typename Backend>
void expect_same_as_scalar(const std::vector<Case>& cases, std::mt19937& rng) {
  static auto scalar = std::make_unique<beeline::SadMatcher<max_w, max_d, be::Scalar>>();
  static auto simd = std::make_unique<beeline::SadMatcher<max_w, max_d, Backend>>();
  long valid = 0, total = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const Pair pair = make_pair(rng, c.w, c.h, c.p.num_disparities - 1, c.kind);
    const auto want = run(*scalar, pair, c.p);
    const auto got = run(*simd, pair, c.p);
    for (std::size_t j = 0; j < want.size(); ++j) {
      ASSERT_EQ(got[j], want[j]) << beeline::to_string(Backend::target) << " case " << i << " pixel ("
                                 << j % static_cast<std::size_t>(c.w) << ", " << j / static_cast<std::size_t>(c.w)
                                 << ") w=" << c.w << " h=" << c.h << " window=" << c.p.window << "x" << c.p.cols()
                                 << " D=" << c.p.num_disparities << " lr=" << c.p.lr_check
                                 << " uniq=" << c.p.uniqueness_percent << " tex=" << c.p.texture_threshold
                                 << " kind=" << static_cast<int>(c.kind);
      valid += want[j] >= 0;
    }
    total += static_cast<long>(want.size());
  }
  EXPECT_GT(valid, total / 20);  // the comparison covered valid matches, not only rejections
}

// Every window with every width 3..70 and 200 it fits in.
std::vector<Case> windows_by_widths(std::mt19937& rng) {
  std::vector<Case> cases;
  std::vector<int> widths;
  for (int w = 3; w <= 70; ++w) widths.push_back(w);
  widths.push_back(max_w);
  int i = 0;
  for (int window = 3; window <= beeline::sad_max_window; window += 2)
    for (int w : widths) {
      if (w < window) continue;
      const int nd = std::uniform_int_distribution<int>(1, 40)(rng);
      cases.push_back(random_case(rng, w, window, nd, i++));
    }
  return cases;
}

// Every rectangular window (rows 3..31, columns 3..15, at most 225 pixels),
// each at an odd width and the widest.
std::vector<Case> rectangular_windows(std::mt19937& rng) {
  std::vector<Case> cases;
  int i = 0;
  for (int cols = 3; cols <= beeline::sad_max_window; cols += 2)
    for (int rows = 3; rows <= beeline::sad_max_window_rows && rows * cols <= beeline::sad_max_window_area; rows += 2) {
      if (rows == cols) continue;  // square: windows x widths
      for (int w : {cols + 2 * (rows % 7) + 1, max_w}) {
        const int nd = std::uniform_int_distribution<int>(1, 40)(rng);
        cases.push_back(random_case(rng, w, rows, nd, i++, cols));
      }
    }
  return cases;
}

// Every disparity range 1..64, at a wide and a few odd widths.
std::vector<Case> disparity_ranges(std::mt19937& rng) {
  std::vector<Case> cases;
  int i = 0;
  for (int nd = 1; nd <= max_d; ++nd)
    for (int w : {max_w, 23 + nd % 41}) {
      const int window = 3 + 2 * std::uniform_int_distribution<int>(0, 6)(rng);
      cases.push_back(random_case(rng, std::max(w, window), window, nd, i++));
    }
  return cases;
}

template <typename Backend>
void check_backend() {
  std::mt19937 rng(2024);
  {
    SCOPED_TRACE("windows x widths");
    expect_same_as_scalar<Backend>(windows_by_widths(rng), rng);
  }
  {
    SCOPED_TRACE("disparity ranges");
    expect_same_as_scalar<Backend>(disparity_ranges(rng), rng);
  }
  {
    SCOPED_TRACE("rectangular windows");
    expect_same_as_scalar<Backend>(rectangular_windows(rng), rng);
  }
}

// Backend::box_sum alone, for every tap count 1..16 (the matcher makes the
// odd ones 3..15; the others take the generic path) and every row length up
// to 90, around the vector blocks and the doubling's look-ahead: the sums it
// returns equal the direct 16-bit wrapping sums, and it reads only the row
// (in[0 .. n + taps - 2], a buffer of exactly that size: the sanitizer build
// catches a read past it).
template <typename Backend>
void expect_box_sums_exact() {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(0, 65535);
  for (int taps = 1; taps <= 16; ++taps)
    for (int n = 0; n <= 90; ++n) {
      std::vector<std::uint16_t> in(static_cast<std::size_t>(n + taps - 1));
      for (auto& v : in) v = static_cast<std::uint16_t>(value(rng));
      std::vector<std::uint16_t> out(static_cast<std::size_t>(std::max(n, 1)), 0);
      const int c = Backend::box_sum(in.data(), out.data(), taps, 0, n);
      ASSERT_GE(c, 0);
      ASSERT_LE(c, n);
      if (taps % 2 == 1 && taps >= 3 && Backend::target != beeline::Target::scalar) {
        ASSERT_GT(c, n - 8) << "taps " << taps << " n " << n;  // the vector code reaches the last whole block
      }
      for (int k = 0; k < c; ++k) {
        std::uint16_t want = 0;
        for (int j = 0; j < taps; ++j) want = static_cast<std::uint16_t>(want + in[static_cast<std::size_t>(k + j)]);
        ASSERT_EQ(out[static_cast<std::size_t>(k)], want) << "taps " << taps << " n " << n << " column " << k;
      }
    }
}

// Backend::argmin and Backend::fold alone, on arbitrary state (not only the
// states the matcher makes), against plain per-column code written from
// The ring's form of the fold (SadMatcher::rear_minimum_from_ring) on planes
// of exactly n columns each, against the minimum with the lowest d on ties
// and its neighbours at d + 1 and d - 1 (cost_none past the ends; minus is
// only read for d > 0): every dmax 0..63.
template <typename Backend>
void expect_rear_fold_exact(std::mt19937& rng, int n, bool ties) {
  std::uniform_int_distribution<int> any(0, 65535), few(0, 4);
  const std::uint16_t tie_values[5] = {0, 1, 2, 32768, 65535};
  constexpr std::uint16_t guard16 = 0xBEEF, none = 0xFFFF;
  constexpr std::uint8_t guard8 = 0xA5;
  const auto un = static_cast<std::size_t>(n);
  for (int dmax = 0; dmax < 64; ++dmax) {
    std::vector<std::unique_ptr<std::uint16_t[]>> planes;
    std::vector<const std::uint16_t*> ptr;
    for (int d = 0; d <= dmax; ++d) {
      planes.emplace_back(new std::uint16_t[un + (un == 0)]);  // exactly n columns, for ASan
      for (std::size_t k = 0; k < un; ++k)
        planes.back()[k] = ties ? tie_values[few(rng)] : static_cast<std::uint16_t>(any(rng));
      ptr.push_back(planes.back().get());
    }
    std::vector<std::uint16_t> best(un + 1, guard16), plus(un + 1, guard16), minus(un + 1, guard16);
    std::vector<std::uint8_t> bd(un + 1, guard8);
    const int c = Backend::rear_fold(ptr.data(), dmax, best.data(), plus.data(), minus.data(), bd.data(), 0, n);
    ASSERT_GE(c, 0);
    ASSERT_LE(c, n);
    if (Backend::target != beeline::Target::scalar) {
      ASSERT_GT(c, n - 16) << "n " << n;
    }
    for (std::size_t k = 0; k <= un; ++k) {
      if (static_cast<int>(k) >= c) {
        ASSERT_TRUE(best[k] == guard16 && plus[k] == guard16 && minus[k] == guard16 && bd[k] == guard8)
            << "rear_fold wrote column " << k << " past " << c;
        continue;
      }
      int want = 0;
      for (int d = 1; d <= dmax; ++d)
        if (ptr[static_cast<std::size_t>(d)][k] < ptr[static_cast<std::size_t>(want)][k]) want = d;
      const auto uw = static_cast<std::size_t>(want);
      ASSERT_EQ(bd[k], want) << "rear_fold, n " << n << " dmax " << dmax << " column " << k;
      ASSERT_EQ(best[k], ptr[uw][k]) << "rear_fold, n " << n << " dmax " << dmax << " column " << k;
      ASSERT_EQ(plus[k], want < dmax ? ptr[uw + 1][k] : none)
          << "rear_fold, n " << n << " dmax " << dmax << " column " << k;
      if (want > 0) {
        ASSERT_EQ(minus[k], ptr[uw - 1][k]) << "rear_fold, n " << n << " dmax " << dmax << " column " << k;
      }
    }
  }
}

// The fold of one plane, d = count - 1, into random state (the backends
// that keep the rear rows' running minima).
template <typename Backend>
void expect_fold_exact(std::mt19937& rng, int n, int count, bool ties) {
  std::uniform_int_distribution<int> any(0, 65535), few(0, 4), bit(0, 1), dist(0, 63);
  const std::uint16_t tie_values[5] = {0, 1, 2, 32768, 65535};
  auto cost = [&](bool t) { return t ? tie_values[few(rng)] : static_cast<std::uint16_t>(any(rng)); };
  const auto un = static_cast<std::size_t>(n);
  const int d = std::min(count - 1, 62);
  std::vector<std::uint16_t> x(un + 1), best(un + 1), plus(un + 1), minus(un + 1), prev(un + 1);
  std::vector<std::uint8_t> bd(un + 1), need(un + 1);
  for (std::size_t k = 0; k <= un; ++k) {
    x[k] = cost(ties), best[k] = cost(ties), plus[k] = cost(ties), minus[k] = cost(ties), prev[k] = cost(ties);
    bd[k] = static_cast<std::uint8_t>(dist(rng)), need[k] = static_cast<std::uint8_t>(bit(rng));
  }
  auto best2 = best, plus2 = plus, minus2 = minus, prev2 = prev;
  auto bd2 = bd, need2 = need;
  const int cf = Backend::fold(x.data(), best2.data(), plus2.data(), minus2.data(), prev2.data(), bd2.data(),
                               need2.data(), d, 0, n);
  ASSERT_GE(cf, 0);
  ASSERT_LE(cf, n);
  if (Backend::target != beeline::Target::scalar) {
    ASSERT_GT(cf, n - 16) << "n " << n;
  }
  for (std::size_t k = 0; k <= un; ++k) {
    if (static_cast<int>(k) < cf) {
      const bool lower = x[k] <= best[k];
      ASSERT_EQ(minus2[k], need[k] != 0 ? x[k] : minus[k]) << "fold, n " << n << " column " << k;
      ASSERT_EQ(plus2[k], lower ? prev[k] : plus[k]) << "fold, n " << n << " column " << k;
      ASSERT_EQ(best2[k], lower ? x[k] : best[k]) << "fold, n " << n << " column " << k;
      ASSERT_EQ(bd2[k], lower ? d : bd[k]) << "fold, n " << n << " column " << k;
      ASSERT_EQ(need2[k], lower ? 1 : 0) << "fold, n " << n << " column " << k;
      ASSERT_EQ(prev2[k], x[k]) << "fold, n " << n << " column " << k;
    } else {
      ASSERT_TRUE(best2[k] == best[k] && plus2[k] == plus[k] && minus2[k] == minus[k] && prev2[k] == prev[k] &&
                  bd2[k] == bd[k] && need2[k] == need[k])
          << "fold wrote column " << k << " past " << cf;
    }
  }
}

// sad.hpp's description: the lowest cost and the lowest d on ties; the fold's
// minus taken where the flag is set, and a new minimum at x <= best. Costs
// drawn from a few values (ties everywhere) or the whole 16-bit range, every
// row length up to 70 and a few plane counts; the columns past the one the
// backend returns are left to the scalar loop and must be untouched.
template <typename Backend>
void expect_argmin_and_fold_exact() {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> any(0, 65535), few(0, 4), bit(0, 1), dist(0, 63);
  const std::uint16_t tie_values[5] = {0, 1, 2, 32768, 65535};  // and the sign bit of a 16-bit lane
  auto cost = [&](bool ties) { return ties ? tie_values[few(rng)] : static_cast<std::uint16_t>(any(rng)); };
  constexpr std::uint16_t guard16 = 0xBEEF;
  constexpr std::uint8_t guard8 = 0xA5;
  for (int n = 0; n <= 70; ++n)
    for (int count : {1, 2, 3, 16, 64}) {
      const bool ties = (n + count) % 2 == 0;
      const auto un = static_cast<std::size_t>(n);
      std::vector<std::vector<std::uint16_t>> planes(static_cast<std::size_t>(count), std::vector<std::uint16_t>(un + 1));
      std::vector<const std::uint16_t*> ptr;
      for (auto& p : planes) {
        for (auto& v : p) v = cost(ties);
        ptr.push_back(p.data());
      }
      std::vector<std::uint16_t> best_cost(un + 1, guard16);
      std::vector<std::uint8_t> best_d(un + 1, guard8);
      const int c = Backend::argmin(ptr.data(), count, best_cost.data(), best_d.data(), 0, n);
      ASSERT_GE(c, 0);
      ASSERT_LE(c, n);
      if (Backend::target != beeline::Target::scalar) {
        ASSERT_GT(c, n - 16) << "n " << n;
      }
      for (int k = 0; k < n + 1; ++k) {
        const auto uk = static_cast<std::size_t>(k);
        if (k >= c) {
          ASSERT_EQ(best_cost[uk], guard16) << "argmin wrote column " << k << " past " << c;
          ASSERT_EQ(best_d[uk], guard8) << "argmin wrote column " << k << " past " << c;
          continue;
        }
        int want_d = 0;
        for (int d = 1; d < count; ++d)
          if (planes[static_cast<std::size_t>(d)][uk] < planes[static_cast<std::size_t>(want_d)][uk]) want_d = d;
        ASSERT_EQ(best_d[uk], want_d) << "n " << n << " count " << count << " column " << k;
        ASSERT_EQ(best_cost[uk], planes[static_cast<std::size_t>(want_d)][uk]) << "n " << n << " column " << k;
      }

      if constexpr (Backend::rear_cost_ring)
        expect_rear_fold_exact<Backend>(rng, n, ties);
      else
        expect_fold_exact<Backend>(rng, n, count, ties);
    }
}

TEST(SadSimd, DefaultBackendIsTheBuildTarget) {
  using Default = beeline::SadMatcher<max_w, max_d>::backend;
#if BEELINE_TARGET_AVX2
  EXPECT_EQ(Default::target, beeline::Target::avx2);
#elif BEELINE_X86_DISPATCH
  EXPECT_EQ(Default::target, beeline::Target::x86_dispatch);
#elif BEELINE_TARGET_SSE2
  EXPECT_EQ(Default::target, beeline::Target::sse2);
#elif BEELINE_TARGET_NEON
  EXPECT_EQ(Default::target, beeline::Target::neon);
#elif BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
  EXPECT_EQ(Default::target, beeline::Target::dsp);
#else
  EXPECT_EQ(Default::target, beeline::Target::scalar);
#endif
  RecordProperty("build_target", beeline::to_string(beeline::build_target));
  std::printf("build target %s, default SAD backend %s\n", beeline::to_string(beeline::build_target),
              beeline::to_string(Default::target));
}

// The scalar backend against itself through a second instance: the test
// harness is deterministic (a sanity check of the comparison).
TEST(SadSimd, ScalarIsDeterministic) { check_backend<be::Scalar>(); }

// The reverse minimum from the ring of cost planes against the fold into
// the rear rows, both scalar: the two layouts give the same maps.
TEST(SadSimd, CostRingMatchesFold) { check_backend<be::ScalarCostRing>(); }

#if BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
// The Cortex-M DSP backend (SIMD32: uqsub8, uadd16, usub16, sel): run on
// the boards (tests/mcu).
TEST(SadSimd, DspMatchesScalar) { check_backend<be::Dsp>(); }
TEST(SadSimd, DspBoxSumsExact) { expect_box_sums_exact<be::Dsp>(); }
TEST(SadSimd, DspArgminAndFoldExact) { expect_argmin_and_fold_exact<be::Dsp>(); }
// The same with the ring of cost planes (the firmware's): its rear_fold.
TEST(SadSimd, DspCostRingMatchesScalar) { check_backend<be::DspCostRing>(); }
TEST(SadSimd, DspCostRingArgminAndFoldExact) { expect_argmin_and_fold_exact<be::DspCostRing>(); }
#endif

#if BEELINE_HAVE_X86_BACKENDS
TEST(SadSimd, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_backend<be::Sse2>();
}

// The vector fit (float quotient) against sad_detail::subpixel_q4 (integer
// division) over the whole range of window costs, 0 .. 225 * 255, and the
// 16-bit extremes, for every input the matcher can make (c0 <= cm, cp).
// One input of the fit for lane l of case i: near a minimum, any window
// costs, 16-bit edge values, or anything; never c0 above its neighbours.
void random_fit_input(std::mt19937& rng, int i, int l, std::uint16_t& cm, std::uint16_t& c0, std::uint16_t& cp) {
  std::uniform_int_distribution<int> cost(0, 225 * 255), small(0, 64), any(0, 65535);
  static const int edge[] = {0, 1, 2, 3, 255, 32767, 32768, 32769, 57374, 57375, 65534, 65535};
  int v0, vm, vp;
  switch ((i + l) % 4) {
    case 0: v0 = cost(rng), vm = v0 + small(rng), vp = v0 + small(rng); break;  // near a minimum
    case 1: v0 = cost(rng), vm = cost(rng), vp = cost(rng); break;
    case 2: v0 = edge[static_cast<std::size_t>(i + l) % std::size(edge)], vm = any(rng), vp = any(rng); break;
    default: v0 = any(rng), vm = any(rng), vp = any(rng); break;
  }
  v0 = std::min({v0, vm, vp});  // the minimum's cost is never above its neighbours
  c0 = static_cast<std::uint16_t>(std::min(v0, 65535));
  cm = static_cast<std::uint16_t>(std::min(vm, 65535));
  cp = static_cast<std::uint16_t>(std::min(vp, 65535));
}

// A vector fit of Lanes columns, fit(cm, c0, cp, q), on `cases` random
// input sets: every lane against sad_detail::subpixel_q4.
template <int Lanes, typename Fit>
void expect_fit_matches_scalar(unsigned seed, int cases, Fit fit) {
  std::mt19937 rng(seed);
  for (int i = 0; i < cases; ++i) {
    std::uint16_t cm[Lanes], c0[Lanes], cp[Lanes], q[Lanes];
    for (int l = 0; l < Lanes; ++l) random_fit_input(rng, i, l, cm[l], c0[l], cp[l]);
    fit(cm, c0, cp, q);
    for (int l = 0; l < Lanes; ++l)
      ASSERT_EQ(static_cast<std::int16_t>(q[l]), beeline::sad_detail::subpixel_q4(cm[l], c0[l], cp[l]))
          << "lane " << l << ": " << cm[l] << " " << c0[l] << " " << cp[l];
  }
}

void sse2_subpixel(const std::uint16_t* cm, const std::uint16_t* c0, const std::uint16_t* cp, std::uint16_t* q) {
  const auto ld = [](const std::uint16_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  _mm_storeu_si128(reinterpret_cast<__m128i*>(q), be::sse2_ops::subpixel_q4(ld(cm), ld(c0), ld(cp)));
}

TEST(SadSimd, Sse2SubpixelFitMatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  expect_fit_matches_scalar<8>(99, 400000, sse2_subpixel);
}

// avx2_ops::subpixel_q4 on 16 columns (its unpacks and pack work within each
// 128-bit half), compiled for AVX2 whatever the build's target.
__attribute__((target("avx2"))) void avx2_subpixel(const std::uint16_t* cm, const std::uint16_t* c0,
                                                   const std::uint16_t* cp, std::uint16_t* q) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(q),
                      be::avx2_ops::subpixel_q4(be::avx2_ops::load32(cm), be::avx2_ops::load32(c0),
                                                be::avx2_ops::load32(cp)));
}

// As Sse2SubpixelFitMatchesScalar, 16 lanes.
TEST(SadSimd, Avx2SubpixelFitMatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  expect_fit_matches_scalar<16>(98, 200000, avx2_subpixel);
}

TEST(SadSimd, Avx2MatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  check_backend<be::Avx2>();
}

// avx512_ops::subpixel_q4 on 32 columns (two halves of 16 in float, a
// masked division where the denominator is zero), compiled for AVX-512
// whatever the build's target.
__attribute__((target("avx512f,avx512bw"))) void avx512_subpixel(const std::uint16_t* cm, const std::uint16_t* c0,
                                                                 const std::uint16_t* cp, std::uint16_t* q) {
  be::avx512_ops::store64(q, be::avx512_ops::subpixel_q4(be::avx512_ops::load64(cm), be::avx512_ops::load64(c0),
                                                         be::avx512_ops::load64(cp)));
}

// As Sse2SubpixelFitMatchesScalar, 32 lanes.
TEST(SadSimd, Avx512SubpixelFitMatchesScalar) {
  if (!beeline::cpu_has_avx512()) GTEST_SKIP() << "no AVX-512BW on this CPU";
  expect_fit_matches_scalar<32>(97, 100000, avx512_subpixel);
}

TEST(SadSimd, Avx512MatchesScalar) {
  if (!beeline::cpu_has_avx512()) GTEST_SKIP() << "no AVX-512BW on this CPU";
  check_backend<be::Avx512>();
}

TEST(SadSimd, Sse2BoxSumsExact) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  expect_box_sums_exact<be::Sse2>();
}

TEST(SadSimd, Avx2BoxSumsExact) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  expect_box_sums_exact<be::Avx2>();
}

TEST(SadSimd, Avx512BoxSumsExact) {
  if (!beeline::cpu_has_avx512()) GTEST_SKIP() << "no AVX-512BW on this CPU";
  expect_box_sums_exact<be::Avx512>();
}

TEST(SadSimd, Sse2ArgminAndFoldExact) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  expect_argmin_and_fold_exact<be::Sse2>();
}

TEST(SadSimd, Avx2ArgminAndFoldExact) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  expect_argmin_and_fold_exact<be::Avx2>();
}

TEST(SadSimd, Avx512ArgminAndFoldExact) {
  if (!beeline::cpu_has_avx512()) GTEST_SKIP() << "no AVX-512BW on this CPU";
  expect_argmin_and_fold_exact<be::Avx512>();
}

// The run-time dispatch over two backends that count their calls (each
// function's, summed): with the choice fixed, only the chosen one runs, and
// the maps equal the scalar code's; the automatic choice follows the CPU.
template <typename Base, int Id>
struct CountingBackend : Base {
  static inline long calls = 0;
  template <typename... A> static int accumulate_absdiff(A... a) noexcept {
    return ++calls, Base::accumulate_absdiff(a...);
  }
  template <typename... A> static int slide_absdiff(A... a) noexcept { return ++calls, Base::slide_absdiff(a...); }
  template <typename... A> static int box_sum(A... a) noexcept { return ++calls, Base::box_sum(a...); }
  template <typename... A> static int argmin(A... a) noexcept { return ++calls, Base::argmin(a...); }
  template <typename... A> static int rear_fold(A... a) noexcept { return ++calls, Base::rear_fold(a...); }
  template <typename... A> static int decide_front(A... a) noexcept { return ++calls, Base::decide_front(a...); }
  template <typename... A> static int decide_rear(A... a) noexcept { return ++calls, Base::decide_rear(a...); }
  template <typename... A> static int check(A... a) noexcept { return ++calls, Base::check(a...); }
};

TEST(SadSimd, X86DispatchRunsTheChosenBackend) {
  using Widest = CountingBackend<be::Avx512, 0>;
  using Wide = CountingBackend<be::Avx2, 1>;
  using Narrow = CountingBackend<be::Sse2, 2>;
  using Dispatch = be::X86DispatchOf<Widest, Wide, Narrow>;
  static auto scalar = std::make_unique<beeline::SadMatcher<max_w, max_d, be::Scalar>>();
  static auto dispatch = std::make_unique<beeline::SadMatcher<max_w, max_d, Dispatch>>();
  std::mt19937 rng(31);
  // Every hook: the bidirectional check, and texture for the texture column sums.
  MatchParams mp;
  mp.num_disparities = 16;
  mp.texture_threshold = 100;
  const Pair pair = make_pair(rng, 70, 60, 12, Kind::noisy_shift);
  const auto want = run(*scalar, pair, mp);
  const bool avx2 = beeline::cpu_has_avx2(), avx512 = beeline::cpu_has_avx512();
  const beeline::Target automatic = avx512 ? beeline::Target::avx512
                                    : avx2 ? beeline::Target::avx2
                                           : beeline::Target::sse2;
  const beeline::Target choices[] = {beeline::Target::sse2, beeline::Target::avx2, beeline::Target::avx512,
                                     beeline::Target::x86_dispatch};
  for (const beeline::Target t : choices) {
    SCOPED_TRACE(beeline::to_string(t));
    if ((t == beeline::Target::avx2 && !avx2) || (t == beeline::Target::avx512 && !avx512)) {
      const beeline::Target before = beeline::x86_dispatch_choice();
      EXPECT_EQ(beeline::set_x86_dispatch(t), Status::bad_parameter);
      EXPECT_EQ(beeline::x86_dispatch_choice(), before) << "a refused choice must change nothing";
      continue;
    }
    ASSERT_EQ(beeline::set_x86_dispatch(t), Status::ok);
    const beeline::Target ran = t == beeline::Target::x86_dispatch ? automatic : t;
    EXPECT_EQ(beeline::x86_dispatch_choice(), ran);
    Widest::calls = Wide::calls = Narrow::calls = 0;
    EXPECT_TRUE(run(*dispatch, pair, mp) == want) << "the maps differ";
    const long chosen = ran == beeline::Target::avx512 ? Widest::calls
                        : ran == beeline::Target::avx2 ? Wide::calls
                                                       : Narrow::calls;
    EXPECT_EQ(Widest::calls + Wide::calls + Narrow::calls, chosen) << "another backend ran";
    // At least the column sums, box sums, argmin, decisions and fold of every row.
    EXPECT_GE(chosen, 60 * 5);
  }
  EXPECT_EQ(beeline::set_x86_dispatch(beeline::Target::neon), Status::bad_parameter);
  EXPECT_EQ(beeline::set_x86_dispatch(beeline::Target::scalar), Status::bad_parameter);
  EXPECT_EQ(beeline::set_x86_dispatch(beeline::Target::x86_dispatch), Status::ok);
}

// The default dispatch over the real backends, each choice, on the whole
// case list of the SSE2 and AVX2 tests' first part.
TEST(SadSimd, X86DispatchMatchesScalar) {
  for (const beeline::Target t : {beeline::Target::sse2, beeline::Target::avx2, beeline::Target::avx512}) {
    if (beeline::set_x86_dispatch(t) != Status::ok) continue;  // not on this CPU
    SCOPED_TRACE(beeline::to_string(t));
    std::mt19937 rng(7);
    expect_same_as_scalar<be::X86Dispatch>(windows_by_widths(rng), rng);
  }
  beeline::set_x86_dispatch(beeline::Target::x86_dispatch);
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
// Every NEON build targets a CPU with NEON: no run-time check.
TEST(SadSimd, NeonMatchesScalar) { check_backend<be::Neon>(); }

TEST(SadSimd, NeonBoxSumsExact) { expect_box_sums_exact<be::Neon>(); }

TEST(SadSimd, NeonArgminAndFoldExact) { expect_argmin_and_fold_exact<be::Neon>(); }

// As Sse2SubpixelFitMatchesScalar: the exact quotient (a float division on
// AArch64, a corrected reciprocal estimate on ARMv7) against the integer one.
TEST(SadSimd, NeonSubpixelFitMatchesScalar) {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> cost(0, 225 * 255), small(0, 64), any(0, 65535);
  std::vector<int> edge = {0, 1, 2, 3, 255, 32767, 32768, 32769, 57374, 57375, 65534, 65535};
  for (int i = 0; i < 400000; ++i) {
    std::uint16_t cm[8], c0[8], cp[8];
    std::int16_t q[8];
    for (int l = 0; l < 8; ++l) {
      int v0, vm, vp;
      switch ((i + l) % 5) {
        case 0: v0 = cost(rng), vm = v0 + small(rng), vp = v0 + small(rng); break;  // near a minimum
        case 1: v0 = cost(rng), vm = cost(rng), vp = cost(rng); break;
        case 2: v0 = edge[static_cast<std::size_t>(i) % edge.size()], vm = any(rng), vp = any(rng); break;
        case 3: v0 = any(rng), vm = v0 + small(rng), vp = vm + small(rng) % 2; break;  // near half-way roundings
        default: v0 = any(rng), vm = any(rng), vp = any(rng); break;
      }
      v0 = std::min({v0, vm, vp});  // the minimum's cost is never above its neighbours
      c0[l] = static_cast<std::uint16_t>(std::min(v0, 65535));
      cm[l] = static_cast<std::uint16_t>(std::min(vm, 65535));
      cp[l] = static_cast<std::uint16_t>(std::min(vp, 65535));
    }
    vst1q_s16(q, be::neon_ops::subpixel_q4(vld1q_u16(cm), vld1q_u16(c0), vld1q_u16(cp)));
    for (int l = 0; l < 8; ++l)
      ASSERT_EQ(q[l], beeline::sad_detail::subpixel_q4(cm[l], c0[l], cp[l])) << cm[l] << " " << c0[l] << " " << cp[l];
  }
}

// Every (h, a) pair of the fit's quotient, a <= h: (32 a + 2 h) / (4 h) for
// h up to 65535 (the quotient's only inputs), exhaustively for h < 2048 and
// on a stride above.
TEST(SadSimd, NeonSubpixelQuotientExhaustive) {
  long checked = 0;
  for (int h = 1; h <= 65535; h += h < 2048 ? 1 : 97) {
    for (int a0 = 0; a0 <= h; a0 += 8 * (1 + h / 2048)) {
      std::uint16_t cm[8], c0[8], cp[8];
      std::int16_t q[8];
      for (int l = 0; l < 8; ++l) {
        const int a = std::min(a0 + l, h);
        c0[l] = 0;
        cm[l] = static_cast<std::uint16_t>(h);
        cp[l] = static_cast<std::uint16_t>(h - a);
      }
      vst1q_s16(q, be::neon_ops::subpixel_q4(vld1q_u16(cm), vld1q_u16(c0), vld1q_u16(cp)));
      for (int l = 0; l < 8; ++l)
        ASSERT_EQ(q[l], beeline::sad_detail::subpixel_q4(cm[l], c0[l], cp[l])) << cm[l] << " " << c0[l] << " " << cp[l];
      checked += 8;
    }
  }
  EXPECT_GT(checked, 1000000);
}
#endif

}  // namespace
