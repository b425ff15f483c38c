// What the plane fit's accumulation pass (geometry/plane_fit.hpp) and its
// SIMD backends (geometry/plane_fit_sse2.hpp, plane_fit_neon.hpp) share: the
// sums of one row, which a backend starts over its first columns and the
// scalar specification finishes, and the lane mask of an overlapped last block.
#pragma once

#include <cstdint>

namespace beeline {
namespace plane_fit_backend {

// The sums of one row over its used columns, in the types and bounds of
// plane_fit.hpp's accumulation pass (n, s, c, d in int32; the products in int64).
struct RowSums {
  std::int32_t n = 0, s = 0, c = 0, d = 0;
  std::int64_t ss = 0, sc = 0, cc = 0, ds = 0, dc = 0, dd = 0;
};

// Sixteen zero lanes, then sixteen all-ones lanes. The 16 lanes loaded from
// tail_mask + 16 - o have their first o lanes off: a row's last block of 16
// columns is moved back to end at the row's end, and the o columns it shares
// with the block before are masked off (each column is counted once).
inline constexpr std::int16_t tail_mask[32] = {0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,
                                               -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};

}  // namespace plane_fit_backend
}  // namespace beeline
