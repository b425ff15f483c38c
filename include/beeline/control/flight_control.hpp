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
// control_period_s. Roll and pitch are relative to the ground plane the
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
// If the vision estimate goes stale (vision_timeout_s), the rate loops hold
// zero rates on the IMU alone until it returns, and the outer loops are
// re-engaged bumplessly then.
#pragma once

#include <cmath>

#include "beeline/control/guidance.hpp"
#include "beeline/control/pid.hpp"
#include "beeline/core/status.hpp"

namespace beeline {

enum class ControlLayout : unsigned char { cascade, collapsed };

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
  T pitch_trim_rad = T(0);  // added to the height loop's pitch command
  ControlLayout layout = ControlLayout::cascade;
  GuidanceConfig<T> guidance{};

  // Fig. 12, roll.
  PidGains<T> roll_rad_to_rate_rad_s{T(3), T(0.3), T(0), T(0), T(-2), T(2), T(0),
                                     AntiWindup::clamp, T(0), T(0.5), T(0.25)};
  PidGains<T> roll_rate_rad_s_to_aileron_rad{T(0.12), T(1.5), T(0), T(0), T(-0.35), T(0.35), T(4),
                                             AntiWindup::clamp, T(0), T(0), T(0.15)};
  // Fig. 12, pitch.
  PidGains<T> height_m_to_pitch_rad{T(0.1), T(0.03), T(0), T(0.2), T(-0.5), T(0.35), T(1.5),
                                    AntiWindup::clamp, T(0), T(0.2), T(0.25)};
  PidGains<T> pitch_rad_to_rate_rad_s{T(7), T(0.3), T(0), T(0), T(-1.5), T(1.5), T(0),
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
  GuidanceInputs<T> guidance{};
  // IMU gyros, body axes.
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
    const T fast = c.control_period_s, slow = c.vision_period_s;
    const bool collapsed = c.layout == ControlLayout::collapsed;
    if (Status s = guidance_.configure(c.guidance, slow); s != Status::ok) return s;
    if (Status s = height_.configure(c.height_m_to_pitch_rad, slow); s != Status::ok) return s;
    if (Status s = roll_angle_.configure(c.roll_rad_to_rate_rad_s, slow); s != Status::ok) return s;
    if (Status s = pitch_angle_.configure(c.pitch_rad_to_rate_rad_s, slow); s != Status::ok) return s;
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
  // configure() has not succeeded.
  Status engage(const ControlInputs<T>& in, T aileron_now_rad, T elevator_now_rad) noexcept {
    if (!configured_) return Status::not_configured;
    if (!std::isfinite(aileron_now_rad) || !std::isfinite(elevator_now_rad)) return Status::non_finite;
    guidance_.reset();
    out_ = ControlOutputs<T>{};
    out_.aileron_rad = aileron_now_rad;
    out_.elevator_rad = elevator_now_rad;
    out_.roll_rate_command_rad_s = in.roll_rate_rad_s;
    out_.pitch_rate_command_rad_s = in.pitch_rate_rad_s;
    engage_inner(in);
    outer_engaged_ = false;
    if (vision_ok(in)) engage_outer(in);
    engaged_ = true;
    return Status::ok;
  }

  void disengage() noexcept { engaged_ = false; }

  // One control period. Before engage() it returns zero surfaces.
  const ControlOutputs<T>& update(const ControlInputs<T>& in) noexcept {
    if (!engaged_) {
      out_ = ControlOutputs<T>{};
      return out_;
    }
    const bool ok = vision_ok(in);
    if (!ok) {
      if (outer_engaged_ || collapsed_) {
        // Fall back to the rate loops, from where the surfaces are.
        if (collapsed_ && outer_engaged_) engage_inner(in);
        outer_engaged_ = false;
      }
      out_.roll_rate_command_rad_s = T(0);
      out_.pitch_rate_command_rad_s = T(0);
      run_rate_loops(in);
      out_.vision_ok = false;
      return out_;
    }
    if (!outer_engaged_) engage_outer(in);
    if (in.vision_fresh) {
      const GuidanceOutput<T> g = guidance_.update(in.guidance);
      out_.height_setpoint_m = g.height_setpoint_m;
      out_.roll_setpoint_rad = g.roll_setpoint_rad;
      out_.pitch_command_rad = height_.update(g.height_setpoint_m, in.height_m) + c_.pitch_trim_rad;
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
    out_.vision_ok = true;
    return out_;
  }

 private:
  bool vision_ok(const ControlInputs<T>& in) const noexcept {
    return in.vision_valid && in.vision_age_s <= c_.vision_timeout_s && std::isfinite(in.roll_rad) &&
           std::isfinite(in.pitch_rad) && std::isfinite(in.height_m) && in.height_m > T(0);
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
    height_.engage(g.height_setpoint_m, in.height_m, in.pitch_rad - c_.pitch_trim_rad);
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
};

}  // namespace beeline
