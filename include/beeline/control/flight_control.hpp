// The flight-control cascades of the chapter's Fig. 12 (section 4.2), and
// the collapsed variant it calls more responsive:
//
//   cascade:   roll:   roll (vision)   -> roll-rate command  -> aileron   (rate: IMU p)
//              pitch:  height (vision) -> pitch command -> pitch-rate command -> elevator (rate: IMU q)
//   collapsed: roll:   roll (vision)   -> aileron, the D term on the IMU's p
//              pitch:  height (vision) -> pitch command -> elevator, the D term on the IMU's q
//
// Two rates: the loops fed by the vision system (height, and the angle loops
// of the cascade) step when a new estimate arrives (vision_period_s, the
// camera rate); the loops fed by the IMU (the rate loops, and the collapsed
// angle loops, whose P and I hold the last vision angle) step every
// control_period_s. With current_estimate the caller carries the estimate
// to the present every control period instead (control/
// attitude_propagator.hpp with the gyros, control/height_estimator.hpp with
// the vertical acceleration), and every loop steps every control period:
// the height loop then has a D term on the height's rate
// (height_m_to_pitch_rad_current). Roll and pitch are relative to the ground plane the
// vision system fits (geometry/plane_fit.hpp), height above it.
//
// Signs: aileron_rad > 0 rolls right (right wing down); elevator_rad is the
// usual trailing-edge-down-positive deflection, so > 0 pitches the nose
// DOWN: the pitch loops' outputs are negated onto it.
//
// Engagement: the pilot flies manually until engage(); from then on update()
// flies. engage() is bumpless: every loop starts from the present state (each
// inner loop's integrator takes the surface position the pilot holds, each
// outer loop's the rate or angle the aircraft has now) and the slew limits
// carry any remaining difference, so the surfaces do not jump.
//
// Faults (ControlOutputs::mode says which case holds):
//   tracking      vision and IMU good: every loop flies.
//   rate_hold     the vision estimate is invalid, non-finite or stale
//                 (older than vision_timeout_s): the rate loops hold zero
//                 rates on the IMU alone; when it returns the outer loops are
//                 re-engaged bumplessly. After rate_hold_s without vision the
//                 controller hands back.
//   surface_hold  the IMU sample is flagged invalid (imu_valid false, e.g.
//                 by health/imu_check.hpp), non-finite, or a rate beyond
//                 imu_rate_limit_rad_s: no loop can run, so the surfaces stay
//                 where they are and no loop state changes. When the IMU
//                 returns every loop is re-engaged from the held surfaces.
//                 After imu_hold_s without the IMU the controller hands back.
//   handed_back   autonomy has ended on a fault that lasted too long: the
//                 outputs are zero and are not commands; the caller applies
//                 its failsafe (ports/pwm: neutral, then off) until it
//                 engages again. disengaged is the same without a fault.
// Hold times count control periods (rounded to the nearest whole period): 0
// hands back on the first faulty update; infinity holds for ever.
#pragma once

#include <cmath>

#include "beeline/control/guidance.hpp"
#include "beeline/control/pid.hpp"
#include "beeline/core/status.hpp"

namespace beeline {

enum class ControlLayout : unsigned char { cascade, collapsed };

enum class ControlMode : unsigned char { disengaged, tracking, rate_hold, surface_hold, handed_back };

constexpr const char* to_string(ControlMode m) noexcept {
  switch (m) {
    case ControlMode::disengaged: return "disengaged";
    case ControlMode::tracking: return "tracking";
    case ControlMode::rate_hold: return "rate_hold";
    case ControlMode::surface_hold: return "surface_hold";
    case ControlMode::handed_back: return "handed_back";
  }
  return "unknown";
}

// Every gain and limit, in one place. PidGains order: kp, ki_per_s, kd_s,
// derivative_filter_s, output_min, output_max, slew_per_s, anti_windup,
// back_calculation_per_s, integral_limit, transfer_fade_s. Each loop's name gives its input
// and output units. Defaults: tuned on sim/aircraft.hpp's trainer at 15 m/s
// with the vision estimate at 15 Hz and one frame of latency (beeline fly).
template <typename T>
struct FlightControlConfig {
  T control_period_s = T(0.01);    // IMU and rate loops: 100 Hz
  T vision_period_s = T(0.0666667f);  // camera: 15 Hz
  T vision_timeout_s = T(0.5);
  T rate_hold_s = T(2);   // vision lost this long (rate_hold): hand back; >= 0, may be infinite
  T imu_hold_s = T(0.1);  // IMU lost this long (surface_hold): hand back; >= 0, may be infinite
  T imu_rate_limit_rad_s = T(34.906586f);  // |p| or |q| at or above this is an IMU fault (2000 deg/s)
  T pitch_trim_rad = T(0);  // added to the height loop's pitch command
  ControlLayout layout = ControlLayout::cascade;
  // true: roll, pitch and height in ControlInputs are current (carried to
  // the present every control period) and height_rate_m_s is their rate;
  // every loop steps every control period. false: they are the latest
  // frame's, and the vision loops step once per fresh estimate.
  bool current_estimate = false;
  GuidanceConfig<T> guidance{};

  // Fig. 12, roll.
  PidGains<T> roll_rad_to_rate_rad_s{T(3), T(0.3), T(0), T(0), T(-2), T(2), T(0),
                                     AntiWindup::clamp, T(0), T(0.5), T(0.25)};
  PidGains<T> roll_rate_rad_s_to_aileron_rad{T(0.12), T(1.5), T(0), T(0), T(-0.35), T(0.35), T(4),
                                             AntiWindup::clamp, T(0), T(0), T(0.15)};
  // Fig. 12, pitch.
  PidGains<T> height_m_to_pitch_rad{T(0.1), T(0.03), T(0), T(0.2), T(-0.5), T(0.35), T(1.5),
                                    AntiWindup::clamp, T(0), T(0.2), T(0.25)};
  // The height loop on a current height (current_estimate), D on its rate.
  PidGains<T> height_m_to_pitch_rad_current{T(0.29), T(0.04), T(0.08), T(0.02), T(-0.5), T(0.35), T(1),
                                            AntiWindup::clamp, T(0), T(0.2), T(0.25)};
  PidGains<T> pitch_rad_to_rate_rad_s{T(9), T(0.3), T(0), T(0), T(-1.5), T(1.5), T(0),
                                      AntiWindup::clamp, T(0), T(0.5), T(0.25)};
  PidGains<T> pitch_rate_rad_s_to_elevator_rad{T(0.2), T(1.5), T(0), T(0), T(-0.35), T(0.35), T(4),
                                               AntiWindup::clamp, T(0), T(0), T(0.15)};
  // Collapsed: angle -> surface, D on the IMU rate.
  PidGains<T> roll_rad_to_aileron_rad{T(1.5), T(0.3), T(0.05), T(0), T(-0.35), T(0.35), T(4),
                                      AntiWindup::clamp, T(0), T(0.2), T(0.15)};
  PidGains<T> pitch_rad_to_elevator_rad{T(1.5), T(0.3), T(0.05), T(0), T(-0.35), T(0.35), T(4),
                                        AntiWindup::clamp, T(0), T(0.2), T(0.15)};
};

template <typename T>
struct ControlInputs {
  // Vision (the latest estimate, relative to the ground plane).
  bool vision_fresh = false;  // an estimate arrived since the last update()
  bool vision_valid = false;  // the latest estimate is a measurement
  T vision_age_s = T(0);      // since the latest valid estimate was taken
  T roll_rad = T(0);
  T pitch_rad = T(0);
  T height_m = T(0);
  T height_rate_m_s = T(0);  // d height_m / dt (read only with current_estimate)
  GuidanceInputs<T> guidance{};
  // IMU gyros, body axes.
  bool imu_valid = true;  // false: the caller's check (health/imu_check.hpp) refused the sample
  T roll_rate_rad_s = T(0);
  T pitch_rate_rad_s = T(0);
};

template <typename T>
struct ControlOutputs {
  T aileron_rad = T(0);
  T elevator_rad = T(0);
  // The setpoints and commands on the way (for logs and plots).
  T height_setpoint_m = T(0);
  T roll_setpoint_rad = T(0);
  T pitch_command_rad = T(0);
  T roll_rate_command_rad_s = T(0);
  T pitch_rate_command_rad_s = T(0);
  bool vision_ok = false;  // false: holding rates on the IMU alone
  bool imu_ok = false;     // false: the IMU sample was refused (surface_hold)
  ControlMode mode = ControlMode::disengaged;
  T hold_s = T(0);         // how long the present hold has lasted (rate_hold, surface_hold)
};

template <typename T>
class FlightController {
 public:
  Status configure(const FlightControlConfig<T>& c) noexcept {
    configured_ = false;
    engaged_ = false;
    if (!std::isfinite(c.control_period_s) || !(c.control_period_s > T(0))) return Status::bad_time_step;
    if (!std::isfinite(c.vision_period_s) || !(c.vision_period_s >= c.control_period_s)) return Status::bad_time_step;
    if (!std::isfinite(c.vision_timeout_s) || !(c.vision_timeout_s > T(0)) || !std::isfinite(c.pitch_trim_rad))
      return Status::bad_parameter;
    if (!(c.rate_hold_s >= T(0)) || !(c.imu_hold_s >= T(0)) || !std::isfinite(c.imu_rate_limit_rad_s) ||
        !(c.imu_rate_limit_rad_s > T(0)))
      return Status::bad_parameter;
    const T fast = c.control_period_s, slow = c.vision_period_s;
    const T outer = c.current_estimate ? fast : slow;  // the vision loops' period
    const bool collapsed = c.layout == ControlLayout::collapsed;
    if (Status s = guidance_.configure(c.guidance, slow); s != Status::ok) return s;
    if (Status s = height_.configure(c.current_estimate ? c.height_m_to_pitch_rad_current : c.height_m_to_pitch_rad, outer);
        s != Status::ok)
      return s;
    if (Status s = roll_angle_.configure(c.roll_rad_to_rate_rad_s, outer); s != Status::ok) return s;
    if (Status s = pitch_angle_.configure(c.pitch_rad_to_rate_rad_s, outer); s != Status::ok) return s;
    if (Status s = roll_rate_.configure(c.roll_rate_rad_s_to_aileron_rad, fast); s != Status::ok) return s;
    if (Status s = pitch_rate_.configure(c.pitch_rate_rad_s_to_elevator_rad, fast); s != Status::ok) return s;
    if (Status s = roll_direct_.configure(c.roll_rad_to_aileron_rad, fast); s != Status::ok) return s;
    if (Status s = pitch_direct_.configure(c.pitch_rad_to_elevator_rad, fast); s != Status::ok) return s;
    c_ = c;
    collapsed_ = collapsed;
    configured_ = true;
    return Status::ok;
  }

  bool configured() const noexcept { return configured_; }
  bool engaged() const noexcept { return engaged_; }
  const FlightControlConfig<T>& config() const noexcept { return c_; }

  // New height and roll setpoints in flight (Guidance::set_setpoints); the
  // loops keep their state, so a step in the setpoint is followed within the
  // loops' limits. not_configured before configure().
  Status set_setpoints(T height_setpoint_m, T roll_setpoint_rad) noexcept {
    if (!configured_) return Status::not_configured;
    const Status s = guidance_.set_setpoints(height_setpoint_m, roll_setpoint_rad);
    if (s == Status::ok) {
      c_.guidance.height_setpoint_m = height_setpoint_m;
      c_.guidance.roll_setpoint_rad = roll_setpoint_rad;
    }
    return s;
  }

  // Autonomy on, from the surfaces the pilot holds now. not_configured if
  // configure() has not succeeded; non_finite for a non-finite surface or
  // rate, bad_parameter for an IMU sample flagged invalid or beyond
  // imu_rate_limit_rad_s (autonomy never starts on a bad IMU).
  Status engage(const ControlInputs<T>& in, T aileron_now_rad, T elevator_now_rad) noexcept {
    if (!configured_) return Status::not_configured;
    if (!std::isfinite(aileron_now_rad) || !std::isfinite(elevator_now_rad)) return Status::non_finite;
    if (!std::isfinite(in.roll_rate_rad_s) || !std::isfinite(in.pitch_rate_rad_s)) return Status::non_finite;
    if (!imu_ok(in)) return Status::bad_parameter;
    guidance_.reset();
    out_ = ControlOutputs<T>{};
    handed_back_ = false;
    inner_stale_ = false;
    vision_lost_s_ = imu_lost_s_ = T(0);
    out_.aileron_rad = aileron_now_rad;
    out_.elevator_rad = elevator_now_rad;
    out_.roll_rate_command_rad_s = in.roll_rate_rad_s;
    out_.pitch_rate_command_rad_s = in.pitch_rate_rad_s;
    engage_inner(in);
    outer_engaged_ = false;
    out_.imu_ok = true;
    out_.vision_ok = vision_ok(in);
    if (out_.vision_ok) engage_outer(in);
    out_.mode = out_.vision_ok ? ControlMode::tracking : ControlMode::rate_hold;
    engaged_ = true;
    return Status::ok;
  }

  void disengage() noexcept {
    engaged_ = false;
    handed_back_ = false;
  }
  // Autonomy ended on a fault (mode handed_back) and not engaged since.
  bool handed_back() const noexcept { return handed_back_; }

  // One control period. Before engage() it returns zero surfaces.
  const ControlOutputs<T>& update(const ControlInputs<T>& in) noexcept {
    if (!engaged_) {
      out_ = ControlOutputs<T>{};
      out_.mode = handed_back_ ? ControlMode::handed_back : ControlMode::disengaged;
      return out_;
    }
    const bool ok = vision_ok(in);
    const bool imu = imu_ok(in);
    // Each fault's clock runs while it lasts, whatever the other does.
    vision_lost_s_ = ok ? T(0) : vision_lost_s_ + c_.control_period_s;
    imu_lost_s_ = imu ? T(0) : imu_lost_s_ + c_.control_period_s;
    if (expired(vision_lost_s_, c_.rate_hold_s) || expired(imu_lost_s_, c_.imu_hold_s)) return hand_back();
    out_.vision_ok = ok;
    out_.imu_ok = imu;
    if (!imu) {
      // No rate, so no loop can run: hold the surfaces, change no loop's state.
      out_.mode = ControlMode::surface_hold;
      out_.hold_s = imu_lost_s_;
      inner_stale_ = true;
      return out_;
    }
    if (inner_stale_) {
      // The IMU is back: every loop starts again from the held surfaces and the rates now.
      out_.roll_rate_command_rad_s = in.roll_rate_rad_s;
      out_.pitch_rate_command_rad_s = in.pitch_rate_rad_s;
      engage_inner(in);
      outer_engaged_ = false;
      inner_stale_ = false;
    }
    if (!ok) {
      out_.mode = ControlMode::rate_hold;
      out_.hold_s = vision_lost_s_;
      if (outer_engaged_ || collapsed_) {
        // Fall back to the rate loops, from where the surfaces are.
        if (collapsed_ && outer_engaged_) engage_inner(in);
        outer_engaged_ = false;
      }
      out_.roll_rate_command_rad_s = T(0);
      out_.pitch_rate_command_rad_s = T(0);
      run_rate_loops(in);
      return out_;
    }
    out_.mode = ControlMode::tracking;
    out_.hold_s = T(0);
    if (!outer_engaged_) engage_outer(in);
    if (in.vision_fresh) {
      // Guidance takes the frame's clearance and balance.
      const GuidanceOutput<T> g = guidance_.update(in.guidance);
      out_.height_setpoint_m = g.height_setpoint_m;
      out_.roll_setpoint_rad = g.roll_setpoint_rad;
    }
    if (c_.current_estimate) {
      out_.pitch_command_rad =
          height_.update_with_rate(out_.height_setpoint_m, in.height_m, in.height_rate_m_s) + c_.pitch_trim_rad;
      if (!collapsed_) {
        out_.roll_rate_command_rad_s = roll_angle_.update(out_.roll_setpoint_rad, in.roll_rad);
        out_.pitch_rate_command_rad_s = pitch_angle_.update(out_.pitch_command_rad, in.pitch_rad);
      }
    } else if (in.vision_fresh) {
      out_.pitch_command_rad = height_.update(out_.height_setpoint_m, in.height_m) + c_.pitch_trim_rad;
      if (!collapsed_) {
        out_.roll_rate_command_rad_s = roll_angle_.update(out_.roll_setpoint_rad, in.roll_rad);
        out_.pitch_rate_command_rad_s = pitch_angle_.update(out_.pitch_command_rad, in.pitch_rad);
      }
    }
    if (collapsed_) {
      out_.aileron_rad = roll_direct_.update_with_rate(out_.roll_setpoint_rad, in.roll_rad, in.roll_rate_rad_s);
      out_.elevator_rad = -pitch_direct_.update_with_rate(out_.pitch_command_rad, in.pitch_rad, in.pitch_rate_rad_s);
    } else {
      run_rate_loops(in);
    }
    return out_;
  }

 private:
  bool vision_ok(const ControlInputs<T>& in) const noexcept {
    return in.vision_valid && in.vision_age_s <= c_.vision_timeout_s && std::isfinite(in.roll_rad) &&
           std::isfinite(in.pitch_rad) && std::isfinite(in.height_m) && in.height_m > T(0) &&
           (!c_.current_estimate || std::isfinite(in.height_rate_m_s));
  }

  bool imu_ok(const ControlInputs<T>& in) const noexcept {
    return in.imu_valid && std::fabs(in.roll_rate_rad_s) < c_.imu_rate_limit_rad_s &&
           std::fabs(in.pitch_rate_rad_s) < c_.imu_rate_limit_rad_s;  // false for NaN
  }

  // A fault that has lasted longer than limit_s, rounded to the nearest whole control period.
  bool expired(T lost_s, T limit_s) const noexcept { return lost_s > limit_s + T(0.5f) * c_.control_period_s; }

  const ControlOutputs<T>& hand_back() noexcept {
    engaged_ = false;
    handed_back_ = true;
    out_ = ControlOutputs<T>{};
    out_.mode = ControlMode::handed_back;
    return out_;
  }

  void run_rate_loops(const ControlInputs<T>& in) noexcept {
    out_.aileron_rad = roll_rate_.update(out_.roll_rate_command_rad_s, in.roll_rate_rad_s);
    out_.elevator_rad = -pitch_rate_.update(out_.pitch_rate_command_rad_s, in.pitch_rate_rad_s);
  }

  // The rate loops take over the surfaces where they are.
  void engage_inner(const ControlInputs<T>& in) noexcept {
    roll_rate_.engage(out_.roll_rate_command_rad_s, in.roll_rate_rad_s, out_.aileron_rad);
    pitch_rate_.engage(out_.pitch_rate_command_rad_s, in.pitch_rate_rad_s, -out_.elevator_rad);
  }

  // The vision loops start from the state now: the height loop commands the
  // pitch the aircraft has, the angle loops the rates it has.
  void engage_outer(const ControlInputs<T>& in) noexcept {
    const GuidanceOutput<T> g = guidance_.update(in.guidance);
    out_.height_setpoint_m = g.height_setpoint_m;
    out_.roll_setpoint_rad = g.roll_setpoint_rad;
    height_.engage(g.height_setpoint_m, in.height_m, in.pitch_rad - c_.pitch_trim_rad,
                   c_.current_estimate ? in.height_rate_m_s : T(0));
    out_.pitch_command_rad = height_.output() + c_.pitch_trim_rad;
    if (collapsed_) {
      roll_direct_.engage(out_.roll_setpoint_rad, in.roll_rad, out_.aileron_rad, in.roll_rate_rad_s);
      pitch_direct_.engage(out_.pitch_command_rad, in.pitch_rad, -out_.elevator_rad, in.pitch_rate_rad_s);
    } else {
      roll_angle_.engage(out_.roll_setpoint_rad, in.roll_rad, in.roll_rate_rad_s);
      pitch_angle_.engage(out_.pitch_command_rad, in.pitch_rad, in.pitch_rate_rad_s);
      out_.roll_rate_command_rad_s = roll_angle_.output();
      out_.pitch_rate_command_rad_s = pitch_angle_.output();
    }
    outer_engaged_ = true;
  }

  FlightControlConfig<T> c_{};
  Guidance<T> guidance_{};
  Pid<T> height_{}, roll_angle_{}, pitch_angle_{}, roll_rate_{}, pitch_rate_{}, roll_direct_{}, pitch_direct_{};
  ControlOutputs<T> out_{};
  bool configured_ = false;
  bool engaged_ = false;
  bool outer_engaged_ = false;
  bool collapsed_ = false;
  bool handed_back_ = false;
  bool inner_stale_ = false;  // the rate loops missed periods in surface_hold
  T vision_lost_s_ = T(0), imu_lost_s_ = T(0);
};

}  // namespace beeline
