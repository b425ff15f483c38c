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

// Over any two backends, so that a test can tell which one ran. Not a set of
// hooks itself: the matcher takes the choice and runs the chosen backend's.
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
};

using X86Dispatch = X86DispatchOf<Avx2, Sse2>;

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
