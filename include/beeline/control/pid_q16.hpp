// The PID of pid.hpp in fixed point, for targets without an FPU: signals in
// Q16.16 (int32: range +-32768, resolution 1.5e-5, ample for radians, metres
// and normalised surface commands), coefficients in Q7.24 (+-128, resolution
// 6e-8, so that ki dt = 0.005 keeps 7 significant digits). Every product is
// int64 and rounded back with saturation, so nothing wraps. The same law,
// step for step, as Pid<T> (pid.hpp): derivative on measurement through a
// first-order filter, clamp or back-calculation anti-windup, output and slew
// limits, integral limit, bumpless engage() (integrator seed or fading offset). Gains are given as PidGains<float> and converted
// once, in configure() (start-up code; the steps are integer only).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "beeline/control/pid.hpp"
#include "beeline/core/status.hpp"

namespace beeline {

using q16 = std::int32_t;  // Q16.16
constexpr int q16_frac_bits = 16;
constexpr int q24_frac_bits = 24;  // coefficients: Q7.24

constexpr q16 q16_saturate(std::int64_t v) noexcept {
  return v > std::numeric_limits<q16>::max() ? std::numeric_limits<q16>::max()
                                              : (v < std::numeric_limits<q16>::min() ? std::numeric_limits<q16>::min()
                                                                                     : static_cast<q16>(v));
}
// Round-to-nearest right shift of an int64 (ties away from zero), so that
// negative and positive signals round alike.
constexpr std::int64_t round_shift(std::int64_t v, int bits) noexcept {
  const std::int64_t half = std::int64_t{1} << (bits - 1);
  return v >= 0 ? (v + half) >> bits : -((-v + half) >> bits);
}
inline q16 to_q16(float x) noexcept {
  const float s = x * 65536.0f;
  if (!(s < 2147483520.0f)) return std::numeric_limits<q16>::max();  // also NaN
  if (!(s > -2147483520.0f)) return std::numeric_limits<q16>::min();
  return static_cast<q16>(std::lround(s));
}
constexpr float from_q16(q16 x) noexcept { return static_cast<float>(x) * (1.0f / 65536.0f); }
// Q7.24 coefficient times a Q16.16 signal -> Q16.16, saturated.
constexpr q16 mul_coef(std::int32_t coef_q24, q16 x) noexcept {
  return q16_saturate(round_shift(static_cast<std::int64_t>(coef_q24) * x, q24_frac_bits));
}
constexpr q16 add_sat(q16 a, q16 b) noexcept { return q16_saturate(static_cast<std::int64_t>(a) + b); }
constexpr q16 sub_sat(q16 a, q16 b) noexcept { return q16_saturate(static_cast<std::int64_t>(a) - b); }

class PidQ16 {
 public:
  // The float gains' checks (pid.hpp), plus: every coefficient (kp, ki dt,
  // kd, the filter's alpha, the tracking gain times dt) must fit Q7.24 and
  // every limit and 1/dt Q16.16; otherwise too_large.
  Status configure(const PidGains<float>& g, float dt_s) noexcept {
    configured_ = false;
    if (Status s = check_pid_gains(g, dt_s); s != Status::ok) return s;
    const float kt = g.back_calculation_per_s > 0.0f ? g.back_calculation_per_s : 0.1f / dt_s;
    const float fade = g.transfer_fade_s > 0.0f ? exp_neg(dt_s / g.transfer_fade_s) : 0.0f;
    const float coefs[] = {g.kp, g.ki_per_s * dt_s, g.kd_s, dt_s / (g.derivative_filter_s + dt_s), kt * dt_s, fade};
    for (float c : coefs)
      if (!(std::fabs(c) < 127.0f)) return Status::too_large;
    const float ilim = g.integral_limit > 0.0f ? g.integral_limit : std::fmax(std::fabs(g.output_min), std::fabs(g.output_max));
    const float sigs[] = {g.output_min, g.output_max, g.slew_per_s * dt_s, 1.0f / dt_s, ilim};
    for (float v : sigs)
      if (!(std::fabs(v) < 32000.0f)) return Status::too_large;
    kp_ = to_q24(coefs[0]);
    ki_dt_ = to_q24(coefs[1]);
    kd_ = to_q24(coefs[2]);
    alpha_ = to_q24(coefs[3]);
    kt_dt_ = to_q24(coefs[4]);
    fade_ = to_q24(coefs[5]);
    has_fade_ = g.transfer_fade_s > 0.0f;
    lo_ = to_q16(g.output_min);
    hi_ = to_q16(g.output_max);
    slew_step_ = to_q16(g.slew_per_s * dt_s);
    inv_dt_ = to_q16(1.0f / dt_s);
    ilim_ = to_q16(ilim);
    has_i_ = g.ki_per_s > 0.0f;
    has_slew_ = g.slew_per_s > 0.0f;
    back_calc_ = g.anti_windup == AntiWindup::back_calculation;
    configured_ = true;
    reset();
    return Status::ok;
  }

  bool configured() const noexcept { return configured_; }
  q16 output() const noexcept { return u_; }
  q16 integral() const noexcept { return i_; }

  void reset() noexcept {
    i_ = 0;
    transfer_ = 0;
    d_filtered_ = 0;
    prev_y_ = 0;
    u_ = 0;
    have_prev_ = false;
  }

  void engage(q16 setpoint, q16 measurement, q16 output_now, q16 measurement_rate = 0) noexcept {
    if (!configured_) return;
    const q16 u = clampv(output_now, lo_, hi_);
    d_filtered_ = measurement_rate;
    prev_y_ = measurement;
    have_prev_ = true;
    const q16 p = mul_coef(kp_, sub_sat(setpoint, measurement));
    const q16 d = sub_sat(0, mul_coef(kd_, d_filtered_));
    const q16 mismatch = sub_sat(sub_sat(u, p), d);
    if (has_fade_) {
      i_ = 0;
      transfer_ = mismatch;
    } else {
      i_ = has_i_ ? clampv(mismatch, -ilim_, ilim_) : 0;
      transfer_ = 0;
    }
    u_ = u;
  }

  q16 update(q16 setpoint, q16 measurement) noexcept {
    const q16 rate = have_prev_ ? q16_saturate(round_shift(static_cast<std::int64_t>(sub_sat(measurement, prev_y_)) * inv_dt_,
                                                           q16_frac_bits))
                                : 0;
    return step(setpoint, measurement, rate, have_prev_);
  }

  q16 update_with_rate(q16 setpoint, q16 measurement, q16 measurement_rate) noexcept {
    return step(setpoint, measurement, measurement_rate, true);
  }

 private:
  static std::int32_t to_q24(float c) noexcept { return static_cast<std::int32_t>(std::lround(c * 16777216.0f)); }
  static constexpr q16 clampv(q16 x, q16 lo, q16 hi) noexcept { return x < lo ? lo : (x > hi ? hi : x); }

  q16 step(q16 setpoint, q16 measurement, q16 rate, bool have_rate) noexcept {
    if (!configured_) return 0;
    const bool slew = have_prev_ && has_slew_;
    const q16 prev_u = u_;
    if (have_rate) d_filtered_ = add_sat(d_filtered_, mul_coef(alpha_, sub_sat(rate, d_filtered_)));
    prev_y_ = measurement;
    have_prev_ = true;
    const q16 e = sub_sat(setpoint, measurement);
    const q16 p = mul_coef(kp_, e);
    const q16 d = sub_sat(0, mul_coef(kd_, d_filtered_));
    const q16 di = has_i_ ? mul_coef(ki_dt_, e) : 0;
    q16 i = add_sat(i_, di);
    transfer_ = mul_coef(fade_, transfer_);
    const q16 v = add_sat(add_sat(add_sat(p, i), d), transfer_);
    q16 u = clampv(v, lo_, hi_);
    if (slew) u = clampv(u, sub_sat(prev_u, slew_step_), add_sat(prev_u, slew_step_));
    if (has_i_) {
      if (!back_calc_) {
        if ((v > u && di > 0) || (v < u && di < 0)) i = i_;
      } else {
        i = add_sat(i, mul_coef(kt_dt_, sub_sat(u, v)));
      }
      i = clampv(i, -ilim_, ilim_);
    } else {
      i = 0;
    }
    i_ = i;
    u_ = u;
    return u;
  }

  std::int32_t kp_ = 0, ki_dt_ = 0, kd_ = 0, alpha_ = 0, kt_dt_ = 0, fade_ = 0;  // Q7.24
  q16 lo_ = 0, hi_ = 0, slew_step_ = 0, inv_dt_ = 0, ilim_ = 0;
  q16 i_ = 0, transfer_ = 0, d_filtered_ = 0, prev_y_ = 0, u_ = 0;
  bool has_i_ = false, has_slew_ = false, back_calc_ = false, has_fade_ = false;
  bool have_prev_ = false;
  bool configured_ = false;
};

}  // namespace beeline
