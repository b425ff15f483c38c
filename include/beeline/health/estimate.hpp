// The state estimate of one frame pair, with its validity and the reason
// when it is not valid: what the vision system hands the flight controller.
//
// make_estimate() is the one place the verdicts meet: the frame's health
// (health/frame_check.hpp), the plane fit's Status and its values. The
// estimate is valid only when the frame passed every check, the fit returned
// ok, and roll, pitch and height are finite with a positive height. An
// invalid estimate carries the reason (and the failing stage's Status) and
// NaN values: never the previous frame's values, so that nothing downstream
// can mistake a stale value for a fresh one.
//
// After RANSAC (geometry/ransac.hpp) the estimate also needs the plane to
// explain at least min_inlier_permille of the valid disparities
// (Fault::few_inliers). Matches by chance pass the matcher's checks: two
// unrelated noise images, or a flat grey scene under sensor noise, leave
// about 55 % of a 200 x 288 map valid with D = 16, but the best plane then
// holds about 12 % of them, where rendered terrain from 2 m to 60 m gives
// 50 % to 99 %.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "beeline/core/status.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/health/fault.hpp"
#include "beeline/health/frame_check.hpp"

namespace beeline {

template <typename T>
struct StateEstimate {
  bool valid = false;
  Fault fault = Fault::no_frame;         // none exactly when valid
  FaultCamera camera = FaultCamera::none;
  Status status = Status::ok;            // pipeline_error, fit_failed: the stage's Status
  std::int64_t timestamp_ns = 0;         // the exposure it measures
  T roll_rad = std::numeric_limits<T>::quiet_NaN();
  T pitch_rad = std::numeric_limits<T>::quiet_NaN();
  T height_m = std::numeric_limits<T>::quiet_NaN();
  T residual_px = std::numeric_limits<T>::quiet_NaN();
  std::int32_t points = 0;               // the pixels the fit used
};

// The estimate of a frame whose checks found `h` and whose fit (if it ran)
// returned `fit_status` and `plane`. When h is not ok the fit is ignored.
template <typename T>
StateEstimate<T> make_estimate(const FrameHealth& h, Status fit_status, const PlaneEstimate<T>& plane,
                               std::int64_t timestamp_ns) noexcept {
  StateEstimate<T> e;
  e.timestamp_ns = timestamp_ns;
  if (!h.ok()) {
    e.fault = h.fault;
    e.camera = h.camera;
    e.status = h.status;
    return e;
  }
  if (fit_status != Status::ok) {
    e.fault = Fault::fit_failed;
    e.status = fit_status;
    return e;
  }
  if (!std::isfinite(plane.roll_rad) || !std::isfinite(plane.pitch_rad) || !std::isfinite(plane.height_m) ||
      !(plane.height_m > T(0))) {
    e.fault = Fault::implausible_fit;
    return e;
  }
  e.valid = true;
  e.fault = Fault::none;
  e.roll_rad = plane.roll_rad;
  e.pitch_rad = plane.pitch_rad;
  e.height_m = plane.height_m;
  e.residual_px = plane.residual_px;
  e.points = plane.points;
  return e;
}

constexpr int default_min_inlier_permille = 250;

// The same after fit_plane_ransac: also Fault::few_inliers when the inliers
// are under min_inlier_permille of the valid pixels.
template <typename T>
StateEstimate<T> make_estimate(const FrameHealth& h, Status fit_status, const RansacResult<T>& fit,
                               std::int64_t timestamp_ns,
                               int min_inlier_permille = default_min_inlier_permille) noexcept {
  StateEstimate<T> e = make_estimate(h, fit_status, fit.plane, timestamp_ns);
  if (e.valid && static_cast<std::int64_t>(fit.inliers) * 1000 <
                     static_cast<std::int64_t>(min_inlier_permille) * static_cast<std::int64_t>(fit.valid)) {
    StateEstimate<T> bad;
    bad.timestamp_ns = timestamp_ns;
    bad.fault = Fault::few_inliers;
    return bad;
  }
  return e;
}

}  // namespace beeline
