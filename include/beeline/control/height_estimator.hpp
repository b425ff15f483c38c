// Height above the ground and its rate, now and at the control rate, from
// the vision height (at the camera rate, and late: the frame's exposure is
// latency_s old when its estimate arrives) and the IMU's vertical
// acceleration (earth frame, up positive, gravity removed, at the control
// rate). The height loop then runs every control period on a current height
// with a D term on its rate (FlightControlConfig::current_estimate; the
// attitude's counterpart is control/attitude_propagator.hpp): with 15 Hz
// frames one frame late, latency is what limits the loop (README, closed
// loop).
//
// A third-order complementary filter, states h (m), v (m/s) and the
// accelerometer's bias b (m/s^2):
//   predict, every period dt:  a = accel - b;  h += v dt + a dt^2 / 2;  v += a dt
//   correct, per vision height z taken age seconds ago, against the height
//   predicted for that instant (a ring of the last MaxDelaySteps heights):
//     e = z - h(then);  h += l1 e;  v += l2 e;  b -= l3 e
//   with l1 = 3 w T, l2 = 3 w^2 T, l3 = w^3 T for the time T since the last
//   correction (at most 0.5 s): the continuous filter's triple pole at -w,
//   applied per frame, l1 at most 1 (never past the measurement; at the
//   default w = 6 rad/s and 15 Hz it is 1: the height is the frame's,
//   carried to the present by the accelerometer). The heights in the ring move by l1 e too, so that the
//   next frame is compared with the corrected past.
// Above the crossover w the inertial path carries the height, below it the
// vision path (which also follows the terrain: the accelerometer knows only
// the aircraft's motion, the vision the ground's too).
#pragma once

#include <cmath>

#include "beeline/core/status.hpp"

namespace beeline {

template <typename T>
struct HeightEstimatorConfig {
  T period_s = T(0.01);          // the control period: predict() once each
  T crossover_rad_s = T(6);      // w; w T (frame period) at most about 0.5 (0.4 at 15 Hz)
  T max_age_s = T(0.3);          // a vision height older than this is refused
  T max_accel_m_s2 = T(100);     // |accel| at or above this: not a measurement (the sample is refused)
};

template <typename T, int MaxDelaySteps = 32>
class HeightEstimator {
  static_assert(MaxDelaySteps >= 1, "the ring holds at least one height");

 public:
  Status configure(const HeightEstimatorConfig<T>& c) noexcept {
    configured_ = false;
    if (!std::isfinite(c.period_s) || !(c.period_s > T(0))) return Status::bad_time_step;
    if (!std::isfinite(c.crossover_rad_s) || !(c.crossover_rad_s > T(0)) || !std::isfinite(c.max_age_s) ||
        !(c.max_age_s >= T(0)) || !(c.max_accel_m_s2 > T(0)))
      return Status::bad_parameter;
    // The ring must reach back max_age_s.
    if (c.max_age_s / c.period_s > T(MaxDelaySteps - 1)) return Status::too_large;
    c_ = c;
    configured_ = true;
    reset();
    return Status::ok;
  }

  // Forgets the state (the next vision height starts it again); the bias
  // is kept, being the IMU's, unless forget_bias.
  void reset(bool forget_bias = false) noexcept {
    started_ = false;
    h_ = v_ = T(0);
    if (forget_bias) b_ = T(0);
    since_correction_s_ = T(0);
    for (T& x : ring_) x = T(0);
    head_ = 0;
    filled_ = 0;
  }

  // One control period with the IMU's vertical acceleration; a sample that
  // is not finite or beyond max_accel_m_s2 is refused (the prediction then
  // carries the last rate). false before the first vision height.
  bool predict(T accel_up_m_s2) noexcept {
    if (!configured_ || !started_) return false;
    const T dt = c_.period_s;
    const bool ok = std::isfinite(accel_up_m_s2) && std::fabs(accel_up_m_s2) < c_.max_accel_m_s2;
    const T a = ok ? accel_up_m_s2 - b_ : T(0);
    h_ += v_ * dt + T(0.5f) * a * dt * dt;
    v_ += a * dt;
    since_correction_s_ += dt;
    push(h_);
    return ok;
  }

  // A vision height, taken age_s before now. false (and nothing changed)
  // for a non-finite or non-positive height, or an age outside 0..max_age_s.
  bool correct(T height_m, T age_s) noexcept {
    if (!configured_ || !std::isfinite(height_m) || !(height_m > T(0)) || !std::isfinite(age_s) ||
        !(age_s >= T(0)) || !(age_s <= c_.max_age_s))
      return false;
    if (!started_) {
      // Start at the measurement, level, and hold it over the ring.
      started_ = true;
      h_ = height_m;
      v_ = T(0);
      since_correction_s_ = T(0);
      for (T& x : ring_) x = height_m;
      filled_ = MaxDelaySteps;
      return true;
    }
    const int back = static_cast<int>(std::lround(age_s / c_.period_s));
    const T then = back < filled_ ? ring_[(head_ + MaxDelaySteps - 1 - back) % MaxDelaySteps] : h_;
    const T e = height_m - then;
    const T w = c_.crossover_rad_s;
    const T t = since_correction_s_ < T(0.5f) ? (since_correction_s_ > T(0) ? since_correction_s_ : c_.period_s)
                                              : T(0.5f);
    const T l1 = T(3) * w * t, l2 = T(3) * w * w * t, l3 = w * w * w * t;
    const T g1 = l1 < T(1) ? l1 : T(1);  // never past the measurement
    h_ += g1 * e;
    v_ += l2 * e;
    b_ -= l3 * e;
    for (T& x : ring_) x += g1 * e;
    since_correction_s_ = T(0);
    return true;
  }

  bool valid() const noexcept { return configured_ && started_; }
  T height_m() const noexcept { return h_; }
  T rate_m_s() const noexcept { return v_; }
  T accel_bias_m_s2() const noexcept { return b_; }

 private:
  void push(T h) noexcept {
    ring_[head_] = h;
    head_ = (head_ + 1) % MaxDelaySteps;
    if (filled_ < MaxDelaySteps) ++filled_;
  }

  HeightEstimatorConfig<T> c_{};
  bool configured_ = false;
  bool started_ = false;
  T h_ = T(0), v_ = T(0), b_ = T(0);
  T since_correction_s_ = T(0);
  T ring_[MaxDelaySteps] = {};
  int head_ = 0;    // the next slot; the newest height is at head_ - 1
  int filled_ = 0;
};

}  // namespace beeline
