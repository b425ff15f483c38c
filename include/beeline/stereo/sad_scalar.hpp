// The scalar backend of the SAD matcher (stereo/sad.hpp): every vector body
// is empty, so the scalar loops in sad.hpp, the specification, do all the
// work. A backend that speeds up only some loops (stereo/sad_dsp.hpp)
// derives from it and hides the ones it does.
#pragma once

#include <cstdint>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/target.hpp"

namespace beeline {
namespace sad_backend {

struct Scalar {
  static constexpr Target target = Target::scalar;
  // The reverse minimum: folded into the rear rows (false), or read from a
  // ring of cost planes (true; see SadMatcher::rear_minimum_from_ring).
  static constexpr bool rear_cost_ring = false;
  static int accumulate_absdiff(const std::uint8_t*, const std::uint8_t*, std::uint16_t*, int c, int) noexcept {
    return c;
  }
  static int slide_absdiff(const std::uint8_t*, const std::uint8_t*, const std::uint8_t*, const std::uint8_t*,
                           std::uint16_t*, int c, int) noexcept {
    return c;
  }
  static int box_sum(const std::uint16_t*, std::uint16_t*, int, int c, int) noexcept { return c; }
  static int argmin(const std::uint16_t* const*, int, std::uint16_t*, std::uint8_t*, int c, int) noexcept { return c; }
  static int fold(const std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint8_t*,
                  std::uint8_t*, int, int c, int) noexcept {
    return c;
  }
  static int fold_first(const std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint16_t*,
                        std::uint8_t*, std::uint8_t*, int, int c, int) noexcept {
    return c;
  }
  static int decide_front(const std::uint16_t* const*, int, int, int, int, const std::uint8_t*, const std::uint16_t*,
                          const std::uint16_t*, int, disparity_q4*, int c) noexcept {
    return c;
  }
  static int decide_rear(int, int, int, int, const std::uint8_t*, const std::uint16_t*, const std::uint16_t*,
                         const std::uint16_t*, std::int16_t*, int c) noexcept {
    return c;
  }
  static int check(const std::int16_t*, int, int, int, int, disparity_q4*, int c) noexcept { return c; }
  static int rear_fold(const std::uint16_t* const*, int, std::uint16_t*, std::uint16_t*, std::uint16_t*, std::uint8_t*,
                       int c, int) noexcept {
    return c;
  }
};

// The scalar code with the ring of cost planes: the specification of that
// path, which the tests compare with the fold's.
struct ScalarCostRing : Scalar {
  static constexpr bool rear_cost_ring = true;
};

}  // namespace sad_backend
}  // namespace beeline
