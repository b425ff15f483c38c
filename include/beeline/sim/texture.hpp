// A deterministic, band-limited procedural texture for tests and demos
// (desktop only: uses <cmath> and std::vector).
//
// T(x, y) is a continuous function, a sum of 2-D sinusoids with wavelengths
// from 3 px to 40 px (log-uniform) in random directions, so it can be sampled
// at any real point: a copy shifted by an exact sub-pixel amount is rendered
// by sampling, not by interpolating pixels. All frequencies are below the
// Nyquist limit (1/3 < 1/2 cycle per px), so point samples do not alias.
//
// The parameters come from splitmix64, not std::mt19937 plus a distribution
// (whose output is not specified across standard libraries), so a seed gives
// the same components everywhere. Pixel values also depend on std::sin and
// std::pow, on which common libms agree to about an ulp: a pixel could differ
// only where its value lies within that of a rounding boundary.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace beeline::sim {

// splitmix64 (Steele, Lea, Flood 2014): tiny, fully specified, good enough here.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  constexpr double uniform() noexcept { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  std::uint64_t state_;
};

class Texture {
 public:
  static constexpr int components = 40;
  static constexpr double min_wavelength = 3.0;  // px
  static constexpr double max_wavelength = 40.0;  // px
  static constexpr double mean = 127.5;
  // Each sinusoid's amplitude. The sum has a standard deviation of
  // amplitude * sqrt(components / 2) = 44 grey levels, so +-2.9 sigma fits
  // 0..255 and fewer than 0.5 % of the pixels clip.
  static constexpr double amplitude = 9.8;

  explicit Texture(std::uint64_t seed) noexcept {
    constexpr double two_pi = 6.283185307179586476925286766559;
    SplitMix64 rng(seed);
    for (Wave& w : waves_) {
      const double wavelength = min_wavelength * std::pow(max_wavelength / min_wavelength, rng.uniform());
      const double direction = two_pi * rng.uniform();
      w.kx = two_pi * std::cos(direction) / wavelength;
      w.ky = two_pi * std::sin(direction) / wavelength;
      w.phase = two_pi * rng.uniform();
    }
  }

  // The unclipped texture value at a real point (grey levels).
  double operator()(double x, double y) const noexcept {
    double sum = 0.0;
    for (const Wave& w : waves_) sum += std::sin(w.kx * x + w.ky * y + w.phase);
    return mean + amplitude * sum;
  }

 private:
  struct Wave {
    double kx = 0.0, ky = 0.0, phase = 0.0;  // rad per px, rad
  };
  std::array<Wave, components> waves_{};
};

// Rounds and saturates a texture value to a pixel.
inline std::uint8_t texture_pixel(double v) noexcept {
  if (!(v > 0.0)) return 0;  // also catches NaN
  if (v >= 255.0) return 255;
  return static_cast<std::uint8_t>(std::lround(v));
}

// width x height pixels, row-major (stride = width), with
//     pixel(x, y) = round(clamp(T(x - dx, y - dy), 0, 255)),
// i.e. the texture moved by (+dx, +dy). For a coaxial pair with disparity d:
//     front = render_texture(seed, w, h, 0, 0), rear = render_texture(seed, w, h, 0, d),
// so rear(x, y) = front(x, y - d) and front row k matches rear row k + d.
inline std::vector<std::uint8_t> render_texture(std::uint64_t seed, int width, int height, double dx = 0.0,
                                                double dy = 0.0) {
  if (width <= 0 || height <= 0) return {};
  const Texture t(seed);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)] =
          texture_pixel(t(static_cast<double>(x) - dx, static_cast<double>(y) - dy));
    }
  }
  return out;
}

}  // namespace beeline::sim
