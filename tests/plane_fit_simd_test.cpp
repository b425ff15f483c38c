// The plane fit accumulation pass's SIMD backends (geometry/plane_fit_sse2.hpp,
// plane_fit_avx2.hpp and its run-time dispatch, plane_fit_neon.hpp,
// plane_fit_dsp.hpp) against the scalar specification
// (plane_detail::accumulate in geometry/plane_fit.hpp): all 13 integer sums
// equal, for every width 1 to 70 and 100 to 140, 200 and a 4096-wide row,
// heights 1 to 4 and 288, random disparities with random invalid pixels, the
// extremes (d = 32767 everywhere, |sin|, |cos| = 2^14 of either sign, all
// invalid, all valid), padded strides whose padding holds valid-looking
// values, the predicted (guarded) selection on random hypotheses, and the row
// kernels alone on arrays allocated to exactly the width (no element past it
// is read: AddressSanitizer would say). Independently of the backends, the
// scalar sums are checked against a direct per-pixel int64 reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beeline/geometry/plane_fit.hpp"
#include "beeline/sim/texture.hpp"  // SplitMix64
#include "support/x86_dispatch.hpp"

namespace {

using beeline::disparity_q4;
using beeline::ImageView;
using beeline::PlaneSums;
using beeline::Status;
namespace pb = beeline::plane_fit_backend;

constexpr int MaxW = 4096, MaxH = 288;
using Rays = beeline::RayTable<MaxW, MaxH>;

enum class Content { random, sparse, all_valid, all_invalid, max_d };
enum class Table { random, extreme_signs, plus_plus, plus_minus };

std::int32_t uniform(beeline::sim::SplitMix64& rng, std::int32_t lo, std::int32_t hi) {  // [lo, hi]
  return lo + static_cast<std::int32_t>(rng.next() % static_cast<std::uint64_t>(hi - lo + 1));
}

disparity_q4 pixel(beeline::sim::SplitMix64& rng, Content c) {
  const auto invalid = [&] {  // -1 (the border code), -32768, or any negative value
    const std::uint64_t r = rng.next() % 3;
    return static_cast<disparity_q4>(r == 0 ? -1 : (r == 1 ? -32768 : uniform(rng, -32768, -1)));
  };
  const auto valid = [&] {  // 0 and 32767 often, else uniform
    const std::uint64_t r = rng.next() % 8;
    return static_cast<disparity_q4>(r == 0 ? 0 : (r == 1 ? 32767 : uniform(rng, 0, 32767)));
  };
  switch (c) {
    case Content::random: return rng.next() % 10 < 3 ? invalid() : valid();
    case Content::sparse: return rng.next() % 10 < 9 ? invalid() : valid();
    case Content::all_valid: return valid();
    case Content::all_invalid: return invalid();
    case Content::max_d: return 32767;
  }
  return 0;
}

void fill_table(Rays& t, int w, int h, Table kind, std::uint64_t seed) {
  beeline::sim::SplitMix64 rng(seed);
  t.width = w;
  t.height = h;
  for (int k = 0; k < h; ++k)
    t.r_q14[k] = kind == Table::random ? uniform(rng, 0, beeline::ray_r_limit_q14 - 1) : beeline::ray_r_limit_q14 - 1;
  for (int c = 0; c < w; ++c) {
    const auto pm = [&] { return static_cast<std::int16_t>(rng.next() & 1 ? 16384 : -16384); };
    switch (kind) {
      case Table::random:
        t.sin_q14[c] = static_cast<std::int16_t>(uniform(rng, -16384, 16384));
        t.cos_q14[c] = static_cast<std::int16_t>(uniform(rng, -16384, 16384));
        break;
      case Table::extreme_signs:
        t.sin_q14[c] = pm();
        t.cos_q14[c] = pm();
        break;
      case Table::plus_plus: t.sin_q14[c] = t.cos_q14[c] = 16384; break;
      case Table::plus_minus:
        t.sin_q14[c] = 16384;
        t.cos_q14[c] = -16384;
        break;
    }
  }
}

// A w x h map at the given stride; the padding holds valid disparities, which
// a kernel reading past the width would add.
std::vector<disparity_q4> make_map(int w, int h, int stride, Content c, std::uint64_t seed) {
  std::vector<disparity_q4> m(static_cast<std::size_t>(stride) * static_cast<std::size_t>(h), 12345);
  beeline::sim::SplitMix64 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m[static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) + static_cast<std::size_t>(x)] = pixel(rng, c);
  return m;
}

::testing::AssertionResult same(const PlaneSums& a, const PlaneSums& b) {
  const std::int64_t pa[13] = {a.n, a.d_sum, a.dd, a.a_rr, a.a_rs, a.a_rc, a.a_ss, a.a_sc, a.a_cc, a.b_r, a.b_s, a.b_c, 0};
  const std::int64_t pb_[13] = {b.n, b.d_sum, b.dd, b.a_rr, b.a_rs, b.a_rc, b.a_ss, b.a_sc, b.a_cc, b.b_r, b.b_s, b.b_c, 0};
  const char* names[12] = {"n", "d_sum", "dd", "a_rr", "a_rs", "a_rc", "a_ss", "a_sc", "a_cc", "b_r", "b_s", "b_c"};
  for (int i = 0; i < 12; ++i)
    if (pa[i] != pb_[i])
      return ::testing::AssertionFailure() << names[i] << ": " << pa[i] << " vs " << pb_[i];
  return ::testing::AssertionSuccess();
}

// Random hypotheses q (px) and thresholds, some of them far out (clamped predictions).
struct Hypothesis {
  double q[3];
  double min_px;
};
std::vector<Hypothesis> hypotheses(std::uint64_t seed) {
  beeline::sim::SplitMix64 rng(seed);
  const auto u = [&](double a) { return a * (2.0 * rng.uniform() - 1.0); };
  std::vector<Hypothesis> v;
  for (int i = 0; i < 2; ++i) v.push_back({{u(64.0), u(64.0), u(64.0)}, u(64.0)});
  v.push_back({{u(2048.0), u(4096.0), u(4096.0)}, u(2048.0)});
  v.push_back({{1e9, -1e9, 1e9}, 0.375});  // every prediction clamped
  return v;
}

template <typename Backend>
void check_map(const Rays& rays, const std::vector<disparity_q4>& m, int w, int h, int stride, const std::string& what,
               long& cases) {
  const ImageView<const disparity_q4> v(m.data(), w, h, stride);
  PlaneSums a, b;
  ASSERT_EQ(beeline::accumulate_plane_sums<pb::Scalar>(v, rays, a), Status::ok);
  ASSERT_EQ(beeline::accumulate_plane_sums<Backend>(v, rays, b), Status::ok);
  ASSERT_TRUE(same(a, b)) << what;
  ++cases;
  for (const Hypothesis& hy : hypotheses(static_cast<std::uint64_t>(w * 1000 + h))) {
    PlaneSums pa, pq;
    ASSERT_EQ(beeline::accumulate_plane_sums_predicted<pb::Scalar>(v, rays, hy.q, hy.min_px, pa), Status::ok);
    ASSERT_EQ(beeline::accumulate_plane_sums_predicted<Backend>(v, rays, hy.q, hy.min_px, pq), Status::ok);
    ASSERT_TRUE(same(pa, pq)) << what << ", predicted, q " << hy.q[0] << " " << hy.q[1] << " " << hy.q[2] << ", min "
                              << hy.min_px;
    ++cases;
  }
}

// The row sums of columns [from, to), by definition, in int64.
struct RefRow {
  std::int64_t n = 0, s = 0, c = 0, d = 0, ss = 0, sc = 0, cc = 0, ds = 0, dc = 0, dd = 0;
};
RefRow ref_row(const disparity_q4* d, const std::int16_t* sn, const std::int16_t* cs, const std::int32_t* col,
               std::int32_t min_col, int from, int to) {
  RefRow r;
  for (int x = from; x < to; ++x) {
    if (d[x] < 0 || (col != nullptr && col[x] < min_col)) continue;
    const std::int64_t dv = d[x], s = sn[x], c = cs[x];
    r.n += 1;
    r.s += s;
    r.c += c;
    r.d += dv;
    r.ss += s * s;
    r.sc += s * c;
    r.cc += c * c;
    r.ds += dv * s;
    r.dc += dv * c;
    r.dd += dv * dv;
  }
  return r;
}

::testing::AssertionResult same_row(const pb::RowSums& v, const RefRow& r) {
  const std::int64_t a[10] = {v.n, v.s, v.c, v.d, v.ss, v.sc, v.cc, v.ds, v.dc, v.dd};
  const std::int64_t b[10] = {r.n, r.s, r.c, r.d, r.ss, r.sc, r.cc, r.ds, r.dc, r.dd};
  const char* names[10] = {"n", "S", "C", "Dk", "SS", "SC", "CC", "DS", "DC", "DD"};
  for (int i = 0; i < 10; ++i)
    if (a[i] != b[i]) return ::testing::AssertionFailure() << names[i] << ": " << a[i] << " vs " << b[i];
  return ::testing::AssertionSuccess();
}

// The row kernels alone, every array allocated to exactly the width: the
// backend's columns plus the reference over the rest equal the reference.
template <typename Backend>
void check_rows_exact(int w, Content content, Table kind, std::uint64_t seed) {
  beeline::sim::SplitMix64 rng(seed);
  std::unique_ptr<disparity_q4[]> d(new disparity_q4[static_cast<std::size_t>(w)]);
  std::unique_ptr<std::int16_t[]> sn(new std::int16_t[static_cast<std::size_t>(w)]);
  std::unique_ptr<std::int16_t[]> cs(new std::int16_t[static_cast<std::size_t>(w)]);
  std::unique_ptr<std::int32_t[]> col(new std::int32_t[static_cast<std::size_t>(w)]);
  static Rays t;
  fill_table(t, w, 1, kind, seed);
  for (int x = 0; x < w; ++x) {
    d[x] = pixel(rng, content);
    sn[x] = t.sin_q14[x];
    cs[x] = t.cos_q14[x];
    // The predictions' range (+-2^20, clamped), with runs at the bounds.
    const std::uint64_t r = rng.next() % 8;
    col[x] = r == 0 ? -(1 << 20) : (r == 1 ? (1 << 20) : uniform(rng, -2048, 2048));
  }
  {
    pb::RowSums v;
    const int x = Backend::row(d.get(), sn.get(), cs.get(), w, v);
    ASSERT_TRUE(x >= 0 && x <= w) << "width " << w;
    const RefRow rest = ref_row(d.get(), sn.get(), cs.get(), nullptr, 0, x, w);
    v.n += static_cast<std::int32_t>(rest.n);
    v.s += static_cast<std::int32_t>(rest.s);
    v.c += static_cast<std::int32_t>(rest.c);
    v.d += static_cast<std::int32_t>(rest.d);
    v.ss += rest.ss, v.sc += rest.sc, v.cc += rest.cc, v.ds += rest.ds, v.dc += rest.dc, v.dd += rest.dd;
    ASSERT_TRUE(same_row(v, ref_row(d.get(), sn.get(), cs.get(), nullptr, 0, 0, w))) << "row, width " << w;
    if (Backend::target == beeline::Target::dsp) {
      EXPECT_EQ(x, w & ~1) << "the DSP backend does every pair of columns";
    } else if (w >= 16) {
      EXPECT_EQ(x, w) << "rows of 16 columns or more are done whole";
    }
  }
  for (std::int32_t min_col : {-(1 << 22), -(1 << 20), -17, 0, 1, 300, 1 << 20, (1 << 20) + 1, 1 << 22}) {
    pb::RowSums v;
    const int x = Backend::row_predicted(d.get(), sn.get(), cs.get(), col.get(), min_col, w, v);
    ASSERT_TRUE(x >= 0 && x <= w) << "width " << w;
    const RefRow rest = ref_row(d.get(), sn.get(), cs.get(), col.get(), min_col, x, w);
    v.n += static_cast<std::int32_t>(rest.n);
    v.s += static_cast<std::int32_t>(rest.s);
    v.c += static_cast<std::int32_t>(rest.c);
    v.d += static_cast<std::int32_t>(rest.d);
    v.ss += rest.ss, v.sc += rest.sc, v.cc += rest.cc, v.ds += rest.ds, v.dc += rest.dc, v.dd += rest.dd;
    ASSERT_TRUE(same_row(v, ref_row(d.get(), sn.get(), cs.get(), col.get(), min_col, 0, w)))
        << "row_predicted, width " << w << ", min_col " << min_col;
  }
}

template <typename Backend>
void check_backend() {
  static Rays rays;
  long cases = 0;
  std::vector<int> widths;
  for (int w = 1; w <= 70; ++w) widths.push_back(w);
  for (int w = 100; w <= 140; ++w) widths.push_back(w);
  widths.push_back(200);
  const Content contents[] = {Content::random, Content::sparse, Content::all_valid, Content::all_invalid,
                              Content::max_d};
  const Table tables[] = {Table::random, Table::extreme_signs, Table::plus_plus, Table::plus_minus};
  for (int w : widths)
    for (int h = 1; h <= 4; ++h)
      for (int ti = 0; ti < 4; ++ti) {
        fill_table(rays, w, h, tables[ti], static_cast<std::uint64_t>(w * 16 + h * 4 + ti));
        for (int ci = 0; ci < 5; ++ci) {
          const int stride = w + ((w + ci) % 3) * 5;  // padded for two cases in three
          const auto m = make_map(w, h, stride, contents[ci], static_cast<std::uint64_t>(w * 100 + h * 10 + ci));
          check_map<Backend>(rays, m, w, h, stride,
                             "width " + std::to_string(w) + ", height " + std::to_string(h) + ", stride " +
                                 std::to_string(stride) + ", table " + std::to_string(ti) + ", content " +
                                 std::to_string(ci),
                             cases);
          if (::testing::Test::HasFatalFailure()) return;
        }
      }
  // Full-height maps, and the widest row the bounds allow.
  for (int w : {1, 15, 16, 17, 33, 200})
    for (int ci = 0; ci < 5; ++ci) {
      fill_table(rays, w, 288, ci % 2 ? Table::extreme_signs : Table::random, static_cast<std::uint64_t>(w + ci));
      const auto m = make_map(w, 288, w + 3, contents[ci], static_cast<std::uint64_t>(7 * w + ci));
      check_map<Backend>(rays, m, w, 288, w + 3, "width " + std::to_string(w) + ", height 288", cases);
      if (::testing::Test::HasFatalFailure()) return;
    }
  for (int ti = 0; ti < 4; ++ti)
    for (int ci = 0; ci < 5; ++ci) {
      fill_table(rays, 4096, 1, tables[ti], static_cast<std::uint64_t>(ti));
      const auto m = make_map(4096, 1, 4096, contents[ci], static_cast<std::uint64_t>(ci));
      check_map<Backend>(rays, m, 4096, 1, 4096, "width 4096", cases);
      if (::testing::Test::HasFatalFailure()) return;
    }
  // A single exact-width row through the public function (a view of a heap
  // row of exactly w elements), then the row kernels alone.
  for (int w : widths) {
    fill_table(rays, w, 1, Table::random, static_cast<std::uint64_t>(w));
    std::unique_ptr<disparity_q4[]> row(new disparity_q4[static_cast<std::size_t>(w)]);
    beeline::sim::SplitMix64 rng(static_cast<std::uint64_t>(w) + 99);
    for (int x = 0; x < w; ++x) row[x] = pixel(rng, Content::random);
    const ImageView<const disparity_q4> v(row.get(), w, 1);
    PlaneSums a, b;
    ASSERT_EQ(beeline::accumulate_plane_sums<pb::Scalar>(v, rays, a), Status::ok);
    ASSERT_EQ(beeline::accumulate_plane_sums<Backend>(v, rays, b), Status::ok);
    ASSERT_TRUE(same(a, b)) << "exact-width row, width " << w;
  }
  std::vector<int> row_widths = widths;
  row_widths.push_back(4096);
  for (int w : row_widths)
    for (int ci = 0; ci < 5; ++ci)
      for (int ti = 0; ti < 4; ++ti) {
        check_rows_exact<Backend>(w, contents[ci], tables[ti], static_cast<std::uint64_t>(w * 20 + ci * 4 + ti));
        if (::testing::Test::HasFatalFailure()) return;
      }
  EXPECT_GT(cases, 20000);
}

// The specification itself, against the sums written out per pixel in int64
// (and the predicted selection from the hypothesis's predictions in double).
TEST(PlaneFitSimd, ScalarMatchesADirectReference) {
  static Rays rays;
  for (int w : {1, 7, 16, 37, 200})
    for (int h : {1, 3, 288})
      for (int ci = 0; ci < 5; ++ci) {
        const Content content = static_cast<Content>(ci);
        fill_table(rays, w, h, ci % 2 ? Table::extreme_signs : Table::random, static_cast<std::uint64_t>(w * h + ci));
        const auto m = make_map(w, h, w + 2, content, static_cast<std::uint64_t>(w + 31 * h + ci));
        // Small integers: every product and sum of the predictions is exact
        // in double (so also with fused multiply-adds, as on ARM).
        const Hypothesis hy{{3.0, -20.0, 25.0}, 0.375};
        for (bool predicted : {false, true}) {
          PlaneSums ref;
          for (int k = 0; k < h; ++k) {
            const std::int64_t r = rays.r_q14[k];
            const long pr = std::lround(hy.q[0] * (static_cast<double>(r) / 16384.0) * 16.0);
            for (int c = 0; c < w; ++c) {
              const std::int64_t d = m[static_cast<std::size_t>(k * (w + 2) + c)];
              const std::int64_t s = rays.sin_q14[c], co = rays.cos_q14[c];
              const long pc = std::lround(
                  (hy.q[1] * (static_cast<double>(s) / 16384.0) + hy.q[2] * (static_cast<double>(co) / 16384.0)) * 16.0);
              if (d < 0 || (predicted && pr + pc < 6)) continue;  // 0.375 px = 6 in Q4
              ref.n += 1;
              ref.d_sum += d;
              ref.dd += d * d;
              ref.a_rr += r * r;
              ref.a_rs += r * s;
              ref.a_rc += r * co;
              ref.a_ss += s * s;
              ref.a_sc += s * co;
              ref.a_cc += co * co;
              ref.b_r += r * d;
              ref.b_s += s * d;
              ref.b_c += co * d;
            }
          }
          PlaneSums got;
          const ImageView<const disparity_q4> v(m.data(), w, h, w + 2);
          if (predicted) {
            ASSERT_EQ(beeline::accumulate_plane_sums_predicted<pb::Scalar>(v, rays, hy.q, hy.min_px, got), Status::ok);
          } else {
            ASSERT_EQ(beeline::accumulate_plane_sums<pb::Scalar>(v, rays, got), Status::ok);
          }
          ASSERT_TRUE(same(ref, got)) << w << " x " << h << ", content " << ci << (predicted ? ", predicted" : "");
          if (content == Content::all_invalid) {
            EXPECT_EQ(got.n, 0);
          }
          if (content == Content::max_d && !predicted) {
            EXPECT_EQ(got.d_sum, std::int64_t{32767} * w * h);
          }
        }
      }
}

TEST(PlaneFitSimd, TheDefaultBackendIsTheBuildTarget) {
#if BEELINE_TARGET_AVX2
  EXPECT_EQ(pb::Default::target, beeline::Target::avx2);
#elif BEELINE_X86_DISPATCH
  EXPECT_EQ(pb::Default::target, beeline::Target::x86_dispatch);
#elif BEELINE_TARGET_SSE2
  EXPECT_EQ(pb::Default::target, beeline::Target::sse2);
#elif BEELINE_TARGET_NEON
  EXPECT_EQ(pb::Default::target, beeline::Target::neon);
#elif BEELINE_TARGET_DSP && BEELINE_HAVE_DSP_BACKEND
  EXPECT_EQ(pb::Default::target, beeline::Target::dsp);
#else
  EXPECT_EQ(pb::Default::target, beeline::Target::scalar);
#endif
}

#if BEELINE_HAVE_X86_BACKENDS
TEST(PlaneFitSimd, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_backend<pb::Sse2>();
}
TEST(PlaneFitSimd, Avx2MatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  check_backend<pb::Avx2>();
}

// The run-time dispatch over two backends that count their rows: with the
// choice fixed only the chosen one runs, and the sums equal the
// specification's; the automatic choice follows the CPU.
template <typename Base>
struct CountingBackend : Base {
  static inline long rows = 0;
  static int row(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs, int w,
                 pb::RowSums& out) noexcept {
    ++rows;
    return Base::row(d, sn, cs, w, out);
  }
  static int row_predicted(const std::int16_t* d, const std::int16_t* sn, const std::int16_t* cs,
                           const std::int32_t* col, std::int32_t min_col, int w, pb::RowSums& out) noexcept {
    ++rows;
    return Base::row_predicted(d, sn, cs, col, min_col, w, out);
  }
};

TEST(PlaneFitSimd, X86DispatchRunsTheChosenBackend) {
  using Wide = CountingBackend<pb::Avx2>;
  using Narrow = CountingBackend<pb::Sse2>;
  using Dispatch = pb::X86DispatchOf<Wide, Narrow>;
  static Rays rays;
  const int w = 200, h = 30;
  fill_table(rays, w, h, Table::random, 5);
  const auto m = make_map(w, h, w, Content::random, 6);
  const ImageView<const disparity_q4> v(m.data(), w, h);
  const float q[3] = {3.0f, -0.5f, 1.25f};
  PlaneSums want, want_p;
  ASSERT_EQ(beeline::accumulate_plane_sums<pb::Scalar>(v, rays, want), Status::ok);
  ASSERT_EQ(beeline::accumulate_plane_sums_predicted<pb::Scalar>(v, rays, q, 0.5f, want_p), Status::ok);
  beeline_test::for_each_dispatch_choice([&](bool wide) {
    Wide::rows = Narrow::rows = 0;
    PlaneSums got, got_p;
    ASSERT_EQ(beeline::accumulate_plane_sums<Dispatch>(v, rays, got), Status::ok);
    ASSERT_EQ(beeline::accumulate_plane_sums_predicted<Dispatch>(v, rays, q, 0.5f, got_p), Status::ok);
    EXPECT_TRUE(same(got, want)) << "all valid pixels: the sums differ";
    EXPECT_TRUE(same(got_p, want_p)) << "predicted selection: the sums differ";
    EXPECT_EQ(wide ? Narrow::rows : Wide::rows, 0) << "the other backend ran";
    EXPECT_EQ(wide ? Wide::rows : Narrow::rows, 2 * h);
  });
}

// The default dispatch over the real backends, each choice, on the suite of
// the SSE2 and AVX2 tests.
TEST(PlaneFitSimd, X86DispatchMatchesScalar) {
  beeline_test::for_each_fixed_choice([] { check_backend<pb::X86Dispatch>(); });
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
TEST(PlaneFitSimd, NeonMatchesScalar) { check_backend<pb::Neon>(); }
#endif

#if BEELINE_HAVE_DSP_BACKEND
// The Cortex-M DSP backend: run on the boards (tests/mcu).
TEST(PlaneFitSimd, DspMatchesScalar) { check_backend<pb::Dsp>(); }
#endif

}  // namespace
