// The plane fit accumulation's run-time dispatch backend (desktop x86,
// core/dispatch.hpp): every row goes to the AVX2 backend
// (geometry/plane_fit_avx2.hpp) where the CPU has AVX2, else to SSE2
// (geometry/plane_fit_sse2.hpp). The sums are exact integers either way, so
// the choice changes the speed only. The default backend of a plain x86-64
// build (BEELINE_X86_DISPATCH).
#pragma once

#include <cstdint>

#include "beeline/core/dispatch.hpp"
#include "beeline/geometry/plane_fit_avx2.hpp"
#include "beeline/geometry/plane_fit_row.hpp"
#include "beeline/geometry/plane_fit_sse2.hpp"

#if BEELINE_HAVE_X86_BACKENDS

namespace beeline {
namespace plane_fit_backend {

// Over any two backends, so that a test can tell which one ran.
template <typename Avx2Backend, typename Sse2Backend>
struct X86DispatchOf {
  static constexpr Target target = Target::x86_dispatch;
  static int row(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14, int width,
                 RowSums& out) noexcept {
    return ::beeline::detail::x86_dispatch_avx2() ? Avx2Backend::row(d, sin_q14, cos_q14, width, out)
                                                  : Sse2Backend::row(d, sin_q14, cos_q14, width, out);
  }
  static int row_predicted(const std::int16_t* d, const std::int16_t* sin_q14, const std::int16_t* cos_q14,
                           const std::int32_t* col_q4, std::int32_t min_col, int width, RowSums& out) noexcept {
    return ::beeline::detail::x86_dispatch_avx2()
               ? Avx2Backend::row_predicted(d, sin_q14, cos_q14, col_q4, min_col, width, out)
               : Sse2Backend::row_predicted(d, sin_q14, cos_q14, col_q4, min_col, width, out);
  }
};

using X86Dispatch = X86DispatchOf<Avx2, Sse2>;

}  // namespace plane_fit_backend
}  // namespace beeline

#endif  // BEELINE_HAVE_X86_BACKENDS
