// The Scharr kernel's SIMD backends (filter/scharr_sse2.hpp,
// filter/scharr_avx2.hpp and its run-time dispatch, filter/scharr_neon.hpp,
// filter/scharr_dsp.hpp) against the scalar specification
// (filter/scharr.hpp): every width 1 to 70 and 100 to 140 (the vector step
// and its remainders, and widths below one step), heights 1 to 4, both axes,
// int16 and every 8-bit shift 0 to 8, on random bytes, on the extremes (0
// and 255 checkerboards, which give |g| = 4080 and saturate every shift),
// padded strides, and the row kernel alone at every width 1 to 70 on rows
// that, on Linux, end at an inaccessible page or start just after one (no
// byte outside the row is read or written: the test faults, under
// emulation too).
// Independently of the backends, the scalar kernel is checked against a
// direct double-precision convolution with reflect-101 borders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "beeline/filter/scharr.hpp"
#include "beeline/sim/texture.hpp"  // SplitMix64
#include "support/x86_dispatch.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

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

// A row of n bytes. On Linux it ends at the end of a page and the next page
// is inaccessible (Guard::after), or it starts at the start of a page and
// the page before is inaccessible (Guard::before): a kernel that reads or
// writes past the row's end, or before its start, faults, on every target,
// under emulation too (AddressSanitizer, on the host only, sees the same for
// the heap rows elsewhere).
enum class Guard { after, before };
class Row {
 public:
  explicit Row(int n, Guard g = Guard::after) : n_(static_cast<std::size_t>(n)) {
#if defined(__linux__)
    page_ = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    void* m = mmap(nullptr, 2 * page_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) return;
    base_ = static_cast<std::uint8_t*>(m);
    if (mprotect(g == Guard::after ? base_ + page_ : base_, page_, PROT_NONE) != 0) return;
    p_ = g == Guard::after ? base_ + page_ - n_ : base_ + page_;
#else
    (void)g;
    heap_.reset(new std::uint8_t[n_]);
    p_ = heap_.get();
#endif
  }
  ~Row() {
#if defined(__linux__)
    if (base_ != nullptr) munmap(base_, 2 * page_);
#endif
  }
  Row(const Row&) = delete;
  Row& operator=(const Row&) = delete;
  std::uint8_t* get() const noexcept { return p_; }

 private:
  std::size_t n_;
  std::uint8_t* p_ = nullptr;
#if defined(__linux__)
  std::size_t page_ = 0;
  std::uint8_t* base_ = nullptr;
#else
  std::unique_ptr<std::uint8_t[]> heap_;
#endif
};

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
  // The row kernel on rows that end at the width, or start at column 0,
  // next to an inaccessible page (Row): no byte outside is read or written.
  for (int w = 1; w <= 70; ++w)
    for (Guard guard : {Guard::after, Guard::before}) {
      std::vector<std::unique_ptr<Row>> rows;
      beeline::sim::SplitMix64 rng(static_cast<std::uint64_t>(w));
      for (int r = 0; r < 3; ++r) {
        rows.emplace_back(new Row(w, guard));
        ASSERT_NE(rows.back()->get(), nullptr);
        for (int x = 0; x < w; ++x) rows.back()->get()[x] = static_cast<std::uint8_t>(rng.next() >> 56);
      }
      Row o1(w, guard), o2(w, guard), s1(2 * w, guard), s2(2 * w, guard);
      ASSERT_NE(o1.get(), nullptr);
      ASSERT_NE(o2.get(), nullptr);
      ASSERT_NE(s1.get(), nullptr);
      ASSERT_NE(s2.get(), nullptr);
      for (Axis axis : {Axis::x, Axis::y}) {
        beeline::scharr_row_u8<sb::Scalar>(rows[0]->get(), rows[1]->get(), rows[2]->get(), w, axis, 4, o1.get());
        beeline::scharr_row_u8<Backend>(rows[0]->get(), rows[1]->get(), rows[2]->get(), w, axis, 4, o2.get());
        for (int x = 0; x < w; ++x) ASSERT_EQ(o1.get()[x], o2.get()[x]) << "row kernel, width " << w << ", column " << x;
        // int16 rows: 2 w bytes, next to the inaccessible page too.
        auto* g1 = reinterpret_cast<std::int16_t*>(s1.get());
        auto* g2 = reinterpret_cast<std::int16_t*>(s2.get());
        beeline::scharr_row_s16<sb::Scalar>(rows[0]->get(), rows[1]->get(), rows[2]->get(), w, axis, g1);
        beeline::scharr_row_s16<Backend>(rows[0]->get(), rows[1]->get(), rows[2]->get(), w, axis, g2);
        for (int x = 0; x < w; ++x) ASSERT_EQ(g1[x], g2[x]) << "int16 row kernel, width " << w << ", column " << x;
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
#if BEELINE_TARGET_AVX2
  EXPECT_EQ(sb::Default::target, beeline::Target::avx2);
#elif BEELINE_X86_DISPATCH
  EXPECT_EQ(sb::Default::target, beeline::Target::x86_dispatch);
#elif BEELINE_TARGET_SSE2
  EXPECT_EQ(sb::Default::target, beeline::Target::sse2);
#elif BEELINE_TARGET_NEON
  EXPECT_EQ(sb::Default::target, beeline::Target::neon);
#elif BEELINE_TARGET_DSP
  EXPECT_EQ(sb::Default::target, beeline::Target::dsp);
#else
  EXPECT_EQ(sb::Default::target, beeline::Target::scalar);
#endif
}

#if BEELINE_HAVE_X86_BACKENDS
TEST(ScharrSimd, Sse2MatchesScalar) {
  if (!__builtin_cpu_supports("sse2")) GTEST_SKIP() << "no SSE2 on this CPU";
  check_backend<sb::Sse2>();
}
TEST(ScharrSimd, Avx2MatchesScalar) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
  check_backend<sb::Avx2>();
}

// The run-time dispatch over two backends that count their rows: with the
// choice fixed only the chosen one runs, and the images equal the
// specification's; the automatic choice follows the CPU.
template <typename Base>
struct CountingBackend : Base {
  static inline long rows = 0;
  static int row_s16(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int w, Axis axis,
                     std::int16_t* out) noexcept {
    ++rows;
    return Base::row_s16(a, c, b, w, axis, out);
  }
  static int row_u8(const std::uint8_t* a, const std::uint8_t* c, const std::uint8_t* b, int w, Axis axis, int shift,
                    std::uint8_t* out) noexcept {
    ++rows;
    return Base::row_u8(a, c, b, w, axis, shift, out);
  }
};

TEST(ScharrSimd, X86DispatchRunsTheChosenBackend) {
  using Wide = CountingBackend<sb::Avx2>;
  using Narrow = CountingBackend<sb::Sse2>;
  using Dispatch = sb::X86DispatchOf<Wide, Narrow>;
  const int w = 200, h = 30;
  const std::vector<std::uint8_t> src = make(w, h, w, Content::random, 3);
  const ImageView<const std::uint8_t> sv(src.data(), w, h);
  std::vector<std::int16_t> want(static_cast<std::size_t>(w * h)), got(want.size());
  std::vector<std::uint8_t> want8(want.size()), got8(want.size());
  ASSERT_EQ(beeline::scharr<sb::Scalar>(sv, {want.data(), w, h}), Status::ok);
  ASSERT_EQ(beeline::scharr_u8<sb::Scalar>(sv, {want8.data(), w, h}), Status::ok);
  beeline_test::for_each_dispatch_choice([&](bool wide) {
    Wide::rows = Narrow::rows = 0;
    ASSERT_EQ(beeline::scharr<Dispatch>(sv, {got.data(), w, h}), Status::ok);
    ASSERT_EQ(beeline::scharr_u8<Dispatch>(sv, {got8.data(), w, h}), Status::ok);
    EXPECT_TRUE(got == want) << "int16: the images differ";
    EXPECT_TRUE(got8 == want8) << "8-bit: the images differ";
    EXPECT_EQ(wide ? Narrow::rows : Wide::rows, 0) << "the other backend ran";
    EXPECT_EQ(wide ? Wide::rows : Narrow::rows, 2 * h);
  });
}

// The default dispatch over the real backends, each choice, on the suite of
// the SSE2 and AVX2 tests.
TEST(ScharrSimd, X86DispatchMatchesScalar) {
  beeline_test::for_each_fixed_choice([] { check_backend<sb::X86Dispatch>(); });
}
#endif

#if BEELINE_HAVE_NEON_BACKEND
TEST(ScharrSimd, NeonMatchesScalar) { check_backend<sb::Neon>(); }
#endif

#if BEELINE_HAVE_DSP_BACKEND
// The Cortex-M DSP backend (Axis::y; Axis::x is the scalar code's): run on
// the Cortex-M boards (tests/mcu), and on ARMv7-A, which has the same
// SIMD32 instructions.
TEST(ScharrSimd, DspMatchesScalar) { check_backend<sb::Dsp>(); }
#endif

}  // namespace
