// The one compile-time target switch. Embedded targets cannot detect CPUs at
// run time, so every kernel's backend is chosen here, from the compiler's
// predefined macros, once for the whole build:
//
//   __AVX2__               -> BEELINE_TARGET_AVX2
//   __SSE2__ (any x86-64)  -> BEELINE_TARGET_SSE2
//   __ARM_NEON             -> BEELINE_TARGET_NEON  (AArch64, ARMv7-A with -mfpu=neon)
//   __ARM_FEATURE_DSP      -> BEELINE_TARGET_DSP   (Cortex-M4/M7: the SAD matcher, the plane fit, the remap, Scharr)
//   otherwise              -> BEELINE_TARGET_SCALAR
//
// Exactly one of those five macros is 1, the others 0. To override, define
// before the first beeline include (or on the command line):
//   BEELINE_FORCE_SCALAR                       the scalar specification code, or
//   BEELINE_TARGET=BEELINE_TARGET_ID_<NAME>    any target the compiler can emit.
//
// One run-time choice, on desktop x86 only: when the compiler's target is
// plain SSE2 (no -mavx2) and BEELINE_TARGET was not set by hand, the default
// backends of the kernels with an AVX2 backend (the remap, Scharr, the SAD
// matcher and the plane fit's accumulation) are the run-time dispatch
// (core/dispatch.hpp), which runs AVX2 on a CPU that has it (the matcher
// AVX-512 where it has AVX-512BW) and SSE2 otherwise, bit for bit the same results:
// BEELINE_X86_DISPATCH is 1 there. Define BEELINE_NO_X86_DISPATCH for plain SSE2.
//
// Independent of the switch, on x86 with g++ or clang every x86 backend is
// compiled (through function target attributes, without -mavx2), so that the
// tests can run each backend the machine supports against the scalar code:
// BEELINE_HAVE_X86_BACKENDS is 1 there. On ARM, the NEON backends are compiled
// whenever the compiler targets NEON (__ARM_NEON; ARMv7-A needs -mfpu=neon, which
// Debian's arm-linux-gnueabihf default does not give), whatever the switch, so
// that a BEELINE_FORCE_SCALAR build still tests them: BEELINE_HAVE_NEON_BACKEND
// is 1 there. The scalar backend is always compiled.
#pragma once

#define BEELINE_TARGET_ID_SCALAR 0
#define BEELINE_TARGET_ID_SSE2 1
#define BEELINE_TARGET_ID_AVX2 2
#define BEELINE_TARGET_ID_NEON 3
#define BEELINE_TARGET_ID_DSP 4

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define BEELINE_HAVE_X86_BACKENDS 1
#else
#define BEELINE_HAVE_X86_BACKENDS 0
#endif

#if defined(__ARM_NEON) && (defined(__GNUC__) || defined(__clang__))
#define BEELINE_HAVE_NEON_BACKEND 1
#else
#define BEELINE_HAVE_NEON_BACKEND 0
#endif

// The Cortex-M DSP extension's SIMD32 instructions (__uqsub8, __uxtb16,
// __uadd16, __smlad, ...; stereo/sad_dsp.hpp, geometry/plane_fit_dsp.hpp,
// remap/remap_dsp.hpp): compiled whenever the compiler targets them.
#if defined(__ARM_FEATURE_DSP) && (defined(__GNUC__) || defined(__clang__))
#define BEELINE_HAVE_DSP_BACKEND 1
#else
#define BEELINE_HAVE_DSP_BACKEND 0
#endif

#if defined(BEELINE_FORCE_SCALAR)
#undef BEELINE_TARGET
#define BEELINE_TARGET BEELINE_TARGET_ID_SCALAR
#elif !defined(BEELINE_TARGET)
#define BEELINE_TARGET_FROM_COMPILER 1
#if defined(__AVX2__)
#define BEELINE_TARGET BEELINE_TARGET_ID_AVX2
#elif defined(__SSE2__) || defined(_M_X64)
#define BEELINE_TARGET BEELINE_TARGET_ID_SSE2
#elif defined(__ARM_NEON)  // before DSP: ARMv7-A defines __ARM_FEATURE_DSP too
#define BEELINE_TARGET BEELINE_TARGET_ID_NEON
#elif defined(__ARM_FEATURE_DSP)
#define BEELINE_TARGET BEELINE_TARGET_ID_DSP
#else
#define BEELINE_TARGET BEELINE_TARGET_ID_SCALAR
#endif
#endif

#define BEELINE_TARGET_SCALAR (BEELINE_TARGET == BEELINE_TARGET_ID_SCALAR)
#define BEELINE_TARGET_SSE2 (BEELINE_TARGET == BEELINE_TARGET_ID_SSE2)
#define BEELINE_TARGET_AVX2 (BEELINE_TARGET == BEELINE_TARGET_ID_AVX2)
#define BEELINE_TARGET_NEON (BEELINE_TARGET == BEELINE_TARGET_ID_NEON)
#define BEELINE_TARGET_DSP (BEELINE_TARGET == BEELINE_TARGET_ID_DSP)

#if !(BEELINE_TARGET_SCALAR || BEELINE_TARGET_SSE2 || BEELINE_TARGET_AVX2 || BEELINE_TARGET_NEON || BEELINE_TARGET_DSP)
#error "BEELINE_TARGET must be one of the BEELINE_TARGET_ID_* values"
#endif
#if BEELINE_TARGET_SSE2 && BEELINE_HAVE_X86_BACKENDS && defined(BEELINE_TARGET_FROM_COMPILER) && \
    !defined(BEELINE_NO_X86_DISPATCH)
#define BEELINE_X86_DISPATCH 1
#else
#define BEELINE_X86_DISPATCH 0
#endif

#if (BEELINE_TARGET_SSE2 || BEELINE_TARGET_AVX2) && !BEELINE_HAVE_X86_BACKENDS
#error "BEELINE_TARGET: the x86 backends need an x86 target and g++ or clang"
#endif
#if BEELINE_TARGET_NEON && !BEELINE_HAVE_NEON_BACKEND
#error "BEELINE_TARGET: the NEON backends need a NEON target (AArch64, or ARMv7-A with -mfpu=neon) and g++ or clang"
#endif

namespace beeline {

// x86_dispatch is no build target: it names the run-time dispatch backends.
// Nor is avx512: the SAD matcher's AVX-512 backend runs through the dispatch,
// or where a program names it (stereo/sad_avx512.hpp).
enum class Target : unsigned char { scalar, sse2, avx2, neon, dsp, x86_dispatch, avx512 };

// The target this translation unit was built for.
constexpr Target build_target = static_cast<Target>(BEELINE_TARGET);

constexpr const char* to_string(Target t) noexcept {
  switch (t) {
    case Target::scalar: return "scalar";
    case Target::sse2: return "sse2";
    case Target::avx2: return "avx2";
    case Target::neon: return "neon";
    case Target::dsp: return "dsp";
    case Target::x86_dispatch: return "x86-dispatch";
    case Target::avx512: return "avx512";
  }
  return "?";
}

}  // namespace beeline
