// Helpers shared by the Cortex-M DSP-extension backends
// (stereo/sad_dsp.hpp, remap/remap_dsp.hpp, geometry/plane_fit_dsp.hpp):
// word and halfword loads at any address (an LDR / LDRH: unaligned accesses
// are allowed on ARMv7-M, not for LDRD / LDM), and the three SIMD32 forms
// that g++ does not make from C or the ACLE intrinsics (it emits two
// instructions for each): UXTB16 of a rotated operand, PKHBT and PKHTB. They
// touch no flags, so they may sit between a GE-setting instruction and its
// SEL. Compiled with BEELINE_HAVE_DSP_BACKEND (core/target.hpp); elsewhere
// this header is empty.
#pragma once

#include <cstdint>
#include <cstring>

#include "beeline/core/target.hpp"

#if BEELINE_HAVE_DSP_BACKEND

namespace beeline {
namespace dsp {

inline std::uint32_t load32(const void* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store32(void* p, std::uint32_t v) noexcept { std::memcpy(p, &v, sizeof v); }
inline std::uint32_t load16(const void* p) noexcept {
  std::uint16_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Bytes 1 and 3 of x as two 16-bit lanes: __uxtb16 of x rotated by 8.
inline std::uint32_t uxtb16_ror8(std::uint32_t x) noexcept {
  std::uint32_t r;
  __asm__("uxtb16 %0, %1, ror #8" : "=r"(r) : "r"(x));
  return r;
}
// a[15:0] | b[15:0] << 16
inline std::uint32_t pkhbt(std::uint32_t a, std::uint32_t b) noexcept {
  std::uint32_t r;
  __asm__("pkhbt %0, %1, %2, lsl #16" : "=r"(r) : "r"(a), "r"(b));
  return r;
}
// a[31:16] << 16 | b[31:16]
inline std::uint32_t pkhtb(std::uint32_t a, std::uint32_t b) noexcept {
  std::uint32_t r;
  __asm__("pkhtb %0, %1, %2, asr #16" : "=r"(r) : "r"(a), "r"(b));
  return r;
}

}  // namespace dsp
}  // namespace beeline

#endif  // BEELINE_HAVE_DSP_BACKEND
