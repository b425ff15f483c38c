// The remap's run-time dispatch backend (desktop x86, core/dispatch.hpp):
// every row goes to the AVX2 backend (remap/remap_avx2.hpp) where the CPU has
// AVX2, else to SSE2 (remap/remap_sse2.hpp). Both are bit-exact with the
// scalar specification, Status and bytes, so the choice changes the speed
// only. The default backend of a plain x86-64 build (BEELINE_X86_DISPATCH).
#pragma once

#include "beeline/core/dispatch.hpp"
#include "beeline/remap/remap_avx2.hpp"
#include "beeline/remap/remap_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS

namespace beeline {
namespace remap_backend {

// Over any two backends, so that a test can tell which one ran.
template <typename Avx2Backend, typename Sse2Backend>
struct X86DispatchOf {
  static constexpr Target target = Target::x86_dispatch;
  static bool row(const RemapTableView& t, const ImageView<const std::uint8_t>& raw, std::uint8_t* dst,
                  int k) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::row(t, raw, dst, k) : Sse2Backend::row(t, raw, dst, k);
  }
  static bool packed_row(const PackedRemapTableView& t, const std::uint8_t* raw, std::uint8_t* dst, int k) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::packed_row(t, raw, dst, k)
                                                  : Sse2Backend::packed_row(t, raw, dst, k);
  }
};

using X86Dispatch = X86DispatchOf<Avx2, Sse2>;

}  // namespace remap_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
