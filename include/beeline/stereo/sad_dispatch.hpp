// The SAD matcher's run-time dispatch backend (desktop x86, core/dispatch.hpp):
// the matcher runs on the AVX-512 backend (stereo/sad_avx512.hpp) where the
// CPU has AVX-512BW, else on AVX2 (stereo/sad_avx2.hpp) where it has AVX2,
// else on SSE2 (stereo/sad_sse2.hpp), chosen once per match(). All are
// bit-exact with the scalar specification, so the choice changes the speed
// only. The default backend of a plain x86-64 build (BEELINE_X86_DISPATCH).
#pragma once

#include "beeline/core/dispatch.hpp"
#include "beeline/stereo/sad_avx2.hpp"
#include "beeline/stereo/sad_avx512.hpp"
#include "beeline/stereo/sad_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS

namespace beeline {
namespace sad_backend {

// Over any three backends, so that a test can tell which one ran. Not a set
// of hooks itself: the matcher takes the choice and runs the chosen backend's.
template <typename Avx512Backend, typename Avx2Backend, typename Sse2Backend>
struct X86DispatchOf {
  static_assert(Avx512Backend::rear_cost_ring == Sse2Backend::rear_cost_ring &&
                    Avx2Backend::rear_cost_ring == Sse2Backend::rear_cost_ring,
                "one matcher layout for all");
  static constexpr Target target = Target::x86_dispatch;
  static constexpr bool rear_cost_ring = Sse2Backend::rear_cost_ring;
  // SadMatcher::match() makes the choice once per call and runs every row on
  // the chosen backend's calls directly (sad_detail::dispatches).
  using avx512_backend = Avx512Backend;
  using avx2_backend = Avx2Backend;
  using sse2_backend = Sse2Backend;
  static Target chosen() noexcept { return x86_dispatch_choice(); }
};

using X86Dispatch = X86DispatchOf<Avx512, Avx2, Sse2>;

}  // namespace sad_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
