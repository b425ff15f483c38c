// A small trainer aircraft for closed-loop simulation (desktop only: double,
// no embedded rules): the chapter's Super Frontier Senior-46 class, about
// 1.9 m span, 3 kg, at 15 m/s, with servo lag, turbulence and an IMU.
//
// The model: the aerodynamic forces and moments are LINEAR in the state
// (stability derivatives about level trim at 15 m/s, body axes taken as
// stability axes, trim angle of attack and pitch both 0, throttle fixed),
// while the rigid-body kinematics stay exact (Euler angles, gravity
// projected through them, the flight path from the body velocity), so that
// a bank costs lift and a climb costs speed, as the pilot of an abnormal
// attitude finds. States: speed change u, angle of attack alpha, pitch rate
// q, pitch theta (longitudinal: short period and phugoid), sideslip beta,
// roll rate p, yaw rate r, roll phi, heading psi (lateral: roll subsidence,
// Dutch roll, spiral), position x, y and altitude (up), and the two surface
// deflections. No rudder (the chapter's loops use ailerons and elevator).
//   u'     = X_u u + X_a alpha_a - g sin(theta)
//   alpha' = q + Z_a alpha_a + Z_u u + Z_de de + (g / V)(cos(theta) cos(phi) - 1)
//   q'     = M_a alpha_a + M_q q + M_de de
//   beta'  = Y_b beta_a - r + (g / V) cos(theta) sin(phi)
//   p'     = L_b beta_a + L_p p + L_r r + L_da da
//   r'     = N_b beta_a + N_p p + N_r r + N_da da
//   Euler kinematics; position from V [cos a cos b, sin b, sin a cos b] rotated
//   by R_z(psi) R_y(theta) R_x(phi); alpha_a = alpha - w_g / V, beta_a = beta - v_g / V.
// The derivatives come from textbook coefficients for a high-wing trainer
// (C_La 4.8, C_ma -0.6, C_mq -12, C_mde -1.0, C_lb -0.08, C_lp -0.45,
// C_lr 0.1, C_lda 0.15, C_nb 0.06, C_np -0.03, C_nr -0.1, C_nda -0.01,
// C_Yb -0.4, C_D 0.05) on the assumed airframe: S = 0.60 m^2, b = 1.9 m,
// c = 0.32 m, m = 3.0 kg, Ixx 0.35, Iyy 0.25, Izz 0.50 kg m^2, sea-level air.
// They are plausible, not identified from a flight log: short period
// 13.5 rad/s (damping 0.83), phugoid 0.9 rad/s, roll subsidence 0.08 s,
// Dutch roll 4.3 rad/s, a slightly stable spiral.
// Servos: first-order lag of actuator_tau_s (50 ms), rate and travel limits.
// Turbulence: "Dryden-like": vertical and lateral gust velocities, each a
// first-order Gauss-Markov process of the Dryden length scale and intensity
// (MIL-F-8785C's low-altitude form has L_w = h; the second-order shaping is
// left out). IMU: rate gyros with a constant bias drawn per flight and white
// noise per sample, and the vertical acceleration in the earth frame (an
// AHRS's output; the change of the climb rate over the step) with the same
// kinds of error.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "beeline/sim/texture.hpp"  // SplitMix64

namespace beeline::sim {

struct AircraftParams {
  double airspeed_m_s = 15.0;
  double gravity_m_s2 = 9.81;
  // Longitudinal.
  double x_u_per_s = -0.18;
  double x_alpha_m_s2 = 7.0;
  double z_alpha_per_s = -8.9;
  double z_u_rad_per_m = -0.0872;  // -2 g / V^2
  double z_de_per_s = -0.73;
  double m_alpha_per_s2 = -63.5;
  double m_q_per_s = -13.5;
  double m_de_per_s2 = -106.0;
  // Lateral.
  double y_beta_per_s = -0.74;
  double l_beta_per_s2 = -36.0;
  double l_p_per_s = -12.8;
  double l_r_per_s = 2.8;
  double l_da_per_s2 = 67.0;
  double n_beta_per_s2 = 18.8;
  double n_p_per_s = -0.6;
  double n_r_per_s = -2.0;
  double n_da_per_s2 = -3.1;
  // Servos.
  double actuator_tau_s = 0.05;
  double surface_limit_rad = 0.35;    // 20 degrees
  double surface_rate_rad_s = 6.0;    // a standard servo: 60 degrees in 0.17 s
};

struct GustParams {
  double sigma_vertical_m_s = 0.5;
  double sigma_lateral_m_s = 0.5;
  double length_m = 20.0;  // Dryden low-altitude L_w = h, at about twice the 10 m setpoint
  std::uint64_t seed = 1;
};

struct ImuParams {
  double gyro_noise_rad_s = 0.005;  // per sample (1 sigma)
  double gyro_bias_rad_s = 0.01;    // each axis' bias drawn uniformly within +-this, once per flight
  // The vertical acceleration (earth frame, up, gravity removed: what an
  // AHRS reports from its accelerometers and attitude), with a bias drawn
  // within +-this once per flight and white noise per sample. From a
  // random stream of its own, so that the gyro samples stay as they were.
  double accel_noise_m_s2 = 0.05;
  double accel_bias_m_s2 = 0.1;
  std::uint64_t seed = 1;
};

struct AircraftState {
  double u = 0, alpha = 0, q = 0, theta = 0;  // m/s, rad, rad/s, rad
  double beta = 0, p = 0, r = 0, phi = 0, psi = 0;
  double x = 0, y = 0, altitude = 0;  // m; altitude up, world
  double elevator = 0, aileron = 0;   // actual surface deflections, rad
  double gust_w = 0, gust_v = 0;      // gust velocities, m/s (w down, v right)
};

struct ImuSample {
  double p = 0, q = 0, r = 0;  // rad/s, body axes, with bias and noise
  double accel_up_m_s2 = 0;    // vertical acceleration, earth frame, with bias and noise
};

class Aircraft {
 public:
  explicit Aircraft(const AircraftParams& a = {}, const GustParams& g = {}, const ImuParams& i = {})
      : a_(a), g_(g), i_(i), gust_rng_(g.seed * 0x9E3779B97F4A7C15ull + 3), imu_rng_(i.seed * 0xD1B54A32D192ED03ull + 5),
        accel_rng_(i.seed * 0x94D049BB133111EBull + 9) {
    bias_p_ = i.gyro_bias_rad_s * (2.0 * imu_rng_.uniform() - 1.0);
    bias_q_ = i.gyro_bias_rad_s * (2.0 * imu_rng_.uniform() - 1.0);
    bias_r_ = i.gyro_bias_rad_s * (2.0 * imu_rng_.uniform() - 1.0);
    bias_az_ = i.accel_bias_m_s2 * (2.0 * accel_rng_.uniform() - 1.0);
  }

  AircraftState& state() noexcept { return s_; }
  const AircraftState& state() const noexcept { return s_; }
  const AircraftParams& params() const noexcept { return a_; }

  // Advances by dt with the servo commands held (RK4 on the rigid body,
  // the servos and gusts updated exactly over the step).
  void step(double dt, double elevator_cmd_rad, double aileron_cmd_rad) noexcept {
    gust_step(dt);
    const double de_cmd = std::clamp(elevator_cmd_rad, -a_.surface_limit_rad, a_.surface_limit_rad);
    const double da_cmd = std::clamp(aileron_cmd_rad, -a_.surface_limit_rad, a_.surface_limit_rad);
    // Servos: first-order lag, then the rate limit, at the step's start.
    const double k = 1.0 - std::exp(-dt / a_.actuator_tau_s);
    const double max_move = a_.surface_rate_rad_s * dt;
    s_.elevator += std::clamp(k * (de_cmd - s_.elevator), -max_move, max_move);
    s_.aileron += std::clamp(k * (da_cmd - s_.aileron), -max_move, max_move);
    double x[n], k1[n], k2[n], k3[n], k4[n], t[n];
    pack(s_, x);
    deriv(x, k1);
    for (int j = 0; j < n; ++j) t[j] = x[j] + 0.5 * dt * k1[j];
    deriv(t, k2);
    for (int j = 0; j < n; ++j) t[j] = x[j] + 0.5 * dt * k2[j];
    deriv(t, k3);
    for (int j = 0; j < n; ++j) t[j] = x[j] + dt * k3[j];
    deriv(t, k4);
    for (int j = 0; j < n; ++j) x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    unpack(x, s_);
    // The vertical acceleration over the step: the change of the climb rate.
    deriv(x, t);
    vertical_accel_ = (t[11] - k1[11]) / dt;
  }

  ImuSample imu() noexcept {
    ImuSample m;
    m.p = s_.p + bias_p_ + i_.gyro_noise_rad_s * normal();
    m.q = s_.q + bias_q_ + i_.gyro_noise_rad_s * normal();
    m.r = s_.r + bias_r_ + i_.gyro_noise_rad_s * normal();
    m.accel_up_m_s2 = vertical_accel_ + bias_az_ + i_.accel_noise_m_s2 * box_muller(accel_rng_);
    return m;
  }

  double airspeed() const noexcept { return a_.airspeed_m_s + s_.u; }
  // Rate of climb, m/s (up).
  double climb_rate() const noexcept {
    double x[n], d[n];
    pack(s_, x);
    deriv(x, d);
    return d[11];
  }

 private:
  static constexpr int n = 12;
  static void pack(const AircraftState& s, double* x) noexcept {
    const double v[n] = {s.u, s.alpha, s.q, s.theta, s.beta, s.p, s.r, s.phi, s.psi, s.x, s.y, s.altitude};
    for (int j = 0; j < n; ++j) x[j] = v[j];
  }
  static void unpack(const double* x, AircraftState& s) noexcept {
    s.u = x[0], s.alpha = x[1], s.q = x[2], s.theta = x[3], s.beta = x[4], s.p = x[5], s.r = x[6], s.phi = x[7];
    s.psi = x[8], s.x = x[9], s.y = x[10], s.altitude = x[11];
  }

  void deriv(const double* x, double* d) const noexcept {
    const double u = x[0], al = x[1], q = x[2], th = x[3], be = x[4], p = x[5], r = x[6], ph = x[7], ps = x[8];
    const double V = std::max(a_.airspeed_m_s + u, 1.0);
    const double g = a_.gravity_m_s2;
    const double al_a = al - s_.gust_w / V, be_a = be - s_.gust_v / V;
    const double de = s_.elevator, da = s_.aileron;
    const double cth = std::cos(th), sth = std::sin(th), cph = std::cos(ph), sph = std::sin(ph);
    d[0] = a_.x_u_per_s * u + a_.x_alpha_m_s2 * al_a - g * sth;
    d[1] = q + a_.z_alpha_per_s * al_a + a_.z_u_rad_per_m * u + a_.z_de_per_s * de + g / V * (cth * cph - 1.0);
    d[2] = a_.m_alpha_per_s2 * al_a + a_.m_q_per_s * q + a_.m_de_per_s2 * de;
    d[3] = q * cph - r * sph;
    d[4] = a_.y_beta_per_s * be_a - r + g / V * cth * sph;
    d[5] = a_.l_beta_per_s2 * be_a + a_.l_p_per_s * p + a_.l_r_per_s * r + a_.l_da_per_s2 * da;
    d[6] = a_.n_beta_per_s2 * be_a + a_.n_p_per_s * p + a_.n_r_per_s * r + a_.n_da_per_s2 * da;
    const double cth_safe = std::fabs(cth) > 1e-3 ? cth : (cth < 0 ? -1e-3 : 1e-3);
    d[7] = p + (q * sph + r * cph) * sth / cth_safe;
    d[8] = (q * sph + r * cph) / cth_safe;
    // Body velocity, then world (x north, y east, z down).
    const double vb[3] = {V * std::cos(al) * std::cos(be), V * std::sin(be), V * std::sin(al) * std::cos(be)};
    // R_y(theta) R_x(phi) vb
    const double w1[3] = {vb[0], cph * vb[1] - sph * vb[2], sph * vb[1] + cph * vb[2]};
    const double w2[3] = {cth * w1[0] + sth * w1[2], w1[1], -sth * w1[0] + cth * w1[2]};
    const double cps = std::cos(ps), sps = std::sin(ps);
    d[9] = cps * w2[0] - sps * w2[1];
    d[10] = sps * w2[0] + cps * w2[1];
    d[11] = -w2[2];
  }

  void gust_step(double dt) noexcept {
    const double V = std::max(airspeed(), 1.0);
    const double a = std::exp(-V * dt / g_.length_m);
    const double b = std::sqrt(1.0 - a * a);
    s_.gust_w = a * s_.gust_w + g_.sigma_vertical_m_s * b * normal_gust();
    s_.gust_v = a * s_.gust_v + g_.sigma_lateral_m_s * b * normal_gust();
  }

  static double box_muller(SplitMix64& rng) noexcept {
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal() noexcept { return box_muller(imu_rng_); }
  double normal_gust() noexcept { return box_muller(gust_rng_); }

  AircraftParams a_;
  GustParams g_;
  ImuParams i_;
  SplitMix64 gust_rng_, imu_rng_, accel_rng_;
  double vertical_accel_ = 0;  // over the last step, m/s^2 up
  double bias_az_ = 0;
  AircraftState s_{};
  double bias_p_ = 0, bias_q_ = 0, bias_r_ = 0;
};

}  // namespace beeline::sim
