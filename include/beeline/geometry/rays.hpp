// The per-pixel ray table of the remapped image, in fixed point (use side).
//
// geometry.md: the ray of pixel (c, k), scaled so that its radial part has
// unit length, is f = [r_k, sin psi_c, cos psi_c]. The ray is SEPARABLE: its
// forward part depends on the row only, its radial part on the column only.
// So the "per-pixel" table is two small arrays, r_k per row and
// (sin, cos) psi_c per column: 4 bytes per row and 4 per column, 2 kB at the
// reference size instead of 57,600 rays. The rays stay nominal: the stereo
// calibration correction (chapter 3.2) is applied inside the remap tables.
//
// Format (Q14, ray_frac_bits): r_k in int32 (r < 8, so r_q14 < 2^17),
// sin and cos in int16 (|value| <= 2^14). Every quantity the fits accumulate
// is an exact integer function of these values, so the fixed-point sums are
// exactly the sums over the quantised rays (no rounding inside the pass).
//
// Generation from float parameters (start-up or offline) is in
// geometry/rays_generate.hpp; firmware may flash a table instead.
#pragma once

#include <cstdint>

#include "beeline/core/status.hpp"

namespace beeline {

constexpr int ray_frac_bits = 14;
constexpr std::int32_t ray_one = std::int32_t{1} << ray_frac_bits;
// r_max must be below 8, so that r_q14 < 2^17 (the accumulator bounds use it).
constexpr std::int32_t ray_r_limit_q14 = std::int32_t{8} << ray_frac_bits;

// Capacity in the type (MaxW columns, MaxH rows), runtime size within it.
// The accumulator bounds of plane_fit.hpp are proven for MaxW, MaxH <= 4096.
template <int MaxW, int MaxH>
struct RayTable {
  static_assert(MaxW > 0 && MaxH > 0, "capacity must be positive");
  static_assert(MaxW <= 4096 && MaxH <= 4096, "the fixed-point accumulator bounds are proven up to 4096 x 4096");
  static constexpr int max_width = MaxW;
  static constexpr int max_height = MaxH;

  int width = 0;   // columns c (azimuth)
  int height = 0;  // rows k (forward ratio)
  std::int32_t r_q14[MaxH] = {};
  std::int16_t sin_q14[MaxW] = {};
  std::int16_t cos_q14[MaxW] = {};

  // The quantised ray in floating point (the same rays every method uses).
  template <typename T>
  T r(int k) const noexcept {
    return static_cast<T>(r_q14[k]) * (T(1) / static_cast<T>(ray_one));
  }
  template <typename T>
  T sin_psi(int c) const noexcept {
    return static_cast<T>(sin_q14[c]) * (T(1) / static_cast<T>(ray_one));
  }
  template <typename T>
  T cos_psi(int c) const noexcept {
    return static_cast<T>(cos_q14[c]) * (T(1) / static_cast<T>(ray_one));
  }
  template <typename T>
  void ray(int c, int k, T f[3]) const noexcept {
    f[0] = r<T>(k);
    f[1] = sin_psi<T>(c);
    f[2] = cos_psi<T>(c);
  }
};

// Checks a table that did not come from generate_ray_table (e.g. one read
// from flash) against the format's ranges, once at start-up.
template <int MaxW, int MaxH>
constexpr Status check_ray_table(const RayTable<MaxW, MaxH>& t) noexcept {
  if (t.width <= 0 || t.height <= 0) return Status::zero_size;
  if (t.width > MaxW || t.height > MaxH) return Status::too_large;
  for (int k = 0; k < t.height; ++k)
    if (t.r_q14[k] < 0 || t.r_q14[k] >= ray_r_limit_q14) return Status::table_corrupt;
  for (int c = 0; c < t.width; ++c) {
    if (t.sin_q14[c] < -ray_one || t.sin_q14[c] > ray_one) return Status::table_corrupt;
    if (t.cos_q14[c] < -ray_one || t.cos_q14[c] > ray_one) return Status::table_corrupt;
  }
  return Status::ok;
}

}  // namespace beeline
