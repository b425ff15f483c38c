// Timings of each beeline kernel at the reference configuration
// (two 1280 x 960 raw fisheye frames -> 200 x 288, D = 16, 9 x 9 window),
// and of the OpenCV peers in the same run, one core, one thread.
//
//   build/bench/bench/beeline_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Every benchmark processes the pair (x2). Compare figures only inside one run.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "beeline/core/target.hpp"
#if BEELINE_HAVE_X86_BACKENDS
#include <emmintrin.h>
#endif

#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "scene.hpp"

#if BEELINE_BENCH_HAVE_OPENCV
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace {

using bench::out_h;
using bench::out_w;
using bench::raw_h;
using bench::raw_w;
using bench::view_of;

bench::Reference* ref = nullptr;
bench::Matcher matcher_lr;    // static storage, as on the target (~53 kB each)
bench::Matcher matcher_nolr;

// The same matcher with each backend (stereo/sad.hpp), for the comparison in
// one run; bench::Matcher above has the build's default backend.
template <typename Backend>
using MatcherWith = beeline::SadMatcher<out_w, bench::num_disp, Backend>;
template <typename Backend>
struct BackendMatchers {
  MatcherWith<Backend> lr, nolr;
};
BackendMatchers<beeline::sad_backend::Scalar> matchers_scalar;
#if BEELINE_HAVE_X86_BACKENDS
BackendMatchers<beeline::sad_backend::Sse2> matchers_sse2;
BackendMatchers<beeline::sad_backend::Avx2> matchers_avx2;
BackendMatchers<beeline::sad_backend::Avx512> matchers_avx512;
#endif

void set_bytes_counter(benchmark::State& state, const char* name, double bytes) {
  state.counters[name] = benchmark::Counter(bytes, benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
}

// ---------------------------------------------------------------- ours

// Keeps a pair's Status and images alive past the optimiser.
void keep_pair(beeline::Status s1, beeline::Status s2, std::vector<std::uint8_t>& f, std::vector<std::uint8_t>& r) {
  benchmark::DoNotOptimize(s1);
  benchmark::DoNotOptimize(s2);
  benchmark::DoNotOptimize(f.data());
  benchmark::DoNotOptimize(r.data());
  benchmark::ClobberMemory();
}

void remap_pair(const beeline::RemapTableView& t, std::vector<std::uint8_t>& f, std::vector<std::uint8_t>& r) {
  beeline::Status s1 = beeline::remap(t, view_of(ref->raw_front, raw_w, raw_h), view_of(f, out_w, out_h));
  beeline::Status s2 = beeline::remap(t, view_of(ref->raw_rear, raw_w, raw_h), view_of(r, out_w, out_h));
  keep_pair(s1, s2, f, r);
}

void BM_ours_remap_x2_multitap(benchmark::State& state) {
  std::vector<std::uint8_t> f(static_cast<std::size_t>(out_w) * out_h), r(f.size());
  for (auto _ : state) remap_pair(ref->table_multi.view, f, r);
  set_bytes_counter(state, "table_bytes", static_cast<double>(ref->table_multi.view.bytes()));
  state.counters["taps"] = static_cast<double>(ref->table_multi.view.num_taps());
}
BENCHMARK(BM_ours_remap_x2_multitap)->Unit(benchmark::kMicrosecond);

void BM_ours_remap_x2_singletap(benchmark::State& state) {
  std::vector<std::uint8_t> f(static_cast<std::size_t>(out_w) * out_h), r(f.size());
  for (auto _ : state) remap_pair(ref->table_single.view, f, r);
  set_bytes_counter(state, "table_bytes", static_cast<double>(ref->table_single.view.bytes()));
  state.counters["taps"] = static_cast<double>(ref->table_single.view.num_taps());
}
BENCHMARK(BM_ours_remap_x2_singletap)->Unit(benchmark::kMicrosecond);

// Whether the entry is skipped: it needs AVX2 and the CPU has none.
bool skip_without_avx2(benchmark::State& state, bool needs_avx2) {
#if BEELINE_HAVE_X86_BACKENDS
  if (needs_avx2 && !__builtin_cpu_supports("avx2")) {
    state.SkipWithError("no AVX2 on this CPU");
    return true;
  }
#endif
  (void)state, (void)needs_avx2;
  return false;
}

// The same remaps with each backend (remap/remap.hpp), for the comparison in
// one run; the two above run the build's default backend.
template <typename Backend>
void remap_pair_with(const beeline::RemapTableView& t, std::vector<std::uint8_t>& f, std::vector<std::uint8_t>& r) {
  beeline::Status s1 = beeline::remap<Backend>(t, view_of(ref->raw_front, raw_w, raw_h), view_of(f, out_w, out_h));
  beeline::Status s2 = beeline::remap<Backend>(t, view_of(ref->raw_rear, raw_w, raw_h), view_of(r, out_w, out_h));
  keep_pair(s1, s2, f, r);
}

template <typename Backend>
void BM_ours_remap_x2_backend(benchmark::State& state, bool multi, bool needs_avx2) {
  if (skip_without_avx2(state, needs_avx2)) return;
  const beeline::RemapTableView& t = multi ? ref->table_multi.view : ref->table_single.view;
  std::vector<std::uint8_t> f(static_cast<std::size_t>(out_w) * out_h), r(f.size());
  for (auto _ : state) remap_pair_with<Backend>(t, f, r);
  state.counters["taps"] = static_cast<double>(t.num_taps());
}
void BM_ours_remap_x2_multitap_scalar(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Scalar>(s, true, false); }
void BM_ours_remap_x2_singletap_scalar(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Scalar>(s, false, false); }
BENCHMARK(BM_ours_remap_x2_multitap_scalar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_singletap_scalar)->Unit(benchmark::kMicrosecond);
#if BEELINE_HAVE_X86_BACKENDS
void BM_ours_remap_x2_multitap_sse2(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Sse2>(s, true, false); }
void BM_ours_remap_x2_singletap_sse2(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Sse2>(s, false, false); }
void BM_ours_remap_x2_multitap_avx2(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Avx2>(s, true, true); }
void BM_ours_remap_x2_singletap_avx2(benchmark::State& s) { BM_ours_remap_x2_backend<beeline::remap_backend::Avx2>(s, false, true); }
BENCHMARK(BM_ours_remap_x2_multitap_sse2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_singletap_sse2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_multitap_avx2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_singletap_avx2)->Unit(benchmark::kMicrosecond);
#endif

// The packed tables (remap/packed_table.hpp): the same images, offsets and
// weights loaded instead of computed.
template <typename Backend>
void remap_pair_packed(const beeline::PackedRemapTableView& t, std::vector<std::uint8_t>& f,
                       std::vector<std::uint8_t>& r) {
  beeline::Status s1 = beeline::remap_packed<Backend>(t, view_of(ref->raw_front, raw_w, raw_h), view_of(f, out_w, out_h));
  beeline::Status s2 = beeline::remap_packed<Backend>(t, view_of(ref->raw_rear, raw_w, raw_h), view_of(r, out_w, out_h));
  keep_pair(s1, s2, f, r);
}

template <typename Backend>
void BM_ours_remap_x2_packed_backend(benchmark::State& state, bool multi, bool needs_avx2) {
  if (skip_without_avx2(state, needs_avx2)) return;
  const beeline::PackedRemapTableView& t = multi ? ref->packed_multi.view : ref->packed_single.view;
  std::vector<std::uint8_t> f(static_cast<std::size_t>(out_w) * out_h), r(f.size()), wf(f.size()), wr(f.size());
  remap_pair_with<beeline::remap_backend::Scalar>(multi ? ref->table_multi.view : ref->table_single.view, wf, wr);
  remap_pair_packed<Backend>(t, f, r);
  if (f != wf || r != wr) {
    state.SkipWithError("packed remap differs from the table's");
    return;
  }
  for (auto _ : state) remap_pair_packed<Backend>(t, f, r);
  state.counters["tap_lanes"] = static_cast<double>(t.vectors()) * beeline::remap_packed_lanes;
  set_bytes_counter(state, "table_bytes", static_cast<double>(t.bytes()));
}
void BM_ours_remap_x2_packed_multitap(benchmark::State& s) { BM_ours_remap_x2_packed_backend<beeline::remap_backend::Default>(s, true, false); }
void BM_ours_remap_x2_packed_singletap(benchmark::State& s) { BM_ours_remap_x2_packed_backend<beeline::remap_backend::Default>(s, false, false); }
void BM_ours_remap_x2_packed_multitap_scalar(benchmark::State& s) { BM_ours_remap_x2_packed_backend<beeline::remap_backend::Scalar>(s, true, false); }
BENCHMARK(BM_ours_remap_x2_packed_multitap)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_packed_singletap)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ours_remap_x2_packed_multitap_scalar)->Unit(benchmark::kMicrosecond);
#if BEELINE_HAVE_X86_BACKENDS
void BM_ours_remap_x2_packed_multitap_avx2(benchmark::State& s) { BM_ours_remap_x2_packed_backend<beeline::remap_backend::Avx2>(s, true, true); }
BENCHMARK(BM_ours_remap_x2_packed_multitap_avx2)->Unit(benchmark::kMicrosecond);

#if BEELINE_HAVE_X86_BACKENDS
// The floor under any remap of the two raw frames: reading them once, 2 x
// 1280 x 960 bytes, a cache line a step (four 16-byte loads summed in four
// chains, which the loads bound). BM_read_raw_x2 reads them from where the
// remap entries do, the caches, as the loop repeats them; _uncached first
// flushes them (clflush, outside the timing), so that they come from DRAM,
// as a camera's new frame would.
__attribute__((target("sse2"))) std::uint64_t read_lines(const std::vector<std::uint8_t>& img) {
  __m128i s[4] = {_mm_setzero_si128(), _mm_setzero_si128(), _mm_setzero_si128(), _mm_setzero_si128()};
  const std::size_t lines = img.size() / 64;
  for (std::size_t i = 0; i < lines; ++i)
    for (int k = 0; k < 4; ++k)
      s[k] = _mm_add_epi64(s[k], _mm_loadu_si128(reinterpret_cast<const __m128i*>(img.data() + 64 * i + 16 * k)));
  alignas(16) std::uint64_t out[2];
  _mm_store_si128(reinterpret_cast<__m128i*>(out), _mm_add_epi64(_mm_add_epi64(s[0], s[1]), _mm_add_epi64(s[2], s[3])));
  return out[0] + out[1];
}
void read_raw_x2(benchmark::State& state, bool flush) {
  static_assert(raw_w * raw_h % 64 == 0, "whole cache lines");
  for (auto _ : state) {
    if (flush) {
      state.PauseTiming();
      for (const auto* img : {&ref->raw_front, &ref->raw_rear})
        for (std::size_t i = 0; i < img->size(); i += 64) _mm_clflush(img->data() + i);
      _mm_mfence();
      state.ResumeTiming();
    }
    std::uint64_t sum = read_lines(ref->raw_front) + read_lines(ref->raw_rear);
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * raw_w * raw_h);
}
void BM_read_raw_x2(benchmark::State& state) { read_raw_x2(state, false); }
void BM_read_raw_x2_uncached(benchmark::State& state) { read_raw_x2(state, true); }
BENCHMARK(BM_read_raw_x2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_read_raw_x2_uncached)->Unit(benchmark::kMicrosecond);
#endif
#endif

template <typename Backend = beeline::scharr_backend::Default>
void scharr_pair(const std::vector<std::uint8_t>& f, const std::vector<std::uint8_t>& r, std::vector<std::uint8_t>& gf,
                 std::vector<std::uint8_t>& gr) {
  beeline::Status s1 =
      beeline::scharr_u8<Backend>(view_of(f, out_w, out_h), view_of(gf, out_w, out_h), beeline::Axis::y, 2);
  beeline::Status s2 =
      beeline::scharr_u8<Backend>(view_of(r, out_w, out_h), view_of(gr, out_w, out_h), beeline::Axis::y, 2);
  benchmark::DoNotOptimize(s1);
  benchmark::DoNotOptimize(s2);
  benchmark::DoNotOptimize(gf.data());
  benchmark::DoNotOptimize(gr.data());
  benchmark::ClobberMemory();
}

void BM_ours_scharr_u8_x2(benchmark::State& state) {
  std::vector<std::uint8_t> gf(static_cast<std::size_t>(out_w) * out_h), gr(gf.size());
  for (auto _ : state) scharr_pair(ref->rem_front, ref->rem_rear, gf, gr);
}
BENCHMARK(BM_ours_scharr_u8_x2)->Unit(benchmark::kMicrosecond);

// The scalar specification, for the backend's ratio.
void BM_ours_scharr_u8_x2_scalar(benchmark::State& state) {
  std::vector<std::uint8_t> gf(static_cast<std::size_t>(out_w) * out_h), gr(gf.size());
  for (auto _ : state) scharr_pair<beeline::scharr_backend::Scalar>(ref->rem_front, ref->rem_rear, gf, gr);
}
BENCHMARK(BM_ours_scharr_u8_x2_scalar)->Unit(benchmark::kMicrosecond);

#if BEELINE_HAVE_X86_BACKENDS
// The x86 backends held, for their ratio in one run (the default is the dispatch).
void BM_ours_scharr_u8_x2_sse2(benchmark::State& state) {
  std::vector<std::uint8_t> gf(static_cast<std::size_t>(out_w) * out_h), gr(gf.size());
  for (auto _ : state) scharr_pair<beeline::scharr_backend::Sse2>(ref->rem_front, ref->rem_rear, gf, gr);
}
BENCHMARK(BM_ours_scharr_u8_x2_sse2)->Unit(benchmark::kMicrosecond);
void BM_ours_scharr_u8_x2_avx2(benchmark::State& state) {
  if (!beeline::cpu_has_avx2()) {
    state.SkipWithError("this CPU has no AVX2");
    return;
  }
  std::vector<std::uint8_t> gf(static_cast<std::size_t>(out_w) * out_h), gr(gf.size());
  for (auto _ : state) scharr_pair<beeline::scharr_backend::Avx2>(ref->rem_front, ref->rem_rear, gf, gr);
}
BENCHMARK(BM_ours_scharr_u8_x2_avx2)->Unit(benchmark::kMicrosecond);
#endif

// The int16 output alone (the like-for-like of cv::Scharr CV_16S without conversion).
void BM_ours_scharr_s16_x2(benchmark::State& state) {
  std::vector<std::int16_t> gf(static_cast<std::size_t>(out_w) * out_h), gr(gf.size());
  for (auto _ : state) {
    beeline::Status s1 = beeline::scharr(view_of(ref->rem_front, out_w, out_h),
                                         beeline::ImageView<std::int16_t>(gf.data(), out_w, out_h));
    beeline::Status s2 = beeline::scharr(view_of(ref->rem_rear, out_w, out_h),
                                         beeline::ImageView<std::int16_t>(gr.data(), out_w, out_h));
    benchmark::DoNotOptimize(s1);
    benchmark::DoNotOptimize(s2);
    benchmark::DoNotOptimize(gf.data());
    benchmark::DoNotOptimize(gr.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ours_scharr_s16_x2)->Unit(benchmark::kMicrosecond);

template <typename M>
void match_once(M& m, const std::vector<std::uint8_t>& gf, const std::vector<std::uint8_t>& gr,
                std::vector<beeline::disparity_q4>& disp) {
  beeline::Status s = m.match(view_of(gf, out_w, out_h), view_of(gr, out_w, out_h),
                              beeline::ImageView<beeline::disparity_q4>(disp.data(), out_w, out_h));
  benchmark::DoNotOptimize(s);
  benchmark::DoNotOptimize(disp.data());
  benchmark::ClobberMemory();
}

void BM_ours_match_bidirectional(benchmark::State& state) {
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(out_w) * out_h);
  for (auto _ : state) match_once(matcher_lr, ref->grad_front, ref->grad_rear, disp);
  set_bytes_counter(state, "working_bytes", static_cast<double>(bench::Matcher::working_bytes));
}
BENCHMARK(BM_ours_match_bidirectional)->Unit(benchmark::kMicrosecond);

void BM_ours_match_one_way(benchmark::State& state) {
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(out_w) * out_h);
  for (auto _ : state) match_once(matcher_nolr, ref->grad_front, ref->grad_rear, disp);
  set_bytes_counter(state, "working_bytes", static_cast<double>(bench::Matcher::working_bytes));
}
BENCHMARK(BM_ours_match_one_way)->Unit(benchmark::kMicrosecond);

// Per backend: BM_ours_match_{bidirectional,one_way}/{scalar,sse2,avx2,avx512},
// registered in main() for the backends this CPU runs.
template <typename Backend>
void BM_ours_match_backend(benchmark::State& state, MatcherWith<Backend>* m) {
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(out_w) * out_h);
  for (auto _ : state) match_once(*m, ref->grad_front, ref->grad_rear, disp);
  set_bytes_counter(state, "working_bytes", static_cast<double>(MatcherWith<Backend>::working_bytes));
}

template <typename Backend>
void register_backend(BackendMatchers<Backend>& ms) {
  const std::string name = beeline::to_string(Backend::target);
  bench::require(ms.lr.configure(bench::match_params(true), out_w, out_h), "configure");
  bench::require(ms.nolr.configure(bench::match_params(false), out_w, out_h), "configure");
  benchmark::RegisterBenchmark(("BM_ours_match_bidirectional/" + name).c_str(), BM_ours_match_backend<Backend>, &ms.lr)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(("BM_ours_match_one_way/" + name).c_str(), BM_ours_match_backend<Backend>, &ms.nolr)
      ->Unit(benchmark::kMicrosecond);
  // Every backend must give the default backend's map, bit for bit.
  std::vector<beeline::disparity_q4> want(static_cast<std::size_t>(out_w) * out_h), got(want.size());
  for (bool lr : {true, false}) {
    match_once(lr ? matcher_lr : matcher_nolr, ref->grad_front, ref->grad_rear, want);
    match_once(lr ? ms.lr : ms.nolr, ref->grad_front, ref->grad_rear, got);
    if (got != want) {
      std::fprintf(stderr, "backend %s differs from the default backend\n", name.c_str());
      std::exit(1);
    }
  }
  std::printf("backend %s: registered, bit-exact with the default backend (%s)\n", name.c_str(),
              beeline::to_string(bench::Matcher::backend::target));
}

// Which remap tables a frame uses: the multi-tap default, its packed form,
// or the single-tap table (like cv::remap's one bilinear sample a pixel).
enum class Tables { multi, packed, single };

// The images between the stages of one frame.
struct FrameImages {
  std::vector<std::uint8_t> f, r, gf, gr;
  std::vector<beeline::disparity_q4> disp;
  FrameImages() : f(static_cast<std::size_t>(out_w) * out_h), r(f.size()), gf(f.size()), gr(f.size()), disp(f.size()) {}
  // remap x2 (see Tables) + scharr_u8 x2 + bidirectional match.
  void run(Tables tables = Tables::multi) {
    if (tables == Tables::packed)
      remap_pair_packed<beeline::remap_backend::Default>(ref->packed_multi.view, f, r);
    else
      remap_pair(tables == Tables::single ? ref->table_single.view : ref->table_multi.view, f, r);
    scharr_pair(f, r, gf, gr);
    match_once(matcher_lr, gf, gr, disp);
  }
};

// The whole frame so far: remap x2 (multi-tap default) + scharr_u8 x2 + bidirectional match.
void BM_ours_frame(benchmark::State& state) {
  FrameImages im;
  for (auto _ : state) im.run();
  // Two tables (one per camera on a real rig), the matcher, and the images
  // between stages: 2 remapped + 2 gradient (8 bit) + 1 disparity (16 bit).
  const std::size_t px = static_cast<std::size_t>(out_w) * out_h;
  set_bytes_counter(state, "working_bytes",
                    static_cast<double>(2 * ref->table_multi.view.bytes() + bench::Matcher::working_bytes + 6 * px));
}
BENCHMARK(BM_ours_frame)->Unit(benchmark::kMicrosecond);

// The same with the packed remap tables (the same images).
void BM_ours_frame_packed(benchmark::State& state) {
  FrameImages im;
  for (auto _ : state) im.run(Tables::packed);
  const std::size_t px = static_cast<std::size_t>(out_w) * out_h;
  set_bytes_counter(state, "working_bytes",
                    static_cast<double>(2 * ref->packed_multi.view.bytes() + bench::Matcher::working_bytes + 6 * px));
}
BENCHMARK(BM_ours_frame_packed)->Unit(benchmark::kMicrosecond);

// The whole frame, to attitude: BM_ours_frame, then the guarded
// closed-form plane fit of the map (geometry/plane_fit.hpp: two passes,
// the second on the pixels whose predicted disparity is at least 0.375 px).
beeline::RayTable<out_w, out_h> rays;  // static storage, as on the target
float k_m_px = 0.0f;

void frame_to_attitude(benchmark::State& state, Tables tables) {
  FrameImages im;
  for (auto _ : state) {
    im.run(tables);
    beeline::PlaneEstimate<float> e;
    beeline::Status st = beeline::fit_plane_guarded(
        beeline::ImageView<const beeline::disparity_q4>{im.disp.data(), out_w, out_h}, rays, k_m_px,
        beeline::PlaneFitParams{}, e);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(e);
  }
}
void BM_ours_frame_to_attitude(benchmark::State& state) { frame_to_attitude(state, Tables::multi); }
BENCHMARK(BM_ours_frame_to_attitude)->Unit(benchmark::kMicrosecond);
// The same with the packed remap tables.
void BM_ours_frame_to_attitude_packed(benchmark::State& state) { frame_to_attitude(state, Tables::packed); }
BENCHMARK(BM_ours_frame_to_attitude_packed)->Unit(benchmark::kMicrosecond);
// With the single-tap tables: the remap like for like with OpenCV's chain,
// whose cv::remap takes one bilinear sample a pixel.
void BM_ours_frame_to_attitude_singletap(benchmark::State& state) { frame_to_attitude(state, Tables::single); }
BENCHMARK(BM_ours_frame_to_attitude_singletap)->Unit(benchmark::kMicrosecond);

#if BEELINE_X86_DISPATCH
// The default backends' run-time dispatch (core/dispatch.hpp) held on SSE2
// (what a plain x86-64 build ran before it dispatched) or on AVX2 (before
// the matcher's AVX-512 backend), for the ratios in one run.
void frame_to_attitude_held(benchmark::State& state, Tables tables, beeline::Target t) {
  if (beeline::set_x86_dispatch(t) != beeline::Status::ok) {
    state.SkipWithError("this CPU cannot run the backend");
    return;
  }
  frame_to_attitude(state, tables);
  bench::require(beeline::set_x86_dispatch(beeline::Target::x86_dispatch), "set_x86_dispatch");
}
void BM_ours_frame_to_attitude_dispatch_sse2(benchmark::State& state) {
  frame_to_attitude_held(state, Tables::multi, beeline::Target::sse2);
}
BENCHMARK(BM_ours_frame_to_attitude_dispatch_sse2)->Unit(benchmark::kMicrosecond);
void BM_ours_frame_to_attitude_packed_dispatch_sse2(benchmark::State& state) {
  frame_to_attitude_held(state, Tables::packed, beeline::Target::sse2);
}
BENCHMARK(BM_ours_frame_to_attitude_packed_dispatch_sse2)->Unit(benchmark::kMicrosecond);
void BM_ours_frame_to_attitude_packed_dispatch_avx2(benchmark::State& state) {
  frame_to_attitude_held(state, Tables::packed, beeline::Target::avx2);
}
BENCHMARK(BM_ours_frame_to_attitude_packed_dispatch_avx2)->Unit(benchmark::kMicrosecond);
#endif

#if BEELINE_BENCH_HAVE_OPENCV
// ---------------------------------------------------------------- OpenCV

// The layout StereoBM needs: transposed and mirrored, T(x, c) = remapped(c, k = out_h - 1 - x),
// so that the front pixel x matches the rear pixel x - d (StereoBM's left -> right with
// left = front, right = rear), and the disparity stays front-referenced as ours.
struct CvPeer {
  cv::Mat map1, map2;      // 200 x 288, our layout (CV_16SC2 + CV_16UC1)
  cv::Mat map1_t, map2_t;  // 288 x 200 (width x height), StereoBM's layout
  cv::Mat raw_front, raw_rear;
  cv::Mat grad_front_t, grad_rear_t;  // the chain's Scharr + conversion outputs, StereoBM layout
  cv::Ptr<cv::StereoBM> bm;
  cv::Ptr<cv::StereoBM> bm_disp12;

  static cv::Ptr<cv::StereoBM> make_bm(int disp12) {
    cv::Ptr<cv::StereoBM> b = cv::StereoBM::create(bench::num_disp, bench::window);
    // Like ours: no uniqueness, no texture threshold, no speckle filter. The
    // default prefilter (x-Sobel, cap 31) cannot be switched off.
    b->setUniquenessRatio(0);
    b->setTextureThreshold(0);
    b->setSpeckleWindowSize(0);
    b->setSpeckleRange(0);
    b->setMinDisparity(0);
    b->setDisp12MaxDiff(disp12);
    return b;
  }

  CvPeer() {
    // Maps from our camera model in double, stored as float, then fixed point.
    const beeline::detail::RemapGeometry g(ref->cam, bench::reference_params(1));
    cv::Mat mx(out_h, out_w, CV_32F), my(out_h, out_w, CV_32F);
    cv::Mat mxt(out_w, out_h, CV_32F), myt(out_w, out_h, CV_32F);
    for (int k = 0; k < out_h; ++k) {
      for (int c = 0; c < out_w; ++c) {
        double u = 0, v = 0;
        if (!g.project(c, k, u, v) || !g.inside(u, v)) u = v = -10.0;  // unmapped: the border value 0, as ours
        mx.at<float>(k, c) = static_cast<float>(u);
        my.at<float>(k, c) = static_cast<float>(v);
        mxt.at<float>(c, out_h - 1 - k) = static_cast<float>(u);
        myt.at<float>(c, out_h - 1 - k) = static_cast<float>(v);
      }
    }
    cv::convertMaps(mx, my, map1, map2, CV_16SC2, false);
    cv::convertMaps(mxt, myt, map1_t, map2_t, CV_16SC2, false);
    raw_front = cv::Mat(raw_h, raw_w, CV_8U, ref->raw_front.data());
    raw_rear = cv::Mat(raw_h, raw_w, CV_8U, ref->raw_rear.data());
    bm = make_bm(-1);
    bm_disp12 = make_bm(1);
    cv::Mat rf, rr;
    remap_pair(map1_t, map2_t, rf, rr);
    cv::Mat sf, sr;
    scharr_pair(rf, rr, 1, 0, sf, sr, grad_front_t, grad_rear_t);
  }

  std::size_t map_bytes() const { return map1.total() * map1.elemSize() + map2.total() * map2.elemSize(); }

  void remap_pair(const cv::Mat& m1, const cv::Mat& m2, cv::Mat& f, cv::Mat& r) const {
    cv::remap(raw_front, f, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::remap(raw_rear, r, m1, m2, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  // cv::Scharr CV_16S, then the same 8-bit mapping as scharr_u8 (shift 2):
  // 128 + g / 4, saturated (convertTo rounds half to even where ours rounds half up).
  static void scharr_pair(const cv::Mat& f, const cv::Mat& r, int dx, int dy, cv::Mat& sf, cv::Mat& sr, cv::Mat& gf,
                          cv::Mat& gr) {
    cv::Scharr(f, sf, CV_16S, dx, dy);
    cv::Scharr(r, sr, CV_16S, dx, dy);
    sf.convertTo(gf, CV_8U, 0.25, 128.0);
    sr.convertTo(gr, CV_8U, 0.25, 128.0);
  }
  // One pass: front-referenced disparity (CV_16S, Q4, invalid = -16).
  void one_pass(const cv::Mat& gf, const cv::Mat& gr, cv::Mat& disp) const { bm->compute(gf, gr, disp); }

  // A true left-right check: a second pass with the pair swapped and flipped
  // (so that the rear image becomes StereoBM's left), flipped back, then the
  // same consistency test as ours (tolerance 1 px, 16 in Q4).
  struct TwoPassBuffers {
    cv::Mat disp_r_flipped, disp_r, gf_flipped, gr_flipped;
  };
  void two_pass(const cv::Mat& gf, const cv::Mat& gr, cv::Mat& disp, TwoPassBuffers& b) const {
    bm->compute(gf, gr, disp);
    cv::flip(gf, b.gf_flipped, 1);
    cv::flip(gr, b.gr_flipped, 1);
    bm->compute(b.gr_flipped, b.gf_flipped, b.disp_r_flipped);
    cv::flip(b.disp_r_flipped, b.disp_r, 1);
    // disp_r(x) = d: rear pixel x matches front pixel x + d.
    const int w = disp.cols;
    for (int y = 0; y < disp.rows; ++y) {
      std::int16_t* dl = disp.ptr<std::int16_t>(y);
      const std::int16_t* dr = b.disp_r.ptr<std::int16_t>(y);
      for (int x = 0; x < w; ++x) {
        const int v = dl[x];
        if (v < 0) continue;
        const int xr = x - ((v + 8) >> 4);
        const int rv = xr >= 0 ? dr[xr] : -16;
        if (rv < 0 || std::abs(v - rv) > 16) dl[x] = -16;
      }
    }
  }
};

CvPeer* cvp = nullptr;

void clobber(const cv::Mat& m) {
  benchmark::DoNotOptimize(m.data);
  benchmark::ClobberMemory();
}

void BM_cv_remap_x2_fixedpoint(benchmark::State& state) {
  cv::Mat f, r;
  for (auto _ : state) {
    cvp->remap_pair(cvp->map1, cvp->map2, f, r);
    clobber(f);
    clobber(r);
  }
  set_bytes_counter(state, "table_bytes", static_cast<double>(cvp->map_bytes()));
}
BENCHMARK(BM_cv_remap_x2_fixedpoint)->Unit(benchmark::kMicrosecond);

// The same maps in StereoBM's layout (the transpose and mirror come free with the maps).
void BM_cv_remap_x2_fixedpoint_transposed(benchmark::State& state) {
  cv::Mat f, r;
  for (auto _ : state) {
    cvp->remap_pair(cvp->map1_t, cvp->map2_t, f, r);
    clobber(f);
    clobber(r);
  }
  set_bytes_counter(state, "table_bytes", static_cast<double>(cvp->map_bytes()));
}
BENCHMARK(BM_cv_remap_x2_fixedpoint_transposed)->Unit(benchmark::kMicrosecond);

void BM_cv_scharr_x2_plus_convert(benchmark::State& state) {
  const cv::Mat f(out_h, out_w, CV_8U, ref->rem_front.data()), r(out_h, out_w, CV_8U, ref->rem_rear.data());
  cv::Mat sf, sr, gf, gr;
  for (auto _ : state) {
    CvPeer::scharr_pair(f, r, 0, 1, sf, sr, gf, gr);
    clobber(gf);
    clobber(gr);
  }
}
BENCHMARK(BM_cv_scharr_x2_plus_convert)->Unit(benchmark::kMicrosecond);

void BM_cv_scharr_x2_s16_only(benchmark::State& state) {
  const cv::Mat f(out_h, out_w, CV_8U, ref->rem_front.data()), r(out_h, out_w, CV_8U, ref->rem_rear.data());
  cv::Mat sf, sr;
  for (auto _ : state) {
    cv::Scharr(f, sf, CV_16S, 0, 1);
    cv::Scharr(r, sr, CV_16S, 0, 1);
    clobber(sf);
    clobber(sr);
  }
}
BENCHMARK(BM_cv_scharr_x2_s16_only)->Unit(benchmark::kMicrosecond);

void BM_cv_convert_x2_only(benchmark::State& state) {
  const cv::Mat f(out_h, out_w, CV_8U, ref->rem_front.data()), r(out_h, out_w, CV_8U, ref->rem_rear.data());
  cv::Mat sf, sr, gf, gr;
  cv::Scharr(f, sf, CV_16S, 0, 1);
  cv::Scharr(r, sr, CV_16S, 0, 1);
  for (auto _ : state) {
    sf.convertTo(gf, CV_8U, 0.25, 128.0);
    sr.convertTo(gr, CV_8U, 0.25, 128.0);
    clobber(gf);
    clobber(gr);
  }
}
BENCHMARK(BM_cv_convert_x2_only)->Unit(benchmark::kMicrosecond);

void BM_cv_stereobm_one_pass(benchmark::State& state) {
  cv::Mat disp;
  for (auto _ : state) {
    cvp->one_pass(cvp->grad_front_t, cvp->grad_rear_t, disp);
    clobber(disp);
  }
}
BENCHMARK(BM_cv_stereobm_one_pass)->Unit(benchmark::kMicrosecond);

void BM_cv_stereobm_one_pass_disp12(benchmark::State& state) {
  cv::Mat disp;
  for (auto _ : state) {
    cvp->bm_disp12->compute(cvp->grad_front_t, cvp->grad_rear_t, disp);
    clobber(disp);
  }
}
BENCHMARK(BM_cv_stereobm_one_pass_disp12)->Unit(benchmark::kMicrosecond);

void BM_cv_stereobm_two_pass_lr(benchmark::State& state) {
  cv::Mat disp;
  CvPeer::TwoPassBuffers b;
  for (auto _ : state) {
    cvp->two_pass(cvp->grad_front_t, cvp->grad_rear_t, disp, b);
    clobber(disp);
  }
}
BENCHMARK(BM_cv_stereobm_two_pass_lr)->Unit(benchmark::kMicrosecond);

// OpenCV's chain: remap x2 (maps straight to StereoBM's layout), Scharr x2 +
// conversion, StereoBM two-pass with the left-right check.
struct CvFrame {
  cv::Mat f, r, sf, sr, gf, gr, disp;
  CvPeer::TwoPassBuffers b;
  void run() {
    cvp->remap_pair(cvp->map1_t, cvp->map2_t, f, r);
    CvPeer::scharr_pair(f, r, 1, 0, sf, sr, gf, gr);
    cvp->two_pass(gf, gr, disp, b);
  }
};

void BM_cv_frame(benchmark::State& state) {
  CvFrame fr;
  for (auto _ : state) {
    fr.run();
    clobber(fr.disp);
  }
}
BENCHMARK(BM_cv_frame)->Unit(benchmark::kMicrosecond);

// A least-squares plane fit as a desktop tool does it: the valid
// disparities' rays and values (px) into an N x 3 system, solved by
// cv::solve through the normal equations (Cholesky). The rays (the same
// table as ours, in float) are laid out as StereoBM's map: row c, column k.
struct CvFit {
  cv::Mat rays_t, a, b, q;
  void setup() {
    rays_t.create(out_w, out_h, CV_32FC3);
    for (int c = 0; c < out_w; ++c)
      for (int k = 0; k < out_h; ++k) {
        float f[3];
        rays.ray<float>(c, k, f);
        rays_t.at<cv::Vec3f>(c, k) = cv::Vec3f(f[0], f[1], f[2]);
      }
    a.create(out_w * out_h, 3, CV_32F);
    b.create(out_w * out_h, 1, CV_32F);
  }
  bool fit(const cv::Mat& disp) {  // CV_16S, Q4; invalid below 0
    int n = 0;
    for (int y = 0; y < disp.rows; ++y) {
      const std::int16_t* d = disp.ptr<std::int16_t>(y);
      const cv::Vec3f* f = rays_t.ptr<cv::Vec3f>(y);
      for (int x = 0; x < disp.cols; ++x) {
        if (d[x] < 0) continue;
        float* row = a.ptr<float>(n);
        row[0] = f[x][0], row[1] = f[x][1], row[2] = f[x][2];
        b.at<float>(n) = static_cast<float>(d[x]) / 16.0f;
        ++n;
      }
    }
    return n >= 3 && cv::solve(a.rowRange(0, n), b.rowRange(0, n), q, cv::DECOMP_NORMAL | cv::DECOMP_CHOLESKY);
  }
};
CvFit* cv_fit = nullptr;

void BM_cv_frame_to_attitude(benchmark::State& state) {
  CvFrame fr;
  for (auto _ : state) {
    fr.run();
    bool ok = cv_fit->fit(fr.disp);
    benchmark::DoNotOptimize(ok);
    clobber(cv_fit->q);
  }
}
BENCHMARK(BM_cv_frame_to_attitude)->Unit(benchmark::kMicrosecond);
#endif

// ---------------------------------------------------------------- set-up report

struct DispStats {
  int valid = 0;
  int total = 0;
  double mean = 0;
};

template <typename Get>
DispStats disparity_stats(int w, int h, Get get) {
  DispStats s;
  double sum = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int v = get(x, y);
      ++s.total;
      if (v >= 0) {
        ++s.valid;
        sum += v / 16.0;
      }
    }
  }
  s.mean = s.valid > 0 ? sum / s.valid : 0;
  return s;
}

void report_setup() {
  std::vector<beeline::disparity_q4> ours(static_cast<std::size_t>(out_w) * out_h);
  match_once(matcher_lr, ref->grad_front, ref->grad_rear, ours);
  const auto at = [&](int c, int k) { return int{ours[static_cast<std::size_t>(k) * out_w + static_cast<std::size_t>(c)]}; };
  const DispStats so = disparity_stats(out_w, out_h, at);
  std::printf("reference: raw %d x %d -> %d x %d, D = %d, window %d x %d\n", raw_w, raw_h, out_w, out_h,
              bench::num_disp, bench::window, bench::window);
  std::printf("memory: remap table multi-tap %zu B (%u taps) per camera, single-tap %zu B (%u taps) per camera; "
              "SadMatcher<%d,%d>::working_bytes %zu B\n",
              ref->table_multi.view.bytes(), ref->table_multi.view.num_taps(), ref->table_single.view.bytes(),
              ref->table_single.view.num_taps(), out_w, bench::num_disp, bench::Matcher::working_bytes);
  std::printf("ours (bidirectional): %d of %d pixels valid (%.1f %%), mean disparity %.2f px\n", so.valid, so.total,
              100.0 * so.valid / so.total, so.mean);
  {
    // Every remap backend timed here gives the scalar specification's bytes on the reference frame.
    std::vector<std::uint8_t> want(static_cast<std::size_t>(out_w) * out_h), want_r(want.size()), got(want.size()),
        got_r(want.size());
    std::printf("remap: default backend %s", beeline::to_string(beeline::remap_backend::Default::target));
#if BEELINE_X86_DISPATCH
    // The remap has no AVX-512 code: where the dispatch chose avx512, it runs AVX2.
    std::printf(" (running %s; dispatch choice %s)", beeline::detail::x86_dispatch_avx2() ? "avx2" : "sse2",
                beeline::to_string(beeline::x86_dispatch_choice()));
#endif
    for (const beeline::RemapTableView* t : {&ref->table_multi.view, &ref->table_single.view}) {
      remap_pair_with<beeline::remap_backend::Scalar>(*t, want, want_r);
      remap_pair(*t, got, got_r);
      std::printf("; %s: default %s", t == &ref->table_multi.view ? "multi-tap" : "single-tap",
                  got == want && got_r == want_r ? "= scalar" : "DIFFERS from scalar");
#if BEELINE_HAVE_X86_BACKENDS
      remap_pair_with<beeline::remap_backend::Sse2>(*t, got, got_r);
      std::printf(", sse2 %s", got == want && got_r == want_r ? "= scalar" : "DIFFERS from scalar");
      if (__builtin_cpu_supports("avx2")) {
        remap_pair_with<beeline::remap_backend::Avx2>(*t, got, got_r);
        std::printf(", avx2 %s", got == want && got_r == want_r ? "= scalar" : "DIFFERS from scalar");
      }
#endif
    }
    std::printf("\n");
  }
#if BEELINE_BENCH_HAVE_OPENCV
  std::printf("OpenCV %s: cv::remap maps CV_16SC2 + CV_16UC1 %zu B per camera; threads %d\n", CV_VERSION,
              cvp->map_bytes(), cv::getNumThreads());
  cv::Mat disp;
  CvPeer::TwoPassBuffers b;
  cvp->two_pass(cvp->grad_front_t, cvp->grad_rear_t, disp, b);
  const DispStats sc = disparity_stats(disp.cols, disp.rows, [&](int x, int y) { return int{disp.at<std::int16_t>(y, x)}; });
  // Agreement: StereoBM's pixel (x, row c) is our (c, k = out_h - 1 - x).
  int both = 0, agree = 0;
  for (int c = 0; c < out_w; ++c) {
    for (int k = 0; k < out_h; ++k) {
      const int a = at(c, k);
      const int bv = disp.at<std::int16_t>(c, out_h - 1 - k);
      if (a >= 0 && bv >= 0) {
        ++both;
        if (std::abs(a - bv) <= 16) ++agree;
      }
    }
  }
  std::printf("StereoBM two-pass: %d of %d pixels valid (%.1f %%), mean disparity %.2f px; "
              "valid in both: %d, of which within 1 px: %.1f %%\n",
              sc.valid, sc.total, 100.0 * sc.valid / sc.total, sc.mean, both, both > 0 ? 100.0 * agree / both : 0.0);
  // cv::remap (single-tap, fixed point) against our single-tap table.
  cv::Mat f, r;
  cvp->remap_pair(cvp->map1, cvp->map2, f, r);
  std::vector<std::uint8_t> of(static_cast<std::size_t>(out_w) * out_h);
  beeline::remap(ref->table_single.view, view_of(ref->raw_front, raw_w, raw_h), view_of(of, out_w, out_h));
  int maxdiff = 0;
  for (int k = 0; k < out_h; ++k)
    for (int c = 0; c < out_w; ++c)
      maxdiff = std::max(maxdiff, std::abs(int{f.at<std::uint8_t>(k, c)} - int{of[static_cast<std::size_t>(k) * out_w + static_cast<std::size_t>(c)]}));
  std::printf("single-tap remap vs cv::remap (fixed point): largest difference %d grey levels\n", maxdiff);
#endif
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
#if BEELINE_BENCH_HAVE_OPENCV
  cv::setNumThreads(1);
#endif
  static bench::Reference reference;
  ref = &reference;
  bench::require(matcher_lr.configure(bench::match_params(true), out_w, out_h), "configure");
  bench::require(matcher_nolr.configure(bench::match_params(false), out_w, out_h), "configure");
  {
    beeline::RayParams rp;
    rp.width = out_w;
    rp.height = out_h;
    beeline::Ranging<float> rng;
    bench::require(beeline::generate_ray_table(rp, rays), "rays");
    bench::require(beeline::make_ranging(0.2f, out_h, static_cast<float>(rp.r_max), rng), "ranging");
    k_m_px = rng.k_m_px;
  }
#if BEELINE_BENCH_HAVE_OPENCV
  static CvPeer peer;
  cvp = &peer;
  static CvFit fit;
  fit.setup();
  cv_fit = &fit;
#endif
  report_setup();
  register_backend(matchers_scalar);
#if BEELINE_HAVE_X86_BACKENDS
  if (__builtin_cpu_supports("sse2")) register_backend(matchers_sse2);
  if (__builtin_cpu_supports("avx2")) register_backend(matchers_avx2);
  if (beeline::cpu_has_avx512()) register_backend(matchers_avx512);
#endif
  std::fflush(stdout);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
