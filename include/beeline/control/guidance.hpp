// Guidance: the setpoints the flight-control cascades (flight_control.hpp)
// track, from what the vision system measures (chapter 3.1 and 4.2):
//   - terrain following: a height setpoint above the ground plane the vision
//     system fits (the ground, not the horizontal, is the reference, so the
//     aircraft follows the terrain's slope);
//   - repulsion: when anything enters the collision-free cylinder of radius
//     safe_radius_m around the optical axis (geometry/clearance.hpp), the
//     height setpoint rises by repulsion_m_per_m per metre of intrusion, up
//     to max_repulsion_m. The ground directly below is at least the height
//     away, so safe_radius_m must stay below the height setpoint;
//   - gorge centring: the roll setpoint from the left/right balance
//     (geometry/clearance.hpp, offset_m > 0: the centreline is to the right)
//     through a PID (bank towards the centreline; D damps the drift).
// Updated at the camera rate.
#pragma once

#include <cmath>

#include "beeline/control/pid.hpp"
#include "beeline/core/status.hpp"

namespace beeline {

template <typename T>
struct GuidanceConfig {
  T height_setpoint_m = T(10);
  T roll_setpoint_rad = T(0);
  T safe_radius_m = T(0);  // 0: repulsion off
  T repulsion_m_per_m = T(1);
  T max_repulsion_m = T(10);
  bool gorge_centring = false;
  // offset (m, + right) -> roll setpoint (rad, + right wing down)
  PidGains<T> gorge_offset_m_to_roll_rad{T(0.1), T(0), T(0.15), T(0.3), T(-0.35), T(0.35), T(0.5),
                                         AntiWindup::clamp, T(0), T(0)};
};

template <typename T>
struct GuidanceInputs {
  bool clearance_valid = false;  // the cylinder radius is a measurement
  T cylinder_radius_m = T(0);
  bool balance_valid = false;  // both gorge walls seen
  T gorge_offset_m = T(0);
};

template <typename T>
struct GuidanceOutput {
  T height_setpoint_m = T(10);
  T roll_setpoint_rad = T(0);
  T repulsion_m = T(0);   // the height added by repulsion
  bool centring = false;  // the roll setpoint comes from the gorge balance
};

template <typename T>
class Guidance {
 public:
  Status configure(const GuidanceConfig<T>& c, T period_s) noexcept {
    configured_ = false;
    const T v[] = {c.height_setpoint_m, c.roll_setpoint_rad, c.safe_radius_m, c.repulsion_m_per_m, c.max_repulsion_m};
    for (T x : v)
      if (!std::isfinite(x)) return Status::non_finite;
    if (!(c.height_setpoint_m > T(0)) || c.safe_radius_m < T(0) || c.repulsion_m_per_m < T(0) ||
        c.max_repulsion_m < T(0) || !(c.safe_radius_m < c.height_setpoint_m) ||
        !(std::fabs(c.roll_setpoint_rad) < T(1.5)))
      return Status::bad_parameter;
    if (Status s = centre_.configure(c.gorge_offset_m_to_roll_rad, period_s); s != Status::ok) return s;
    c_ = c;
    configured_ = true;
    return Status::ok;
  }

  void reset() noexcept { centre_.reset(); }

  // New setpoints in flight (a mission's or the pilot's), checked as in
  // configure(); the next update() uses them. The centring loop keeps its state.
  Status set_setpoints(T height_setpoint_m, T roll_setpoint_rad) noexcept {
    if (!configured_) return Status::not_configured;
    if (!std::isfinite(height_setpoint_m) || !std::isfinite(roll_setpoint_rad)) return Status::non_finite;
    if (!(height_setpoint_m > T(0)) || !(c_.safe_radius_m < height_setpoint_m) || !(std::fabs(roll_setpoint_rad) < T(1.5)))
      return Status::bad_parameter;
    c_.height_setpoint_m = height_setpoint_m;
    c_.roll_setpoint_rad = roll_setpoint_rad;
    return Status::ok;
  }

  GuidanceOutput<T> update(const GuidanceInputs<T>& in) noexcept {
    GuidanceOutput<T> o;
    if (!configured_) return o;
    o.height_setpoint_m = c_.height_setpoint_m;
    o.roll_setpoint_rad = c_.roll_setpoint_rad;
    if (c_.safe_radius_m > T(0) && in.clearance_valid && std::isfinite(in.cylinder_radius_m) &&
        in.cylinder_radius_m < c_.safe_radius_m) {
      const T r = c_.repulsion_m_per_m * (c_.safe_radius_m - in.cylinder_radius_m);
      o.repulsion_m = r < c_.max_repulsion_m ? r : c_.max_repulsion_m;
      o.height_setpoint_m += o.repulsion_m;
    }
    if (c_.gorge_centring && in.balance_valid && std::isfinite(in.gorge_offset_m)) {
      // e = 0 - (-offset) = offset: bank towards the centreline.
      o.roll_setpoint_rad = c_.roll_setpoint_rad + centre_.update(T(0), -in.gorge_offset_m);
      o.centring = true;
    }
    return o;
  }

 private:
  GuidanceConfig<T> c_{};
  Pid<T> centre_{};
  bool configured_ = false;
};

}  // namespace beeline
