// Status values: the one error mechanism of the library (no exceptions).
#pragma once

namespace beeline {

enum class Status : unsigned char {
  ok = 0,
  null_buffer,          // a view has no data pointer
  zero_size,            // width or height is zero or negative
  size_mismatch,        // two images that must agree in size do not
  stride_too_small,     // a row stride is smaller than the width
  too_large,            // a size exceeds a compile-time capacity
  bad_window,           // window even, below 3 or above the maximum
  window_too_large,     // the window does not fit in the image
  bad_disparity_range,  // disparity range empty, above the maximum or at least the image extent
  bad_parameter,        // another parameter out of its documented range
  table_mismatch,       // a remap table built for another size
  table_capacity,       // generated table does not fit the storage given
  not_configured,       // an object used before a successful configure()
  no_solution,          // a numeric solve did not converge or is degenerate
  table_corrupt,        // a remap table inconsistent with itself or reading outside its raw image
  too_few_points,       // a fit with fewer than 3 usable points
  degenerate_support,   // the points do not constrain a plane (e.g. all in one column)
  non_finite,           // a NaN or infinity in a float input
  plane_at_infinity,    // all disparities zero: the plane is at infinity, no height
  bad_time_step,        // a controller's time step is not positive and finite
  inverted_limits       // a lower limit above its upper limit
};

constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::null_buffer: return "null buffer";
    case Status::zero_size: return "zero or negative size";
    case Status::size_mismatch: return "image sizes do not match";
    case Status::stride_too_small: return "row stride smaller than width";
    case Status::too_large: return "size exceeds compile-time capacity";
    case Status::bad_window: return "window sides must be odd, rows 3 to 31, columns 3 to 15, 225 pixels at most";
    case Status::window_too_large: return "window larger than the image";
    case Status::bad_disparity_range: return "disparity range empty, too large or not smaller than the image extent";
    case Status::bad_parameter: return "parameter out of range";
    case Status::table_mismatch: return "remap table built for another size";
    case Status::table_capacity: return "remap table storage too small";
    case Status::not_configured: return "not configured";
    case Status::no_solution: return "no solution";
    case Status::table_corrupt: return "remap table inconsistent or out of bounds";
    case Status::too_few_points: return "fewer than 3 usable points";
    case Status::degenerate_support: return "degenerate support: the points do not constrain a plane";
    case Status::non_finite: return "non-finite value in a float input";
    case Status::plane_at_infinity: return "all disparities zero: plane at infinity, no height";
    case Status::bad_time_step: return "time step must be positive and finite";
    case Status::inverted_limits: return "lower limit above upper limit";
  }
  return "unknown status";
}

}  // namespace beeline
