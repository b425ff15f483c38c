// Roll and pitch to the ground plane, now and at the control rate, from the
// vision attitude (at the camera rate, and late: the frame's exposure is
// age_s old when its estimate arrives) and the IMU's body rates. The angle
// loops then run every control period on a current attitude
// (FlightControlConfig::current_estimate): with 15 Hz frames one frame late,
// the delay in the angle loops is what limits the height loop (README,
// closed loop).
//
//   predict, every period dt, with the gyros p, q, r (Euler kinematics):
//     roll  += (p + (q sin roll + r cos roll) tan pitch) dt
//     pitch += (q cos roll - r sin roll) dt
//   correct, per vision attitude z taken age seconds ago, against the
//   attitude predicted for that instant (a ring of the last MaxDelaySteps):
//     e = z - attitude(then);  attitude += gain e
//   and the ring moves by gain e too, so that the next frame is compared
//   with the corrected past.
// With gain 1 the attitude is the latest frame's carried to the present by
// the gyros (their bias then costs bias x age, about a milliradian); a
// smaller gain also averages the frames' noise over about 1 / gain frames.
// The ground plane's own slope under the aircraft changes little over a few
// frames, so the body rates carry the angles to it.
#pragma once

#include <cmath>

#include "beeline/core/status.hpp"

namespace beeline {

template <typename T>
struct AttitudePropagatorConfig {
  T period_s = T(0.01);              // the control period: predict() once each
  T gain = T(0.3);                   // (0, 1]: the share of each frame's innovation taken
  T max_age_s = T(0.3);              // a vision attitude older than this is refused
  T max_rate_rad_s = T(34.906586f);  // |rate| at or above this: the gyro sample is refused
  T max_pitch_rad = T(1.3);          // beyond this (75 deg) the Euler kinematics are refused
};

template <typename T, int MaxDelaySteps = 32>
class AttitudePropagator {
  static_assert(MaxDelaySteps >= 1, "the ring holds at least one attitude");

 public:
  Status configure(const AttitudePropagatorConfig<T>& c) noexcept {
    configured_ = false;
    if (!std::isfinite(c.period_s) || !(c.period_s > T(0))) return Status::bad_time_step;
    if (!std::isfinite(c.gain) || !(c.gain > T(0)) || !(c.gain <= T(1)) || !std::isfinite(c.max_age_s) ||
        !(c.max_age_s >= T(0)) || !(c.max_rate_rad_s > T(0)) || !std::isfinite(c.max_pitch_rad) ||
        !(c.max_pitch_rad > T(0)) || !(c.max_pitch_rad < T(1.5)))
      return Status::bad_parameter;
    if (c.max_age_s / c.period_s > T(MaxDelaySteps - 1)) return Status::too_large;  // the ring must reach back
    c_ = c;
    configured_ = true;
    reset();
    return Status::ok;
  }

  // Forgets the attitude; the next vision attitude starts it again.
  void reset() noexcept {
    started_ = false;
    roll_ = pitch_ = T(0);
    for (int i = 0; i < MaxDelaySteps; ++i) ring_roll_[i] = ring_pitch_[i] = T(0);
    head_ = 0;
    filled_ = 0;
  }

  // One control period with the gyros (rad/s, body axes). A sample that is
  // not finite or beyond max_rate_rad_s is refused and the attitude held.
  // false before the first vision attitude or for a refused sample.
  bool predict(T p, T q, T r) noexcept {
    if (!configured_ || !started_) return false;
    const bool ok = std::fabs(p) < c_.max_rate_rad_s && std::fabs(q) < c_.max_rate_rad_s &&
                    std::fabs(r) < c_.max_rate_rad_s;  // false for NaN
    if (ok) {
      const T dt = c_.period_s;
      const T sr = std::sin(roll_), cr = std::cos(roll_);
      const T droll = (p + (q * sr + r * cr) * std::tan(pitch_)) * dt;
      const T dpitch = (q * cr - r * sr) * dt;
      roll_ += droll;
      pitch_ = clamp_pitch(pitch_ + dpitch);
    }
    push();
    return ok;
  }

  // A vision attitude, taken age_s before now. false (and nothing changed)
  // for non-finite angles, a pitch beyond max_pitch_rad, or an age outside
  // 0 .. max_age_s.
  bool correct(T roll_rad, T pitch_rad, T age_s) noexcept {
    if (!configured_ || !std::isfinite(roll_rad) || !std::isfinite(pitch_rad) || !(std::fabs(pitch_rad) <= c_.max_pitch_rad) ||
        !std::isfinite(age_s) || !(age_s >= T(0)) || !(age_s <= c_.max_age_s))
      return false;
    if (!started_) {
      // Start at the measurement and hold it over the ring.
      started_ = true;
      roll_ = roll_rad;
      pitch_ = pitch_rad;
      for (int i = 0; i < MaxDelaySteps; ++i) ring_roll_[i] = roll_rad, ring_pitch_[i] = pitch_rad;
      filled_ = MaxDelaySteps;
      return true;
    }
    const int back = static_cast<int>(std::lround(age_s / c_.period_s));
    const bool in_ring = back < filled_;
    const int at = (head_ + MaxDelaySteps - 1 - back) % MaxDelaySteps;
    const T er = c_.gain * (roll_rad - (in_ring ? ring_roll_[at] : roll_));
    const T ep = c_.gain * (pitch_rad - (in_ring ? ring_pitch_[at] : pitch_));
    roll_ += er;
    pitch_ = clamp_pitch(pitch_ + ep);
    for (int i = 0; i < MaxDelaySteps; ++i) ring_roll_[i] += er, ring_pitch_[i] += ep;
    return true;
  }

  bool valid() const noexcept { return configured_ && started_; }
  T roll_rad() const noexcept { return roll_; }
  T pitch_rad() const noexcept { return pitch_; }

 private:
  T clamp_pitch(T x) const noexcept { return x > c_.max_pitch_rad ? c_.max_pitch_rad : (x < -c_.max_pitch_rad ? -c_.max_pitch_rad : x); }

  void push() noexcept {
    ring_roll_[head_] = roll_;
    ring_pitch_[head_] = pitch_;
    head_ = (head_ + 1) % MaxDelaySteps;
    if (filled_ < MaxDelaySteps) ++filled_;
  }

  AttitudePropagatorConfig<T> c_{};
  bool configured_ = false;
  bool started_ = false;
  T roll_ = T(0), pitch_ = T(0);
  T ring_roll_[MaxDelaySteps] = {};
  T ring_pitch_[MaxDelaySteps] = {};
  int head_ = 0;  // the next slot; the newest attitude is at head_ - 1
  int filled_ = 0;
};

}  // namespace beeline
