// The PID (control/pid.hpp) and its fixed-point twin (control/pid_q16.hpp)
// against references written here in double: the analytic step response of
// a first-order plant, hand-computed PID sequences, and the fixed-point
// variant against the float one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "beeline/control/pid.hpp"
#include "beeline/control/pid_q16.hpp"
#include "beeline/core/status.hpp"

namespace {

using beeline::AntiWindup;
using beeline::Pid;
using beeline::PidGains;
using beeline::Status;

PidGains<double> gains(double kp, double ki, double kd, double lo = -1e6, double hi = 1e6) {
  PidGains<double> g;
  g.kp = kp;
  g.ki_per_s = ki;
  g.kd_s = kd;
  g.output_min = lo;
  g.output_max = hi;
  return g;
}

// P control of y' = (u - y) / tau, the plant discretised exactly with u held
// over each step: y+ = a y + (1 - a) u, a = exp(-dt / tau). With u = kp (r - y)
// the closed loop is y_k = y_inf (1 - c^k), c = a - (1 - a) kp, y_inf = kp r / (1 + kp).
TEST(Pid, ProportionalStepMatchesTheAnalyticFirstOrderResponse) {
  const double dt = 0.01, tau = 0.2, kp = 3.0, r = 2.0;
  Pid<double> pid;
  ASSERT_EQ(pid.configure(gains(kp, 0, 0), dt), Status::ok);
  const double a = std::exp(-dt / tau);
  const double c = a - (1 - a) * kp, y_inf = kp * r / (1 + kp);
  double y = 0;
  for (int k = 0; k < 200; ++k) {
    EXPECT_NEAR(y, y_inf * (1 - std::pow(c, k)), 1e-12) << k;
    const double u = pid.update(r, y);
    y = a * y + (1 - a) * u;
  }
}

// PI on the same plant: the integrator removes the offset, and the sequence
// equals a hand-written PI (rectangle rule, I after the error) step for step.
TEST(Pid, ProportionalIntegralSequenceEqualsAHandComputedOne) {
  const double dt = 0.02, tau = 0.3, kp = 1.5, ki = 4.0, r = 1.0;
  Pid<double> pid;
  ASSERT_EQ(pid.configure(gains(kp, ki, 0), dt), Status::ok);
  const double a = std::exp(-dt / tau);
  double y = 0, y_ref = 0, integ = 0;
  for (int k = 0; k < 500; ++k) {
    const double u = pid.update(r, y);
    const double e = r - y_ref;
    integ += ki * e * dt;
    const double u_ref = kp * e + integ;
    ASSERT_NEAR(u, u_ref, 1e-12) << k;
    y = a * y + (1 - a) * u;
    y_ref = a * y_ref + (1 - a) * u_ref;
  }
  EXPECT_NEAR(y, r, 1e-3);  // no steady-state error
}

// D on the measurement: a setpoint step gives no kick; a measurement ramp of
// slope s gives -kd s, through the first-order filter: d_k = s (1 - (1 - alpha)^k).
TEST(Pid, DerivativeActsOnTheMeasurementThroughTheFilter) {
  const double dt = 0.01, kd = 0.5, tau = 0.05, slope = 2.0;
  PidGains<double> g = gains(0, 0, kd);
  g.derivative_filter_s = tau;
  Pid<double> pid;
  ASSERT_EQ(pid.configure(g, dt), Status::ok);
  EXPECT_EQ(pid.update(0.0, 1.0), 0.0);
  EXPECT_EQ(pid.update(5.0, 1.0), 0.0);  // setpoint step: no derivative kick
  const double alpha = dt / (tau + dt);
  for (int k = 1; k <= 50; ++k) {
    const double u = pid.update(5.0, 1.0 + slope * dt * k);
    EXPECT_NEAR(u, -kd * slope * (1 - std::pow(1 - alpha, k)), 1e-12) << k;
  }
  // A measured rate (the IMU's) drives the same filter.
  Pid<double> imu;
  g.derivative_filter_s = 0;
  ASSERT_EQ(imu.configure(g, dt), Status::ok);
  EXPECT_NEAR(imu.update_with_rate(0.0, 0.3, -1.2), kd * 1.2, 1e-12);
}

TEST(Pid, OutputAndSlewLimits) {
  PidGains<double> g = gains(10, 0, 0, -0.5, 0.8);
  g.slew_per_s = 2.0;
  Pid<double> pid;
  const double dt = 0.01;
  ASSERT_EQ(pid.configure(g, dt), Status::ok);
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0), 0.8);  // first step: the limit, no previous output to slew from
  // A reversal to -infinity moves at most slew dt per step, then stops at the limit.
  double prev = 0.8;
  int steps = 0;
  while (prev > -0.5 && steps < 1000) {
    const double u = pid.update(-1.0, 0.0);
    EXPECT_NEAR(prev - u, std::fmin(2.0 * dt, prev + 0.5), 1e-12);
    prev = u;
    ++steps;
  }
  EXPECT_EQ(steps, 65);  // 1.3 / 0.02
  EXPECT_TRUE(pid.terms().saturated);
}

// A long saturation, then the error reverses. A naive integrator (written
// here) winds up and holds the output at the limit for seconds; clamping and
// back-calculation leave the limit within a few steps.
TEST(Pid, WindupRecovery) {
  const double dt = 0.01, kp = 0.5, ki = 2.0;
  const auto run = [&](AntiWindup mode, bool naive) {
    PidGains<double> g = gains(kp, ki, 0, -1, 1);
    g.anti_windup = mode;
    g.integral_limit = 1000;  // leave the windup to the anti-windup scheme alone
    Pid<double> pid;
    EXPECT_EQ(pid.configure(g, dt), Status::ok);
    double integ = 0;
    int k = 0;
    for (; k < 500; ++k) {  // 5 s at +2 error: saturated high
      pid.update(2.0, 0.0);
      integ += ki * 2.0 * dt;
    }
    for (int j = 0; j < 2000; ++j) {  // error -0.5: the output should go negative
      const double u = pid.update(-0.5, 0.0);
      integ += ki * -0.5 * dt;
      const double u_naive = std::fmax(-1.0, std::fmin(1.0, kp * -0.5 + integ));
      if ((naive ? u_naive : u) < 0.99) return j;
    }
    return -1;
  };
  const int naive = run(AntiWindup::clamp, true);
  const int clamp = run(AntiWindup::clamp, false);
  const int back = run(AntiWindup::back_calculation, false);
  EXPECT_GT(naive, 1000);  // 20 units of windup unwound at 1 per second: about 10 s
  EXPECT_GE(clamp, 0);
  EXPECT_LT(clamp, 60);
  EXPECT_GE(back, 0);
  EXPECT_LT(back, 120);
}

TEST(Pid, IntegralLimit) {
  PidGains<double> g = gains(0, 10, 0, -5, 5);
  g.integral_limit = 0.3;
  Pid<double> pid;
  ASSERT_EQ(pid.configure(g, 0.01), Status::ok);
  for (int k = 0; k < 100; ++k) pid.update(1.0, 0.0);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.3);
}

// Engagement continues from the pilot's output: with a seeded integrator the
// next output differs only by this step's integration; with a fading offset
// it decays to the loop's own law by exp(-dt / fade) per step.
TEST(Pid, BumplessTransfer) {
  const double dt = 0.01;
  Pid<double> seeded;
  ASSERT_EQ(seeded.configure(gains(2.0, 1.0, 0.1, -1, 1), dt), Status::ok);
  seeded.engage(1.0, 0.8, 0.35, 0.0);
  const double u = seeded.update(1.0, 0.8);
  EXPECT_NEAR(u, 0.35 + 1.0 * 0.2 * dt, 1e-12);

  PidGains<double> g = gains(2.0, 0, 0, -1, 1);
  g.transfer_fade_s = 0.1;
  Pid<double> fading;
  ASSERT_EQ(fading.configure(g, dt), Status::ok);
  fading.engage(1.0, 0.8, -0.6);  // the law says +0.4; the pilot holds -0.6
  const double f = std::exp(-dt / 0.1);
  for (int k = 1; k <= 100; ++k) {
    const double v = fading.update(1.0, 0.8);
    ASSERT_NEAR(v, 0.4 + (-0.6 - 0.4) * std::pow(f, k), 1e-12) << k;
  }
  // Beyond integral_limit the slew limit carries the rest: no step larger than slew dt.
  PidGains<double> h = gains(2.0, 1.0, 0, -1, 1);
  h.integral_limit = 0.1;
  h.slew_per_s = 1.0;
  Pid<double> slewed;
  ASSERT_EQ(slewed.configure(h, dt), Status::ok);
  slewed.engage(1.0, 0.0, -0.9);  // the law wants +1 (limited): the mismatch exceeds the integral limit
  double prev = -0.9;
  for (int k = 0; k < 300; ++k) {
    const double v = slewed.update(1.0, 0.0);
    ASSERT_LE(std::fabs(v - prev), 1.0 * dt + 1e-12) << k;
    prev = v;
  }
  EXPECT_NEAR(prev, 1.0, 1e-9);
}

TEST(Pid, BadConfigurationGivesAClearStatus) {
  Pid<double> pid;
  EXPECT_EQ(pid.update(1.0, 0.0), 0.0);  // not configured: a safe zero
  EXPECT_EQ(pid.configure(gains(1, 0, 0), -0.01), Status::bad_time_step);
  EXPECT_EQ(pid.configure(gains(1, 0, 0), 0.0), Status::bad_time_step);
  EXPECT_EQ(pid.configure(gains(1, 0, 0), NAN), Status::bad_time_step);
  EXPECT_EQ(pid.configure(gains(1, 0, 0), INFINITY), Status::bad_time_step);
  EXPECT_EQ(pid.configure(gains(1, 0, 0, 1.0, -1.0), 0.01), Status::inverted_limits);
  EXPECT_EQ(pid.configure(gains(1, 0, 0, 1.0, 1.0), 0.01), Status::inverted_limits);
  EXPECT_EQ(pid.configure(gains(-1, 0, 0), 0.01), Status::bad_parameter);
  EXPECT_EQ(pid.configure(gains(NAN, 0, 0), 0.01), Status::non_finite);
  PidGains<double> g = gains(1, 0, 0);
  g.slew_per_s = -1;
  EXPECT_EQ(pid.configure(g, 0.01), Status::bad_parameter);
  EXPECT_FALSE(pid.configured());
  EXPECT_EQ(pid.update(1.0, 0.0), 0.0);
  EXPECT_STREQ(beeline::to_string(Status::bad_time_step), "time step must be positive and finite");
  EXPECT_STREQ(beeline::to_string(Status::inverted_limits), "lower limit above upper limit");
}

TEST(Pid, FloatVariantTracksDouble) {
  PidGains<float> gf;
  gf.kp = 0.8f, gf.ki_per_s = 1.2f, gf.kd_s = 0.05f, gf.derivative_filter_s = 0.03f;
  gf.output_min = -0.35f, gf.output_max = 0.35f, gf.slew_per_s = 3.0f;
  PidGains<double> gd;
  gd.kp = 0.8, gd.ki_per_s = 1.2, gd.kd_s = 0.05, gd.derivative_filter_s = 0.03;
  gd.output_min = -0.35, gd.output_max = 0.35, gd.slew_per_s = 3.0;
  Pid<float> pf;
  Pid<double> pd;
  ASSERT_EQ(pf.configure(gf, 0.01f), Status::ok);
  ASSERT_EQ(pd.configure(gd, 0.01), Status::ok);
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.01 * k;
    const double sp = std::sin(0.7 * t) > 0 ? 0.3 : -0.2, y = 0.25 * std::sin(2.1 * t + 0.3);
    worst = std::fmax(worst, std::fabs(pf.update(static_cast<float>(sp), static_cast<float>(y)) - pd.update(sp, y)));
  }
  EXPECT_LT(worst, 1e-4);
}

// ---- fixed point

TEST(PidQ16, TracksTheFloatVariant) {
  for (AntiWindup mode : {AntiWindup::clamp, AntiWindup::back_calculation}) {
    PidGains<float> g;
    g.kp = 0.9f, g.ki_per_s = 1.5f, g.kd_s = 0.04f, g.derivative_filter_s = 0.05f;
    g.output_min = -0.35f, g.output_max = 0.35f, g.slew_per_s = 4.0f, g.anti_windup = mode;
    g.integral_limit = 0.3f;
    g.transfer_fade_s = 0.2f;
    Pid<float> pf;
    beeline::PidQ16 pq;
    ASSERT_EQ(pf.configure(g, 0.01f), Status::ok);
    ASSERT_EQ(pq.configure(g, 0.01f), Status::ok);
    pf.engage(0.1f, 0.05f, -0.2f, 0.0f);
    pq.engage(beeline::to_q16(0.1f), beeline::to_q16(0.05f), beeline::to_q16(-0.2f), 0);
    float worst = 0;
    bool saturated = false;
    for (int k = 0; k < 4000; ++k) {
      const float t = 0.01f * static_cast<float>(k);
      const float sp = std::sin(0.5f * t) > 0.0f ? 0.6f : -0.4f;  // large steps: saturation and windup
      const float y = 0.2f * std::sin(1.7f * t);
      const float rate = 0.34f * std::cos(1.7f * t);
      const float uf = (k % 2) ? pf.update(sp, y) : pf.update_with_rate(sp, y, rate);
      const beeline::q16 uq =
          (k % 2) ? pq.update(beeline::to_q16(sp), beeline::to_q16(y))
                  : pq.update_with_rate(beeline::to_q16(sp), beeline::to_q16(y), beeline::to_q16(rate));
      worst = std::fmax(worst, std::fabs(uf - beeline::from_q16(uq)));
      saturated = saturated || pf.terms().saturated;
    }
    EXPECT_TRUE(saturated);
    EXPECT_LT(worst, 4e-3f) << static_cast<int>(mode);  // 0.6 % of the output range (0.7)
  }
}

TEST(PidQ16, BadConfigurationAndSaturation) {
  beeline::PidQ16 pq;
  PidGains<float> g;
  EXPECT_EQ(pq.configure(g, -1.0f), Status::bad_time_step);
  g.output_min = 2.0f;
  g.output_max = 1.0f;
  EXPECT_EQ(pq.configure(g, 0.01f), Status::inverted_limits);
  g = PidGains<float>{};
  g.kp = 500.0f;  // beyond Q7.24
  EXPECT_EQ(pq.configure(g, 0.01f), Status::too_large);
  g.kp = 1.0f;
  g.output_max = 1e6f;  // beyond Q16.16
  EXPECT_EQ(pq.configure(g, 0.01f), Status::too_large);
  EXPECT_EQ(pq.update(100, 0), 0);  // not configured
  // Saturating arithmetic: extreme inputs clamp instead of wrapping.
  g = PidGains<float>{};
  g.kp = 100.0f;
  g.output_min = -30000.0f;
  g.output_max = 30000.0f;
  ASSERT_EQ(pq.configure(g, 0.01f), Status::ok);
  EXPECT_EQ(pq.update(INT32_MAX, INT32_MIN), beeline::to_q16(30000.0f));
  EXPECT_EQ(pq.update(INT32_MIN, INT32_MAX), beeline::to_q16(-30000.0f));
}

}  // namespace

// The fade factor's exp(-x), from basic arithmetic alone (the same bits on
// every target), against the C library's.
TEST(Pid, ExpNegMatchesTheLibrary) {
  double worst_d = 0, worst_f = 0;
  for (int i = 0; i <= 4000; ++i) {
    const double x = i * 0.001;  // 0 to 4 (the fades have dt / fade below 1)
    const double ref = std::exp(-x);
    worst_d = std::max(worst_d, std::fabs(beeline::exp_neg(x) - ref) / ref);
    const float xf = static_cast<float>(x);
    const double reff = std::exp(-static_cast<double>(xf));
    worst_f = std::max(worst_f, std::fabs(static_cast<double>(beeline::exp_neg(xf)) - reff) / reff);
  }
  std::printf("exp_neg: worst relative error %.2e (double), %.2e (float)\n", worst_d, worst_f);
  EXPECT_LT(worst_d, 1e-14);
  EXPECT_LT(worst_f, 2e-6);  // x up to 4: three squarings of a float
  EXPECT_EQ(beeline::exp_neg(0.0), 1.0);
  EXPECT_EQ(beeline::exp_neg(-1.0), 1.0);
  EXPECT_EQ(beeline::exp_neg(NAN), 1.0);
  EXPECT_EQ(beeline::exp_neg(100.0), 0.0);
}
