// beeline-flight: the application for a Raspberry Pi-class board. Frame
// pairs (two cameras, or --replay DIR) -> the embedded pipeline (remap,
// Scharr, SAD, RANSAC plane fit, clearance, gorge balance) -> the flight
// controller (include/beeline/control/flight_control.hpp) -> two servos on
// sysfs PWM (ports/pwm). Every frame pair and IMU sample goes through the
// health checks (include/beeline/health/); a fault is logged with its reason
// and ends the engagement at once: the servos hold their last pulse, and the
// watchdog takes them to neutral and off if the fault lasts. See README.md
// beside this file.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "beeline/control/flight_control.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/health/estimate.hpp"
#include "beeline/health/fault.hpp"
#include "beeline/health/frame_check.hpp"
#include "beeline/health/imu_check.hpp"
#include "beeline/pipeline.hpp"
#include "beeline/ports/sysfs_pwm.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/render.hpp"
#include "flight_log.hpp"
#include "frame_source.hpp"
#if BEELINE_FLIGHT_HAVE_RIG_IO
#include "beeline/io/calibration.hpp"
#endif

namespace beeline_flight {
namespace {

constexpr int exit_error = 2;       // bad arguments, no camera, no PWM chip: nothing flew
constexpr int exit_lost = 3;        // the cameras were lost in flight (failsafe done)
constexpr int remap_w = 200, remap_h = 288;
constexpr double deg = 3.14159265358979323846 / 180.0;
using Config = beeline::PipelineConfig<remap_w, remap_h, 16>;
using Rays = beeline::RayTable<remap_w, remap_h>;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int fail(const std::string& m) {
  std::fprintf(stderr, "beeline-flight: error: %s\n", m.c_str());
  return exit_error;
}

struct Options {
  std::string replay;
  std::string rig;
  std::string pwm_root = "/sys/class/pwm";
  std::string log = "flight.csv";
  std::string mode = "manual";
  std::string mode_file;
  std::string pwm_trace;
  CameraOptions cam;
  int pwm_chip = 0;
  int aileron_channel = 0, elevator_channel = 1;
  bool reverse_aileron = false, reverse_elevator = false;
  int aileron_trim_us = 0, elevator_trim_us = 0;
  int min_us = 1000, max_us = 2000, neutral_us = 1500, period_us = 20000;
  double watchdog_s = 0.25;
  double max_deflection_deg = 20.0;  // a command of +-1 on the servo
  double height_setpoint_m = 10.0;
  double r_max = 1.5;  // the default rig's remap (as beeline demo)
  std::string layout = "cascade";
  bool log_sync = true;  // fdatasync every log line
  beeline::FrameCheckParams checks{};
};

// The pilot's switch and sticks outside replay: a file whose first word is
// manual or auto, optionally followed by the manual aileron and elevator
// commands in [-1, 1]; read every frame (written by whatever reads the RC
// receiver's mode channel). Missing or unreadable: manual, sticks centred.
struct PilotInput {
  std::string mode = "manual";
  double aileron = 0.0, elevator = 0.0;
};
PilotInput read_mode_file(const std::string& path) {
  PilotInput p;
  std::ifstream f(path);
  std::string word;
  if (!(f >> word)) return p;
  if (word == "auto") p.mode = "auto";
  double a = 0, e = 0;
  if (f >> a >> e && std::isfinite(a) && std::isfinite(e)) {
    p.aileron = std::clamp(a, -1.0, 1.0);
    p.elevator = std::clamp(e, -1.0, 1.0);
  }
  return p;
}

std::string num(double v, const char* fmt = "%.5g") {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[48];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

const char* state_name(beeline::ports::ServoOutput::State s) {
  using S = beeline::ports::ServoOutput::State;
  switch (s) {
    case S::closed: return "closed";
    case S::neutral: return "neutral";
    case S::active: return "active";
    case S::failsafe: return "failsafe";
    case S::stopped: return "stopped";
  }
  return "?";
}

struct Estimate {
  bool valid = false;
  const char* status = "no_frame";  // the fit's Status, "skipped" when a check stopped the frame before it
  beeline::Fault fault = beeline::Fault::no_frame;  // none exactly when valid
  beeline::FaultCamera camera = beeline::FaultCamera::none;
  double roll = NAN, pitch = NAN, height = NAN, clearance = NAN, offset = NAN;
  bool clearance_valid = false, balance_valid = false;
  double pipeline_ms = 0;
};

int run(const Options& o) {
  using beeline::Status;
  using beeline::to_string;
  if (o.mode != "manual" && o.mode != "auto") return fail("--mode must be manual or auto");
  if (!(o.watchdog_s > 0.0 && o.watchdog_s <= 10.0)) return fail("--watchdog-s must be above 0 and at most 10");
  if (!(o.max_deflection_deg > 0.0 && o.max_deflection_deg <= 60.0)) return fail("--max-deflection-deg must be 0 to 60");
  if (!(o.cam.fps >= 1.0 && o.cam.fps <= 240.0)) return fail("--fps must be 1 to 240");
  beeline::FrameCheck checks;
  if (checks.configure(o.checks) != Status::ok)
    return fail("frame checks: a threshold is out of range (--max-gain-ratio 1 to 100, --min-valid-share 0 to 1)");

  // ---- frames
  std::unique_ptr<FrameSource> source;
  int raw_w = o.cam.width, raw_h = o.cam.height;
  const bool replay = !o.replay.empty();
  if (replay) {
    auto r = std::make_unique<ReplaySource>();
    if (std::string e = r->open(o.replay, o.cam.fps); !e.empty()) return fail(e);
    std::string e;
    if (!r->first_size(raw_w, raw_h, e)) return fail(e);
    source = std::move(r);
  }

  // ---- the rig, the tables, the pipeline
  beeline::RemapCamera front_cam, rear_cam;
  beeline::RemapParams rp;
  beeline::MatchParams mp;
  double baseline_m = 0.2;
  if (!o.rig.empty()) {
#if BEELINE_FLIGHT_HAVE_RIG_IO
    const beeline::io::RigResult rr = beeline::io::read_rig(o.rig);
    if (!rr.ok()) return fail(rr.error);
    if (std::string e = beeline::io::check_frame_sizes(rr.rig, raw_w, raw_h, raw_w, raw_h); !e.empty()) return fail(e);
    const beeline::io::RigRemapCameras rc = beeline::io::remap_cameras(rr.rig);
    front_cam = rc.front;
    rear_cam = rc.rear;
    rp = rr.rig.remap;
    mp = rr.rig.match;
    baseline_m = rr.rig.baseline();
#else
    return fail("--rig: this beeline-flight was built without yaml-cpp, nlohmann_json and tinyxml2");
#endif
  } else {
    const beeline::sim::RenderRig rig = beeline::sim::default_rig(raw_w, raw_h, 0.2);
    front_cam = rig.front;
    rear_cam = rig.rear;
    rp.r_max = o.r_max;
  }
  if (rp.width != remap_w || rp.height != remap_h)
    return fail("the rig's remap is " + std::to_string(rp.width) + "x" + std::to_string(rp.height) +
                "; beeline-flight is built for 200x288 (the chapter's Table 1)");
  if (mp.num_disparities > 16) return fail("the rig's matcher asks for more than 16 disparities; beeline-flight has 16");
  std::size_t taps = 0;
  if (Status s = beeline::remap_table_tap_count(front_cam, rp, taps); s != Status::ok)
    return fail("remap table: " + std::string(to_string(s)));
  std::size_t rear_taps = 0;
  if (Status s = beeline::remap_table_tap_count(rear_cam, rp, rear_taps); s != Status::ok)
    return fail("rear remap table: " + std::string(to_string(s)));
  std::vector<std::uint8_t> codes(remap_w * remap_h), rear_codes(codes.size());
  std::vector<std::uint32_t> starts(remap_h + 1), rear_starts(remap_h + 1);
  std::vector<beeline::RemapTap> tapv(taps), rear_tapv(rear_taps);
  beeline::RemapTableView front_table, rear_table;
  if (Status s = beeline::generate_remap_table(front_cam, rp, {codes.data(), codes.size(), starts.data(), starts.size(), tapv.data(), tapv.size()}, front_table); s != Status::ok)
    return fail("front remap table: " + std::string(to_string(s)));
  if (Status s = beeline::generate_remap_table(rear_cam, rp, {rear_codes.data(), rear_codes.size(), rear_starts.data(), rear_starts.size(), rear_tapv.data(), rear_tapv.size()}, rear_table); s != Status::ok)
    return fail("rear remap table: " + std::string(to_string(s)));
  auto pipeline = std::make_unique<beeline::Pipeline<Config>>();
  if (Status s = pipeline->configure(front_table, rear_table, mp); s != Status::ok)
    return fail("pipeline: " + std::string(to_string(s)));
  auto rays = std::make_unique<Rays>();
  beeline::RayParams rayp;
  rayp.psi_min_deg = rp.psi_min_deg;
  rayp.psi_max_deg = rp.psi_max_deg;
  rayp.r_max = rp.r_max;
  if (Status s = beeline::generate_ray_table(rayp, *rays); s != Status::ok) return fail("rays: " + std::string(to_string(s)));
  beeline::Ranging<double> rng;
  if (Status s = beeline::make_ranging(baseline_m, remap_h, rp.r_max, rng); s != Status::ok)
    return fail("ranging: " + std::string(to_string(s)));

  // ---- the controller
  beeline::FlightControlConfig<double> cc;
  cc.control_period_s = 1.0 / o.cam.fps;  // no IMU port yet: everything at the camera rate
  cc.vision_period_s = cc.control_period_s;
  cc.vision_timeout_s = o.watchdog_s;
  // The application's hold is the servos': a fault ends the engagement at
  // once, the servos keep their last pulse, and their watchdog ends the hold.
  cc.rate_hold_s = 0.0;
  cc.imu_hold_s = 0.0;
  cc.guidance.height_setpoint_m = o.height_setpoint_m;
  if (o.layout == "collapsed") cc.layout = beeline::ControlLayout::collapsed;
  else if (o.layout != "cascade") return fail("--layout must be cascade or collapsed");
  beeline::FlightController<double> controller;
  if (Status s = controller.configure(cc); s != Status::ok) return fail("controller: " + std::string(to_string(s)));
  const double max_defl = o.max_deflection_deg * deg;
  constexpr double max_rate = 2.0;  // rad/s, the finite-difference rates' clamp

  // ---- the log (before the servos: an unwritable log must not leave them armed)
  FlightLog log;
  if (std::string e = log.open(o.log, o.log_sync); !e.empty()) return fail(e);
  if (std::string e = log.write_line("step,frame,t_s,mode,frame_ok,fit_status,fault,fault_camera,imu,control,roll_deg,"
                                     "pitch_deg,height_m,clearance_m,offset_m,skew_us,aileron_cmd,elevator_cmd,"
                                     "aileron_us,elevator_us,aileron_state,elevator_state,pipeline_ms\n");
      !e.empty())
    return fail(e);

  // ---- the cameras (after everything that can fail cheaply)
  if (!replay) {
    CameraOptions co = o.cam;
    co.stale_s = o.watchdog_s;
    std::string e;
    source = open_cameras(co, e);
    if (!source) return fail(e);
  }

  // ---- the servos
  beeline::ports::ServoConfig sc[2];
  const char* names[2] = {"aileron", "elevator"};
  const int channels[2] = {o.aileron_channel, o.elevator_channel};
  const bool reversed[2] = {o.reverse_aileron, o.reverse_elevator};
  const int trims[2] = {o.aileron_trim_us, o.elevator_trim_us};
  // --pwm-trace: every sysfs write with the frame time it was made at.
  double trace_t = 0.0;
  std::FILE* trace = o.pwm_trace.empty() ? nullptr : std::fopen(o.pwm_trace.c_str(), "w");
  if (!o.pwm_trace.empty() && !trace) return fail(o.pwm_trace + ": cannot write the PWM trace");
  beeline::ports::PwmWriteObserver observer;
  if (trace)
    observer = [&trace_t, trace](const std::string& path, const std::string& value) {
      std::fprintf(trace, "%.4f %s %s\n", trace_t, path.c_str(), value.c_str());
      std::fflush(trace);
    };
  beeline::ports::ServoOutput servo[2];  // after the observer's state: destroyed (and stopped) first
  for (int i = 0; i < 2; ++i) {
    sc[i].name = names[i];
    sc[i].chip = o.pwm_chip;
    sc[i].channel = channels[i];
    sc[i].reversed = reversed[i];
    sc[i].trim_us = trims[i];
    sc[i].min_us = o.min_us;
    sc[i].max_us = o.max_us;
    sc[i].neutral_us = o.neutral_us;
    sc[i].period_us = o.period_us;
    sc[i].watchdog_us = static_cast<std::int64_t>(std::llround(o.watchdog_s * 1e6));
    if (beeline::ports::PwmStatus s = servo[i].open(sc[i], o.pwm_root, observer); s != beeline::ports::PwmStatus::ok) {
      for (int j = 0; j < i; ++j) servo[j].stop();
      if (trace) std::fclose(trace);
      return fail("PWM: " + servo[i].last_error());
    }
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // ---- the loop
  bool engaged = false;
  double cmd[2] = {0.0, 0.0};  // the last normalised commands written
  double prev_t = NAN, prev_roll = NAN, prev_pitch = NAN;
  long frames = 0, fitted = 0, failsafes = 0, faults = 0, step = 0;
  int rc = 0;
  beeline::ControlMode control_mode = beeline::ControlMode::disengaged;
  FrameInput in;
  for (;; ++step) {
    if (g_stop) break;
    const SourceResult r = source->next(in);
    if (r == SourceResult::end) break;
    if (r == SourceResult::lost) {
      std::fprintf(stderr, "beeline-flight: %s: failsafe (servos neutral, then off)\n", source->error().c_str());
      rc = exit_lost;
      break;
    }
    const auto now = std::chrono::microseconds(std::llround(in.t_s * 1e6));
    trace_t = in.t_s;
    // The pilot's switch and sticks.
    PilotInput pilot;
    pilot.mode = o.mode;
    if (!o.mode_file.empty()) pilot = read_mode_file(o.mode_file);
    if (!in.mode.empty()) pilot.mode = in.mode;
    if (in.has_manual) {
      pilot.aileron = in.manual_aileron;
      pilot.elevator = in.manual_elevator;
    }
    // The estimate: the frame checks around the pipeline, then the fit.
    Estimate est;
    if (in.have_frame) {
      ++frames;
      const auto t0 = std::chrono::steady_clock::now();
      const beeline::FramePair pair{in.front, in.rear, in.has_timestamps, in.front_timestamp_ns, in.rear_timestamp_ns};
      beeline::FrameHealth health;
      const Status ps = pipeline->process(pair, checks, health);
      est.status = "skipped";
      beeline::RansacResult<double> rr;
      Status fs = Status::ok;
      if (ps == Status::ok && health.ok()) {
        const beeline::ImageView<const beeline::disparity_q4> disp = pipeline->disparity();
        beeline::RansacParams rps;
        rps.seed = static_cast<std::uint64_t>(in.index) * 7919ull + 1;
        fs = beeline::fit_plane_ransac(disp, *rays, rng.k_m_px, rps, rr);
        est.status = fs == Status::ok ? "ok" : to_string(fs);
        beeline::Clearance<double> cyl;
        if (beeline::cylinder_clearance(disp, rng, cyl) == Status::ok) {
          est.clearance_valid = cyl.valid;
          est.clearance = cyl.valid ? cyl.radius_m : (cyl.clear_to_infinity ? INFINITY : NAN);
        }
        beeline::Balance<double> bal;
        if (beeline::gorge_balance(disp, *rays, rng, bal) == Status::ok && bal.valid) {
          est.balance_valid = true;
          est.offset = bal.offset_m;
        }
      } else if (ps != Status::ok) {
        est.status = to_string(ps);
      }
      const beeline::StateEstimate<double> se = beeline::make_estimate(health, fs, rr, in.front_timestamp_ns);
      est.valid = se.valid;
      est.fault = se.fault;
      est.camera = se.camera;
      est.roll = se.roll_rad;  // NaN unless valid: never the previous frame's
      est.pitch = se.pitch_rad;
      est.height = se.height_m;
      if (est.valid) ++fitted;
      est.pipeline_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    if (!est.valid) ++faults;
    // The rates: the replay's IMU columns (checked), else the vision
    // estimate's finite difference (no IMU port yet), usable only with a valid estimate.
    beeline::ControlInputs<double> ci;
    ci.vision_fresh = est.valid;
    ci.vision_valid = est.valid;
    ci.roll_rad = est.roll;
    ci.pitch_rad = est.pitch;
    ci.height_m = est.height;
    ci.guidance.clearance_valid = est.clearance_valid;
    ci.guidance.cylinder_radius_m = est.clearance;
    ci.guidance.balance_valid = est.balance_valid;
    ci.guidance.gorge_offset_m = est.offset;
    const char* imu_name = "vision";  // the log's imu column
    if (in.has_rates) {
      beeline::ImuMeasurement<double> m;
      m.gyro_rad_s[0] = in.p_rad_s;
      m.gyro_rad_s[1] = in.q_rad_s;
      const beeline::Fault imu_fault = beeline::check_imu(m);
      imu_name = to_string(imu_fault);
      ci.imu_valid = imu_fault == beeline::Fault::none;
      ci.roll_rate_rad_s = in.p_rad_s;
      ci.pitch_rate_rad_s = in.q_rad_s;
    } else {
      ci.imu_valid = est.valid;
      if (est.valid && std::isfinite(prev_roll) && in.t_s > prev_t) {
        // Clamped to what the airframe can do: a jump between two estimates
        // (a mismatch, a gap) must not read as a violent rate.
        ci.roll_rate_rad_s = std::clamp((est.roll - prev_roll) / (in.t_s - prev_t), -max_rate, max_rate);
        ci.pitch_rate_rad_s = std::clamp((est.pitch - prev_pitch) / (in.t_s - prev_t), -max_rate, max_rate);
      }
    }
    if (est.valid) {
      prev_t = in.t_s;
      prev_roll = est.roll;
      prev_pitch = est.pitch;
    }
    // Manual: the pilot's sticks go straight through. Auto: the controller,
    // engaged bumplessly from the surfaces as they are (the pulse held
    // through a fault, or neutral after a failsafe). A fault in the estimate
    // or the IMU hands the controller back at once: no command is written,
    // the servos hold, and the watchdog takes them to neutral and off once
    // the last command is older than --watchdog-s.
    bool write = false;
    double next_cmd[2] = {cmd[0], cmd[1]};
    if (pilot.mode == "manual") {
      if (engaged) controller.disengage();
      engaged = false;
      control_mode = beeline::ControlMode::disengaged;
      next_cmd[0] = pilot.aileron;
      next_cmd[1] = pilot.elevator;
      write = true;
    } else {
      const bool failsafed = servo[0].state() == beeline::ports::ServoOutput::State::failsafe ||
                             servo[1].state() == beeline::ports::ServoOutput::State::failsafe;
      if ((!engaged || failsafed) && est.valid && ci.imu_valid) {
        const double a0 = failsafed ? 0.0 : cmd[0] * max_defl, e0 = failsafed ? 0.0 : cmd[1] * max_defl;
        engaged = controller.engage(ci, a0, e0) == Status::ok;
      }
      if (engaged) {
        const beeline::ControlOutputs<double>& out = controller.update(ci);
        control_mode = out.mode;
        if (out.mode == beeline::ControlMode::tracking) {
          next_cmd[0] = std::clamp(out.aileron_rad / max_defl, -1.0, 1.0);
          next_cmd[1] = std::clamp(out.elevator_rad / max_defl, -1.0, 1.0);
          write = true;
        } else {
          engaged = false;  // handed back
        }
      } else if (control_mode != beeline::ControlMode::handed_back) {
        control_mode = beeline::ControlMode::disengaged;
      }
    }
    for (int i = 0; i < 2; ++i) {
      if (write) {
        if (beeline::ports::PwmStatus s = servo[i].command(next_cmd[i], now); s != beeline::ports::PwmStatus::ok) {
          std::fprintf(stderr, "beeline-flight: PWM: %s\n", servo[i].last_error().c_str());
          rc = exit_error;
        }
        cmd[i] = next_cmd[i];
      }
      const long trips = servo[i].watchdog_trips();
      servo[i].tick(now);
      failsafes += servo[i].watchdog_trips() - trips;
    }
    source->release();
    const std::string row =
        std::to_string(step) + "," + std::to_string(in.index) + "," + num(in.t_s, "%.4f") + "," + pilot.mode + "," +
        (in.have_frame ? "1" : "0") + "," + est.status + "," + to_string(est.fault) + "," + to_string(est.camera) +
        "," + imu_name + "," + to_string(control_mode) + "," + num(est.roll / deg) + "," + num(est.pitch / deg) +
        "," + num(est.height) + "," + num(est.clearance) + "," + num(est.offset) + "," + num(in.skew_us, "%.1f") +
        "," + num(cmd[0], "%.4f") + "," + num(cmd[1], "%.4f") + "," +
        num(static_cast<double>(servo[0].duty_ns()) / 1000.0, "%.1f") + "," +
        num(static_cast<double>(servo[1].duty_ns()) / 1000.0, "%.1f") + "," + state_name(servo[0].state()) + "," +
        state_name(servo[1].state()) + "," + num(est.pipeline_ms, "%.2f") + "\n";
    // One write per line, synced (--log-sync): a crash loses at most the step in progress.
    if (std::string e = log.write_line(row); !e.empty()) {
      std::fprintf(stderr, "beeline-flight: log: %s\n", e.c_str());
      rc = exit_error;
    }
    if (rc == exit_error) break;
  }
  for (auto& s : servo)
    if (s.stop() != beeline::ports::PwmStatus::ok) {
      std::fprintf(stderr, "beeline-flight: PWM at stop: %s\n", s.last_error().c_str());
      if (rc == 0) rc = exit_error;
    }
  log.close();
  if (trace) std::fclose(trace);
  std::fprintf(stderr, "beeline-flight: %ld steps, %ld frames, %ld fitted, %ld without an estimate, %ld watchdog failsafe(s)%s%s; log %s\n",
               step, frames, fitted, faults, failsafes, source->summary().empty() ? "" : "; ", source->summary().c_str(),
               o.log.c_str());
  return rc;
}

}  // namespace
}  // namespace beeline_flight

int main(int argc, char** argv) {
  beeline_flight::Options o;
  CLI::App app{"beeline-flight: two coaxial cameras (or --replay DIR) -> pipeline -> controller -> servos on sysfs PWM"};
  app.add_option("--replay", o.replay, "Replay frame pairs from DIR instead of the cameras (front_NNNN/rear_NNNN .pgm|.png, optional replay.csv)");
  app.add_option("--rig", o.rig, "Rig file (Kalibr camchain + beeline section); default: equidistant fisheye of the frame size, 0.2 m, r_max --r-max");
  app.add_option("--r-max", o.r_max, "Remap forward ratio of the default rig")->capture_default_str();
  app.add_option("--pwm-root", o.pwm_root, "sysfs PWM root")->capture_default_str();
  app.add_option("--pwm-chip", o.pwm_chip, "pwmchip number")->capture_default_str();
  app.add_option("--aileron-channel", o.aileron_channel, "PWM channel of the aileron servo")->capture_default_str();
  app.add_option("--elevator-channel", o.elevator_channel, "PWM channel of the elevator servo")->capture_default_str();
  app.add_flag("--reverse-aileron", o.reverse_aileron, "Reverse the aileron servo");
  app.add_flag("--reverse-elevator", o.reverse_elevator, "Reverse the elevator servo");
  app.add_option("--aileron-trim-us", o.aileron_trim_us, "Aileron trim, us")->capture_default_str();
  app.add_option("--elevator-trim-us", o.elevator_trim_us, "Elevator trim, us")->capture_default_str();
  app.add_option("--min-us", o.min_us, "Servo pulse at command -1")->capture_default_str();
  app.add_option("--max-us", o.max_us, "Servo pulse at command +1")->capture_default_str();
  app.add_option("--neutral-us", o.neutral_us, "Servo pulse at command 0")->capture_default_str();
  app.add_option("--period-us", o.period_us, "PWM period (20000: 50 Hz)")->capture_default_str();
  app.add_option("--watchdog-s", o.watchdog_s, "Failsafe when no command for this long (stale frames)")->capture_default_str();
  app.add_option("--max-deflection-deg", o.max_deflection_deg, "Surface deflection at a servo command of +-1")->capture_default_str();
  app.add_option("--height-m", o.height_setpoint_m, "Height setpoint above the ground plane")->capture_default_str();
  app.add_option("--layout", o.layout, "Controller: cascade or collapsed (chapter Fig. 12)")->capture_default_str();
  app.add_option("--mode", o.mode, "Initial mode: manual or auto (replay.csv's mode column and --mode-file override it)")->capture_default_str();
  app.add_option("--mode-file", o.mode_file, "File read every frame: 'manual|auto [aileron elevator]'");
  app.add_option("--pwm-trace", o.pwm_trace, "Write every sysfs PWM write to FILE ('t_s path value' lines)");
  app.add_option("--log", o.log, "CSV log, one row per time step, written per step")->capture_default_str();
  app.add_option("--log-sync", o.log_sync, "fdatasync the log after every row (a power loss loses at most one)")
      ->capture_default_str();
  double max_gain_ratio = 1.25, min_valid_share = 0.02;
  app.add_option("--max-gain-ratio", max_gain_ratio, "Frame check: the brighter camera's mean level over the darker's")
      ->capture_default_str();
  app.add_option("--min-valid-share", min_valid_share, "Frame check: valid disparities over the matchable pixels, at least")
      ->capture_default_str();
  app.add_option("--front", o.cam.front, "Front camera: libcamera id or index")->capture_default_str();
  app.add_option("--rear", o.cam.rear, "Rear camera: libcamera id or index")->capture_default_str();
  app.add_option("--width", o.cam.width, "Camera frame width")->capture_default_str();
  app.add_option("--height", o.cam.height, "Camera frame height")->capture_default_str();
  app.add_option("--fps", o.cam.fps, "Camera frame rate (replay: the rate without a t_s column)")->capture_default_str();
  app.add_option("--tolerance-us", o.cam.tolerance_us, "Pairing tolerance on the sensor timestamps")->capture_default_str();
  app.add_option("--lost-s", o.cam.lost_s, "No pair for this long: the cameras are lost (exit 3)")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "beeline-flight: error: %s\n", e.what());
    return beeline_flight::exit_error;
  }
  if (!(max_gain_ratio >= 1.0 && max_gain_ratio <= 100.0) || !(min_valid_share >= 0.0 && min_valid_share <= 1.0)) {
    std::fprintf(stderr, "beeline-flight: error: --max-gain-ratio must be 1 to 100 and --min-valid-share 0 to 1\n");
    return beeline_flight::exit_error;
  }
  o.checks.max_gain_percent = static_cast<int>(std::lround(max_gain_ratio * 100.0));
  o.checks.min_valid_permille = static_cast<int>(std::lround(min_valid_share * 1000.0));
  return beeline_flight::run(o);
}
