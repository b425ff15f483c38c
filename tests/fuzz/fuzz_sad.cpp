// The SAD matcher on arbitrary sizes, strides, MatchParams and pixels,
// through its status-checked API (configure, then match). When configure
// accepts, match must succeed, every output must be a valid Q4 disparity in
// range or one of the four invalid codes, the winner must be the brute-force
// argmin of the window costs (when no check can overrule it), and the SSE2
// and AVX2 backends must agree with the scalar specification bit for bit.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "beeline/stereo/sad.hpp"
#include "fuzz_util.hpp"

using beeline::MatchParams;
using beeline::Status;
namespace be = beeline::sad_backend;

namespace {

constexpr int max_w = 48;
constexpr int max_d = 24;

template <typename Backend>
beeline::SadMatcher<max_w, max_d, Backend>& matcher() {
  static beeline::SadMatcher<max_w, max_d, Backend> m;  // 18 KB each: static, as in firmware
  return m;
}

template <typename Backend>
Status run(const MatchParams& p, int w, int h, const beeline::ImageView<const std::uint8_t>& f,
           const beeline::ImageView<const std::uint8_t>& r, std::vector<std::int16_t>& out, int os) {
  auto& m = matcher<Backend>();
  const Status c = m.configure(p, w, h);
  if (c != Status::ok) return c;
  out.assign(static_cast<std::size_t>(os) * (h - 1) + w, 0x7777);
  const Status s = m.match(f, r, {out.data(), w, h, os});
  BEELINE_FUZZ_CHECK(s == Status::ok);
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const int w = in.ConsumeIntegralInRange(1, max_w + 2);
  const int h = in.ConsumeIntegralInRange(1, 56);
  MatchParams p;
  p.window = in.ConsumeIntegralInRange(1, 17);
  p.num_disparities = in.ConsumeIntegralInRange(0, max_d + 2);
  p.lr_check = in.ConsumeBool();
  p.lr_tolerance_q4 = in.ConsumeIntegralInRange(-1, 40);
  p.lr_average = (p.lr_tolerance_q4 & 1) != 0;  // derived: the corpora keep their meaning
  p.uniqueness_percent = in.ConsumeBool() ? 0 : in.ConsumeIntegralInRange(-1, 1001);
  p.texture_threshold = in.ConsumeBool() ? 0 : in.ConsumeIntegralInRange(-1, 65536);
  const int fs = w + in.ConsumeIntegralInRange(0, 5);
  const int rs = w + in.ConsumeIntegralInRange(0, 5);
  const int os = w + in.ConsumeIntegralInRange(0, 5);
  const int pattern = in.ConsumeIntegralInRange(0, 3);
  std::vector<std::uint8_t> front(static_cast<std::size_t>(fs) * (h - 1) + w);
  std::vector<std::uint8_t> rear(static_cast<std::size_t>(rs) * (h - 1) + w);
  const int shift = in.ConsumeIntegralInRange(0, 20);
  for (std::size_t i = 0; i < front.size(); ++i) front[i] = in.ConsumeIntegral<std::uint8_t>();
  for (std::size_t i = 0; i < rear.size(); ++i) {
    const std::size_t y = i / rs, x = i % rs;
    switch (pattern) {
      case 0: rear[i] = in.ConsumeIntegral<std::uint8_t>(); break;
      case 1:  // the front shifted by `shift` rows: a real match
        rear[i] = (y >= static_cast<std::size_t>(shift) && x < static_cast<std::size_t>(w))
                      ? front[(y - shift) * fs + x]
                      : 0;
        break;
      case 2: rear[i] = 255; break;  // with an all-0 front: the largest window costs
      default: rear[i] = static_cast<std::uint8_t>(255 - (i < front.size() ? front[i] : 0)); break;
    }
  }
  if (pattern == 2)
    for (auto& v : front) v = 0;
  // The window's shape, read last so that older corpus inputs (which run out
  // before it: 0) keep their square windows: columns 0..31 (0: square, the
  // rest mostly illegal), and 14 more rows (15..31 from 1..17).
  const int shape = in.ConsumeIntegralInRange(0, 63);
  p.window_cols = shape & 31;
  if (shape & 32) p.window += 14;
  const beeline::ImageView<const std::uint8_t> fv(front.data(), w, h, fs), rv(rear.data(), w, h, rs);

  std::vector<std::int16_t> out;
  const Status s = run<be::Scalar>(p, w, h, fv, rv, out, os);
  // The configuration rules, restated.
  const int cols = p.window_cols == 0 ? p.window : p.window_cols;
  const bool legal = w <= max_w && p.window >= 3 && p.window <= 31 && p.window % 2 == 1 &&
                     (p.window_cols == 0 || (p.window_cols >= 3 && p.window_cols <= 15 && p.window_cols % 2 == 1)) &&
                     p.window * cols <= 225 && cols <= w && p.window <= h && p.num_disparities >= 1 && p.num_disparities <= max_d &&
                     p.num_disparities < h && p.lr_tolerance_q4 >= 0 && p.uniqueness_percent >= 0 &&
                     p.uniqueness_percent <= 1000 && p.texture_threshold >= 0 && p.texture_threshold <= 65535;
  BEELINE_FUZZ_CHECK((s == Status::ok) == legal);
  if (s != Status::ok) return 0;

  const int n = p.num_disparities, r = p.window / 2, rc = cols / 2;
  for (int k = 0; k < h; ++k) {
    for (int c = 0; c < w; ++c) {
      const int v = out[static_cast<std::size_t>(k) * os + c];
      if (v < 0) {
        BEELINE_FUZZ_CHECK(v >= -4);
        continue;
      }
      BEELINE_FUZZ_CHECK(k >= r && k <= h - 1 - r && c >= rc && c <= w - 1 - rc);
      BEELINE_FUZZ_CHECK(v <= (n - 1) * beeline::disparity_one);
      const int nd = (h - r - k) < n ? (h - r - k) : n;
      // The integer winner: the brute-force argmin (lowest d on ties).
      long best_cost = -1;
      int best = 0;
      for (int d = 0; d < nd; ++d) {
        long cost = 0;
        for (int i = -r; i <= r; ++i)
          for (int j = -rc; j <= rc; ++j)
            cost += std::abs(int(front[(k + i) * std::size_t(fs) + c + j]) - int(rear[(k + i + d) * std::size_t(rs) + c + j]));
        BEELINE_FUZZ_CHECK(cost <= 225L * 255);
        if (best_cost < 0 || cost < best_cost) best_cost = cost, best = d;
      }
      const int frac = v - best * beeline::disparity_one;
      // lr_average moves a kept disparity by at most half the tolerance (and the rounding).
      const int slack = p.lr_check && p.lr_average ? p.lr_tolerance_q4 / 2 + 1 : 0;
      BEELINE_FUZZ_CHECK(frac >= -8 - slack && frac <= 8 + slack);
    }
  }
#if BEELINE_HAVE_X86_BACKENDS
  if (__builtin_cpu_supports("sse2")) {
    std::vector<std::int16_t> o2;
    BEELINE_FUZZ_CHECK(run<be::Sse2>(p, w, h, fv, rv, o2, os) == Status::ok);
    BEELINE_FUZZ_CHECK(o2 == out);
  }
  if (__builtin_cpu_supports("avx2")) {
    std::vector<std::int16_t> o3;
    BEELINE_FUZZ_CHECK(run<be::Avx2>(p, w, h, fv, rv, o3, os) == Status::ok);
    BEELINE_FUZZ_CHECK(o3 == out);
  }
  if (beeline::cpu_has_avx512()) {
    std::vector<std::int16_t> o4;
    BEELINE_FUZZ_CHECK(run<be::Avx512>(p, w, h, fv, rv, o4, os) == Status::ok);
    BEELINE_FUZZ_CHECK(o4 == out);
  }
#endif
  return 0;
}
