// The run-time choice between the AVX2 and SSE2 backends, desktop x86 only
// (BEELINE_HAVE_X86_BACKENDS: g++ or clang on x86). Embedded builds never
// dispatch; the compile-time switch is core/target.hpp.
//
// The dispatch backends (remap_backend::X86Dispatch in remap/remap_dispatch.hpp,
// sad_backend::X86Dispatch in stereo/sad_dispatch.hpp) ask x86_dispatch_choice()
// at every backend call (per row, or per row and disparity): one relaxed load
// and a predictable branch. Both choices give the scalar specification's
// results bit for bit, so the choice changes the speed only, and it may be
// changed between calls, from any thread.
#pragma once

#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_X86_BACKENDS
#include <atomic>

namespace beeline {

// The CPU and the operating system support AVX2 (libgcc's and compiler-rt's
// CPU model, which checks the OS's saving of the YMM registers).
inline bool cpu_has_avx2() noexcept { return __builtin_cpu_supports("avx2") != 0; }

namespace detail {
// 0: not decided yet (automatic); otherwise a Target value, sse2 or avx2.
inline std::atomic<unsigned char> x86_dispatch_state{0};
}  // namespace detail

// The backend the dispatch runs: avx2 where the CPU has it, else sse2,
// unless set_x86_dispatch() chose.
inline Target x86_dispatch_choice() noexcept {
  unsigned char s = detail::x86_dispatch_state.load(std::memory_order_relaxed);
  if (s == 0) {
    s = static_cast<unsigned char>(cpu_has_avx2() ? Target::avx2 : Target::sse2);
    detail::x86_dispatch_state.store(s, std::memory_order_relaxed);
  }
  return static_cast<Target>(s);
}

// Target::sse2 or Target::avx2 fixes the choice (to compare the two, or to
// keep a process on SSE2); Target::x86_dispatch restores the automatic one.
// Errors: bad_parameter for any other target, and for avx2 on a CPU without
// it (the choice is then unchanged).
inline Status set_x86_dispatch(Target t) noexcept {
  if (t == Target::x86_dispatch) {
    detail::x86_dispatch_state.store(0, std::memory_order_relaxed);
    return Status::ok;
  }
  if (t != Target::sse2 && !(t == Target::avx2 && cpu_has_avx2())) return Status::bad_parameter;
  detail::x86_dispatch_state.store(static_cast<unsigned char>(t), std::memory_order_relaxed);
  return Status::ok;
}

namespace detail {
inline bool x86_dispatch_avx2() noexcept { return x86_dispatch_choice() == Target::avx2; }
}  // namespace detail

}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
