// The check of one IMU sample before the rate loops use it: every value
// finite (Fault::imu_non_finite) and within the sensor's range
// (Fault::imu_out_of_range: a reading at or beyond full scale is a clipped
// or corrupt sample, not a measurement). Float or double.
#pragma once

#include <cmath>

#include "beeline/health/fault.hpp"

namespace beeline {

template <typename T>
struct ImuMeasurement {
  T gyro_rad_s[3] = {T(0), T(0), T(0)};    // p, q, r: body x, y, z
  T accel_m_s2[3] = {T(0), T(0), T(0)};    // specific force, body axes
  bool has_accel = false;                  // false: accel_m_s2 is not checked
};

// A sample is out of range when |value| >= the limit. Defaults: a
// 2000 deg/s gyro and a 16 g accelerometer (the common MEMS full scales).
template <typename T>
struct ImuLimits {
  T max_rate_rad_s = T(34.906586f);
  T max_accel_m_s2 = T(156.9064f);
};

// none, imu_non_finite (first: a NaN compares false against any limit), or imu_out_of_range.
template <typename T>
Fault check_imu(const ImuMeasurement<T>& m, const ImuLimits<T>& lim = ImuLimits<T>{}) noexcept {
  const int n = m.has_accel ? 6 : 3;
  for (int i = 0; i < n; ++i) {
    const T v = i < 3 ? m.gyro_rad_s[i] : m.accel_m_s2[i - 3];
    if (!std::isfinite(v)) return Fault::imu_non_finite;
  }
  for (int i = 0; i < n; ++i) {
    const T v = i < 3 ? m.gyro_rad_s[i] : m.accel_m_s2[i - 3];
    const T limit = i < 3 ? lim.max_rate_rad_s : lim.max_accel_m_s2;
    if (!(std::fabs(v) < limit)) return Fault::imu_out_of_range;
  }
  return Fault::none;
}

}  // namespace beeline
