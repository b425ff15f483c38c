// The ground-plane fits in one run (Google Benchmark):
//  - the closed-form disparity-space fit (fixed-point accumulation + 3 x 3 solve),
//  - the chapter's method: the same objective minimised by NLopt's LN_BOBYQA
//    over (roll, pitch, height), on the same 6000 points,
//  - the 3D total-least-squares fit on the same points,
//  - RANSAC with a 30 % obstacle, and the full accumulation pass over a
//    200 x 288 map (BM_AccumulatePass_*: per backend, scalar and default;
//    BM_AccumulatePredicted_*: the guarded pass's selection).
// Before the timings, one line per check: the closed form reaches BOBYQA's
// objective to 1e-9 relative, and its speed-up.
//
//   cmake -S . -B build/bench -DBEELINE_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release
//   cmake --build build/bench -j2 --target beeline_fit_bench
//   build/bench/bench/beeline_fit_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include <nlopt.hpp>

#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "plane_synth.hpp"

namespace {

using beeline::disparity_q4;
using beeline::Status;
constexpr int W = 200, H = 288;
constexpr int n_points = 6000;

struct Scene {
  beeline::RayTable<W, H> rays;
  beeline::Ranging<double> rng;
  beeline::Ranging<float> rng_f;
  synth::Config cfg;
  synth::Pose pose{8 * synth::deg, -6 * synth::deg, 5.0};
  std::vector<disparity_q4> full;    // every pixel the ground gives
  std::vector<disparity_q4> sparse;  // the same map keeping n_points valid pixels, spread evenly
  std::vector<disparity_q4> obstacle;
  // The sparse map's points, for BOBYQA: quantised rays and disparities in px;
  // and as a point list (column, row, Q4 disparity) for the closed form.
  std::vector<double> f0, f1, f2, d;
  struct Pt {
    int c, k;
    disparity_q4 d;
  };
  std::vector<Pt> pts;

  Scene() {
    if (beeline::generate_ray_table(beeline::RayParams{}, rays) != Status::ok ||
        beeline::make_ranging(0.2, H, 3.5, rng) != Status::ok ||
        beeline::make_ranging(0.2f, H, 3.5f, rng_f) != Status::ok) {
      std::fprintf(stderr, "fit_bench: setup failed\n");
      std::exit(2);
    }
    std::mt19937 gen(2026);
    synth::render(cfg, pose, gen, full);
    const auto valid = static_cast<std::size_t>(std::count_if(full.begin(), full.end(), [](disparity_q4 v) { return v >= 0; }));
    sparse.assign(full.size(), beeline::disparity_border);
    std::size_t seen = 0, kept = 0;
    for (std::size_t i = 0; i < full.size() && kept < n_points; ++i) {
      if (full[i] < 0) continue;
      // Keep pixel number `seen` when it crosses the next multiple of valid / n_points.
      if ((seen * n_points) / valid != ((seen + 1) * n_points) / valid) {
        sparse[i] = full[i];
        const int c = static_cast<int>(i % W), k = static_cast<int>(i / W);
        double f[3];
        rays.ray<double>(c, k, f);
        f0.push_back(f[0]);
        f1.push_back(f[1]);
        f2.push_back(f[2]);
        d.push_back(full[i] / 16.0);
        pts.push_back({c, k, full[i]});
        ++kept;
      }
      ++seen;
    }
    obstacle = full;
    synth::add_obstacle(cfg, gen, 0.30, 3.0, obstacle);
  }
  beeline::ImageView<const disparity_q4> view(const std::vector<disparity_q4>& m) const { return {m.data(), W, H}; }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// The chapter's objective in its parameters: sum (D_i - K (n . f_i) / h)^2.
double objective(unsigned, const double* x, double*, void* data) {
  const Scene& s = *static_cast<const Scene*>(data);
  const double roll = x[0], pitch = x[1], h = x[2];
  const double q0 = -std::sin(pitch) * s.rng.k_m_px / h;
  const double q1 = std::cos(pitch) * std::sin(roll) * s.rng.k_m_px / h;
  const double q2 = std::cos(pitch) * std::cos(roll) * s.rng.k_m_px / h;
  double sum = 0;
  for (std::size_t i = 0; i < s.d.size(); ++i) {
    const double e = s.d[i] - (q0 * s.f0[i] + q1 * s.f1[i] + q2 * s.f2[i]);
    sum += e * e;
  }
  return sum;
}

struct BobyqaResult {
  double x[3];
  double f;
  int evals;
};

BobyqaResult run_bobyqa(const Scene& s) {
  nlopt::opt opt(nlopt::LN_BOBYQA, 3);
  opt.set_min_objective(objective, const_cast<Scene*>(&s));
  opt.set_lower_bounds({-1.5, -1.4, 0.3});
  opt.set_upper_bounds({1.5, 1.4, 100.0});
  opt.set_initial_step({0.1, 0.1, 1.0});
  opt.set_xtol_rel(1e-12);
  opt.set_ftol_rel(1e-15);
  opt.set_maxeval(5000);
  std::vector<double> x = {0.0, 0.0, 10.0};  // level at 10 m: a start the estimate does not depend on
  double f = 0;
  int evals = 0;
  try {
    opt.optimize(x, f);
    evals = opt.get_numevals();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit_bench: BOBYQA: %s\n", e.what());
    std::exit(2);
  }
  return {{x[0], x[1], x[2]}, f, evals};
}

template <typename F>
double median_us(F&& f, int reps) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    const auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[static_cast<std::size_t>(reps / 2)];
}

// The closed form from the point list: the exact integer sums, then the solve.
template <typename T>
Status closed_form_points(const Scene& s, T k, beeline::PlaneEstimate<T>& e) {
  beeline::PlaneSums sums;
  for (const Scene::Pt& p : s.pts) beeline::add_plane_point(sums, s.rays, p.c, p.k, p.d);
  return beeline::solve_plane(sums, k, e);
}

int summary() {
  const Scene& s = scene();
  beeline::PlaneEstimate<double> cf;
  if (beeline::fit_plane(s.view(s.sparse), s.rays, s.rng.k_m_px, cf) != Status::ok) return 1;
  beeline::PlaneEstimate<double> cfp;
  if (closed_form_points(s, s.rng.k_m_px, cfp) != Status::ok || cfp.q[0] != cf.q[0] || cfp.q[1] != cf.q[1] ||
      cfp.q[2] != cf.q[2])
    return 1;  // the point list and the map give the same sums, hence the same bits
  const double f_cf = beeline::plane_objective(s.view(s.sparse), s.rays, cf.q);
  const BobyqaResult bq = run_bobyqa(s);
  beeline::PlaneEstimate<double> e3;
  if (beeline::fit_plane_3d(s.view(s.sparse), s.rays, s.rng, e3) != Status::ok) return 1;
  const double f_3d = beeline::plane_objective(s.view(s.sparse), s.rays, e3.q);
  const double rel = (f_cf - bq.f) / bq.f;
  std::printf("fit_bench: %zu points of a 200 x 288 map, pose roll %.1f deg, pitch %.1f deg, height %.1f m, noise %.2f px\n",
              s.d.size(), s.pose.roll / synth::deg, s.pose.pitch / synth::deg, s.pose.height, s.cfg.noise_px);
  std::printf("  closed form: objective %.12g px^2 (roll %.4f deg, pitch %.4f deg, h %.5f m)\n", f_cf,
              cf.roll_rad / synth::deg, cf.pitch_rad / synth::deg, cf.height_m);
  std::printf("  BOBYQA:      objective %.12g px^2 (roll %.4f deg, pitch %.4f deg, h %.5f m), %d evaluations\n", bq.f,
              bq.x[0] / synth::deg, bq.x[1] / synth::deg, bq.x[2], bq.evals);
  std::printf("  3D fit:      objective %.12g px^2 (roll %.4f deg, pitch %.4f deg, h %.5f m)\n", f_3d,
              e3.roll_rad / synth::deg, e3.pitch_rad / synth::deg, e3.height_m);
  std::printf("  closed form vs BOBYQA: relative objective difference %+.3e (%s 1e-9)\n", rel,
              std::fabs(rel) <= 1e-9 || rel < 0 ? "within" : "NOT within");
  volatile double sink = 0;
  const double t_cf = median_us(
      [&] {
        beeline::PlaneEstimate<double> e;
        (void)beeline::fit_plane(s.view(s.sparse), s.rays, s.rng.k_m_px, e);
        sink = sink + e.height_m;
      },
      201);
  const double t_cfp = median_us(
      [&] {
        beeline::PlaneEstimate<double> e;
        (void)closed_form_points(s, s.rng.k_m_px, e);
        sink = sink + e.height_m;
      },
      201);
  const double t_bq = median_us([&] { sink = sink + run_bobyqa(s).f; }, 21);
  const double t_3d = median_us(
      [&] {
        beeline::PlaneEstimate<double> e;
        (void)beeline::fit_plane_3d(s.view(s.sparse), s.rays, s.rng, e);
        sink = sink + e.height_m;
      },
      201);
  std::printf("  median time: BOBYQA %.1f us; closed form %.1f us from the point list (%.0fx faster), %.1f us "
              "scanning the whole 200 x 288 map that holds them (%.1fx faster); 3D fit %.1f us (map)\n",
              t_bq, t_cfp, t_bq / t_cfp, t_cf, t_bq / t_cf, t_3d);
  return std::fabs(rel) <= 1e-9 || rel < 0 ? 0 : 1;
}

// ---- timings

void BM_ClosedForm_6000(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<double> e;
    benchmark::DoNotOptimize(beeline::fit_plane(s.view(s.sparse), s.rays, s.rng.k_m_px, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_ClosedForm_6000);

void BM_ClosedFormFloat_6000(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<float> e;
    benchmark::DoNotOptimize(beeline::fit_plane(s.view(s.sparse), s.rays, s.rng_f.k_m_px, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_ClosedFormFloat_6000);

void BM_ClosedFormPoints_6000(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<double> e;
    benchmark::DoNotOptimize(closed_form_points(s, s.rng.k_m_px, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_ClosedFormPoints_6000);

void BM_Bobyqa_6000(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) benchmark::DoNotOptimize(run_bobyqa(s));
}
BENCHMARK(BM_Bobyqa_6000)->Unit(benchmark::kMicrosecond);

void BM_Fit3d_6000(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<double> e;
    benchmark::DoNotOptimize(beeline::fit_plane_3d(s.view(s.sparse), s.rays, s.rng, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_Fit3d_6000);

void BM_Accumulate_200x288(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneSums sums;
    benchmark::DoNotOptimize(beeline::accumulate_plane_sums(s.view(s.full), s.rays, sums));
    benchmark::DoNotOptimize(sums);
  }
  st.SetItemsProcessed(st.iterations() * W * H);
}
BENCHMARK(BM_Accumulate_200x288);

// The accumulation pass per backend, same run: the scalar specification and
// the build's default (SSE2 on x86, NEON on ARM); the guarded pass's
// selection (predicted disparity >= 0.375 px) as well.
template <typename Backend>
void BM_AccumulatePass_200x288(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneSums sums;
    benchmark::DoNotOptimize(beeline::accumulate_plane_sums<Backend>(s.view(s.full), s.rays, sums));
    benchmark::DoNotOptimize(sums);
  }
  st.SetItemsProcessed(st.iterations() * W * H);
  st.SetLabel(beeline::to_string(Backend::target));
}
BENCHMARK_TEMPLATE(BM_AccumulatePass_200x288, beeline::plane_fit_backend::Scalar);
BENCHMARK_TEMPLATE(BM_AccumulatePass_200x288, beeline::plane_fit_backend::Default);

template <typename Backend>
void BM_AccumulatePredicted_200x288(benchmark::State& st) {
  const Scene& s = scene();
  beeline::PlaneEstimate<float> e;
  if (beeline::fit_plane(s.view(s.full), s.rays, s.rng_f.k_m_px, e) != Status::ok) {
    st.SkipWithError("fit_plane failed");
    return;
  }
  for (auto _ : st) {
    beeline::PlaneSums sums;
    benchmark::DoNotOptimize(beeline::accumulate_plane_sums_predicted<Backend>(s.view(s.full), s.rays, e.q, 0.375f, sums));
    benchmark::DoNotOptimize(sums);
  }
  st.SetItemsProcessed(st.iterations() * W * H);
  st.SetLabel(beeline::to_string(Backend::target));
}
BENCHMARK_TEMPLATE(BM_AccumulatePredicted_200x288, beeline::plane_fit_backend::Scalar);
BENCHMARK_TEMPLATE(BM_AccumulatePredicted_200x288, beeline::plane_fit_backend::Default);

void BM_SolveOnly(benchmark::State& st) {
  const Scene& s = scene();
  beeline::PlaneSums sums;
  (void)beeline::accumulate_plane_sums(s.view(s.full), s.rays, sums);
  for (auto _ : st) {
    beeline::PlaneEstimate<float> e;
    benchmark::DoNotOptimize(beeline::solve_plane(sums, s.rng_f.k_m_px, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_SolveOnly);

void BM_FitGuarded_200x288(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<float> e;
    benchmark::DoNotOptimize(beeline::fit_plane_guarded(s.view(s.full), s.rays, s.rng_f.k_m_px, beeline::PlaneFitParams{}, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_FitGuarded_200x288);

void BM_Fit3d_200x288(benchmark::State& st) {
  const Scene& s = scene();
  for (auto _ : st) {
    beeline::PlaneEstimate<double> e;
    benchmark::DoNotOptimize(beeline::fit_plane_3d(s.view(s.full), s.rays, s.rng, e));
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_Fit3d_200x288);

void BM_Ransac_200x288_30pct(benchmark::State& st) {
  const Scene& s = scene();
  beeline::RansacParams p;
  double iters = 0;
  for (auto _ : st) {
    beeline::RansacResult<float> r;
    benchmark::DoNotOptimize(beeline::fit_plane_ransac(s.view(s.obstacle), s.rays, s.rng_f.k_m_px, p, r));
    benchmark::DoNotOptimize(r);
    iters += r.iterations;
  }
  st.counters["hypotheses"] = iters / static_cast<double>(st.iterations());
  st.SetLabel("float, refits 3");
}
BENCHMARK(BM_Ransac_200x288_30pct)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  const int check = summary();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return check;
}
