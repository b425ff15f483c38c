// The flight controller's single-precision path, instantiated for float:
// compiled by the rules test rules.control_float_path with -Wdouble-promotion
// -Wfloat-conversion -fsingle-precision-constant -Werror (and the project's
// warnings), so that no double arithmetic hides in what firmware runs. The
// fixed-point PID is compiled alongside (its configure() is float start-up code),
// and so is the IMU sample check the rate loops' input goes through, and the
// estimate's propagation to the present (current_estimate).
#include "beeline/control/attitude_propagator.hpp"
#include "beeline/control/flight_control.hpp"
#include "beeline/control/guidance.hpp"
#include "beeline/control/height_estimator.hpp"
#include "beeline/control/pid.hpp"
#include "beeline/control/pid_q16.hpp"
#include "beeline/health/imu_check.hpp"

namespace {
beeline::FlightController<float> cascade, collapsed, current;
beeline::AttitudePropagator<float> attitude;
beeline::HeightEstimator<float> height;
beeline::PidQ16 fixed;
}  // namespace

int main() {
  using beeline::Status;
  int bad = 0;
  beeline::FlightControlConfig<float> c;
  bad += cascade.configure(c) != Status::ok;
  c.layout = beeline::ControlLayout::collapsed;
  c.guidance.gorge_centring = true;
  c.guidance.safe_radius_m = 5.0f;
  bad += collapsed.configure(c) != Status::ok;
  beeline::ControlInputs<float> in;
  in.vision_fresh = true;
  in.vision_valid = true;
  in.height_m = 12.0f;
  in.guidance.clearance_valid = true;
  in.guidance.cylinder_radius_m = 4.0f;
  bad += cascade.engage(in, 0.1f, -0.1f) != Status::ok;
  bad += collapsed.engage(in, 0.1f, -0.1f) != Status::ok;
  float sum = 0.0f;
  for (int k = 0; k < 10; ++k) {
    sum += cascade.update(in).elevator_rad;
    sum += collapsed.update(in).aileron_rad;
  }
  // The faults: an IMU sample refused, held, handed back.
  beeline::ImuMeasurement<float> imu;
  imu.gyro_rad_s[0] = 0.5f;
  in.imu_valid = beeline::check_imu(imu) == beeline::Fault::none;
  in.roll_rate_rad_s = imu.gyro_rad_s[0];
  in.vision_valid = false;
  for (int k = 0; k < 3; ++k) sum += cascade.update(in).aileron_rad;
  in.pitch_rate_rad_s = 1e6f;
  for (int k = 0; k < 30; ++k) sum += collapsed.update(in).elevator_rad + cascade.update(in).hold_s;
  beeline::Pid<float> pid;
  bad += pid.configure(beeline::PidGains<float>{}, 0.01f) != Status::ok;
  pid.engage(1.0f, 0.5f, 0.2f, 0.1f);
  sum += pid.update(1.0f, 0.4f) + pid.update_with_rate(1.0f, 0.4f, 0.2f);
  bad += fixed.configure(beeline::PidGains<float>{}, 0.01f) != Status::ok;
  fixed.engage(beeline::to_q16(1.0f), 0, 0, 0);
  sum += beeline::from_q16(fixed.update(beeline::to_q16(1.0f), 0));
  // The estimate carried to the present, and the loops flown on it every period.
  c = beeline::FlightControlConfig<float>{};
  c.current_estimate = true;
  bad += current.configure(c) != Status::ok;
  bad += attitude.configure(beeline::AttitudePropagatorConfig<float>{}) != Status::ok;
  bad += height.configure(beeline::HeightEstimatorConfig<float>{}) != Status::ok;
  bad += !attitude.correct(0.1f, -0.05f, 0.07f) + !height.correct(11.0f, 0.07f);
  in = beeline::ControlInputs<float>{};
  in.vision_valid = true;
  in.height_m = 11.0f;
  bad += current.engage(in, 0.0f, 0.0f) != Status::ok;
  for (int k = 0; k < 10; ++k) {
    attitude.predict(0.1f, 0.02f, 0.0f);
    height.predict(0.3f);
    if (k == 7) bad += !attitude.correct(0.12f, -0.05f, 0.07f) + !height.correct(11.1f, 0.07f);
    in.roll_rad = attitude.roll_rad();
    in.pitch_rad = attitude.pitch_rad();
    in.height_m = height.height_m();
    in.height_rate_m_s = height.rate_m_s();
    sum += current.update(in).elevator_rad;
  }
  return bad + (sum > 1e6f ? 1 : 0);
}
