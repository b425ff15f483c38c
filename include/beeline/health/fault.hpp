// Why a frame, an estimate or a sensor sample is not to be used: the reason
// codes of the health checks (health/frame_check.hpp, health/imu_check.hpp)
// and of the state estimate (health/estimate.hpp). One enum, one byte, so
// that a log line or a telemetry field carries it and to_string() names it.
//
// A Status (core/status.hpp) says that a call was wrong (bad sizes, a
// corrupt table); a Fault says that the call was right but the data cannot
// give a measurement (a black frame, a frozen camera, a NaN gyro sample).
#pragma once

namespace beeline {

enum class Fault : unsigned char {
  none = 0,             // a measurement: use it
  no_frame,             // no frame pair arrived for this time step
  missing,              // one camera's frame of the pair did not arrive (FaultCamera says which)
  timestamp_backwards,  // a camera's timestamp is earlier than its previous frame's
  timestamp_repeated,   // a camera's timestamp equals its previous frame's (the same frame again)
  black,                // almost every pixel at or below the black level (lens cap, no exposure)
  saturated,            // almost every pixel at or above the saturation level (sun, overexposure)
  textureless,          // too little contrast along the matching axis to match (fog, flat grey)
  frozen,               // the image is identical, bit for bit, to the camera's previous one
  gain_mismatch,        // the two cameras' mean levels differ by more than the allowed ratio
  too_few_matches,      // too small a share of the disparity map survived the matcher's checks
  pipeline_error,       // a stage returned an error Status (its Status is kept beside the fault)
  fit_failed,           // the plane fit returned an error Status (kept beside the fault)
  implausible_fit,      // the fit succeeded but its height or angles are not finite, or height <= 0
  few_inliers,          // the plane explains too small a share of the valid disparities (chance matches)
  imu_non_finite,       // an IMU sample holds a NaN or an infinity
  imu_out_of_range      // an IMU sample is beyond the sensor's range
};

// Which camera a fault was seen on (none for the faults of the pair or the fit).
enum class FaultCamera : unsigned char { none = 0, front = 1, rear = 2, both = 3 };

constexpr FaultCamera operator|(FaultCamera a, FaultCamera b) noexcept {
  return static_cast<FaultCamera>(static_cast<unsigned char>(a) | static_cast<unsigned char>(b));
}

// Short snake_case names, as written into logs (no spaces, no commas).
constexpr const char* to_string(Fault f) noexcept {
  switch (f) {
    case Fault::none: return "none";
    case Fault::no_frame: return "no_frame";
    case Fault::missing: return "missing";
    case Fault::timestamp_backwards: return "timestamp_backwards";
    case Fault::timestamp_repeated: return "timestamp_repeated";
    case Fault::black: return "black";
    case Fault::saturated: return "saturated";
    case Fault::textureless: return "textureless";
    case Fault::frozen: return "frozen";
    case Fault::gain_mismatch: return "gain_mismatch";
    case Fault::too_few_matches: return "too_few_matches";
    case Fault::pipeline_error: return "pipeline_error";
    case Fault::fit_failed: return "fit_failed";
    case Fault::implausible_fit: return "implausible_fit";
    case Fault::few_inliers: return "few_inliers";
    case Fault::imu_non_finite: return "imu_non_finite";
    case Fault::imu_out_of_range: return "imu_out_of_range";
  }
  return "unknown";
}

constexpr const char* to_string(FaultCamera c) noexcept {
  switch (c) {
    case FaultCamera::none: return "none";
    case FaultCamera::front: return "front";
    case FaultCamera::rear: return "rear";
    case FaultCamera::both: return "both";
  }
  return "unknown";
}

}  // namespace beeline
