// One reference frame through our stages, N times (N from argv, default 1),
// for instruction counts under callgrind. Each stage is its own non-inlined
// extern "C" function, so that callgrind can collect it alone:
//
//   valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.frame
//     --toggle-collect=beeline_stage_remap --toggle-collect=beeline_stage_scharr
//     --toggle-collect=beeline_stage_match build/bench/bench/beeline_frame_once 10
//   callgrind_annotate --inclusive=yes /tmp/cg.frame | grep beeline_stage_
// (one command line; the continuation backslashes are left out here)
//
// (inclusive Ir of each stage / N = instructions per frame), or total Ir of
// N = 11 minus N = 1, divided by 10. Stages: remap x2 (multi-tap default, or
// single-tap with the argument "single"; its packed table, remap/packed_table.hpp,
// with "packed"), scharr_u8 x2, match (bidirectional,
// or one-way with "oneway"). Remap, Scharr and match run the build's default
// backends (a plain x86-64 build's: "x86-dispatch", AVX2 where the CPU has
// it), or the one named by the argument "scalar", "sse2", "avx2", "avx512"
// or "neon" (remap/remap.hpp, filter/scharr.hpp, stereo/sad.hpp; only the
// matcher has an AVX-512 backend, "avx512" runs the remap's and Scharr's
// AVX2 ones; valgrind cannot run AVX-512); "remap=NAME" sets the remap's alone.
//
// ARM (cross builds, no callgrind): with "only=remap", "only=scharr" or
// "only=match" the loop runs that stage alone, on the reference frame's
// stored inputs, so that an instruction-counting emulator run with N frames
// minus one with 0 frames (same arguments otherwise, e.g. "00" and "10")
// gives one stage's count: tools/qemu-insn-count/count_frame.sh.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "scene.hpp"

namespace {

std::vector<std::uint8_t> f, r, gf, gr;
std::vector<beeline::disparity_q4> disp;

// One matcher per backend (stereo/sad.hpp); the match stage runs the chosen one.
template <typename Backend>
beeline::SadMatcher<bench::out_w, bench::num_disp, Backend> matcher_with;

template <typename Backend>
int match_with() {
  using bench::view_of;
  return static_cast<int>(matcher_with<Backend>.match(
      view_of(gf, bench::out_w, bench::out_h), view_of(gr, bench::out_w, bench::out_h),
      beeline::ImageView<beeline::disparity_q4>(disp.data(), bench::out_w, bench::out_h)));
}

template <typename Backend>
beeline::Status configure_with(bool lr) {
  return matcher_with<Backend>.configure(bench::match_params(lr), bench::out_w, bench::out_h);
}

int (*match_chosen)() = match_with<bench::Matcher::backend>;

// The remap of both cameras with one backend (remap/remap.hpp).
template <typename Backend>
int remap_with(const beeline::RemapTableView& t, const bench::Reference& ref) {
  using bench::view_of;
  const beeline::Status s1 = beeline::remap<Backend>(t, view_of(ref.raw_front, bench::raw_w, bench::raw_h),
                                                     view_of(f, bench::out_w, bench::out_h));
  const beeline::Status s2 = beeline::remap<Backend>(t, view_of(ref.raw_rear, bench::raw_w, bench::raw_h),
                                                     view_of(r, bench::out_w, bench::out_h));
  return static_cast<int>(s1) | static_cast<int>(s2);
}

int (*remap_chosen)(const beeline::RemapTableView&, const bench::Reference&) = remap_with<beeline::remap_backend::Default>;

// The same with the packed table ("packed": remap/packed_table.hpp); t is
// only the table it was packed from.
const beeline::PackedRemapTableView* packed_chosen = nullptr;
template <typename Backend>
int remap_packed_with(const beeline::RemapTableView&, const bench::Reference& ref) {
  using bench::view_of;
  const beeline::Status s1 = beeline::remap_packed<Backend>(
      *packed_chosen, view_of(ref.raw_front, bench::raw_w, bench::raw_h), view_of(f, bench::out_w, bench::out_h));
  const beeline::Status s2 = beeline::remap_packed<Backend>(
      *packed_chosen, view_of(ref.raw_rear, bench::raw_w, bench::raw_h), view_of(r, bench::out_w, bench::out_h));
  return static_cast<int>(s1) | static_cast<int>(s2);
}

// The remap backend named `name`, or null if this build or CPU has none of that name.
int (*remap_named(const char* name, bool packed))(const beeline::RemapTableView&, const bench::Reference&) {
  namespace rb = beeline::remap_backend;
  if (std::strcmp(name, "scalar") == 0) return packed ? remap_packed_with<rb::Scalar> : remap_with<rb::Scalar>;
#if BEELINE_HAVE_X86_BACKENDS
  if (std::strcmp(name, "sse2") == 0) return packed ? remap_packed_with<rb::Sse2> : remap_with<rb::Sse2>;
  if ((std::strcmp(name, "avx2") == 0 && __builtin_cpu_supports("avx2")) ||
      (std::strcmp(name, "avx512") == 0 && beeline::cpu_has_avx512()))
    return packed ? remap_packed_with<rb::Avx2> : remap_with<rb::Avx2>;
  if (std::strcmp(name, "x86-dispatch") == 0)
    return packed ? remap_packed_with<rb::X86Dispatch> : remap_with<rb::X86Dispatch>;
#endif
#if BEELINE_HAVE_NEON_BACKEND
  if (std::strcmp(name, "neon") == 0) return packed ? remap_packed_with<rb::Neon> : remap_with<rb::Neon>;
#endif
  return nullptr;
}

// The Scharr pair with one backend (filter/scharr.hpp).
template <typename Backend>
int scharr_with() {
  using bench::view_of;
  const beeline::Status s1 =
      beeline::scharr_u8<Backend>(view_of(f, bench::out_w, bench::out_h), view_of(gf, bench::out_w, bench::out_h));
  const beeline::Status s2 =
      beeline::scharr_u8<Backend>(view_of(r, bench::out_w, bench::out_h), view_of(gr, bench::out_w, bench::out_h));
  return static_cast<int>(s1) | static_cast<int>(s2);
}

int (*scharr_chosen)() = scharr_with<beeline::scharr_backend::Default>;

// The Scharr backend named `name`, or null if this build has none of that name.
int (*scharr_named(const char* name))() {
  if (std::strcmp(name, "scalar") == 0) return scharr_with<beeline::scharr_backend::Scalar>;
#if BEELINE_HAVE_X86_BACKENDS
  if (std::strcmp(name, "sse2") == 0) return scharr_with<beeline::scharr_backend::Sse2>;
  if (std::strcmp(name, "avx2") == 0 || std::strcmp(name, "avx512") == 0)
    return beeline::cpu_has_avx2() ? scharr_with<beeline::scharr_backend::Avx2> : nullptr;
  if (std::strcmp(name, "x86-dispatch") == 0) return scharr_with<beeline::scharr_backend::X86Dispatch>;
#endif
#if BEELINE_HAVE_NEON_BACKEND
  if (std::strcmp(name, "neon") == 0) return scharr_with<beeline::scharr_backend::Neon>;
#endif
  return nullptr;
}

}  // namespace

extern "C" {

__attribute__((noinline)) int beeline_stage_remap(const beeline::RemapTableView* t, const bench::Reference* ref) {
  return remap_chosen(*t, *ref);
}

__attribute__((noinline)) int beeline_stage_scharr() { return scharr_chosen(); }

__attribute__((noinline)) int beeline_stage_match() { return match_chosen(); }

}  // extern "C"

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1;
  bool single = false, oneway = false, packed = false;
  const char* only = nullptr;  // one stage alone (the ARM instruction counts)
  const char* backend = beeline::to_string(bench::Matcher::backend::target);
  const char* remap_name = nullptr;  // the same as the matcher's when named
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "single") == 0) single = true;
    if (std::strcmp(argv[i], "oneway") == 0) oneway = true;
    if (std::strcmp(argv[i], "packed") == 0) packed = true;
    if (std::strcmp(argv[i], "scalar") == 0 || std::strcmp(argv[i], "sse2") == 0 || std::strcmp(argv[i], "avx2") == 0 ||
        std::strcmp(argv[i], "avx512") == 0 || std::strcmp(argv[i], "neon") == 0 ||
        std::strcmp(argv[i], "x86-dispatch") == 0)
      backend = argv[i];
    if (std::strncmp(argv[i], "only=", 5) == 0) only = argv[i] + 5;
    if (std::strncmp(argv[i], "remap=", 6) == 0) remap_name = argv[i] + 6;
  }
  if (remap_name == nullptr) remap_name = backend;
  remap_chosen = remap_named(remap_name, packed);
  if (remap_chosen == nullptr) {
    std::fprintf(stderr, "remap backend %s not available here\n", remap_name);
    return 1;
  }
  scharr_chosen = scharr_named(backend);
  if (scharr_chosen == nullptr) {
    std::fprintf(stderr, "Scharr backend %s not available here\n", backend);
    return 1;
  }
  const bool only_ok = only == nullptr || std::strcmp(only, "remap") == 0 || std::strcmp(only, "scharr") == 0 ||
                       std::strcmp(only, "match") == 0;
  if (n < 0 || !only_ok) {
    std::fprintf(stderr, "usage: %s N [single] [oneway] [packed] [scalar|sse2|avx2|avx512|neon|x86-dispatch] [remap=scalar|sse2|avx2|avx512|neon|x86-dispatch] [only=remap|scharr|match]\n", argv[0]);
    return 1;
  }
  static bench::Reference ref;
  const std::size_t px = static_cast<std::size_t>(bench::out_w) * bench::out_h;
  f.assign(px, 0);
  r.assign(px, 0);
  gf.assign(px, 0);
  gr.assign(px, 0);
  disp.assign(px, 0);
  if (std::strcmp(backend, "scalar") == 0) {
    match_chosen = match_with<beeline::sad_backend::Scalar>;
    bench::require(configure_with<beeline::sad_backend::Scalar>(!oneway), "configure");
#if BEELINE_HAVE_X86_BACKENDS
  } else if (std::strcmp(backend, "sse2") == 0) {
    match_chosen = match_with<beeline::sad_backend::Sse2>;
    bench::require(configure_with<beeline::sad_backend::Sse2>(!oneway), "configure");
  } else if (std::strcmp(backend, "avx2") == 0 && __builtin_cpu_supports("avx2")) {
    match_chosen = match_with<beeline::sad_backend::Avx2>;
    bench::require(configure_with<beeline::sad_backend::Avx2>(!oneway), "configure");
  } else if (std::strcmp(backend, "avx512") == 0 && beeline::cpu_has_avx512()) {
    match_chosen = match_with<beeline::sad_backend::Avx512>;
    bench::require(configure_with<beeline::sad_backend::Avx512>(!oneway), "configure");
  } else if (std::strcmp(backend, "x86-dispatch") == 0) {
    match_chosen = match_with<beeline::sad_backend::X86Dispatch>;
    bench::require(configure_with<beeline::sad_backend::X86Dispatch>(!oneway), "configure");
#endif
#if BEELINE_HAVE_NEON_BACKEND
  } else if (std::strcmp(backend, "neon") == 0) {
    match_chosen = match_with<beeline::sad_backend::Neon>;
    bench::require(configure_with<beeline::sad_backend::Neon>(!oneway), "configure");
#endif
  } else {
    std::fprintf(stderr, "backend %s not available here\n", backend);
    return 1;
  }
  const beeline::RemapTableView& t = single ? ref.table_single.view : ref.table_multi.view;
  packed_chosen = single ? &ref.packed_single.view : &ref.packed_multi.view;
  int status = 0;
  if (only == nullptr) {
    for (int i = 0; i < n; ++i) {
      status |= beeline_stage_remap(&t, &ref);
      status |= beeline_stage_scharr();
      status |= beeline_stage_match();
    }
  } else {
    // The stage's inputs from the reference frame (remapped with the multi-tap table).
    f = ref.rem_front, r = ref.rem_rear, gf = ref.grad_front, gr = ref.grad_rear;
    const char which = only[0];  // r, s or m
    for (int i = 0; i < n; ++i)
      status |= which == 'r' ? beeline_stage_remap(&t, &ref) : which == 's' ? beeline_stage_scharr() : beeline_stage_match();
  }
  long valid = 0;
  for (beeline::disparity_q4 d : disp) valid += d >= 0;
  std::printf("frames %d, table %s%s (%u taps, %s remap), match %s (%s backend): %ld valid disparities, status %d\n", n,
              single ? "single-tap" : "multi-tap", packed ? ", packed" : "", t.num_taps(), remap_name, oneway ? "one-way" : "bidirectional",
              backend, valid, status);
  return status == 0 ? 0 : 1;
}
