// Carrying the late vision estimate to the present with the IMU
// (control/attitude_propagator.hpp, control/height_estimator.hpp), and the
// controller's current_estimate mode that flies on it. The references are
// the true trajectories, integrated here independently (RK4 on the Euler
// kinematics at a fine step, closed forms for the height).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <deque>

#include "beeline/control/attitude_propagator.hpp"
#include "beeline/control/flight_control.hpp"
#include "beeline/control/height_estimator.hpp"
#include "beeline/sim/texture.hpp"  // SplitMix64

namespace {

using beeline::AttitudePropagator;
using beeline::AttitudePropagatorConfig;
using beeline::HeightEstimator;
using beeline::HeightEstimatorConfig;
using beeline::Status;

double gauss(beeline::sim::SplitMix64& rng) {
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

TEST(AttitudePropagator, BadConfigurationAndInputGiveAClearStatus) {
  AttitudePropagator<double, 32> a;
  AttitudePropagatorConfig<double> c;
  EXPECT_FALSE(a.predict(0, 0, 0)) << "not configured";
  EXPECT_FALSE(a.correct(0, 0, 0));
  c.period_s = 0;
  EXPECT_EQ(a.configure(c), Status::bad_time_step);
  c.period_s = NAN;
  EXPECT_EQ(a.configure(c), Status::bad_time_step);
  c = {};
  c.gain = 0;
  EXPECT_EQ(a.configure(c), Status::bad_parameter);
  c.gain = 1.5;
  EXPECT_EQ(a.configure(c), Status::bad_parameter);
  c = {};
  c.max_pitch_rad = 1.6;  // tan() blows up at 90 degrees
  EXPECT_EQ(a.configure(c), Status::bad_parameter);
  c = {};
  c.max_age_s = 0.5;  // 50 periods back, the ring holds 32
  EXPECT_EQ(a.configure(c), Status::too_large);
  EXPECT_FALSE(a.valid());
  ASSERT_EQ(a.configure(AttitudePropagatorConfig<double>{}), Status::ok);
  EXPECT_FALSE(a.predict(0.1, 0, 0)) << "nothing to carry before the first frame";
  EXPECT_FALSE(a.correct(NAN, 0, 0));
  EXPECT_FALSE(a.correct(0, 1.4, 0)) << "beyond max_pitch_rad";
  EXPECT_FALSE(a.correct(0, 0, -0.01));
  EXPECT_FALSE(a.correct(0, 0, 0.31)) << "older than max_age_s";
  EXPECT_FALSE(a.valid());
  ASSERT_TRUE(a.correct(0.2, -0.1, 0.05));
  EXPECT_TRUE(a.valid());
  EXPECT_FALSE(a.predict(NAN, 0, 0));
  EXPECT_FALSE(a.predict(0, 40.0, 0)) << "beyond max_rate_rad_s";
  EXPECT_DOUBLE_EQ(a.roll_rad(), 0.2) << "a refused sample holds the attitude";
  EXPECT_DOUBLE_EQ(a.pitch_rad(), -0.1);
}

// Euler rates of body rates p, q, r at roll phi, pitch theta.
void euler_rates(double phi, double theta, double p, double q, double r, double& dphi, double& dtheta) {
  dphi = p + (q * std::sin(phi) + r * std::cos(phi)) * std::tan(theta);
  dtheta = q * std::cos(phi) - r * std::sin(phi);
}

// A manoeuvring aircraft (body rates up to 1 rad/s, roll to 40 degrees);
// frames at 15 Hz, each delivered 67 ms after its exposure with the true
// attitude of that instant; gyros with a bias. Carried to the present, the
// attitude stays within the bias times the age (plus the Euler
// integration's error) of the truth now, while the latest frame alone is
// off by the motion over its age.
TEST(AttitudePropagator, CarriesLateFramesToThePresent) {
  const double dt = 0.01, latency = 0.07;
  const int frame_every = 7;
  AttitudePropagatorConfig<double> c;
  c.gain = 1.0;
  AttitudePropagator<double, 32> a;
  ASSERT_EQ(a.configure(c), Status::ok);
  double phi = 0.1, theta = 0.05;  // truth
  const double bias[3] = {0.01, -0.01, 0.008};
  struct Frame {
    int due;
    double phi, theta;
  };
  std::deque<Frame> pending;
  double worst = 0, worst_late = 0;
  double latest_phi = NAN;
  for (int k = 0; k < 600; ++k) {
    const double t = k * dt;
    if (k % frame_every == 0) pending.push_back({k + static_cast<int>(std::lround(latency / dt)), phi, theta});
    const auto rates = [](double tt, double& p, double& q, double& r) {
      p = 1.0 * std::sin(1.3 * tt);
      q = 0.4 * std::sin(2.1 * tt + 0.5);
      r = 0.3 * std::cos(0.7 * tt);
    };
    double p, q, r;
    rates(t, p, q, r);
    // The IMU sample of this period, then any frame due now.
    a.predict(p + bias[0], q + bias[1], r + bias[2]);
    while (!pending.empty() && pending.front().due <= k) {
      a.correct(pending.front().phi, pending.front().theta, (k - pending.front().due) * dt + latency);
      latest_phi = pending.front().phi;
      pending.pop_front();
    }
    if (k > 20 && a.valid()) {
      // predict() with this period's sample carried the estimate to now.
      worst = std::max({worst, std::fabs(a.roll_rad() - phi), std::fabs(a.pitch_rad() - theta)});
      worst_late = std::max(worst_late, std::fabs(latest_phi - phi));
    }
    // The truth advances over the period (RK4, 10 sub-steps).
    const int sub = 10;
    const double h = dt / sub;
    for (int j = 0; j < sub; ++j) {
      const double tt = t + j * h;
      double p1, q1, r1, p2, q2, r2, p3, q3, r3;
      rates(tt, p1, q1, r1);
      rates(tt + h / 2, p2, q2, r2);
      rates(tt + h, p3, q3, r3);
      double k1a, k1b, k2a, k2b, k3a, k3b, k4a, k4b;
      euler_rates(phi, theta, p1, q1, r1, k1a, k1b);
      euler_rates(phi + h / 2 * k1a, theta + h / 2 * k1b, p2, q2, r2, k2a, k2b);
      euler_rates(phi + h / 2 * k2a, theta + h / 2 * k2b, p2, q2, r2, k3a, k3b);
      euler_rates(phi + h * k3a, theta + h * k3b, p3, q3, r3, k4a, k4b);
      phi += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
      theta += h / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
    }
  }
  std::printf("carried: worst %.4f rad; the latest frame alone: worst %.4f rad\n", worst, worst_late);
  // Age at most 0.07 + 0.07 s: bias 0.01 rad/s gives 1.4 mrad; the forward-Euler
  // step at rates of 1 rad/s and accelerations of 1.3 rad/s^2 adds about as much.
  EXPECT_LT(worst, 0.006);
  EXPECT_GT(worst_late, 0.1) << "the test must move the aircraft";
}

// A gain below 1 averages the frames' noise: with noisy frames of a steady
// attitude the error shrinks about as sqrt(gain / (2 - gain)).
TEST(AttitudePropagator, AGainBelowOneAveragesNoisyFrames) {
  double rms[2];
  const double gains[2] = {1.0, 0.25};
  for (int g = 0; g < 2; ++g) {
    AttitudePropagatorConfig<double> c;
    c.gain = gains[g];
    AttitudePropagator<double, 32> a;
    ASSERT_EQ(a.configure(c), Status::ok);
    beeline::sim::SplitMix64 rng(7);
    double s = 0;
    long n = 0;
    for (int k = 0; k < 7000; ++k) {
      a.predict(0, 0, 0);
      if (k % 7 == 0) a.correct(0.3 + 0.02 * gauss(rng), 0.02 * gauss(rng), 0.07);
      if (k > 700) s += (a.roll_rad() - 0.3) * (a.roll_rad() - 0.3), ++n;
    }
    rms[g] = std::sqrt(s / static_cast<double>(n));
  }
  std::printf("frame noise 0.02 rad: rms %.4f (gain 1), %.4f (gain 0.25)\n", rms[0], rms[1]);
  EXPECT_NEAR(rms[0], 0.02, 0.003);
  EXPECT_NEAR(rms[1], 0.02 * std::sqrt(0.25 / 1.75), 0.003);
}

TEST(HeightEstimator, BadConfigurationAndInputGiveAClearStatus) {
  HeightEstimator<double, 32> h;
  HeightEstimatorConfig<double> c;
  EXPECT_FALSE(h.predict(0));
  c.period_s = -0.01;
  EXPECT_EQ(h.configure(c), Status::bad_time_step);
  c = {};
  c.crossover_rad_s = 0;
  EXPECT_EQ(h.configure(c), Status::bad_parameter);
  c = {};
  c.max_age_s = 1.0;
  EXPECT_EQ(h.configure(c), Status::too_large);
  ASSERT_EQ(h.configure(HeightEstimatorConfig<double>{}), Status::ok);
  EXPECT_FALSE(h.predict(0.0)) << "nothing to carry before the first frame";
  EXPECT_FALSE(h.correct(-1.0, 0.0));
  EXPECT_FALSE(h.correct(INFINITY, 0.0));
  EXPECT_FALSE(h.correct(10.0, 0.5)) << "older than max_age_s";
  EXPECT_FALSE(h.valid());
  ASSERT_TRUE(h.correct(10.0, 0.07));
  EXPECT_TRUE(h.valid());
  EXPECT_FALSE(h.predict(NAN)) << "a refused sample carries the last rate";
  EXPECT_FALSE(h.predict(500.0));
  EXPECT_DOUBLE_EQ(h.height_m(), 10.0);
}

// A climb that changes (h = h0 + v0 t + a t^2 / 2 with a reversing
// acceleration), frames at 15 Hz delivered 70 ms late, an accelerometer
// with a bias: the estimate follows the height now and its rate, the bias
// is learnt, and the latest frame alone lags by the climb over its age.
TEST(HeightEstimator, FollowsAClimbFromLateFramesAndABiasedAccelerometer) {
  const double dt = 0.01, bias = 0.3;
  HeightEstimatorConfig<double> c;
  c.crossover_rad_s = 3;
  HeightEstimator<double, 32> e;
  ASSERT_EQ(e.configure(c), Status::ok);
  const auto truth = [](double t, double& h, double& v, double& acc) {
    // Piecewise: accelerate up 1 m/s^2 for 2 s, coast 2 s, brake for 2 s, then level.
    const double t1 = std::min(t, 2.0), t2 = std::clamp(t - 2.0, 0.0, 2.0), t3 = std::clamp(t - 4.0, 0.0, 2.0);
    h = 10 + 0.5 * t1 * t1 + 2.0 * t2 + 2.0 * t3 - 0.5 * t3 * t3;
    v = t1 - t3;
    acc = t < 2 ? 1.0 : (t < 4 ? 0.0 : (t < 6 ? -1.0 : 0.0));
  };
  std::deque<std::pair<int, double>> pending;
  double worst_h = 0, worst_v = 0, worst_late = 0, latest = NAN;
  for (int k = 0; k < 1500; ++k) {
    double h, v, acc;
    truth(k * dt, h, v, acc);
    if (k % 7 == 0) pending.push_back({k + 7, h});
    e.predict(acc + bias);  // this period's sample carries the estimate to now
    while (!pending.empty() && pending.front().first <= k) {
      e.correct(pending.front().second, (k - (pending.front().first - 7)) * dt);
      latest = pending.front().second;
      pending.pop_front();
    }
    if (k * dt > 3.0) {  // after the filter's settling (3 / w = 1 s), and well into the climb
      worst_h = std::max(worst_h, std::fabs(e.height_m() - h));
      worst_v = std::max(worst_v, std::fabs(e.rate_m_s() - v));
      worst_late = std::max(worst_late, std::fabs(latest - h));
    }
  }
  std::printf("height: worst %.3f m, rate %.3f m/s, bias learnt %.3f m/s^2 (true %.1f); the latest frame alone: %.3f m\n",
              worst_h, worst_v, e.accel_bias_m_s2(), bias, worst_late);
  EXPECT_LT(worst_h, 0.03);
  EXPECT_LT(worst_v, 0.1);
  EXPECT_NEAR(e.accel_bias_m_s2(), bias, 0.02);
  EXPECT_GT(worst_late, 0.2) << "the test must climb";
}

// current_estimate: the vision loops step every control period (no fresh
// frame needed), the height loop's D term takes the height rate, and a
// non-finite rate is a vision fault.
TEST(FlightControl, CurrentEstimateRunsTheVisionLoopsEveryPeriod) {
  using beeline::ControlInputs;
  beeline::FlightControlConfig<double> cfg;
  cfg.current_estimate = true;
  beeline::FlightController<double> c;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  ControlInputs<double> in;
  in.vision_fresh = true;
  in.vision_valid = true;
  in.height_m = 10.0;
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  in.vision_fresh = false;
  // At the setpoint but climbing at 2 m/s: the D term asks for nose down at once.
  in.height_rate_m_s = 2.0;
  double first = 0, pitch = 0;
  for (int k = 0; k < 20; ++k) {
    pitch = c.update(in).pitch_command_rad;
    if (k == 0) first = pitch;
  }
  EXPECT_LT(first, 0.0) << "the first period already moves";
  EXPECT_LT(pitch, first) << "and every period after it";
  EXPECT_NEAR(pitch, -cfg.height_m_to_pitch_rad_current.kd_s * 2.0, 0.02);
  EXPECT_EQ(c.update(in).mode, beeline::ControlMode::tracking);
  in.height_rate_m_s = NAN;
  EXPECT_EQ(c.update(in).mode, beeline::ControlMode::rate_hold);
  // Without current_estimate the same inputs never move the height loop between frames.
  cfg.current_estimate = false;
  ASSERT_EQ(c.configure(cfg), Status::ok);
  in.height_rate_m_s = 2.0;
  in.vision_fresh = true;
  ASSERT_EQ(c.engage(in, 0.0, 0.0), Status::ok);
  in.vision_fresh = false;
  for (int k = 0; k < 20; ++k) pitch = c.update(in).pitch_command_rad;
  EXPECT_DOUBLE_EQ(pitch, 0.0);
}

}  // namespace
