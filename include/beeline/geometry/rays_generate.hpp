// Generation of the ray table (geometry/rays.hpp) from the remap geometry:
// floating point, at start-up or offline. Kept apart from the use side so that
// firmware flashing a precomputed table needs no <cmath> here.
#pragma once

#include <cmath>
#include <cstdint>

#include "beeline/core/status.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline {

// The remapped image's geometry, the same fields and defaults as RemapParams
// (remap/generate.hpp, chapter Table 1), without the camera model:
//   psi_c = psi_min + (c + 1/2) dpsi,  r_k = r_max (k + 1/2) / height.
struct RayParams {
  int width = 200;             // columns c, azimuth psi
  int height = 288;            // rows k, forward ratio r
  double psi_min_deg = -100;   // from down (+z) towards right (+y)
  double psi_max_deg = 100;
  double r_max = 3.5;          // below 8 (the Q14 row format)
};

template <int MaxW, int MaxH>
Status generate_ray_table(const RayParams& p, RayTable<MaxW, MaxH>& t) noexcept {
  if (!std::isfinite(p.psi_min_deg) || !std::isfinite(p.psi_max_deg) || !std::isfinite(p.r_max))
    return Status::non_finite;
  if (p.width <= 0 || p.height <= 0) return Status::zero_size;
  if (p.width > MaxW || p.height > MaxH) return Status::too_large;
  if (!(p.psi_max_deg > p.psi_min_deg) || p.psi_min_deg < -180.0 || p.psi_max_deg > 180.0)
    return Status::bad_parameter;
  if (!(p.r_max > 0.0) || !(p.r_max * static_cast<double>(ray_one) < static_cast<double>(ray_r_limit_q14) - 1.0))
    return Status::bad_parameter;
  constexpr double pi = 3.14159265358979323846;
  const double one = static_cast<double>(ray_one);
  const double dpsi = (p.psi_max_deg - p.psi_min_deg) / p.width * (pi / 180.0);
  const double psi0 = p.psi_min_deg * (pi / 180.0);
  for (int c = 0; c < p.width; ++c) {
    const double psi = psi0 + (c + 0.5) * dpsi;
    t.sin_q14[c] = static_cast<std::int16_t>(std::lround(std::sin(psi) * one));
    t.cos_q14[c] = static_cast<std::int16_t>(std::lround(std::cos(psi) * one));
  }
  for (int k = 0; k < p.height; ++k)
    t.r_q14[k] = static_cast<std::int32_t>(std::lround(p.r_max * (k + 0.5) / p.height * one));
  t.width = p.width;
  t.height = p.height;
  return Status::ok;
}

}  // namespace beeline
