// The cascades and guidance (control/flight_control.hpp, control/guidance.hpp):
// signs, bumpless engagement, vision loss, bad configuration; and the closed
// loop on the simulated trainer (sim/aircraft.hpp) with a perfect vision
// estimate, which checks the control alone, fast, over all 18 engagements.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "beeline/control/flight_control.hpp"
#include "beeline/control/guidance.hpp"
#include "beeline/sim/closed_loop.hpp"

namespace {

using beeline::ControlInputs;
using beeline::ControlLayout;
using beeline::FlightControlConfig;
using beeline::FlightController;
using beeline::Status;

ControlInputs<double> level(double height = 10.0) {
  ControlInputs<double> in;
  in.vision_fresh = true;
  in.vision_valid = true;
  in.height_m = height;
  return in;
}

TEST(FlightControl, BadConfigurationGivesAClearStatus) {
  FlightController<double> c;
  EXPECT_EQ(c.engage(level(), 0, 0), Status::not_configured);
  FlightControlConfig<double> cfg;
  cfg.control_period_s = -0.01;
  EXPECT_EQ(c.configure(cfg), Status::bad_time_step);
  cfg = FlightControlConfig<double>{};
  cfg.vision_period_s = 0.001;  // faster than the control loop
  EXPECT_EQ(c.configure(cfg), Status::bad_time_step);
  cfg = FlightControlConfig<double>{};
  cfg.pitch_rad_to_rate_rad_s.output_min = 2.0;  // inverted limits in one loop
  EXPECT_EQ(c.configure(cfg), Status::inverted_limits);
  cfg = FlightControlConfig<double>{};
  cfg.guidance.safe_radius_m = 12.0;  // the ground below would always repel
  EXPECT_EQ(c.configure(cfg), Status::bad_parameter);
  EXPECT_FALSE(c.configured());
  EXPECT_EQ(c.update(level()).aileron_rad, 0.0);
}

TEST(FlightControl, SetpointsChangeInFlight) {
  FlightController<double> c;
  EXPECT_EQ(c.set_setpoints(10.0, 0.0), Status::not_configured);
  FlightControlConfig<double> cfg;
  cfg.guidance.safe_radius_m = 4.0;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  EXPECT_EQ(c.set_setpoints(NAN, 0.0), Status::non_finite);
  EXPECT_EQ(c.set_setpoints(10.0, INFINITY), Status::non_finite);
  EXPECT_EQ(c.set_setpoints(-1.0, 0.0), Status::bad_parameter);
  EXPECT_EQ(c.set_setpoints(3.0, 0.0), Status::bad_parameter) << "below the repulsion radius";
  EXPECT_EQ(c.set_setpoints(10.0, 1.6), Status::bad_parameter) << "beyond +-1.5 rad";
  EXPECT_DOUBLE_EQ(c.config().guidance.height_setpoint_m, 10.0) << "a refused setpoint leaves the old one";
  // Level at the setpoint: no command; then a 0.4 rad roll setpoint and a
  // height setpoint 3 m up call for right aileron and nose up.
  ControlInputs<double> in = level(10.0);
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  beeline::ControlOutputs<double> o = c.update(in);
  EXPECT_NEAR(o.aileron_rad, 0.0, 1e-9);
  ASSERT_EQ(c.set_setpoints(13.0, 0.4), Status::ok);
  for (int k = 0; k < 30; ++k) {
    in.vision_fresh = k % 7 == 0;
    o = c.update(in);
  }
  EXPECT_DOUBLE_EQ(o.height_setpoint_m, 13.0);
  EXPECT_DOUBLE_EQ(o.roll_setpoint_rad, 0.4);
  EXPECT_GT(o.aileron_rad, 0.05) << "roll right";
  EXPECT_LT(o.elevator_rad, -0.05) << "nose up (trailing edge up)";
}

TEST(FlightControl, SignsOfBothCascadesAndTheCollapsedVariant) {
  for (ControlLayout layout : {ControlLayout::cascade, ControlLayout::collapsed}) {
    FlightControlConfig<double> cfg;
    cfg.layout = layout;
    FlightController<double> c;
    ASSERT_EQ(c.configure(cfg), Status::ok);
    ControlInputs<double> in = level(7.0);  // 3 m low
    in.roll_rad = -0.3;                     // left wing down
    ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
    beeline::ControlOutputs<double> o;
    for (int k = 0; k < 30; ++k) {
      in.vision_fresh = k % 7 == 0;
      o = c.update(in);
    }
    EXPECT_GT(o.aileron_rad, 0.05) << "roll right";
    EXPECT_LT(o.elevator_rad, -0.05) << "nose up (trailing edge up)";
    EXPECT_GT(o.pitch_command_rad, 0.1);
    EXPECT_TRUE(o.vision_ok);
  }
  // The collapsed variant's D term is the IMU rate: rolling right at the setpoint calls for left aileron.
  FlightControlConfig<double> cfg;
  cfg.layout = ControlLayout::collapsed;
  FlightController<double> c;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ControlInputs<double> in = level();
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  in.roll_rate_rad_s = 1.0;
  in.vision_fresh = false;
  double a = 0;
  for (int k = 0; k < 50; ++k) a = c.update(in).aileron_rad;
  EXPECT_NEAR(a, -cfg.roll_rad_to_aileron_rad.kd_s * 1.0, 0.02);
}

// Engagement from the pilot's surfaces: the outputs continue from them (the
// first step starts from the pilot's values) and no step moves a surface
// faster than its slew limit, although the laws want full deflection.
TEST(FlightControl, EngagementIsBumpless) {
  for (ControlLayout layout : {ControlLayout::cascade, ControlLayout::collapsed}) {
    FlightControlConfig<double> cfg;
    cfg.layout = layout;
    FlightController<double> c;
    ASSERT_EQ(c.configure(cfg), Status::ok);
    ControlInputs<double> in = level(20.0);  // far off: the laws want full surfaces
    in.roll_rad = 0.4;
    in.pitch_rad = -0.2;
    in.roll_rate_rad_s = 0.2;
    in.pitch_rate_rad_s = -0.1;
    ASSERT_EQ(c.engage(in, 0.12, -0.08), Status::ok);
    double a = 0.12, e = -0.08;
    const double step = 4.0 * cfg.control_period_s + 1e-12;  // slew 4 rad/s
    for (int k = 0; k < 100; ++k) {
      in.vision_fresh = k % 7 == 0;
      const beeline::ControlOutputs<double>& o = c.update(in);
      ASSERT_LE(std::fabs(o.aileron_rad - a), step) << k;
      ASSERT_LE(std::fabs(o.elevator_rad - e), step) << k;
      a = o.aileron_rad;
      e = o.elevator_rad;
    }
  }
}

TEST(FlightControl, VisionLossHoldsRatesOnTheImu) {
  FlightControlConfig<double> cfg;
  FlightController<double> c;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ControlInputs<double> in = level(12.0);
  ASSERT_EQ(c.engage(in, 0, 0), Status::ok);
  c.update(in);
  in.vision_valid = false;
  in.roll_rate_rad_s = 0.5;
  beeline::ControlOutputs<double> o;
  for (int k = 0; k < 20; ++k) o = c.update(in);
  EXPECT_FALSE(o.vision_ok);
  EXPECT_EQ(o.roll_rate_command_rad_s, 0.0);
  EXPECT_LT(o.aileron_rad, 0.0);  // damping the roll rate
  in.vision_valid = true;  // back: re-engaged from the state, outputs continue
  const double before = o.aileron_rad;
  o = c.update(in);
  EXPECT_TRUE(o.vision_ok);
  EXPECT_LE(std::fabs(o.aileron_rad - before), 4.0 * cfg.control_period_s + 1e-12);
  // Stale: older than the timeout counts as lost.
  in.vision_age_s = 1.0;
  EXPECT_FALSE(c.update(in).vision_ok);
}

// An IMU sample the controller cannot use (NaN, beyond the gyro's range, or
// flagged by the caller's check): no loop can run, so the surfaces hold
// exactly where they were; back within imu_hold_s, every loop continues from
// the held surfaces; longer, the controller hands back (zero outputs, mode
// handed_back) until it is engaged again.
TEST(FlightControl, ImuFaultHoldsTheSurfacesThenHandsBack) {
  for (ControlLayout layout : {ControlLayout::cascade, ControlLayout::collapsed}) {
    FlightControlConfig<double> cfg;
    cfg.layout = layout;
    FlightController<double> c;
    ASSERT_EQ(c.configure(cfg), Status::ok);
    ControlInputs<double> in = level(8.0);
    in.roll_rad = 0.2;
    ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
    beeline::ControlOutputs<double> o;
    for (int k = 0; k < 20; ++k) {
      in.vision_fresh = k % 7 == 0;
      o = c.update(in);
    }
    ASSERT_EQ(o.mode, beeline::ControlMode::tracking);
    ASSERT_NE(o.aileron_rad, 0.0);
    // Three kinds of bad sample, each for less than imu_hold_s (0.1 s = 10 periods), then good again.
    for (int kind = 0; kind < 3; ++kind) {
      ControlInputs<double> bad = in;
      if (kind == 0) bad.roll_rate_rad_s = NAN;
      if (kind == 1) bad.pitch_rate_rad_s = 50.0;
      if (kind == 2) bad.imu_valid = false;
      const double a0 = o.aileron_rad, e0 = o.elevator_rad;
      for (int k = 0; k < 10; ++k) {
        o = c.update(bad);
        ASSERT_EQ(o.mode, beeline::ControlMode::surface_hold) << kind << " " << k;
        EXPECT_FALSE(o.imu_ok);
        EXPECT_EQ(o.aileron_rad, a0) << "held exactly";
        EXPECT_EQ(o.elevator_rad, e0);
        EXPECT_NEAR(o.hold_s, (k + 1) * cfg.control_period_s, 1e-12);
      }
      o = c.update(in);
      EXPECT_EQ(o.mode, beeline::ControlMode::tracking) << kind;
      EXPECT_TRUE(o.imu_ok);
      EXPECT_LE(std::fabs(o.aileron_rad - a0), 4.0 * cfg.control_period_s + 1e-12) << "continues from the held surface";
      EXPECT_LE(std::fabs(o.elevator_rad - e0), 4.0 * cfg.control_period_s + 1e-12);
      EXPECT_TRUE(std::isfinite(o.aileron_rad) && std::isfinite(o.elevator_rad));
    }
    // Now for longer: 10 periods held, the 11th hands back.
    ControlInputs<double> bad = in;
    bad.roll_rate_rad_s = NAN;
    for (int k = 0; k < 10; ++k) ASSERT_EQ(c.update(bad).mode, beeline::ControlMode::surface_hold) << k;
    o = c.update(bad);
    EXPECT_EQ(o.mode, beeline::ControlMode::handed_back);
    EXPECT_EQ(o.aileron_rad, 0.0);
    EXPECT_EQ(o.elevator_rad, 0.0);
    EXPECT_FALSE(c.engaged());
    EXPECT_TRUE(c.handed_back());
    // It stays handed back, good samples or not, until engaged again.
    EXPECT_EQ(c.update(in).mode, beeline::ControlMode::handed_back);
    // Autonomy never starts on a bad IMU.
    EXPECT_EQ(c.engage(bad, 0.0, 0.0), Status::non_finite);
    bad.roll_rate_rad_s = 40.0;
    EXPECT_EQ(c.engage(bad, 0.0, 0.0), Status::bad_parameter);
    bad.roll_rate_rad_s = 0.0;
    bad.imu_valid = false;
    EXPECT_EQ(c.engage(bad, 0.0, 0.0), Status::bad_parameter);
    EXPECT_FALSE(c.engaged());
    ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
    EXPECT_FALSE(c.handed_back());
    EXPECT_EQ(c.update(in).mode, beeline::ControlMode::tracking);
    c.disengage();
    EXPECT_EQ(c.update(in).mode, beeline::ControlMode::disengaged);
  }
}

// Vision invalid, non-finite or stale: the rate loops hold zero rates on the
// IMU for rate_hold_s, then the controller hands back; 0 hands back at once,
// infinity never.
TEST(FlightControl, VisionFaultHoldsRatesThenHandsBack) {
  FlightControlConfig<double> cfg;
  cfg.rate_hold_s = 0.25;
  FlightController<double> c;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ControlInputs<double> in = level(12.0);
  ASSERT_EQ(c.engage(in, 0.05, -0.02), Status::ok);
  c.update(in);
  ControlInputs<double> lost = in;
  lost.vision_valid = false;
  lost.roll_rad = NAN;  // an invalid estimate carries NaN values: they must not reach the surfaces
  lost.roll_rate_rad_s = 0.3;
  beeline::ControlOutputs<double> o;
  for (int k = 0; k < 25; ++k) {
    o = c.update(lost);
    ASSERT_EQ(o.mode, beeline::ControlMode::rate_hold) << k;
    ASSERT_TRUE(std::isfinite(o.aileron_rad) && std::isfinite(o.elevator_rad)) << k;
    EXPECT_EQ(o.roll_rate_command_rad_s, 0.0);
  }
  EXPECT_LT(o.aileron_rad, 0.05) << "damping the roll rate";
  EXPECT_EQ(c.update(lost).mode, beeline::ControlMode::handed_back) << "0.25 s = 25 periods, the 26th hands back";
  EXPECT_TRUE(c.handed_back());
  // A shorter loss and vision back: tracking, the hold's clock restarted.
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(c.update(lost).mode, beeline::ControlMode::rate_hold);
  EXPECT_EQ(c.update(in).mode, beeline::ControlMode::tracking);
  for (int k = 0; k < 25; ++k) ASSERT_EQ(c.update(lost).mode, beeline::ControlMode::rate_hold) << k;
  // A stale but valid estimate counts as lost, and so does a non-finite height.
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  ControlInputs<double> stale = in;
  stale.vision_age_s = 1.0;
  EXPECT_EQ(c.update(stale).mode, beeline::ControlMode::rate_hold);
  ControlInputs<double> nan_height = in;
  nan_height.height_m = NAN;
  EXPECT_EQ(c.update(nan_height).mode, beeline::ControlMode::rate_hold);
  // An IMU fault during a vision loss: surfaces held, and the vision clock keeps running.
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  for (int k = 0; k < 20; ++k) c.update(lost);
  ControlInputs<double> both = lost;
  both.pitch_rate_rad_s = INFINITY;
  EXPECT_EQ(c.update(both).mode, beeline::ControlMode::surface_hold);
  for (int k = 0; k < 4; ++k) ASSERT_EQ(c.update(lost).mode, beeline::ControlMode::rate_hold) << k;
  EXPECT_EQ(c.update(lost).mode, beeline::ControlMode::handed_back) << "26 periods without vision";

  cfg.rate_hold_s = 0.0;
  cfg.imu_hold_s = 0.0;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  EXPECT_EQ(c.update(lost).mode, beeline::ControlMode::handed_back) << "0: at once";
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  EXPECT_EQ(c.update(both).mode, beeline::ControlMode::handed_back);
  cfg.rate_hold_s = INFINITY;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  for (int k = 0; k < 10000; ++k) ASSERT_EQ(c.update(lost).mode, beeline::ControlMode::rate_hold) << k;

  for (double badv : {-0.1, static_cast<double>(NAN)}) {
    FlightControlConfig<double> b;
    b.rate_hold_s = badv;
    EXPECT_EQ(c.configure(b), Status::bad_parameter);
    b = FlightControlConfig<double>{};
    b.imu_hold_s = badv;
    EXPECT_EQ(c.configure(b), Status::bad_parameter);
  }
  FlightControlConfig<double> b;
  b.imu_rate_limit_rad_s = 0.0;
  EXPECT_EQ(c.configure(b), Status::bad_parameter);
}

// Whatever arrives, the surfaces are finite: random mixes of NaN, infinite,
// huge and ordinary inputs, with both layouts.
TEST(FlightControl, SurfacesStayFiniteUnderGarbageInputs) {
  const double vals[] = {0.0, 0.3, -1.0, 12.0, 1e9, -1e9, NAN, INFINITY, -INFINITY};
  std::uint32_t x = 12345;
  auto pick = [&] {
    x = x * 1664525u + 1013904223u;
    return vals[(x >> 16) % (sizeof vals / sizeof vals[0])];
  };
  for (ControlLayout layout : {ControlLayout::cascade, ControlLayout::collapsed}) {
    FlightControlConfig<double> cfg;
    cfg.layout = layout;
    cfg.rate_hold_s = INFINITY;
    cfg.imu_hold_s = INFINITY;
    FlightController<double> c;
    ASSERT_EQ(c.configure(cfg), Status::ok);
    ASSERT_EQ(c.engage(level(10.0), 0.0, 0.0), Status::ok);
    for (int k = 0; k < 5000; ++k) {
      ControlInputs<double> in;
      in.vision_fresh = (x & 1) != 0;
      in.vision_valid = (x & 2) != 0;
      in.imu_valid = (x & 4) != 0 || (x & 8) != 0;
      in.roll_rad = pick();
      in.pitch_rad = pick();
      in.height_m = pick();
      in.roll_rate_rad_s = pick();
      in.pitch_rate_rad_s = pick();
      in.guidance.clearance_valid = (x & 16) != 0;
      in.guidance.cylinder_radius_m = pick();
      const beeline::ControlOutputs<double>& o = c.update(in);
      ASSERT_TRUE(std::isfinite(o.aileron_rad) && std::isfinite(o.elevator_rad)) << k;
      ASSERT_LE(std::fabs(o.aileron_rad), 0.35 + 1e-12);
      ASSERT_LE(std::fabs(o.elevator_rad), 0.35 + 1e-12);
    }
  }
}

TEST(Guidance, RepulsionAndGorgeCentring) {
  beeline::GuidanceConfig<double> g;
  g.safe_radius_m = 6.0;
  g.repulsion_m_per_m = 1.5;
  g.max_repulsion_m = 4.0;
  g.gorge_centring = true;
  beeline::Guidance<double> gd;
  ASSERT_EQ(gd.configure(g, 1.0 / 15), Status::ok);
  beeline::GuidanceInputs<double> in;
  in.clearance_valid = true;
  in.cylinder_radius_m = 8.0;  // clear
  EXPECT_DOUBLE_EQ(gd.update(in).height_setpoint_m, 10.0);
  in.cylinder_radius_m = 5.0;  // 1 m inside: +1.5 m
  EXPECT_DOUBLE_EQ(gd.update(in).height_setpoint_m, 11.5);
  in.cylinder_radius_m = 1.0;  // capped
  EXPECT_DOUBLE_EQ(gd.update(in).height_setpoint_m, 14.0);
  in.clearance_valid = false;
  EXPECT_DOUBLE_EQ(gd.update(in).height_setpoint_m, 10.0);
  // The centreline 2 m to the right: bank right; to the left: bank left.
  in.balance_valid = true;
  in.gorge_offset_m = 2.0;
  gd.reset();
  beeline::GuidanceOutput<double> o = gd.update(in);
  EXPECT_TRUE(o.centring);
  EXPECT_GT(o.roll_setpoint_rad, 0.0);
  gd.reset();
  in.gorge_offset_m = -2.0;
  EXPECT_LT(gd.update(in).roll_setpoint_rad, 0.0);
  g.height_setpoint_m = -1;
  EXPECT_EQ(gd.configure(g, 0.1), Status::bad_parameter);
}

// The control alone: the protocol with a perfect (but late, 15 Hz) estimate
// of the ground plane, all 18 engagements, gusts and IMU errors on, for
// both layouts, flown on the estimate carried to the present (the
// simulation's default) and on the latest frame's. Limits: the issue's
// goals for the first (the real vision then spends the margin), and for
// the second, which cannot reach them, the measured figures with a margin.
TEST(ClosedLoop, ProtocolWithPerfectVision) {
  namespace sim = beeline::sim;
  sim::ProtocolSetup ps;
  const std::vector<sim::Engagement> engs = sim::protocol_engagements(ps);
  ASSERT_EQ(engs.size(), 18u);
  for (const sim::Engagement& e : engs) {
    EXPECT_GE(e.height_m, 5.0);
    EXPECT_LE(e.height_m, 25.0);
    EXPECT_GE(std::fabs(e.height_m - 10.0), 2.0);
  }
  sim::TerrainScene scene(sim::protocol_terrain(1, 0));
  sim::FlightSetup fs;
  fs.source = sim::VisionSource::perfect;
  for (bool current : {true, false}) {
    for (ControlLayout layout : {ControlLayout::cascade, ControlLayout::collapsed}) {
      fs.control.current_estimate = current;
      fs.control.layout = layout;
      std::vector<sim::FlightResult> rs;
      for (const sim::Engagement& e : engs) rs.push_back(sim::fly(scene, nullptr, fs, e));
      const sim::ProtocolSummary m = sim::summarise(rs, fs.control_hz);
      std::printf("perfect vision, %s estimate, %s: response %.2f s +- %.2f s (2 sigma), max %.2f s; steady-state %.3f m; "
                  "reached %d/%d\n",
                  current ? "current" : "frame's", layout == ControlLayout::cascade ? "cascade" : "collapsed",
                  m.response_mean_s, m.response_2sigma_s, m.response_max_s, m.steady_error_m, m.reached, m.engagements);
      EXPECT_EQ(m.crashed, 0);
      EXPECT_EQ(m.reached, 18);
      EXPECT_LE(m.response_mean_s, 1.45);
      EXPECT_LE(m.steady_error_m, current ? 0.3 : 0.45);
    }
  }
}

}  // namespace
