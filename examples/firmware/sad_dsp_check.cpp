// The SAD matcher's DSP backend (stereo/sad_dsp.hpp), in both layouts (Dsp's
// fold, and DspCostRing's ring of cost planes, which the firmware uses),
// against the scalar specification, on the Cortex-M itself (qemu-system-arm): random sizes
// (widths 3 to 72, heights up to 80), every window 3 to 15, disparity ranges
// 1 to 64, with and without the bidirectional check, texture threshold and
// uniqueness, on random and on shifted-texture pairs. The disparity maps
// must be identical. Exit status 0 when every case matches.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "beeline/stereo/sad.hpp"
#include "semihosting.hpp"

namespace {

namespace sh = beeline_fw::semihosting;
constexpr int max_w = 72;
constexpr int max_h = 80;
beeline::SadMatcher<max_w, 64, beeline::sad_backend::Scalar> scalar;
#if BEELINE_HAVE_DSP_BACKEND
beeline::SadMatcher<max_w, 64, beeline::sad_backend::Dsp> dsp;
// The ring's memory grows as D^2: up to 32 disparities here (158 KB; 64 would
// take 609 KB, over the image's RAM budget), 64 in the unit suite's boards.
constexpr int ring_max_d = 32;
beeline::SadMatcher<max_w, ring_max_d, beeline::sad_backend::DspCostRing> dsp_ring;
#endif
std::uint8_t front[max_h * max_w], rear[max_h * max_w];
beeline::disparity_q4 out_scalar[max_h * max_w], out_dsp[max_h * max_w], out_ring[max_h * max_w];

std::uint32_t state = 12345u;
std::uint32_t next() {
  state ^= state << 13;
  state ^= state >> 17;
  state ^= state << 5;
  return state;
}
int uniform(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint32_t>(hi - lo + 1)); }

void line(const char* s, long a, long b, long c, long d) {
  char buf[160];
  std::size_t n = 0;
  auto put = [&](long v) {
    char t[16];
    int k = 0;
    unsigned long u = v < 0 ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
    do t[k++] = static_cast<char>('0' + u % 10u), u /= 10u;
    while (u != 0u);
    if (v < 0) t[k++] = '-';
    buf[n++] = ' ';
    while (k > 0) buf[n++] = t[--k];
  };
  for (; *s != '\0'; ++s) buf[n++] = *s;
  put(a), put(b), put(c), put(d);
  buf[n++] = '\n';
  buf[n] = '\0';
  sh::console(buf);
}

}  // namespace

int beeline_fw_main() {
#if !BEELINE_HAVE_DSP_BACKEND
  sh::console("sad_dsp_check: no DSP extension on this target\n");
  return 1;
#else
  int cases = 0, failures = 0;
  for (int window = 3; window <= 15; window += 2) {
    for (int rep = 0; rep < 24; ++rep) {
      const int w = uniform(window, max_w);
      const int h = uniform(window + 1, max_h);
      const int dmax = h - 1 < 64 ? h - 1 : 64;
      beeline::MatchParams p;
      p.window = window;
      p.num_disparities = uniform(1, dmax);
      p.lr_check = (rep % 3) != 0;
      p.lr_tolerance_q4 = uniform(0, 32);
      p.texture_threshold = (rep % 4) == 1 ? uniform(1, 3000) : 0;
      p.uniqueness_percent = (rep % 5) == 2 ? uniform(1, 40) : 0;
      const bool textured = (rep % 2) == 0;
      const int shift = uniform(0, p.num_disparities - 1);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) front[y * w + x] = static_cast<std::uint8_t>(next());
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const int ys = y - shift;
          const int noise = uniform(-3, 3);
          const int v = textured && ys >= 0 ? front[ys * w + x] + noise : static_cast<int>(next() & 0xFFu);
          rear[y * w + x] = static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
        }
      std::memset(out_scalar, 0x55, sizeof out_scalar);
      std::memset(out_dsp, 0x55, sizeof out_dsp);
      std::memset(out_ring, 0x55, sizeof out_ring);
      const beeline::ImageView<const std::uint8_t> f(front, w, h), r(rear, w, h);
      const beeline::Status s1 = scalar.configure(p, w, h);
      const beeline::Status s2 = dsp.configure(p, w, h);
      const beeline::Status m1 = s1 == beeline::Status::ok ? scalar.match(f, r, {out_scalar, w, h}) : s1;
      const beeline::Status m2 = s2 == beeline::Status::ok ? dsp.match(f, r, {out_dsp, w, h}) : s2;
      const beeline::Status s3 = dsp_ring.configure(p, w, h);
      const beeline::Status m3 = s3 == beeline::Status::ok ? dsp_ring.match(f, r, {out_ring, w, h}) : s3;
      const std::size_t bytes = sizeof(beeline::disparity_q4) * static_cast<std::size_t>(w * h);
      ++cases;
      if (m1 != m2 || std::memcmp(out_scalar, out_dsp, bytes) != 0) {
        ++failures;
        line("sad_dsp_check: Dsp mismatch at w h window disparities", w, h, window, p.num_disparities);
      }
      if (p.num_disparities <= ring_max_d && (m1 != m3 || std::memcmp(out_scalar, out_ring, bytes) != 0)) {
        ++failures;
        line("sad_dsp_check: DspCostRing mismatch at w h window disparities", w, h, window, p.num_disparities);
      }
    }
  }
  line("sad_dsp_check: cases, failures", cases, failures, 0, 0);
  return failures == 0 && cases > 0 ? 0 : 1;
#endif
}
