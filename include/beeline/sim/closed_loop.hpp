// Closed-loop flight in the synthetic world (desktop only): the aircraft of
// sim/aircraft.hpp flown by the flight controller of control/, which sees the
// world only through the real embedded pipeline on rendered frames and an
// IMU. The runner of `beeline fly`, and the piece `beeline demo` can call.
//
//   VisionSystem   the rig, remap tables, Pipeline<200, 288, 16>, ray table
//                  and ranging, and the renderer (as cmd_demo.cpp sets them
//                  up): measure(scene, pose) renders a raw pair, runs remap,
//                  Scharr, bidirectional SAD, fit_plane_ransac,
//                  cylinder_clearance and gorge_balance, and returns the
//                  estimate.
//   fly()          one flight: a manual phase (the pilot's surfaces held),
//                  then autonomy engaged bumplessly. Timing: the IMU and the
//                  controller run at control_hz, the aircraft at
//                  control_hz x substeps; a camera frame is taken every
//                  1 / camera_hz and its estimate reaches the controller
//                  latency_s later (the pipeline's processing time on the
//                  aircraft's computer). Every control step gives a record
//                  (callback, and the returned vector), with the truth.
//   protocol       the chapter's 4.2 protocol: engagements from altitudes
//                  between 5 m and 25 m above the ground and abnormal
//                  attitudes, setpoint 10 m and 0 degrees roll; metrics:
//                  the time to the first pass within 1 m of the setpoint,
//                  and the mean unsigned altitude error after it.
// The renderer has no yaw: the simulated heading moves the track, the
// rendered pose keeps roll, pitch, height and position.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "beeline/control/attitude_propagator.hpp"
#include "beeline/control/flight_control.hpp"
#include "beeline/control/height_estimator.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/pipeline.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/aircraft.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

namespace beeline::sim {

// ---------------------------------------------------------------- vision

// The raw pixels the remap tables read (each tap and its bilinear
// neighbours), 1 in a raw_width x raw_height mask: the renderer draws only
// those, the rest of the fisheye frame never reaches the pipeline.
inline std::vector<std::uint8_t> remap_read_mask(std::initializer_list<const RemapTableView*> tables, int raw_width,
                                                 int raw_height) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(raw_width) * static_cast<std::size_t>(raw_height), 0);
  for (const RemapTableView* t : tables)
    for (std::uint32_t i = 0; i < t->row_start[t->height]; ++i) {
      const int x0 = t->taps[i].x, y0 = t->taps[i].y;
      for (int y = std::max(0, y0 - 1); y <= std::min(raw_height - 1, y0 + 2); ++y)
        for (int x = std::max(0, x0 - 1); x <= std::min(raw_width - 1, x0 + 2); ++x)
          mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(raw_width) + static_cast<std::size_t>(x)] = 1;
    }
  return mask;
}

// The near field the plane fit takes: the rows with r_k < fit_r_max, where row
// k looks at r_k = r_max (k + 1/2) / height. At least one row.
inline int near_field_rows(double fit_r_max, double r_max, int height) {
  return std::clamp(static_cast<int>(std::ceil(fit_r_max * height / r_max - 0.5)), 1, height);
}

// RANSAC on rows 0 .. rows - 1 of disp; `scratch` (disp's size) holds the
// copy, the rows beyond left invalid.
template <int MaxW, int MaxH>
Status fit_near_field(ImageView<const disparity_q4> disp, int rows, const RayTable<MaxW, MaxH>& rays, double k_m_px,
                             const RansacParams& p, std::vector<disparity_q4>& scratch, RansacResult<double>& out) {
  const std::size_t w = static_cast<std::size_t>(disp.width);
  scratch.assign(w * static_cast<std::size_t>(disp.height), disparity_border);
  for (int k = 0; k < std::min(rows, disp.height); ++k)
    std::copy(disp.row(k), disp.row(k) + disp.width, scratch.data() + static_cast<std::size_t>(k) * w);
  return fit_plane_ransac(ImageView<const disparity_q4>(scratch.data(), disp.width, disp.height), rays, k_m_px, p, out);
}

struct VisionConfig {
  int raw_width = 320;   // f = 300 px x height / 960 (default_fisheye)
  int raw_height = 240;
  double baseline_m = 0.2;
  double r_max = 1.5;    // as beeline demo: the ground at 10 m needs it
  int texture_threshold = 400;
  int uniqueness_percent = 0;
  int window = 9, window_cols = 0;  // MatchParams: rows along the search, columns (0: square)
  double noise_sigma = 2.0;  // grey levels
  int threads = 1;           // rendering threads
  // The plane fit takes the near field only, the rows with r < fit_r_max:
  // beyond r = 1 the remap samples the fisheye at under 0.4 raw px per row
  // at 640 x 480 (less at 320 x 240), and those disparities are 3 to 6 times
  // noisier. Clearance and balance use the whole map.
  double fit_r_max = 1.0;
  float ransac_threshold_px = 0.4f;
};

struct VisionEstimate {
  bool plane_ok = false;
  double roll_rad = NAN, pitch_rad = NAN, height_m = NAN;
  bool clearance_valid = false;
  double cylinder_radius_m = NAN;  // inf: clear beyond the resolution
  bool balance_valid = false;
  double gorge_offset_m = 0;
  long inliers = 0, valid_px = 0;
  double render_ms = 0, pipeline_ms = 0;  // simulator, embedded pipeline
};

class VisionSystem {
 public:
  static constexpr int remap_w = 200, remap_h = 288;  // Table 1
  using Config = PipelineConfig<remap_w, remap_h, 16>;

  // Builds everything; a non-ok status names what failed in *what.
  Status setup(const VisionConfig& c, std::string* what = nullptr) {
    c_ = c;
    const auto fail = [&](const char* stage, Status s) {
      if (what) *what = std::string(stage) + ": " + to_string(s);
      return s;
    };
    if (c.raw_width < 32 || c.raw_height < 24 || c.threads < 1 || !(c.noise_sigma >= 0.0) || !(c.fit_r_max > 0.0) ||
        !(c.fit_r_max <= c.r_max) || !(c.ransac_threshold_px > 0.0f))
      return fail("vision", Status::bad_parameter);
    // Row k looks at r_k = r_max (k + 1/2) / H.
    fit_rows_ = near_field_rows(c.fit_r_max, c.r_max, remap_h);
    rig_ = default_rig(c.raw_width, c.raw_height, c.baseline_m);
    rp_ = RemapParams{};
    rp_.r_max = c.r_max;
    std::size_t taps = 0;
    if (Status s = remap_table_tap_count(rig_.front, rp_, taps); s != Status::ok) return fail("remap table", s);
    for (int i = 0; i < 2; ++i) {
      codes_[i].assign(static_cast<std::size_t>(remap_w * remap_h), 0);
      starts_[i].assign(remap_h + 1, 0);
      taps_[i].assign(taps, RemapTap{});
      if (Status s = generate_remap_table(i == 0 ? rig_.front : rig_.rear, rp_,
                                          {codes_[i].data(), codes_[i].size(), starts_[i].data(), starts_[i].size(),
                                           taps_[i].data(), taps_[i].size()},
                                          tables_[i]);
          s != Status::ok)
        return fail("remap table", s);
    }
    pipeline_ = std::make_unique<Pipeline<Config>>();
    MatchParams mp;
    mp.texture_threshold = c.texture_threshold;
    mp.uniqueness_percent = c.uniqueness_percent;
    mp.window = c.window;
    mp.window_cols = c.window_cols;
    if (Status s = pipeline_->configure(tables_[0], tables_[1], mp); s != Status::ok) return fail("pipeline", s);
    rays_ = std::make_unique<RayTable<remap_w, remap_h>>();
    RayParams rayp;
    rayp.r_max = c.r_max;
    if (Status s = generate_ray_table(rayp, *rays_); s != Status::ok) return fail("rays", s);
    if (Status s = make_ranging(c.baseline_m, remap_h, c.r_max, rng_); s != Status::ok) return fail("ranging", s);
    renderer_ = std::make_unique<StereoRenderer>(rig_, 1);
    mask_ = remap_read_mask({&tables_[0], &tables_[1]}, c.raw_width, c.raw_height);
    ready_ = true;
    return Status::ok;
  }

  bool ready() const noexcept { return ready_; }
  const VisionConfig& config() const noexcept { return c_; }
  const RemapParams& remap_params() const noexcept { return rp_; }
  const Ranging<double>& ranging() const noexcept { return rng_; }
  const RenderRig& rig() const noexcept { return rig_; }
  int fit_rows() const noexcept { return fit_rows_; }

  // One frame: false if the pose is impossible in the scene (underground).
  bool measure(const Scene& scene, const RenderPose& pose, std::uint64_t seed, VisionEstimate& e) {
    e = VisionEstimate{};
    if (!ready_) return false;
    RenderOptions ro;
    ro.mask = mask_.data();
    ro.noise_sigma = c_.noise_sigma;
    ro.noise_seed = seed;
    ro.threads = c_.threads;
    auto t0 = std::chrono::steady_clock::now();
    if (!renderer_->render(scene, pose, ro, front_, rear_)) return false;
    auto t1 = std::chrono::steady_clock::now();
    e.render_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    const Status ps = pipeline_->process({front_.data(), c_.raw_width, c_.raw_height}, {rear_.data(), c_.raw_width, c_.raw_height});
    if (ps == Status::ok) {
      const ImageView<const disparity_q4> disp = pipeline_->disparity();
      RansacParams rps;
      rps.seed = seed * 7919ull + 1;
      rps.threshold_px = c_.ransac_threshold_px;
      RansacResult<double> rr;
      if (fit_near_field(disp, fit_rows_, *rays_, rng_.k_m_px, rps, near_field_, rr) == Status::ok) {
        e.plane_ok = true;
        e.roll_rad = rr.plane.roll_rad;
        e.pitch_rad = rr.plane.pitch_rad;
        e.height_m = rr.plane.height_m;
      }
      e.inliers = rr.inliers;
      e.valid_px = rr.valid;
      Clearance<double> cyl;
      if (cylinder_clearance(disp, rng_, cyl) == Status::ok) {
        e.clearance_valid = cyl.valid || cyl.clear_to_infinity;
        e.cylinder_radius_m = cyl.valid ? cyl.radius_m : (cyl.clear_to_infinity ? INFINITY : NAN);
      }
      Balance<double> bal;
      if (gorge_balance(disp, *rays_, rng_, bal) == Status::ok && bal.valid) {
        e.balance_valid = true;
        e.gorge_offset_m = bal.offset_m;
      }
    }
    e.pipeline_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    return true;
  }

 private:
  VisionConfig c_{};
  RenderRig rig_{};
  RemapParams rp_{};
  std::vector<std::uint8_t> codes_[2];
  std::vector<std::uint32_t> starts_[2];
  std::vector<RemapTap> taps_[2];
  RemapTableView tables_[2]{};
  std::unique_ptr<Pipeline<Config>> pipeline_;
  std::unique_ptr<RayTable<remap_w, remap_h>> rays_;
  Ranging<double> rng_{};
  std::unique_ptr<StereoRenderer> renderer_;
  std::vector<std::uint8_t> mask_;
  std::vector<std::uint8_t> front_, rear_;
  int fit_rows_ = remap_h;
  std::vector<disparity_q4> near_field_;  // the fit's rows of the disparity map, the rest invalid
  bool ready_ = false;
};

// The exact estimate a perfect vision system would give: the scene's
// tangent plane under the pose (no rendering; for quick runs and tests of
// the control alone).
inline VisionEstimate perfect_estimate(const Scene& scene, const RenderPose& pose) {
  VisionEstimate e;
  const LocalPlane lp = scene_local_plane(scene, pose);
  if (!lp.valid) return e;
  e.plane_ok = true;
  e.roll_rad = lp.roll_rad;
  e.pitch_rad = lp.pitch_rad;
  e.height_m = lp.height_m;
  return e;
}

// ---------------------------------------------------------------- one flight

enum class VisionSource : unsigned char { pipeline, perfect };

// The controller's defaults with current_estimate on: the simulated IMU has
// the accelerometer that the height estimator needs.
inline FlightControlConfig<double> current_estimate_control() {
  FlightControlConfig<double> c;
  c.current_estimate = true;
  return c;
}

struct FlightSetup {
  double control_hz = 100.0;
  int substeps = 2;            // aircraft integration steps per control step
  double camera_hz = 15.0;     // the chapter's frames came at about 12 Hz
  double latency_s = 1.0 / 15.0;  // estimate available one frame after exposure
  VisionSource source = VisionSource::pipeline;
  AircraftParams aircraft{};
  GustParams gusts{};
  ImuParams imu{};
  // The simulation flies on the estimate carried to the present
  // (current_estimate, below); false flies on the latest frame's.
  FlightControlConfig<double> control = current_estimate_control();
  // With control.current_estimate: the estimate carried to the present
  // every control period, the attitude by the gyros
  // (control/attitude_propagator.hpp), the height by the vertical
  // acceleration (control/height_estimator.hpp); both run through the whole
  // flight, the manual phase included. Their period_s is the control's.
  AttitudePropagatorConfig<double> attitude_propagator{};
  HeightEstimatorConfig<double> height_estimator{};
  double min_height_m = 0.5;   // below: crashed, the flight ends
};

// The state at the start of a flight (manual control) and how long each
// phase lasts.
struct Engagement {
  double x_m = 0, y_m = 0;
  double height_m = 15;  // above the ground vertically below
  double roll_rad = 0, pitch_rad = 0;
  double roll_rate_rad_s = 0, pitch_rate_rad_s = 0;
  double climb_angle_rad = 0;  // flight path angle at the start (alpha = pitch - this)
  double aileron_rad = 0, elevator_rad = 0;  // what the pilot holds in the manual phase
  double manual_s = 0.5;
  double autonomous_s = 6.0;
  std::uint64_t seed = 1;  // gusts, IMU, sensor noise, RANSAC
};

struct FlightRecord {
  double t_s = 0;          // from engagement (negative: manual)
  bool engaged = false;
  // Truth.
  double x_m = 0, y_m = 0, height_m = 0;  // height above the ground vertically below
  double roll_rad = 0, pitch_rad = 0;     // to the horizontal (what an IMU's attitude reports)
  double heading_rad = 0;                 // the track's; the renderer looks along +x whatever it is
  double ground_roll_rad = 0, ground_pitch_rad = 0, ground_height_m = 0;  // to the local tangent plane
  double airspeed_m_s = 0, climb_m_s = 0, gust_w_m_s = 0;
  // What the controller saw (the latest estimate) and did.
  bool vision_fresh = false, vision_valid = false;
  double est_roll_rad = NAN, est_pitch_rad = NAN, est_height_m = NAN;  // the latest frame's
  // What the loops flew on: the latest frame's, or with current_estimate that carried to now.
  double flown_roll_rad = NAN, flown_pitch_rad = NAN, flown_height_m = NAN;
  double imu_p_rad_s = 0, imu_q_rad_s = 0;
  double aileron_cmd_rad = 0, elevator_cmd_rad = 0, aileron_rad = 0, elevator_rad = 0;
  double height_setpoint_m = NAN, pitch_command_rad = NAN;
  double roll_rate_command_rad_s = NAN, pitch_rate_command_rad_s = NAN;
  double true_p_rad_s = 0, true_q_rad_s = 0;
};

struct FlightResult {
  Status status = Status::ok;  // of the controller's configure/engage
  bool crashed = false;        // below min_height_m or the pose impossible
  std::vector<FlightRecord> records;
  // The chapter's metrics, on the true height and on the vision estimate
  // (the chapter's figures come from the visual estimate): NaN if never
  // within 1 m.
  double response_s = NAN, response_vision_s = NAN;
  double steady_error_m = NAN, steady_error_vision_m = NAN;  // mean |h - setpoint| after the first pass
  long steady_samples = 0, steady_samples_vision = 0;
  double render_ms = 0, pipeline_ms = 0;  // totals
  long frames = 0, fits_failed = 0;
};

inline RenderPose pose_of(const AircraftState& s, const TerrainScene& scene) {
  RenderPose p;
  p.roll_rad = s.phi;
  p.pitch_rad = s.theta;
  p.x_m = s.x;
  p.y_m = s.y;
  p.height_m = s.altitude - scene.elevation(s.x, s.y);
  return p;
}

// One camera frame: render the pose, run the vision system, fill the
// estimate (false: the pose is impossible in the scene).
using MeasureFn = std::function<bool(const RenderPose& pose, std::uint64_t seed, VisionEstimate& e)>;
// Setpoints over time (t_s from engagement): height above the ground and roll.
using SetpointFn = std::function<void(double t_s, double& height_setpoint_m, double& roll_setpoint_rad)>;

// Flies one engagement with the camera frames measured by `measure` (may be
// empty for VisionSource::perfect); `setpoints`, if given, is asked at every
// control step.
inline FlightResult fly(const TerrainScene& scene, const MeasureFn& measure, const FlightSetup& setup,
                        const Engagement& eng, const std::function<void(const FlightRecord&)>& on_record = {},
                        const SetpointFn& setpoints = {}) {
  FlightResult res;
  FlightController<double> ctl;
  if (Status s = ctl.configure(setup.control); s != Status::ok) {
    res.status = s;
    return res;
  }
  const bool current = setup.control.current_estimate;
  HeightEstimator<double, 64> height_est;
  AttitudePropagator<double, 64> attitude_est;
  if (current) {
    HeightEstimatorConfig<double> hc = setup.height_estimator;
    AttitudePropagatorConfig<double> ac = setup.attitude_propagator;
    hc.period_s = ac.period_s = setup.control.control_period_s;
    Status s = height_est.configure(hc);
    if (s == Status::ok) s = attitude_est.configure(ac);
    if (s != Status::ok) {
      res.status = s;
      return res;
    }
  }
  if (setup.source == VisionSource::pipeline && !measure) {
    res.status = Status::not_configured;
    return res;
  }
  if (!(setup.control_hz > 0) || setup.substeps < 1 || !(setup.camera_hz > 0) || !(setup.latency_s >= 0)) {
    res.status = Status::bad_parameter;
    return res;
  }
  GustParams gp = setup.gusts;
  gp.seed = eng.seed * 31 + gp.seed;
  ImuParams ip = setup.imu;
  ip.seed = eng.seed * 37 + ip.seed;
  Aircraft ac(setup.aircraft, gp, ip);
  AircraftState& s = ac.state();
  s.x = eng.x_m;
  s.y = eng.y_m;
  s.altitude = scene.elevation(eng.x_m, eng.y_m) + eng.height_m;
  s.phi = eng.roll_rad;
  s.theta = eng.pitch_rad;
  s.alpha = std::clamp(eng.pitch_rad - eng.climb_angle_rad, -0.15, 0.15);
  s.p = eng.roll_rate_rad_s;
  s.q = eng.pitch_rate_rad_s;
  s.elevator = eng.elevator_rad;
  s.aileron = eng.aileron_rad;

  const double dt = 1.0 / setup.control_hz;
  const long steps_manual = std::lround(eng.manual_s * setup.control_hz);
  const long steps_total = steps_manual + std::lround(eng.autonomous_s * setup.control_hz);
  const double frame_dt = 1.0 / setup.camera_hz;
  const double setpoint = setup.control.guidance.height_setpoint_m;
  struct Pending {
    double due_s;
    VisionEstimate e;
  };
  std::deque<Pending> pending;
  VisionEstimate latest;
  bool have_latest = false;
  double latest_taken_s = -1e9;
  double next_frame_s = 0.0;
  double aileron_cmd = eng.aileron_rad, elevator_cmd = eng.elevator_rad;
  long frame = 0;
  res.records.reserve(static_cast<std::size_t>(steps_total + 1));
  double sum_err = 0, sum_err_v = 0;
  for (long k = 0; k <= steps_total; ++k) {
    const double t_abs = static_cast<double>(k) * dt;
    const RenderPose pose = pose_of(s, scene);
    if (!(pose.height_m > setup.min_height_m) || !std::isfinite(pose.height_m)) {
      res.crashed = true;
      break;
    }
    // Camera: expose now, deliver after the latency.
    if (t_abs + 1e-9 >= next_frame_s) {
      next_frame_s += frame_dt;
      Pending pd{t_abs + setup.latency_s, {}};
      if (setup.source == VisionSource::pipeline) {
        if (!measure(pose, eng.seed * 1000003ull + static_cast<std::uint64_t>(frame), pd.e)) {
          res.crashed = true;
          break;
        }
        res.render_ms += pd.e.render_ms;
        res.pipeline_ms += pd.e.pipeline_ms;
        if (!pd.e.plane_ok) ++res.fits_failed;
      } else {
        pd.e = perfect_estimate(scene, pose);
      }
      ++frame;
      pending.push_back(pd);
    }
    bool fresh = false;
    while (!pending.empty() && pending.front().due_s <= t_abs + 1e-9) {
      latest = pending.front().e;
      latest_taken_s = pending.front().due_s - setup.latency_s;
      have_latest = true;
      fresh = true;
      pending.pop_front();
    }
    const ImuSample imu = ac.imu();
    if (current) {
      height_est.predict(imu.accel_up_m_s2);
      attitude_est.predict(imu.p, imu.q, imu.r);
      if (fresh && latest.plane_ok) {
        height_est.correct(latest.height_m, t_abs - latest_taken_s);
        attitude_est.correct(latest.roll_rad, latest.pitch_rad, t_abs - latest_taken_s);
      }
    }
    ControlInputs<double> in;
    in.vision_fresh = fresh;
    in.vision_valid = have_latest && latest.plane_ok;
    in.vision_age_s = t_abs - latest_taken_s;
    in.roll_rad = latest.roll_rad;
    in.pitch_rad = latest.pitch_rad;
    in.height_m = latest.height_m;
    if (current) {
      in.vision_valid = in.vision_valid && height_est.valid() && attitude_est.valid();
      in.height_m = height_est.height_m();
      in.height_rate_m_s = height_est.rate_m_s();
      in.roll_rad = attitude_est.roll_rad();
      in.pitch_rad = attitude_est.pitch_rad();
    }
    in.guidance.clearance_valid = latest.clearance_valid;
    in.guidance.cylinder_radius_m = latest.cylinder_radius_m;
    in.guidance.balance_valid = latest.balance_valid;
    in.guidance.gorge_offset_m = latest.gorge_offset_m;
    in.roll_rate_rad_s = imu.p;
    in.pitch_rate_rad_s = imu.q;
    const bool engaged = k >= steps_manual;
    const ControlOutputs<double>* out = nullptr;
    if (engaged && setpoints) {
      double h_sp = setup.control.guidance.height_setpoint_m, r_sp = setup.control.guidance.roll_setpoint_rad;
      setpoints(t_abs - eng.manual_s, h_sp, r_sp);
      if (Status st = ctl.set_setpoints(h_sp, r_sp); st != Status::ok) {
        res.status = st;
        return res;
      }
    }
    if (engaged) {
      if (k == steps_manual) {
        // The pilot lets go: autonomy takes the surfaces where they are.
        if (Status st = ctl.engage(in, s.aileron, s.elevator); st != Status::ok) {
          res.status = st;
          return res;
        }
      }
      out = &ctl.update(in);
      aileron_cmd = out->aileron_rad;
      elevator_cmd = out->elevator_rad;
    }
    FlightRecord r;
    r.t_s = t_abs - eng.manual_s;
    r.engaged = engaged;
    r.x_m = s.x;
    r.y_m = s.y;
    r.height_m = pose.height_m;
    r.roll_rad = s.phi;
    r.pitch_rad = s.theta;
    r.heading_rad = s.psi;
    const LocalPlane lp = scene_local_plane(scene, pose);
    r.ground_roll_rad = lp.roll_rad;
    r.ground_pitch_rad = lp.pitch_rad;
    r.ground_height_m = lp.height_m;
    r.airspeed_m_s = ac.airspeed();
    r.climb_m_s = ac.climb_rate();
    r.gust_w_m_s = s.gust_w;
    r.vision_fresh = fresh;
    r.vision_valid = in.vision_valid;
    r.est_roll_rad = latest.roll_rad;
    r.est_pitch_rad = latest.pitch_rad;
    r.est_height_m = latest.height_m;
    if (in.vision_valid) {
      r.flown_roll_rad = in.roll_rad;
      r.flown_pitch_rad = in.pitch_rad;
      r.flown_height_m = in.height_m;
    }
    r.imu_p_rad_s = imu.p;
    r.imu_q_rad_s = imu.q;
    r.aileron_cmd_rad = aileron_cmd;
    r.elevator_cmd_rad = elevator_cmd;
    r.aileron_rad = s.aileron;
    r.elevator_rad = s.elevator;
    if (out) {
      r.height_setpoint_m = out->height_setpoint_m;
      r.pitch_command_rad = out->pitch_command_rad;
      r.roll_rate_command_rad_s = out->roll_rate_command_rad_s;
      r.pitch_rate_command_rad_s = out->pitch_rate_command_rad_s;
    }
    r.true_p_rad_s = s.p;
    r.true_q_rad_s = s.q;
    // Metrics (autonomous part only).
    if (engaged) {
      if (std::isnan(res.response_s) && std::fabs(r.height_m - setpoint) <= 1.0) res.response_s = r.t_s;
      if (!std::isnan(res.response_s)) {
        sum_err += std::fabs(r.height_m - setpoint);
        ++res.steady_samples;
      }
      if (fresh && in.vision_valid) {
        if (std::isnan(res.response_vision_s) && std::fabs(latest.height_m - setpoint) <= 1.0)
          res.response_vision_s = latest_taken_s - eng.manual_s;
        if (!std::isnan(res.response_vision_s)) {
          sum_err_v += std::fabs(latest.height_m - setpoint);
          ++res.steady_samples_vision;
        }
      }
    }
    res.records.push_back(r);
    if (on_record) on_record(r);
    if (k == steps_total) break;
    const double h = dt / setup.substeps;
    for (int j = 0; j < setup.substeps; ++j) ac.step(h, elevator_cmd, aileron_cmd);
  }
  res.frames = frame;
  if (res.steady_samples > 0) res.steady_error_m = sum_err / static_cast<double>(res.steady_samples);
  if (res.steady_samples_vision > 0) res.steady_error_vision_m = sum_err_v / static_cast<double>(res.steady_samples_vision);
  return res;
}

// Flies one engagement through a VisionSystem (may be null for
// VisionSource::perfect).
inline FlightResult fly(const TerrainScene& scene, VisionSystem* vision, const FlightSetup& setup, const Engagement& eng,
                        const std::function<void(const FlightRecord&)>& on_record = {}) {
  MeasureFn m;
  if (vision != nullptr && vision->ready())
    m = [&scene, vision](const RenderPose& pose, std::uint64_t seed, VisionEstimate& e) {
      return vision->measure(scene, pose, seed, e);
    };
  return fly(scene, m, setup, eng, on_record);
}

// ---------------------------------------------------------------- the protocol

struct ProtocolSetup {
  int engagements = 18;
  double autonomous_s = 6.0;  // the chapter: about 5 to 10 s
  double manual_s = 0.5;
  double min_height_m = 5.0, max_height_m = 25.0;  // the chapter's initial altitudes
  double max_roll_rad = 0.52;    // abnormal attitudes: roll within +-30 degrees,
  double max_pitch_rad = 0.26;   // pitch within +-15 degrees,
  double max_rate_rad_s = 0.3;   // rates within +-0.3 rad/s
  double spacing_m = 160.0;      // along-track distance between engagements
  double void_band_m = 2.0;      // no start within this of the setpoint: the manual phase could bring it within 1 m
  std::uint64_t seed = 1;
};

// Deterministic engagements: heights stratified over [min, max] less
// setpoint +- void_band_m (one per equal slice, in shuffled order, jittered
// within the slice, so the spread is the chapter's whatever the count; near
// the setpoint the response metric would be void); attitudes and rates
// uniform.
inline std::vector<Engagement> protocol_engagements(const ProtocolSetup& p, double setpoint_m = 10.0) {
  std::vector<Engagement> v;
  SplitMix64 rng(p.seed * 0x2545F4914F6CDD1Dull + 11);
  const int n = std::max(0, p.engagements);
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  for (int i = n - 1; i > 0; --i) std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(rng.next() % static_cast<std::uint64_t>(i + 1))]);
  const auto sym = [&](double a) { return a * (2.0 * rng.uniform() - 1.0); };
  for (int i = 0; i < n; ++i) {
    Engagement e;
    // Stratified over [min, max] less the band setpoint +- void_band_m.
    const double lo_band = std::clamp(setpoint_m - p.void_band_m, p.min_height_m, p.max_height_m);
    const double hi_band = std::clamp(setpoint_m + p.void_band_m, p.min_height_m, p.max_height_m);
    const double span = (lo_band - p.min_height_m) + (p.max_height_m - hi_band);
    const double u = span * (order[static_cast<std::size_t>(i)] + rng.uniform()) / std::max(1, n);
    e.height_m = u < lo_band - p.min_height_m ? p.min_height_m + u : hi_band + (u - (lo_band - p.min_height_m));
    e.x_m = p.spacing_m * i;
    e.roll_rad = sym(p.max_roll_rad);
    e.pitch_rad = sym(p.max_pitch_rad);
    e.roll_rate_rad_s = sym(p.max_rate_rad_s);
    e.pitch_rate_rad_s = sym(p.max_rate_rad_s);
    e.climb_angle_rad = e.pitch_rad - sym(0.05);
    e.aileron_rad = sym(0.05);
    e.elevator_rad = sym(0.05);
    e.manual_s = p.manual_s;
    e.autonomous_s = p.autonomous_s;
    e.seed = p.seed * 1000 + static_cast<std::uint64_t>(i) + 1;
    v.push_back(e);
  }
  return v;
}

// The chapter's terrain for the protocol: the rolling hills of TerrainScene
// (three waves of 1.5 m), no ridge, no gorge, cached over the track.
inline TerrainParams protocol_terrain(std::uint64_t seed, double track_m) {
  TerrainParams tp;
  tp.seed = seed;
  tp.ridge_height_m = 0.0;
  tp.max_range_m = 300.0;
  (void)track_m;
  return tp;
}

struct ProtocolSummary {
  int engagements = 0, reached = 0, crashed = 0;
  double response_mean_s = NAN, response_2sigma_s = NAN, response_max_s = NAN;
  double steady_error_m = NAN;  // pooled over every autonomous sample after the first pass (time-weighted)
  double response_vision_mean_s = NAN, response_vision_2sigma_s = NAN;
  double steady_error_vision_m = NAN;
  double steady_seconds = 0;
};

inline ProtocolSummary summarise(const std::vector<FlightResult>& rs, double control_hz) {
  ProtocolSummary m;
  m.engagements = static_cast<int>(rs.size());
  const auto mean_2sigma = [](const std::vector<double>& x, double& mean, double& two_sigma) {
    if (x.empty()) return;
    double s = 0;
    for (double v : x) s += v;
    mean = s / static_cast<double>(x.size());
    double q = 0;
    for (double v : x) q += (v - mean) * (v - mean);
    two_sigma = x.size() > 1 ? 2.0 * std::sqrt(q / static_cast<double>(x.size() - 1)) : 0.0;
  };
  std::vector<double> resp, resp_v;
  double e = 0, ev = 0;
  long n = 0, nv = 0;
  for (const FlightResult& r : rs) {
    if (r.crashed) ++m.crashed;
    if (!std::isnan(r.response_s)) {
      ++m.reached;
      resp.push_back(r.response_s);
      m.response_max_s = std::isnan(m.response_max_s) ? r.response_s : std::max(m.response_max_s, r.response_s);
    }
    if (!std::isnan(r.response_vision_s)) resp_v.push_back(r.response_vision_s);
    if (r.steady_samples > 0) e += r.steady_error_m * static_cast<double>(r.steady_samples), n += r.steady_samples;
    if (r.steady_samples_vision > 0)
      ev += r.steady_error_vision_m * static_cast<double>(r.steady_samples_vision), nv += r.steady_samples_vision;
  }
  mean_2sigma(resp, m.response_mean_s, m.response_2sigma_s);
  mean_2sigma(resp_v, m.response_vision_mean_s, m.response_vision_2sigma_s);
  if (n > 0) m.steady_error_m = e / static_cast<double>(n);
  if (nv > 0) m.steady_error_vision_m = ev / static_cast<double>(nv);
  m.steady_seconds = static_cast<double>(n) / control_hz;
  return m;
}

}  // namespace beeline::sim
