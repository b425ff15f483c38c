// The run-time choice between the AVX-512, AVX2 and SSE2 backends, desktop x86 only
// (BEELINE_HAVE_X86_BACKENDS: g++ or clang on x86). Embedded builds never
// dispatch; the compile-time switch is core/target.hpp.
//
// The dispatch backends (remap_backend::X86Dispatch in remap/remap_dispatch.hpp,
// sad_backend::X86Dispatch in stereo/sad_dispatch.hpp) ask x86_dispatch_choice()
// (the remap: per row; the matcher: once per match()): one relaxed load and
// a predictable branch. Every choice gives the scalar specification's
// results bit for bit, so the choice changes the speed only, and it may be
// changed between calls, from any thread. Only the matcher has an AVX-512
// backend; where avx512 is chosen, the remap runs its AVX2 one.
#pragma once

#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <atomic>

namespace beeline {

// The CPU and the operating system support AVX2 (libgcc's and compiler-rt's
// CPU model, which checks the OS's saving of the YMM registers).
inline bool cpu_has_avx2() noexcept { return __builtin_cpu_supports("avx2") != 0; }
// AVX-512F and AVX-512BW, and the OS saves the ZMM and mask registers (as
// above). valgrind, which cannot run AVX-512, hides them.
inline bool cpu_has_avx512() noexcept {
  return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512bw") != 0;
}

namespace detail {
// 0: not decided yet (automatic); otherwise a Target value, sse2, avx2 or avx512.
inline std::atomic<unsigned char> x86_dispatch_state{0};
}  // namespace detail

// The backend the dispatch runs: the widest the CPU has, avx512, avx2 or
// sse2, unless set_x86_dispatch() chose.
inline Target x86_dispatch_choice() noexcept {
  unsigned char s = detail::x86_dispatch_state.load(std::memory_order_relaxed);
  if (s == 0) {
    s = static_cast<unsigned char>(cpu_has_avx512() ? Target::avx512
                                   : cpu_has_avx2() ? Target::avx2
                                                    : Target::sse2);
    detail::x86_dispatch_state.store(s, std::memory_order_relaxed);
  }
  return static_cast<Target>(s);
}

// Target::sse2, avx2 or avx512 fixes the choice (to compare them, or to
// keep a process on SSE2); Target::x86_dispatch restores the automatic one.
// Errors: bad_parameter for any other target, and for avx2 or avx512 on a
// CPU without it (the choice is then unchanged).
inline Status set_x86_dispatch(Target t) noexcept {
  if (t == Target::x86_dispatch) {
    detail::x86_dispatch_state.store(0, std::memory_order_relaxed);
    return Status::ok;
  }
  if (t != Target::sse2 && !(t == Target::avx2 && cpu_has_avx2()) && !(t == Target::avx512 && cpu_has_avx512()))
    return Status::bad_parameter;
  detail::x86_dispatch_state.store(static_cast<unsigned char>(t), std::memory_order_relaxed);
  return Status::ok;
}

namespace detail {
// The AVX2 code runs for avx2, and for avx512 where a kernel has no AVX-512 code.
inline bool x86_dispatch_avx2() noexcept {
  const Target t = x86_dispatch_choice();
  return t == Target::avx2 || t == Target::avx512;
}
}  // namespace detail

}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
