// A PID controller for the flight-control cascades (chapter 4.2, Fig. 12),
// in floating point (float on the firmware, double on the desktop); the
// fixed-point twin is pid_q16.hpp.
//
// Per step, at a fixed period dt (configure()):
//   e   = setpoint - measurement
//   P   = kp e
//   D   = -kd y' : derivative on the MEASUREMENT, so a setpoint step gives no
//         derivative kick; y' is the backward difference (y - y_prev) / dt
//         through a first-order low-pass of time constant derivative_filter_s
//         (alpha = dt / (tau + dt)), or a rate the caller measures (an IMU's
//         gyro: update_with_rate(), the chapter's collapsed controller),
//         through the same filter
//   I  += ki e dt, stored in output units so that a gain change moves nothing
//   u   = clamp(P + I + D [+ T], output_min, output_max), then at most
//         slew_per_s * dt away from the previous output.
// Anti-windup, where u differs from P + I + D:
//   clamp:            the step's integration is undone when it pushes the
//                     output further into the limit (conditional
//                     integration);
//   back_calculation: I += back_calculation_per_s (u - (P + I + D)) dt, which
//                     bleeds the integrator towards what the limits let
//                     through (Astrom and Hagglund's tracking anti-windup).
// I is kept within +-integral_limit.
// Bumpless transfer: engage(setpoint, measurement, output_now) sets the
// integrator so that the next output continues from output_now (the surface
// position under manual control) as far as integral_limit allows, the
// derivative from the current measurement (no kick) and the slew limit from
// output_now, which carries any remaining difference smoothly. With
// transfer_fade_s > 0 the mismatch is instead an offset T that decays by
// exp(-dt / transfer_fade_s) per step: continuous, and gone in a few tenths
// of a second, where a seeded integrator would unwind at the pace of ki.
#pragma once

#include <cmath>

#include "beeline/core/status.hpp"

namespace beeline {

enum class AntiWindup : unsigned char { clamp, back_calculation };

// Gains and limits of one loop. The units are the loop's: kp in output units
// per error unit, ki_per_s per error unit and second, kd_s per (error unit /
// s). Defaults: a pure P of 1 with output limits -1..1.
template <typename T>
struct PidGains {
  T kp = T(1);
  T ki_per_s = T(0);
  T kd_s = T(0);
  T derivative_filter_s = T(0);  // low-pass time constant of the derivative, 0: none
  T output_min = T(-1);
  T output_max = T(1);
  T slew_per_s = T(0);  // output rate limit, output units per second; 0: none
  AntiWindup anti_windup = AntiWindup::clamp;
  T back_calculation_per_s = T(0);  // tracking gain of back_calculation; 0: 0.1 / dt
  T integral_limit = T(0);  // |I| at most this, output units; 0: max(|output_min|, |output_max|)
  // Bumpless transfer: 0 loads the engagement's mismatch into I (classic);
  // > 0 keeps it as a separate offset that fades out with this time
  // constant, so the loop's own law takes over within a few tenths of a
  // second instead of unwinding a seeded integrator.
  T transfer_fade_s = T(0);
};

// The terms of the last step (for logging and the tests).
template <typename T>
struct PidTerms {
  T p = T(0), i = T(0), d = T(0);
  T unlimited = T(0);  // P + I + D (+ the fading engagement offset)
  T output = T(0);
  bool saturated = false;  // output differs from P + I + D (limits or slew)
};

// The checks every PID variant shares: gains finite and non-negative (the
// cascades choose signs), a positive finite dt, ordered finite limits.
template <typename T>
Status check_pid_gains(const PidGains<T>& g, T dt_s) noexcept {
  if (!std::isfinite(dt_s) || !(dt_s > T(0))) return Status::bad_time_step;
  const T v[] = {g.kp, g.ki_per_s, g.kd_s, g.derivative_filter_s, g.output_min, g.output_max, g.slew_per_s,
                 g.back_calculation_per_s, g.integral_limit, g.transfer_fade_s};
  for (T x : v)
    if (!std::isfinite(x)) return Status::non_finite;
  if (g.kp < T(0) || g.ki_per_s < T(0) || g.kd_s < T(0) || g.derivative_filter_s < T(0) || g.slew_per_s < T(0) ||
      g.back_calculation_per_s < T(0) || g.integral_limit < T(0) || g.transfer_fade_s < T(0))
    return Status::bad_parameter;
  if (!(g.output_min < g.output_max)) return Status::inverted_limits;
  return Status::ok;
}

// exp(-x) for x >= 0 from + - * and / alone, so that configure() gives the
// same factor on every target: the C libraries' expf differ in the last bits
// (newlib's single-precision one on the Cortex-M4F against glibc's), and the
// firmware is checked bit for bit against its host twin. x is halved below
// 1/2, the Taylor series to the 16th power (the rest under 1e-19) is summed
// in nested form, and the result squared back once per halving: a few ulp of
// exp(-x) for the fades' x = dt / fade below 1, more for large x (each
// squaring doubles the relative error).
template <typename T>
constexpr T exp_neg(T x) noexcept {
  if (!(x > T(0))) return T(1);  // also NaN: no fade
  if (x > T(80)) return T(0);    // below the smallest float
  int halvings = 0;
  while (x > T(0.5f)) {
    x = x * T(0.5f);
    ++halvings;
  }
  T e = T(1);
  for (int n = 16; n >= 1; --n) e = T(1) - x * e / T(n);
  for (int i = 0; i < halvings; ++i) e = e * e;
  return e;
}

template <typename T>
class Pid {
 public:
  // Checks and takes the gains; the state is reset. On an error the PID is
  // not configured and update() returns 0.
  Status configure(const PidGains<T>& g, T dt_s) noexcept {
    configured_ = false;
    if (Status s = check_pid_gains(g, dt_s); s != Status::ok) return s;
    g_ = g;
    dt_ = dt_s;
    alpha_ = dt_s / (g.derivative_filter_s + dt_s);
    kt_ = g.back_calculation_per_s > T(0) ? g.back_calculation_per_s : T(0.1) / dt_s;
    const T lo = g.output_min < T(0) ? -g.output_min : g.output_min;
    const T hi = g.output_max < T(0) ? -g.output_max : g.output_max;
    ilim_ = g.integral_limit > T(0) ? g.integral_limit : (lo > hi ? lo : hi);
    fade_ = g.transfer_fade_s > T(0) ? exp_neg(dt_s / g.transfer_fade_s) : T(0);
    configured_ = true;
    reset();
    return Status::ok;
  }

  bool configured() const noexcept { return configured_; }
  const PidGains<T>& gains() const noexcept { return g_; }
  T dt_s() const noexcept { return dt_; }
  const PidTerms<T>& terms() const noexcept { return terms_; }
  T integral() const noexcept { return i_; }
  T output() const noexcept { return terms_.output; }

  // Forgets the past: zero integrator, no previous measurement or output
  // (the next step has no derivative and no slew limit).
  void reset() noexcept {
    i_ = T(0);
    transfer_ = T(0);
    d_filtered_ = T(0);
    prev_y_ = T(0);
    have_prev_ = false;
    terms_ = PidTerms<T>{};
  }

  // Bumpless engagement: the next step continues from output_now.
  // measurement_rate: the measurement's rate now (0 if unknown), the
  // derivative filter's initial value.
  void engage(T setpoint, T measurement, T output_now, T measurement_rate = T(0)) noexcept {
    if (!configured_) return;
    const T u = clampv(output_now, g_.output_min, g_.output_max);
    d_filtered_ = measurement_rate;
    prev_y_ = measurement;
    have_prev_ = true;
    const T p = g_.kp * (setpoint - measurement);
    const T d = -g_.kd_s * d_filtered_;
    // The integrator takes up the mismatch as far as integral_limit allows;
    // beyond that (or without an integrator) the next output is P + I + D
    // and only the slew limit, which starts from output_now, keeps it smooth.
    if (g_.transfer_fade_s > T(0)) {
      i_ = T(0);
      transfer_ = u - p - d;
    } else {
      i_ = g_.ki_per_s > T(0) ? clampv(u - p - d, -ilim_, ilim_) : T(0);
      transfer_ = T(0);
    }
    terms_ = PidTerms<T>{p, i_, d, p + i_ + d + transfer_, u, false};
  }

  // One step, derivative from the measurement's backward difference.
  T update(T setpoint, T measurement) noexcept {
    const T rate = have_prev_ ? (measurement - prev_y_) / dt_ : T(0);
    return step(setpoint, measurement, rate, have_prev_);
  }

  // One step, derivative from a measured rate (e.g. an IMU gyro).
  T update_with_rate(T setpoint, T measurement, T measurement_rate) noexcept {
    return step(setpoint, measurement, measurement_rate, true);
  }

  // Holds the output (e.g. while the measurement is stale): no integration,
  // no derivative update. Returns the last output.
  T hold() const noexcept { return terms_.output; }

 private:
  static T clampv(T x, T lo, T hi) noexcept { return x < lo ? lo : (x > hi ? hi : x); }

  T step(T setpoint, T measurement, T rate, bool have_rate) noexcept {
    if (!configured_) return T(0);
    const bool slew = have_prev_ && g_.slew_per_s > T(0);
    const T prev_u = terms_.output;
    if (have_rate) d_filtered_ += alpha_ * (rate - d_filtered_);
    prev_y_ = measurement;
    have_prev_ = true;
    const T e = setpoint - measurement;
    const T p = g_.kp * e;
    const T d = -g_.kd_s * d_filtered_;
    const T di = g_.ki_per_s * e * dt_;
    T i = i_ + di;
    transfer_ *= fade_;
    const T v = p + i + d + transfer_;
    T u = clampv(v, g_.output_min, g_.output_max);
    if (slew) u = clampv(u, prev_u - g_.slew_per_s * dt_, prev_u + g_.slew_per_s * dt_);
    if (g_.ki_per_s > T(0)) {
      if (g_.anti_windup == AntiWindup::clamp) {
        // Undo this step's integration where it deepens the limit.
        if ((v > u && di > T(0)) || (v < u && di < T(0))) i = i_;
      } else {
        i += kt_ * (u - v) * dt_;
      }
      i = clampv(i, -ilim_, ilim_);
    } else {
      i = T(0);
    }
    i_ = i;
    terms_ = PidTerms<T>{p, i, d, v, u, u != v};
    return u;
  }

  PidGains<T> g_{};
  T dt_ = T(0);
  T alpha_ = T(1);
  T kt_ = T(0);
  T ilim_ = T(0);
  T fade_ = T(0);
  T i_ = T(0);
  T transfer_ = T(0);  // the engagement offset, fading (transfer_fade_s > 0)
  T d_filtered_ = T(0);
  T prev_y_ = T(0);
  bool have_prev_ = false;
  bool configured_ = false;
  PidTerms<T> terms_{};
};

}  // namespace beeline
