// The SAD matcher's run-time dispatch backend (desktop x86, core/dispatch.hpp):
// the matcher runs on the AVX2 backend (stereo/sad_avx2.hpp) where the CPU
// has AVX2, else on SSE2 (stereo/sad_sse2.hpp), chosen once per match(). Both are bit-exact with
// the scalar specification, so the choice changes the speed only. The
// default backend of a plain x86-64 build (BEELINE_X86_DISPATCH).
#pragma once

#include "beeline/core/dispatch.hpp"
#include "beeline/stereo/sad_avx2.hpp"
#include "beeline/stereo/sad_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS

namespace beeline {
namespace sad_backend {

// Over any two backends, so that a test can tell which one ran.
template <typename Avx2Backend, typename Sse2Backend>
struct X86DispatchOf {
  static_assert(Avx2Backend::rear_cost_ring == Sse2Backend::rear_cost_ring, "one matcher layout for both");
  static constexpr Target target = Target::x86_dispatch;
  static constexpr bool rear_cost_ring = Sse2Backend::rear_cost_ring;
  // SadMatcher::match() makes the choice once per call and runs every row on
  // the chosen backend's calls directly (sad_detail::dispatches).
  using avx2_backend = Avx2Backend;
  using sse2_backend = Sse2Backend;
  static bool avx2_chosen() noexcept { return ::beeline::detail::x86_dispatch_avx2(); }
  // Each forwards its arguments, as sad.hpp passes them, to the chosen
  // backend: the per-call form, for a caller of the hooks themselves.
  template <typename... A>
  static int accumulate_absdiff(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::accumulate_absdiff(a...)
                                                  : Sse2Backend::accumulate_absdiff(a...);
  }
  template <typename... A>
  static int slide_absdiff(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::slide_absdiff(a...) : Sse2Backend::slide_absdiff(a...);
  }
  template <typename... A>
  static int box_sum(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::box_sum(a...) : Sse2Backend::box_sum(a...);
  }
  template <typename... A>
  static int argmin(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::argmin(a...) : Sse2Backend::argmin(a...);
  }
  template <typename... A>
  static int decide_front(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::decide_front(a...) : Sse2Backend::decide_front(a...);
  }
  template <typename... A>
  static int decide_rear(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::decide_rear(a...) : Sse2Backend::decide_rear(a...);
  }
  template <typename... A>
  static int rear_fold(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::rear_fold(a...) : Sse2Backend::rear_fold(a...);
  }
  template <typename... A>
  static int check(A... a) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::check(a...) : Sse2Backend::check(a...);
  }
};

using X86Dispatch = X86DispatchOf<Avx2, Sse2>;

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
