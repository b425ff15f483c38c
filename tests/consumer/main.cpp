// Uses the installed headers: matches a pair with a known integer shift.
#include <cstdio>

#include <beeline/beeline.hpp>

namespace {
beeline::SadMatcher<32, 8> matcher;  // static memory, as on a flight board
std::uint8_t front[40][32], rear[40][32];
beeline::disparity_q4 disp[40][32];
}  // namespace

int main() {
  unsigned s = 12345;
  for (int k = 0; k < 40; ++k)
    for (int c = 0; c < 32; ++c) front[k][c] = static_cast<std::uint8_t>((s = s * 1103515245u + 12345u) >> 24);
  for (int k = 0; k < 40; ++k)
    for (int c = 0; c < 32; ++c) rear[k][c] = front[k >= 3 ? k - 3 : 0][c];
  beeline::MatchParams p;
  p.window = 5;
  p.num_disparities = 8;
  if (matcher.configure(p, 32, 40) != beeline::Status::ok) return 1;
  const beeline::Status st = matcher.match({&front[0][0], 32, 40}, {&rear[0][0], 32, 40}, {&disp[0][0], 32, 40});
  if (st != beeline::Status::ok) {
    std::printf("match failed: %s\n", beeline::to_string(st));
    return 1;
  }
  const int d = disp[20][16];
  std::printf("consumer: disparity at (16, 20) = %.4f px (expected 3)\n", beeline::disparity_to_px(static_cast<beeline::disparity_q4>(d)));
  return (d >> beeline::disparity_frac_bits) == 3 || ((d + 8) >> beeline::disparity_frac_bits) == 3 ? 0 : 1;
}
