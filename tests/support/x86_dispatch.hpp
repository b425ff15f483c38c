// The choices a kernel's run-time dispatch test goes through (desktop x86,
// core/dispatch.hpp), shared by the *_simd_test.cpp of the kernels whose
// dispatch is over an AVX2 and an SSE2 backend (remap, Scharr, plane fit).
#pragma once

#include <gtest/gtest.h>

#include "beeline/core/dispatch.hpp"
#include "beeline/core/status.hpp"
#include "beeline/core/target.hpp"

#if BEELINE_HAVE_X86_BACKENDS

namespace beeline_test {

// run(wide) under the choices sse2, avx2 and the automatic one, wide being
// whether the dispatch must run its AVX2 backend; where the CPU has no AVX2,
// set_x86_dispatch must refuse avx2. Stops at a fatal failure; leaves the
// automatic choice set.
template <typename Run>
void for_each_dispatch_choice(Run run) {
  const bool avx2 = beeline::cpu_has_avx2();
  for (const beeline::Target t : {beeline::Target::sse2, beeline::Target::avx2, beeline::Target::x86_dispatch}) {
    SCOPED_TRACE(beeline::to_string(t));
    if (t == beeline::Target::avx2 && !avx2) {
      EXPECT_EQ(beeline::set_x86_dispatch(t), beeline::Status::bad_parameter);
      continue;
    }
    ASSERT_EQ(beeline::set_x86_dispatch(t), beeline::Status::ok);
    run(t == beeline::Target::avx2 || (t == beeline::Target::x86_dispatch && avx2));
    if (::testing::Test::HasFatalFailure()) break;
  }
  EXPECT_EQ(beeline::set_x86_dispatch(beeline::Target::x86_dispatch), beeline::Status::ok);
}

// run() under the fixed choices sse2 and avx2 (where the CPU has it); leaves
// the automatic choice set.
template <typename Run>
void for_each_fixed_choice(Run run) {
  for (const beeline::Target t : {beeline::Target::sse2, beeline::Target::avx2}) {
    if (beeline::set_x86_dispatch(t) != beeline::Status::ok) continue;  // no AVX2 here
    SCOPED_TRACE(beeline::to_string(t));
    run();
    if (::testing::Test::HasFatalFailure()) break;
  }
  beeline::set_x86_dispatch(beeline::Target::x86_dispatch);
}

}  // namespace beeline_test

#endif  // BEELINE_HAVE_X86_BACKENDS
