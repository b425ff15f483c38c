// Fixed-point formats shared by the stages. Each format's name says its
// fractional bits, as CMSIS-DSP's q-types do.
#pragma once

#include <cstdint>

namespace beeline {

// Disparity: int16 with 4 fractional bits (1/16 px), as OpenCV's StereoBM.
// Valid disparities are >= 0 (the coaxial disparity is never negative).
// Negative values are invalid, and say why.
using disparity_q4 = std::int16_t;
constexpr int disparity_frac_bits = 4;
constexpr int disparity_one = 1 << disparity_frac_bits;

enum DisparityInvalid : std::int16_t {
  disparity_border = -1,      // window or search range leaves the image
  disparity_no_texture = -2,  // window texture below the threshold
  disparity_not_unique = -3,  // a second minimum too close to the best
  disparity_lr_mismatch = -4  // forward and reverse estimates disagree
};

constexpr bool disparity_valid(disparity_q4 d) noexcept { return d >= 0; }
constexpr float disparity_to_px(disparity_q4 d) noexcept {
  return static_cast<float>(d) * (1.0f / static_cast<float>(disparity_one));
}

// Remap interpolation weights: Q7 (0..128 inclusive), so that the four
// bilinear products fit 14 bits and 128 is an exact 1.
constexpr int remap_frac_bits = 7;
constexpr int remap_one = 1 << remap_frac_bits;

}  // namespace beeline
