// `beeline demo`: see cmd_demo.hpp.
//
// The world: sim/scene.hpp's TerrainScene (three rolling waves of 1.5 m, a
// 4 m ridge across the track, gorge walls 24 m apart over the last part of
// the track), its elevation cached on a 0.5 m grid for the ray march.
// The rig: sim/render.hpp's default_rig at the chosen raw size (640 x 480 by
// default: the equidistant fisheye with f = 300 px x 480 / 960 = 150 px),
// 200 mm baseline, no supersampling, 2 grey levels of sensor noise, rendered
// on 2 threads. By default the loop is closed: sim/closed_loop.hpp's fly
// flies sim/aircraft.hpp's trainer from 14 m with control/flight_control.hpp
// (cascade, setpoint 10 m), which sees each frame's estimate one frame late.
// The phases, by time:
//   run-in        0 .. 15 %   the descent from 14 m to 10 m
//   terrain       15 .. 50 %  10 m above the ground over the hills and the ridge
//                             (flights of 6 s or more; shorter ones: hills only)
//   banked turn   50 .. 70 %  an S: roll setpoint 25 deg right, then left
//   gorge         70 .. 100 % between the walls, with the guidance's gorge centring
// The renderer has no yaw: it looks along +x whatever the heading. Outside
// the turn and the gorge, a stand-in for the autopilot's navigation holds the
// track on the simulator's heading and cross-track position (the vision
// system gives no heading). --scripted flies the former scripted path
// instead, a smooth function of time at 15 m/s along x: the descent, pitch
// following half the slope, roll to 25 deg and back drifting 5 m right, then
// back to the centreline, with a 1.5 deg, 0.6 Hz roll wobble and a 1 deg,
// 0.4 Hz pitch wobble.
// The embedded pipeline, per frame (timed, apart from rendering): remap,
// Scharr and bidirectional SAD (Pipeline<200, 288, 16>), fit_plane_ransac
// (seeded per frame, threshold 0.4 px) on the near field (rows with r < 1:
// at 640 x 480 the rows beyond sample the fisheye at under 0.4 raw px per
// row, and their disparities are 3 to 6 times noisier), cylinder_clearance
// and gorge_balance on the whole map. The truth, per frame: render_truth's
// exact disparity-space fit of the local ground over the same rows (what
// perfect disparities give; over hills this is the ground the rig sees, not
// the horizontal), and the clearance and balance of the quantised exact
// disparities.
#include "cli_common.hpp"
#include "cmd_demo.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/io/atomic_file.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/pipeline.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/closed_loop.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

extern char** environ;

namespace beeline_cli {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;
constexpr int remap_w = 200, remap_h = 288;  // chapter Table 1
using Config = beeline::PipelineConfig<remap_w, remap_h, 16>;
using Rays = beeline::RayTable<remap_w, remap_h>;

struct DemoArgs {
  std::string out = "demo-out";
  double seconds = 10.0;
  double rate_hz = 30.0;
  int raw_width = 640;
  int raw_height = 480;
  unsigned long long seed = 1;
  int threads = 2;
  double noise = 2.0;
  double r_max = 1.5;
  int texture = 400;
  int uniqueness = 0;
  double fit_r_max = 1.0;
  double ransac_threshold_px = 0.4;
  bool scripted = false;
};

DemoArgs& args() {
  static DemoArgs a;
  return a;
}


// ---- the scripted flight

constexpr double speed_mps = 15.0;
enum Phase : int { run_in = 0, terrain = 1, turn = 2, gorge = 3 };
const char* const phase_names[] = {"run-in", "terrain", "turn", "gorge"};
constexpr double phase_start[] = {0.0, 0.15, 0.50, 0.70, 1.0};

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

struct Flight {
  double duration = 1.0;
  double length() const { return speed_mps * duration; }
  Phase phase(double t) const {
    const double s = t / duration;
    int p = 0;
    while (p < 3 && s >= phase_start[p + 1]) ++p;
    return static_cast<Phase>(p);
  }
  // Fraction of the way through phase p at time t, 0..1.
  double within(double t, int p) const {
    const double s = t / duration;
    return std::clamp((s - phase_start[p]) / (phase_start[p + 1] - phase_start[p]), 0.0, 1.0);
  }
  beeline::sim::RenderPose pose(const beeline::sim::TerrainScene& scene, double t) const {
    beeline::sim::RenderPose p;
    p.x_m = speed_mps * t;
    // Lateral: 5 m right during the turn, back to the centre in the gorge.
    p.y_m = 5.0 * smoothstep(within(t, turn)) * (1.0 - smoothstep(within(t, gorge) * 1.4));
    p.height_m = 10.0 + 4.0 * (1.0 - smoothstep(within(t, run_in))) + 0.3 * std::sin(2.0 * pi * 0.25 * t);
    const double bank = std::sin(pi * within(t, turn));
    p.roll_rad = (25.0 * bank * bank + 1.5 * std::sin(2.0 * pi * 0.6 * t)) * deg;
    double ex = 0, ey = 0;
    scene.gradient(p.x_m, p.y_m, ex, ey);
    p.pitch_rad = 2.0 * deg + 0.5 * std::atan(ex) + 1.0 * deg * std::sin(2.0 * pi * 0.4 * t + 1.0);
    return p;
  }
};

beeline::sim::TerrainParams world(const Flight& f, std::uint64_t seed) {
  beeline::sim::TerrainParams tp;
  tp.seed = seed;
  // The ridge (15 m wide) mid terrain following when that phase is long
  // enough for its flanks (flights of 6 s or more), else off the track.
  tp.ridge_x_m = f.duration >= 6.0 ? speed_mps * f.duration * 0.33 : -200.0;
  tp.ridge_width_m = 15.0;
  tp.gorge = true;
  tp.gorge_half_width_m = 12.0;
  tp.gorge_x_start_m = speed_mps * f.duration * phase_start[gorge] - 5.0;
  tp.gorge_x_end_m = speed_mps * f.duration + 60.0;
  tp.max_range_m = 300.0;  // beyond: black (the disparity there is below 0.06 px)
  return tp;
}

// ---- per-frame record

struct Row {
  double t = 0;
  int phase = 0;
  beeline::sim::RenderPose pose;
  beeline::sim::LocalPlane truth;
  double true_clear = NAN, est_clear = NAN;     // cylinder radius, m (inf: clear)
  double true_offset = NAN, est_offset = NAN;   // gorge balance offset, m (NaN: no balance)
  bool ok = false;
  const char* status = "";
  double roll = NAN, pitch = NAN, height = NAN;  // estimate (rad, m)
  long points = 0, inliers = 0, valid = 0;
  double render_ms = 0, truth_ms = 0, match_ms = 0, fit_ms = 0;
  // Closed loop: the aircraft and the controller at exposure (NaN when scripted).
  double aileron = NAN, elevator = NAN, heading = NAN, airspeed = NAN, height_setpoint = NAN;
};

const char* status_name(beeline::Status s) {
  using beeline::Status;
  switch (s) {
    case Status::ok: return "ok";
    case Status::too_few_points: return "too_few_points";
    case Status::degenerate_support: return "degenerate_support";
    case Status::plane_at_infinity: return "plane_at_infinity";
    case Status::no_solution: return "no_solution";
    default: return "error";
  }
}

std::string num(double v, const char* fmt = "%.5g") {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// ---- statistics

struct Stat {
  double sum = 0, sum2 = 0, max_abs = 0;
  long n = 0;
  void add(double e) {
    if (!std::isfinite(e)) return;
    sum += e;
    sum2 += e * e;
    max_abs = std::max(max_abs, std::fabs(e));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum2 / static_cast<double>(n)) : NAN; }
  double bias() const { return n ? sum / static_cast<double>(n) : NAN; }
};

// ---- the overlay (Fig. 8): remapped grey image | the same with disparity colours

void colour(double s, std::uint8_t rgb[3]) {  // 0..1, blue -> cyan -> yellow -> red
  s = std::clamp(s, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::fabs(4.0 * s - 3.0), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::fabs(4.0 * s - 2.0), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::fabs(4.0 * s - 1.0), 0.0, 1.0);
  rgb[0] = static_cast<std::uint8_t>(255.0 * r);
  rgb[1] = static_cast<std::uint8_t>(255.0 * g);
  rgb[2] = static_cast<std::uint8_t>(255.0 * b);
}

std::vector<std::uint8_t> overlay_rgb(const std::vector<std::uint8_t>& grey, const std::vector<beeline::disparity_q4>& disp,
                                      int scale, double d_max_px, int& out_w, int& out_h) {
  const int gap = 8;
  out_w = 2 * remap_w * scale + gap;
  out_h = remap_h * scale;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(out_w) * static_cast<std::size_t>(out_h) * 3, 255);
  for (int y = 0; y < out_h; ++y)
    for (int x = 0; x < remap_w * scale; ++x) {
      const std::size_t i = static_cast<std::size_t>(y / scale) * remap_w + static_cast<std::size_t>(x / scale);
      const std::uint8_t g = grey[i];
      std::uint8_t* left = &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(out_w) + static_cast<std::size_t>(x)) * 3];
      left[0] = left[1] = left[2] = g;
      std::uint8_t* right = left + static_cast<std::size_t>(remap_w * scale + gap) * 3;
      const beeline::disparity_q4 d = disp[i];
      if (d < 0) {
        right[0] = right[1] = right[2] = static_cast<std::uint8_t>(g / 2);
        continue;
      }
      std::uint8_t c[3];
      colour(d / 16.0 / d_max_px, c);
      for (int k = 0; k < 3; ++k) right[k] = static_cast<std::uint8_t>((g * 2 + c[k] * 3) / 5);
    }
  // A colour bar along the bottom of the right panel: 0 .. d_max px.
  const int x0 = remap_w * scale + gap;
  for (int y = out_h - 10; y < out_h; ++y)
    for (int x = 0; x < remap_w * scale; ++x) {
      std::uint8_t c[3];
      colour(static_cast<double>(x) / (remap_w * scale - 1), c);
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(out_w) + static_cast<std::size_t>(x0 + x)) * 3];
      for (int k = 0; k < 3; ++k) p[k] = c[k];
    }
  return rgb;
}

// ---- gnuplot

std::string gnuplot_script(const std::string& dir, double d_max_clear, const std::string& title) {
  const std::string csv = dir + "/demo.csv";
  std::string s;
  s += "# Generated by beeline demo: estimate against truth over time.\n";
  s += "set datafile separator ','\nset key autotitle columnhead\n";
  s += "set terminal pngcairo size 1100,900 font 'sans,10'\n";
  s += "set output '" + dir + "/attitude_height.png.tmp'\n";
  s += "set multiplot layout 3,1 title '" + title + "'\n";
  s += "set grid\nset key top left horizontal\nset xlabel 'time (s)'\n";
  s += "set ylabel 'roll (deg)'\nplot '" + csv +
       "' using 2:9 with lines lw 2 lc rgb 'black' title 'truth (local ground)', '' using 2:12 with points pt 7 ps 0.4 lc "
       "rgb 'red' title 'estimate', '' using 2:6 with lines dt 2 lc rgb 'gray50' title 'pose (to horizontal)'\n";
  s += "set ylabel 'pitch (deg)'\nplot '" + csv +
       "' using 2:10 with lines lw 2 lc rgb 'black' title 'truth (local ground)', '' using 2:13 with points pt 7 ps 0.4 lc "
       "rgb 'red' title 'estimate', '' using 2:7 with lines dt 2 lc rgb 'gray50' title 'pose (to horizontal)'\n";
  s += "set ylabel 'height (m)'\nplot '" + csv +
       "' using 2:11 with lines lw 2 lc rgb 'black' title 'truth', '' using 2:14 with points pt 7 ps 0.4 lc rgb 'red' "
       "title 'estimate'\n";
  s += "unset multiplot\nset output\n";
  s += "set terminal pngcairo size 1100,650 font 'sans,10'\n";
  s += "set output '" + dir + "/clearance.png.tmp'\n";
  s += "set multiplot layout 2,1 title '" + title + "'\n";
  s += "set ylabel 'cylinder radius (m)'\nset yrange [0:" + num(d_max_clear) + "]\n";
  s += "plot '" + csv + "' using 2:15 with lines lw 2 lc rgb 'black' title 'truth', '' using 2:16 with points pt 7 ps 0.4 lc "
       "rgb 'red' title 'estimate'\n";
  s += "set ylabel 'gorge offset (m, + right)'\nset autoscale y\n";
  s += "plot '" + csv + "' using 2:17 with lines lw 2 lc rgb 'black' title 'truth', '' using 2:18 with points pt 7 ps 0.4 lc "
       "rgb 'red' title 'estimate'\n";
  s += "unset multiplot\nset output\n";
  return s;
}

// Runs gnuplot SCRIPT as a child process; "" on success, else a reason.
std::string run_gnuplot(const std::string& script) {
  pid_t pid = 0;
  std::string prog = "gnuplot";
  std::vector<char*> argv{prog.data(), const_cast<char*>(script.c_str()), nullptr};
  const int rc = posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv.data(), environ);
  if (rc != 0) return "gnuplot not found (install gnuplot-nox: sh cmake/bootstrap.sh)";
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return "gnuplot: wait failed";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) return "gnuplot not found (install gnuplot-nox: sh cmake/bootstrap.sh)";
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed on " + script;
  return "";
}

}  // namespace

void add_demo(CLI::App& app) {
  DemoArgs& o = args();
  CLI::App* d = app.add_subcommand(
      "demo",
      "Fly the synthetic world (run-in, terrain following at 10 m, banked turn, gorge) in closed loop with the "
      "flight controller, the embedded pipeline on every frame as its input; writes DIR/demo.csv, "
      "DIR/attitude_height.png, DIR/clearance.png, DIR/disparity_overlay.png, DIR/summary.md (also printed)");
  d->add_option("-o,--output", o.out, "Output folder (created)")->capture_default_str();
  d->add_option("--seconds", o.seconds, "Flight time, s (0.1 to 600)")->capture_default_str();
  d->add_option("--rate", o.rate_hz, "Camera rate, Hz (1 to 240)")->capture_default_str();
  d->add_option("--raw-width", o.raw_width, "Raw fisheye frame width, px (160 to 2560)")->capture_default_str();
  d->add_option("--raw-height", o.raw_height, "Raw fisheye frame height, px (120 to 1920); f = 300 px x height / 960")
      ->capture_default_str();
  d->add_option("--seed", o.seed, "World (terrain and texture), noise and RANSAC seed, 0 to 2^64 - 1")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  d->add_option("--threads", o.threads, "Rendering threads (1 to 64)")->capture_default_str();
  d->add_option("--noise", o.noise, "Sensor noise, grey levels (0 to 50)")->capture_default_str();
  d->add_option("--r-max", o.r_max, "Forward viewing factor of the remap, 0.5 to 7")->capture_default_str();
  d->add_option("--texture", o.texture, "SAD texture threshold (0: off)")->capture_default_str();
  d->add_option("--uniqueness", o.uniqueness, "SAD uniqueness ratio, percent (0: off)")->capture_default_str();
  d->add_option("--fit-r-max", o.fit_r_max,
                "The plane fit uses the rows with r below this (the near field), 0.1 to --r-max; the truth's fit the same")
      ->capture_default_str();
  d->add_option("--ransac-threshold", o.ransac_threshold_px, "RANSAC inlier threshold, px (0.05 to 4)")
      ->capture_default_str();
  d->add_flag("--scripted", o.scripted,
              "Fly the scripted path (the poses a smooth function of time) instead of closing the loop through the "
              "flight controller");
}

int run_demo() {
  using beeline::Status;
  using beeline::to_string;
  namespace sim = beeline::sim;
  const DemoArgs& o = args();
  if (!std::isfinite(o.seconds) || o.seconds < 0.1 || o.seconds > 600.0)
    return fail("--seconds " + num(o.seconds) + ": must be 0.1 to 600");
  if (!std::isfinite(o.rate_hz) || o.rate_hz < 1.0 || o.rate_hz > 240.0)
    return fail("--rate " + num(o.rate_hz) + ": must be 1 to 240 Hz");
  if (o.raw_width < 160 || o.raw_width > 2560) return fail("--raw-width " + std::to_string(o.raw_width) + ": must be 160 to 2560");
  if (o.raw_height < 120 || o.raw_height > 1920)
    return fail("--raw-height " + std::to_string(o.raw_height) + ": must be 120 to 1920");
  if (o.threads < 1 || o.threads > 64) return fail("--threads " + std::to_string(o.threads) + ": must be 1 to 64");
  if (!std::isfinite(o.noise) || o.noise < 0.0 || o.noise > 50.0) return fail("--noise " + num(o.noise) + ": must be 0 to 50");
  if (!std::isfinite(o.r_max) || o.r_max < 0.5 || o.r_max > 7.0) return fail("--r-max " + num(o.r_max) + ": must be 0.5 to 7");
  if (o.texture < 0 || o.texture > 100000) return fail("--texture " + std::to_string(o.texture) + ": must be 0 to 100000");
  if (o.uniqueness < 0 || o.uniqueness > 100) return fail("--uniqueness " + std::to_string(o.uniqueness) + ": must be 0 to 100");
  if (!std::isfinite(o.fit_r_max) || o.fit_r_max < 0.1 || o.fit_r_max > o.r_max)
    return fail("--fit-r-max " + num(o.fit_r_max) + ": must be 0.1 to --r-max (" + num(o.r_max) + ")");
  if (!std::isfinite(o.ransac_threshold_px) || o.ransac_threshold_px < 0.05 || o.ransac_threshold_px > 4.0)
    return fail("--ransac-threshold " + num(o.ransac_threshold_px) + ": must be 0.05 to 4");
  // Row k looks at r_k = r_max (k + 1/2) / H: the fit takes the rows with r_k < fit_r_max.
  const int fit_rows = sim::near_field_rows(o.fit_r_max, o.r_max, remap_h);
  const long frames = std::max(1L, std::lround(o.seconds * o.rate_hz));
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out)) return fail(o.out + ": cannot create the output folder" + (ec ? " (" + ec.message() + ")" : ""));

  const auto t_start = std::chrono::steady_clock::now();
  // ---- the rig, the tables, the pipeline
  const sim::RenderRig rig = sim::default_rig(o.raw_width, o.raw_height, 0.2);
  beeline::RemapParams rp;  // Table 1: 200 x 288, psi -100 .. 100 deg
  rp.r_max = o.r_max;
  std::size_t taps = 0;
  if (Status s = beeline::remap_table_tap_count(rig.front, rp, taps); s != Status::ok)
    return fail("remap table: " + std::string(to_string(s)));
  std::vector<std::uint8_t> codes(static_cast<std::size_t>(remap_w * remap_h)), rear_codes(codes.size());
  std::vector<std::uint32_t> starts(remap_h + 1), rear_starts(remap_h + 1);
  std::vector<beeline::RemapTap> tapv(taps), rear_tapv(taps);
  beeline::RemapTableView front_table, rear_table;
  if (Status s = beeline::generate_remap_table(rig.front, rp, {codes.data(), codes.size(), starts.data(), starts.size(), tapv.data(), tapv.size()}, front_table); s != Status::ok)
    return fail("front remap table: " + std::string(to_string(s)));
  if (Status s = beeline::generate_remap_table(rig.rear, rp, {rear_codes.data(), rear_codes.size(), rear_starts.data(), rear_starts.size(), rear_tapv.data(), rear_tapv.size()}, rear_table); s != Status::ok)
    return fail("rear remap table: " + std::string(to_string(s)));
  auto pipeline = std::make_unique<beeline::Pipeline<Config>>();
  beeline::MatchParams mp;  // 9 x 9 window, 16 disparities, bidirectional check
  mp.texture_threshold = o.texture;
  mp.uniqueness_percent = o.uniqueness;
  if (Status s = pipeline->configure(front_table, rear_table, mp); s != Status::ok)
    return fail("pipeline: " + std::string(to_string(s)));
  auto rays = std::make_unique<Rays>();
  beeline::RayParams rayp;
  rayp.r_max = o.r_max;
  if (Status s = beeline::generate_ray_table(rayp, *rays); s != Status::ok) return fail("rays: " + std::string(to_string(s)));
  beeline::Ranging<double> rng;
  if (Status s = beeline::make_ranging(rig.baseline_m, remap_h, rp.r_max, rng); s != Status::ok)
    return fail("ranging: " + std::string(to_string(s)));

  // ---- the world and the renderer
  Flight flight;
  flight.duration = static_cast<double>(frames) / o.rate_hz;
  sim::TerrainScene scene(world(flight, o.seed));
  scene.cache_elevation(-200.0, flight.length() + 400.0, -250.0, 250.0, 0.5);
  const sim::StereoRenderer renderer(rig, 1);
  // Only the raw pixels a remap tap reads (and their bilinear neighbours)
  // are rendered: the rest of the fisheye frame never reaches the pipeline.
  const std::vector<std::uint8_t> mask = sim::remap_read_mask({&front_table, &rear_table}, o.raw_width, o.raw_height);
  long masked = 0;
  for (std::uint8_t m : mask) masked += m;
  sim::RenderOptions ro;
  ro.mask = mask.data();
  ro.noise_sigma = o.noise;
  ro.threads = o.threads;
  const double setup_ms = ms_since(t_start);

  std::vector<Row> rows(static_cast<std::size_t>(frames));
  std::vector<std::uint8_t> front, rear;
  std::vector<beeline::disparity_q4> truth_q4(static_cast<std::size_t>(remap_w * remap_h));
  std::vector<beeline::disparity_q4> near_field;
  const long overlay_frame = std::min(frames - 1, static_cast<long>(0.40 * static_cast<double>(frames)));
  std::vector<std::uint8_t> overlay_grey;
  std::vector<beeline::disparity_q4> overlay_disp;
  const bool tty = isatty(fileno(stderr)) != 0;
  const long every = std::max(1L, std::lround(o.rate_hz));
  // One frame at r.pose: render, the embedded pipeline (timed), the truth.
  // Returns an empty string, or what failed.
  const auto process = [&](long f, Row& r) -> std::string {
    ro.noise_seed = o.seed * 1000003ull + static_cast<std::uint64_t>(f);
    auto t0 = std::chrono::steady_clock::now();
    if (!renderer.render(scene, r.pose, ro, front, rear))
      return "frame " + std::to_string(f) + ": the pose (x " + num(r.pose.x_m) + " m, y " + num(r.pose.y_m) + " m, " +
             num(r.pose.height_m) + " m up) is not possible in the scene (in the ground or a wall)";
    r.render_ms = ms_since(t0);
    // The embedded pipeline (timed).
    t0 = std::chrono::steady_clock::now();
    const Status ps = pipeline->process({front.data(), o.raw_width, o.raw_height}, {rear.data(), o.raw_width, o.raw_height});
    r.match_ms = ms_since(t0);
    if (ps != Status::ok) return "frame " + std::to_string(f) + ": pipeline: " + std::string(to_string(ps));
    t0 = std::chrono::steady_clock::now();
    const beeline::ImageView<const beeline::disparity_q4> disp = pipeline->disparity();
    beeline::RansacParams rps;
    rps.seed = o.seed * 7919ull + static_cast<std::uint64_t>(f);
    rps.threshold_px = static_cast<float>(o.ransac_threshold_px);
    // The fit sees the near field only: the rows beyond are left invalid.
    beeline::RansacResult<double> rr;
    const Status fs = sim::fit_near_field(disp, fit_rows, *rays, rng.k_m_px, rps, near_field, rr);
    beeline::Clearance<double> cyl;
    const Status cs = beeline::cylinder_clearance(disp, rng, cyl);
    beeline::Balance<double> bal;
    const Status bs = beeline::gorge_balance(disp, *rays, rng, bal);
    r.fit_ms = ms_since(t0);
    r.ok = fs == Status::ok;
    r.status = status_name(fs);
    if (r.ok) {
      r.roll = rr.plane.roll_rad;
      r.pitch = rr.plane.pitch_rad;
      r.height = rr.plane.height_m;
    }
    r.points = rr.plane.points;
    r.inliers = rr.inliers;
    r.valid = rr.valid;
    if (cs == Status::ok) r.est_clear = cyl.valid ? cyl.radius_m : (cyl.clear_to_infinity ? INFINITY : NAN);
    if (bs == Status::ok && bal.valid) r.est_offset = bal.offset_m;
    if (f == overlay_frame) {
      overlay_grey.resize(static_cast<std::size_t>(remap_w * remap_h));
      overlay_disp.resize(overlay_grey.size());
      const beeline::ImageView<const std::uint8_t> g = pipeline->remapped_front();
      for (int k = 0; k < remap_h; ++k)
        for (int c = 0; c < remap_w; ++c) {
          const std::size_t i = static_cast<std::size_t>(k * remap_w + c);
          overlay_grey[i] = g(c, k);
          overlay_disp[i] = disp(c, k);
        }
    }
    // The truth (not timed as the pipeline: the simulator's).
    t0 = std::chrono::steady_clock::now();
    sim::TruthMaps truth;
    if (!sim::render_truth(scene, r.pose, rp, rig.baseline_m, truth, fit_rows)) return "frame " + std::to_string(f) + ": truth";
    r.truth = truth.fit_plane;
    const beeline::ImageView<beeline::disparity_q4> tq(truth_q4.data(), remap_w, remap_h);
    if (beeline::quantize_disparities({truth.disparity.data(), remap_w, remap_h}, tq) == Status::ok) {
      beeline::Clearance<double> tc;
      if (beeline::cylinder_clearance(beeline::ImageView<const beeline::disparity_q4>(tq), rng, tc) == Status::ok)
        r.true_clear = tc.valid ? tc.radius_m : (tc.clear_to_infinity ? INFINITY : NAN);
      beeline::Balance<double> tb;
      if (beeline::gorge_balance(beeline::ImageView<const beeline::disparity_q4>(tq), *rays, rng, tb) == Status::ok && tb.valid)
        r.true_offset = tb.offset_m;
    }
    r.truth_ms = ms_since(t0);
    // Progress.
    if (tty || (f + 1) % every == 0 || f + 1 == frames) {
      const double el = ms_since(t_start) / 1000.0;
      std::fprintf(stderr, "%sbeeline demo: frame %ld/%ld  t %5.2f s  %-7s  roll %6.1f/%6.1f  pitch %5.1f/%5.1f  h %5.2f/%5.2f m  %.1f s%s",
                   tty ? "\r" : "", f + 1, frames, r.t, phase_names[r.phase], r.roll / deg, r.truth.roll_rad / deg,
                   r.pitch / deg, r.truth.pitch_rad / deg, r.height, r.truth.height_m, el, tty ? "" : "\n");
      std::fflush(stderr);
    }
    return {};
  };

  sim::FlightResult loop;  // closed loop only
  long frames_done = 0;
  if (o.scripted) {
    for (long f = 0; f < frames; ++f) {
      Row& r = rows[static_cast<std::size_t>(f)];
      r.t = static_cast<double>(f) / o.rate_hz;
      r.phase = flight.phase(r.t);
      r.pose = flight.pose(scene, r.t);
      if (std::string e = process(f, r); !e.empty()) return fail(e);
      ++frames_done;
    }
  } else {
    // The loop closed through control/flight_control.hpp on sim/aircraft.hpp's
    // trainer (sim/closed_loop.hpp's fly): each frame's estimate arrives one
    // frame after exposure and the IMU carries it to the present.
    sim::FlightSetup fs;
    fs.camera_hz = o.rate_hz;
    fs.latency_s = 1.0 / o.rate_hz;
    fs.control.vision_period_s = 1.0 / o.rate_hz;
    fs.control.guidance.gorge_centring = true;  // fed in the gorge phase only (below)
    sim::Engagement eng;
    eng.height_m = 14.0;
    eng.manual_s = 0.0;
    eng.autonomous_s = static_cast<double>(frames - 1) / o.rate_hz;
    eng.seed = o.seed;
    sim::FlightRecord last{};
    bool have_last = false;
    const double dt = 1.0 / fs.control_hz;
    std::string frame_error;
    const sim::MeasureFn measure = [&](const sim::RenderPose& pose, std::uint64_t, sim::VisionEstimate& e) {
      e = sim::VisionEstimate{};
      if (frames_done >= frames) return true;  // past the last frame the CSV has room for
      Row& r = rows[static_cast<std::size_t>(frames_done)];
      r.t = have_last ? last.t_s + dt : 0.0;
      r.phase = flight.phase(r.t);
      r.pose = pose;
      if (have_last) {
        r.aileron = last.aileron_rad;
        r.elevator = last.elevator_rad;
        r.heading = last.heading_rad;
        r.airspeed = last.airspeed_m_s;
        r.height_setpoint = last.height_setpoint_m;
      }
      frame_error = process(frames_done, r);
      if (!frame_error.empty()) return false;
      e.plane_ok = r.ok;
      e.roll_rad = r.roll;
      e.pitch_rad = r.pitch;
      e.height_m = r.height;
      e.clearance_valid = !std::isnan(r.est_clear);
      e.cylinder_radius_m = r.est_clear;
      // Centring is engaged in the gorge phase (a mission's switch): in the
      // open, the side windows see the ground, which banking makes differ.
      e.balance_valid = r.phase == gorge && std::isfinite(r.est_offset);
      e.gorge_offset_m = std::isfinite(r.est_offset) ? r.est_offset : 0.0;
      ++frames_done;
      return true;
    };
    // The roll setpoint. Run-in and terrain: the track along +x is held by a
    // stand-in for the autopilot's navigation (GPS and compass; the vision
    // system gives no heading), on the simulator's cross-track position y and
    // heading: aim 30 m ahead on the track, 1 rad of bank per rad of heading
    // error, within 15 deg. The banked turn: an S, 25 deg right then 25 deg
    // left, so that the heading, which the renderer cannot show, comes back
    // near the track. The gorge: 0, plus the gorge centring of the guidance.
    const sim::SetpointFn setpoints = [&](double t_s, double& h, double& roll) {
      h = 10.0;
      const Phase ph = flight.phase(t_s);
      if (ph == turn) {
        roll = 25.0 * deg * std::sin(2.0 * pi * flight.within(t_s, turn));
      } else if (ph == gorge || !have_last) {
        roll = 0.0;
      } else {
        const double heading_wanted = -std::atan(last.y_m / 30.0);
        roll = std::clamp(heading_wanted - last.heading_rad, -15.0 * deg, 15.0 * deg);
      }
    };
    loop = sim::fly(scene, measure, fs, eng, [&](const sim::FlightRecord& rec) { last = rec; have_last = true; }, setpoints);
    if (!frame_error.empty()) return fail(frame_error);
    if (loop.status != Status::ok) return fail("flight controller: " + std::string(to_string(loop.status)));
    if (loop.crashed)
      return fail("the aircraft came within " + num(fs.min_height_m) + " m of the ground at t = " +
                  num(loop.records.empty() ? 0.0 : loop.records.back().t_s) + " s");
  }
  rows.resize(static_cast<std::size_t>(frames_done));
  if (tty) std::fprintf(stderr, "\n");

  // ---- statistics
  Stat roll, pitch, height_pct, clear_pct, offset, match_ms, fit_ms, pipe_ms, render_ms, truth_ms;
  double pipe_max = 0;
  long fitted = 0;
  for (const Row& r : rows) {
    match_ms.add(r.match_ms);
    fit_ms.add(r.fit_ms);
    pipe_ms.add(r.match_ms + r.fit_ms);
    pipe_max = std::max(pipe_max, r.match_ms + r.fit_ms);
    render_ms.add(r.render_ms);
    truth_ms.add(r.truth_ms);
    if (std::isfinite(r.true_clear) && std::isfinite(r.est_clear))
      clear_pct.add(100.0 * (r.est_clear - r.true_clear) / r.true_clear);
    if (std::isfinite(r.true_offset) && std::isfinite(r.est_offset)) offset.add(r.est_offset - r.true_offset);
    if (!r.ok || !r.truth.valid) continue;
    ++fitted;
    roll.add((r.roll - r.truth.roll_rad) / deg);
    pitch.add((r.pitch - r.truth.pitch_rad) / deg);
    height_pct.add(100.0 * (r.height - r.truth.height_m) / r.truth.height_m);
  }
  const double total_s = ms_since(t_start) / 1000.0;
  char line[512];
  std::string md;
  std::snprintf(line, sizeof line,
                "# beeline demo\n\n%ld frames, %.2f s of flight at %g Hz; raw %dx%d (f = %.1f px), remap %dx%d, "
                "r_max %g (K = %.2f m px), %d disparities, SAD texture threshold %d, fit: RANSAC (fit_plane_ransac, threshold %g px) "
                "on rows 0 to %d (r < %g), noise %g grey levels, seed %llu.\n"
                "Plane fitted on %ld of %ld frames. Truth: the exact disparity-space fit of the local ground over the same rows.\n\n",
                frames, flight.duration, o.rate_hz, o.raw_width, o.raw_height, rig.front.model.fu, remap_w, remap_h,
                o.r_max, rng.k_m_px, mp.num_disparities, o.texture, o.ransac_threshold_px, fit_rows - 1, o.fit_r_max, o.noise,
                o.seed, fitted, frames);
  md += line;
  if (o.scripted) {
    md += "Flight: scripted (the poses a smooth function of time).\n\n";
  } else {
    double max_heading = 0, min_speed = INFINITY, max_speed = 0;
    for (const Row& r : rows) {
      if (std::isfinite(r.heading)) max_heading = std::max(max_heading, std::fabs(r.heading));
      if (std::isfinite(r.airspeed)) min_speed = std::min(min_speed, r.airspeed), max_speed = std::max(max_speed, r.airspeed);
    }
    std::snprintf(line, sizeof line,
                  "Flight: closed loop (control/flight_control.hpp, cascade, on sim/aircraft.hpp's trainer; the estimate "
                  "one frame late, carried to the present by the IMU; setpoint 10 m, an S-turn of 25 deg each way, gorge centring). "
                  "From 14 m: first within 1 m of 10 m after %s s, then a mean |height - 10 m| of %s m; airspeed %.1f "
                  "to %.1f m/s; heading within %.1f deg of the track (the renderer looks along it).\n\n",
                  num(loop.response_s, "%.2f").c_str(), num(loop.steady_error_m, "%.3f").c_str(),
                  std::isfinite(min_speed) ? min_speed : 0.0, max_speed, max_heading / deg);
    md += line;
  }
  md += "| error | RMS | bias | max abs | frames |\n|---|---|---|---|---|\n";
  const auto stat_row = [&](const char* name, const Stat& s) {
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %ld |\n", name, num(s.rms(), "%.3f").c_str(),
                  num(s.bias(), "%+.3f").c_str(), num(s.max_abs, "%.3f").c_str(), s.n);
    md += line;
  };
  stat_row("roll (deg)", roll);
  stat_row("pitch (deg)", pitch);
  stat_row("height (%)", height_pct);
  stat_row("cylinder radius (%)", clear_pct);
  stat_row("gorge offset (m)", offset);
  md += "\n| time per frame | mean ms | max ms | implied fps |\n|---|---|---|---|\n";
  const auto time_row = [&](const char* name, double mean, double mx) {
    std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.0f |\n", name, mean, mx, mean > 0 ? 1000.0 / mean : 0.0);
    md += line;
  };
  time_row("embedded pipeline (remap + Scharr + SAD + fit + clearance)", pipe_ms.bias(), pipe_max);
  time_row("  of which remap + Scharr + SAD", match_ms.bias(), match_ms.max_abs);
  time_row("  of which RANSAC fit + clearance + balance", fit_ms.bias(), fit_ms.max_abs);
  time_row("simulator: rendering both raw frames", render_ms.bias(), render_ms.max_abs);
  time_row("simulator: truth maps (200 x 288 rays)", truth_ms.bias(), truth_ms.max_abs);
  std::snprintf(line, sizeof line,
                "\nWall time %.1f s (set-up %.2f s), rendering on %d thread(s) (%ld of %d raw pixels per camera: those "
                "the remap reads); pipeline on one core.\n",
                total_s, setup_ms / 1000.0, o.threads, masked, o.raw_width * o.raw_height);
  md += line;

  // ---- outputs
  const std::string dir = o.out;
  std::string csv =
      "frame,t_s,phase,x_m,y_m,pose_roll_deg,pose_pitch_deg,pose_height_m,true_roll_deg,true_pitch_deg,true_height_m,"
      "est_roll_deg,est_pitch_deg,est_height_m,true_clearance_m,est_clearance_m,true_offset_m,est_offset_m,status,"
      "points,inliers,valid_px,pipeline_ms,match_ms,fit_ms,render_ms,truth_ms,aileron_deg,elevator_deg,heading_deg,"
      "airspeed_m_s,height_setpoint_m\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    csv += std::to_string(i) + "," + num(r.t, "%.4f") + "," + phase_names[r.phase] + "," + num(r.pose.x_m) + "," +
           num(r.pose.y_m) + "," + num(r.pose.roll_rad / deg) + "," + num(r.pose.pitch_rad / deg) + "," +
           num(r.pose.height_m) + "," + num(r.truth.valid ? r.truth.roll_rad / deg : NAN) + "," +
           num(r.truth.valid ? r.truth.pitch_rad / deg : NAN) + "," + num(r.truth.valid ? r.truth.height_m : NAN) + "," +
           num(r.roll / deg) + "," + num(r.pitch / deg) + "," + num(r.height) + "," + num(r.true_clear) + "," +
           num(r.est_clear) + "," + num(r.true_offset) + "," + num(r.est_offset) + "," + r.status + "," +
           std::to_string(r.points) + "," + std::to_string(r.inliers) + "," + std::to_string(r.valid) + "," +
           num(r.match_ms + r.fit_ms, "%.3f") + "," + num(r.match_ms, "%.3f") + "," + num(r.fit_ms, "%.3f") + "," +
           num(r.render_ms, "%.2f") + "," + num(r.truth_ms, "%.2f") + "," + num(r.aileron / deg) + "," +
           num(r.elevator / deg) + "," + num(r.heading / deg) + "," + num(r.airspeed) + "," + num(r.height_setpoint) + "\n";
  }
  std::string err;
  double overlay_scale = 3.0;
  if (!beeline::io::write_file_atomic(dir + "/demo.csv", csv.data(), csv.size(), &err)) return fail(err);
  if (!overlay_grey.empty()) {
    int w = 0, h = 0;
    // Colour scale: 0 to the 99th percentile of the valid disparities.
    std::vector<beeline::disparity_q4> v;
    for (beeline::disparity_q4 d : overlay_disp)
      if (d >= 0) v.push_back(d);
    if (!v.empty()) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() * 99 / 100), v.end());
      overlay_scale = std::max(0.5, v[v.size() * 99 / 100] / 16.0);
    }
    const std::vector<std::uint8_t> rgb = overlay_rgb(overlay_grey, overlay_disp, 2, overlay_scale, w, h);
    if (!beeline::io::write_png_rgb(dir + "/disparity_overlay.png", rgb.data(), w, h, &err)) return fail(err);
  }
  double clear_top = 0;
  for (const Row& r : rows)
    if (std::isfinite(r.true_clear)) clear_top = std::max(clear_top, r.true_clear);
  const std::string title = "beeline demo: " + std::to_string(frames) + " frames at " + num(o.rate_hz) + " Hz, raw " +
                            std::to_string(o.raw_width) + "x" + std::to_string(o.raw_height) + ", RANSAC fit";
  const std::string script = gnuplot_script(dir, std::ceil(clear_top * 1.5 + 1.0), title);
  if (!beeline::io::write_file_atomic(dir + "/plots.gp", script.data(), script.size(), &err)) return fail(err);
  const std::string gp = run_gnuplot(dir + "/plots.gp");
  if (gp.empty()) {
    for (const char* name : {"attitude_height.png", "clearance.png"}) {
      std::filesystem::rename(dir + "/" + name + ".tmp", dir + "/" + name, ec);
      if (ec) return fail(dir + "/" + name + ": " + ec.message());
    }
    md += "\nPlots: attitude_height.png (roll, pitch, height), clearance.png (cylinder radius, gorge offset); "
          "overlay: disparity_overlay.png (frame " + std::to_string(overlay_frame) + ": remapped front image | disparities, "
          "blue 0 to red " + num(overlay_scale, "%.2f") + " px, grey: invalid).\n";
  } else {
    for (const char* name : {"attitude_height.png.tmp", "clearance.png.tmp"}) std::filesystem::remove(dir + "/" + name, ec);
    std::fprintf(stderr, "beeline demo: no plots: %s (the CSV is written)\n", gp.c_str());
    md += "\nNo plots: " + gp + ".\n";
  }
  if (!beeline::io::write_file_atomic(dir + "/summary.md", md.data(), md.size(), &err)) return fail(err);
  std::fputs(md.c_str(), stdout);
  return 0;
}

}  // namespace beeline_cli
