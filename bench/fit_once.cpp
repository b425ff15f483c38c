// The plane fit's accumulation pass over the fit bench's 200 x 288 map (roll
// 8 degrees, pitch -6, height 5 m), N times (N from argv), for instruction
// counts: callgrind on x86, the QEMU counting plugin on ARM (cross builds).
//
//   beeline_fit_once N [scalar|default] [predicted]
//
// "scalar" runs the specification (plane_fit_backend::Scalar), "default" (or
// nothing) the build's default backend (SSE2 on x86, NEON on ARM);
// "predicted" the guarded pass's selection (predicted disparity >= 0.375 px,
// from the one-pass fit) instead of every valid pixel. The pass is the
// non-inlined extern "C" beeline_stage_plane_accumulate:
//
//   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.fit
//     --toggle-collect=beeline_stage_plane_accumulate build/bench/bench/beeline_fit_once 100 scalar
//   callgrind_annotate --inclusive=yes /tmp/cg.fit | grep beeline_stage_
// (one command line; inclusive Ir / N = instructions per pass). On ARM, the
// count of N passes minus that of 0 (arguments of the same length, e.g.
// "000" and "100"), divided by N, as tools/qemu-insn-count/count_frame.sh does.
// Prints the sums, which every backend must give the same.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "plane_synth.hpp"

namespace {

constexpr int W = 200, H = 288;
beeline::RayTable<W, H> rays;
std::vector<beeline::disparity_q4> full;
float q[3] = {0, 0, 0};
bool use_scalar = false, predicted = false;

template <typename Backend>
beeline::Status pass(beeline::PlaneSums& s) {
  const beeline::ImageView<const beeline::disparity_q4> v(full.data(), W, H);
  return predicted ? beeline::accumulate_plane_sums_predicted<Backend>(v, rays, q, 0.375f, s)
                   : beeline::accumulate_plane_sums<Backend>(v, rays, s);
}

}  // namespace

extern "C" __attribute__((noinline)) int beeline_stage_plane_accumulate(beeline::PlaneSums* s) {
  return static_cast<int>(use_scalar ? pass<beeline::plane_fit_backend::Scalar>(*s)
                                     : pass<beeline::plane_fit_backend::Default>(*s));
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "scalar") == 0) {
      use_scalar = true;
    } else if (std::strcmp(argv[i], "predicted") == 0) {
      predicted = true;
    } else if (std::strcmp(argv[i], "default") != 0) {
      std::fprintf(stderr, "fit_once: unknown argument %s (scalar, default, predicted)\n", argv[i]);
      return 2;
    }
  }
  synth::Config cfg;
  const synth::Pose pose{8 * synth::deg, -6 * synth::deg, 5.0};
  std::mt19937 gen(2026);
  synth::render(cfg, pose, gen, full);
  if (beeline::generate_ray_table(beeline::RayParams{}, rays) != beeline::Status::ok) return 2;
  beeline::PlaneEstimate<float> e;
  if (beeline::fit_plane(beeline::ImageView<const beeline::disparity_q4>(full.data(), W, H), rays,
                         static_cast<float>(cfg.k()), e) != beeline::Status::ok)
    return 2;
  for (int i = 0; i < 3; ++i) q[i] = e.q[i];
  beeline::PlaneSums s;
  for (int i = 0; i < n; ++i)
    if (beeline_stage_plane_accumulate(&s) != 0) return 1;
  std::printf("fit_once: %d passes, %s backend (%s), %s: n %" PRId64 " d_sum %" PRId64 " dd %" PRId64
              " a %" PRId64 " %" PRId64 " %" PRId64 " %" PRId64 " %" PRId64 " %" PRId64 " b %" PRId64 " %" PRId64
              " %" PRId64 "\n",
              n, use_scalar ? "scalar" : "default",
              beeline::to_string(use_scalar ? beeline::plane_fit_backend::Scalar::target
                                            : beeline::plane_fit_backend::Default::target),
              predicted ? "predicted >= 0.375 px" : "every valid pixel", s.n, s.d_sum, s.dd, s.a_rr, s.a_rs, s.a_rc,
              s.a_ss, s.a_sc, s.a_cc, s.b_r, s.b_s, s.b_c);
  return 0;
}
