// `beeline fly`: 18 engagements (sim/closed_loop.hpp's protocol) from 5 m to
// 25 m above the undulating terrain and abnormal attitudes, setpoint 10 m and
// 0 degrees roll, the trainer of sim/aircraft.hpp flown by control/'s
// FlightController, which sees the pipeline's estimate of rendered frames and
// an IMU. Writes DIR/fly.csv (every control step of every engagement, on one
// time axis as the chapter's Fig. 15), DIR/height_pitch.png (Fig. 13),
// DIR/roll.png (Fig. 14), DIR/height_all.png (Fig. 15), DIR/plots.gp and
// DIR/summary.md (also printed: per engagement and the metrics table).
#include "cmd_fly.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "beeline/io/atomic_file.hpp"
#include "beeline/sim/closed_loop.hpp"
#include "cli_common.hpp"

extern char** environ;

namespace beeline_cli {
namespace {

struct FlyArgs {
  std::string out = "fly-out";
  int engagements = 18;
  double seconds = 6.0;
  double rate_hz = 15.0;
  double latency_s = -1.0;  // -1: one frame
  int raw_width = 480, raw_height = 360;  // as the closed-loop test; at 320 x 240 the estimate is biased near 10 m
  int threads = 2;
  unsigned long long seed = 1;
  std::string layout = "cascade";
  std::string vision = "pipeline";
  std::string estimate = "current";
  double gust = 0.5;
};

FlyArgs& args() {
  static FlyArgs a;
  return a;
}

std::string num(double v, const char* fmt = "%.4g") {
  if (std::isnan(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string run_gnuplot(const std::string& script) {
  pid_t pid = 0;
  std::string prog = "gnuplot";
  std::vector<char*> argv{prog.data(), const_cast<char*>(script.c_str()), nullptr};
  if (posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv.data(), environ) != 0) return "gnuplot not found";
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return "gnuplot: wait failed";
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed on " + script;
  return "";
}

}  // namespace

void add_fly(CLI::App& app) {
  FlyArgs& o = args();
  CLI::App* f = app.add_subcommand(
      "fly",
      "The chapter's closed-loop protocol: engagements from 5 to 25 m and abnormal attitudes, setpoint 10 m AGL, "
      "flown by the cascaded PID controller through the pipeline; writes DIR/fly.csv, DIR/height_pitch.png, "
      "DIR/roll.png, DIR/height_all.png, DIR/summary.md (also printed)");
  f->add_option("-o,--output", o.out, "Output folder (created)")->capture_default_str();
  f->add_option("--engagements", o.engagements, "Engagements (1 to 100)")->capture_default_str();
  f->add_option("--seconds", o.seconds, "Autonomous time per engagement, s (1 to 60)")->capture_default_str();
  f->add_option("--rate", o.rate_hz, "Camera rate, Hz (5 to 60)")->capture_default_str();
  f->add_option("--latency", o.latency_s, "Vision latency, s (0 to 0.5; default one frame)");
  f->add_option("--raw-width", o.raw_width, "Raw fisheye width, px (160 to 1280)")->capture_default_str();
  f->add_option("--raw-height", o.raw_height, "Raw fisheye height, px (120 to 960)")->capture_default_str();
  f->add_option("--threads", o.threads, "Rendering threads (1 to 64)")->capture_default_str();
  f->add_option("--seed", o.seed, "Terrain, engagements, gusts, IMU and noise seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  f->add_option("--layout", o.layout, "cascade (Fig. 12) or collapsed")->capture_default_str();
  f->add_option("--vision", o.vision, "pipeline (rendered frames) or perfect (the exact ground plane, late)")->capture_default_str();
  f->add_option("--estimate", o.estimate,
                "current (the frame carried to the present by the IMU, every loop at the control rate) or frame "
                "(the latest frame's, the vision loops at the camera rate)")
      ->capture_default_str();
  f->add_option("--gust", o.gust, "Gust intensity, m/s (0 to 3)")->capture_default_str();
}

int run_fly() {
  namespace sim = beeline::sim;
  const FlyArgs& o = args();
  if (o.engagements < 1 || o.engagements > 100) return fail("--engagements " + std::to_string(o.engagements) + ": must be 1 to 100");
  if (!(o.seconds >= 1.0 && o.seconds <= 60.0)) return fail("--seconds " + num(o.seconds) + ": must be 1 to 60");
  if (!(o.rate_hz >= 5.0 && o.rate_hz <= 60.0)) return fail("--rate " + num(o.rate_hz) + ": must be 5 to 60 Hz");
  if (o.latency_s != -1.0 && !(o.latency_s >= 0.0 && o.latency_s <= 0.5)) return fail("--latency " + num(o.latency_s) + ": must be 0 to 0.5 s");
  if (o.raw_width < 160 || o.raw_width > 1280) return fail("--raw-width " + std::to_string(o.raw_width) + ": must be 160 to 1280");
  if (o.raw_height < 120 || o.raw_height > 960) return fail("--raw-height " + std::to_string(o.raw_height) + ": must be 120 to 960");
  if (o.threads < 1 || o.threads > 64) return fail("--threads " + std::to_string(o.threads) + ": must be 1 to 64");
  if (o.layout != "cascade" && o.layout != "collapsed") return fail("--layout " + o.layout + ": must be cascade or collapsed");
  if (o.vision != "pipeline" && o.vision != "perfect") return fail("--vision " + o.vision + ": must be pipeline or perfect");
  if (o.estimate != "current" && o.estimate != "frame") return fail("--estimate " + o.estimate + ": must be current or frame");
  if (!(o.gust >= 0.0 && o.gust <= 3.0)) return fail("--gust " + num(o.gust) + ": must be 0 to 3 m/s");
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out)) return fail(o.out + ": cannot create the output folder");
  const auto t0 = std::chrono::steady_clock::now();

  sim::ProtocolSetup ps;
  ps.engagements = o.engagements;
  ps.autonomous_s = o.seconds;
  ps.seed = o.seed;
  const std::vector<sim::Engagement> engs = sim::protocol_engagements(ps);
  sim::TerrainScene scene(sim::protocol_terrain(o.seed, 0));
  scene.cache_elevation(-200.0, ps.spacing_m * o.engagements + 400.0, -250.0, 250.0, 0.5);
  sim::FlightSetup fs;
  fs.camera_hz = o.rate_hz;
  fs.latency_s = o.latency_s < 0 ? 1.0 / o.rate_hz : o.latency_s;
  fs.control.vision_period_s = 1.0 / o.rate_hz;
  fs.control.current_estimate = o.estimate == "current";
  fs.control.layout = o.layout == "collapsed" ? beeline::ControlLayout::collapsed : beeline::ControlLayout::cascade;
  fs.source = o.vision == "perfect" ? sim::VisionSource::perfect : sim::VisionSource::pipeline;
  fs.gusts.sigma_vertical_m_s = fs.gusts.sigma_lateral_m_s = o.gust;
  sim::VisionSystem vision;
  if (fs.source == sim::VisionSource::pipeline) {
    sim::VisionConfig vc;
    vc.raw_width = o.raw_width;
    vc.raw_height = o.raw_height;
    vc.threads = o.threads;
    std::string what;
    if (vision.setup(vc, &what) != beeline::Status::ok) return fail(what);
  }
  std::string csv =
      "engagement,t_s,clock_s,autonomous,height_m,est_height_m,setpoint_m,pitch_deg,ground_pitch_deg,est_pitch_deg,"
      "pitch_cmd_deg,roll_deg,ground_roll_deg,est_roll_deg,aileron_deg,elevator_deg,airspeed_m_s,gust_w_m_s,"
      "flown_height_m,flown_pitch_deg,flown_roll_deg\n";
  std::vector<sim::FlightResult> rs;
  double clock = 0;
  char line[512];
  std::string table = "| # | start height (m) | roll (deg) | pitch (deg) | response (s) | steady-state error (m) | vision: response (s) | vision: error (m) |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < engs.size(); ++i) {
    const sim::Engagement& e = engs[i];
    sim::FlightResult r = sim::fly(scene, &vision, fs, e);
    if (r.status != beeline::Status::ok) return fail("engagement " + std::to_string(i) + ": " + beeline::to_string(r.status));
    for (std::size_t k = 0; k < r.records.size(); k += 2) {  // 50 Hz in the CSV
      const sim::FlightRecord& q = r.records[k];
      const double d = 57.29577951308232;
      csv += std::to_string(i) + "," + num(q.t_s, "%.3f") + "," + num(clock + q.t_s + e.manual_s, "%.3f") + "," +
             (q.engaged ? "1" : "0") + "," + num(q.height_m) + "," + num(q.est_height_m) + "," + num(q.height_setpoint_m) +
             "," + num(q.pitch_rad * d) + "," + num(q.ground_pitch_rad * d) + "," + num(q.est_pitch_rad * d) + "," +
             num(q.pitch_command_rad * d) + "," + num(q.roll_rad * d) + "," + num(q.ground_roll_rad * d) + "," +
             num(q.est_roll_rad * d) + "," + num(q.aileron_rad * d) + "," + num(q.elevator_rad * d) + "," +
             num(q.airspeed_m_s) + "," + num(q.gust_w_m_s) + "," + num(q.flown_height_m) + "," +
             num(q.flown_pitch_rad * d) + "," + num(q.flown_roll_rad * d) + "\n";
    }
    clock += e.manual_s + e.autonomous_s + 1.0;  // a second of "manual" gap between engagements on the time axis
    std::snprintf(line, sizeof line, "| %zu | %.1f | %.1f | %.1f | %s | %s | %s | %s |%s\n", i, e.height_m, e.roll_rad * 57.2958,
                  e.pitch_rad * 57.2958, num(r.response_s, "%.2f").c_str(), num(r.steady_error_m, "%.3f").c_str(),
                  num(r.response_vision_s, "%.2f").c_str(), num(r.steady_error_vision_m, "%.3f").c_str(),
                  r.crashed ? " crashed" : "");
    table += line;
    std::fprintf(stderr, "beeline fly: engagement %zu/%zu: start %.1f m, response %s s, steady-state %s m\n", i + 1,
                 engs.size(), e.height_m, num(r.response_s, "%.2f").c_str(), num(r.steady_error_m, "%.3f").c_str());
    r.records.clear();
    rs.push_back(std::move(r));
  }
  const sim::ProtocolSummary m = sim::summarise(rs, fs.control_hz);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string md = "# beeline fly\n\n";
  std::snprintf(line, sizeof line,
                "%d engagements of %.1f s (after %.1f s manual), %s layout, vision: %s (raw %dx%d, %g Hz, latency %.0f ms), "
                "estimate: %s, gusts %.2f m/s, seed %llu. Wall time %.1f s.\n\n",
                m.engagements, o.seconds, ps.manual_s, o.layout.c_str(), o.vision.c_str(), o.raw_width, o.raw_height,
                o.rate_hz, fs.latency_s * 1000, o.estimate.c_str(), o.gust, o.seed, wall);
  md += line;
  md += table;
  md += "\n| metric | chapter (real terrain) | goal | true height | vision estimate |\n|---|---|---|---|---|\n";
  std::snprintf(line, sizeof line, "| response time, mean (s) | 1.45 | <= 1.45 | %s | %s |\n", num(m.response_mean_s, "%.2f").c_str(),
                num(m.response_vision_mean_s, "%.2f").c_str());
  md += line;
  std::snprintf(line, sizeof line, "| response time, 2 sigma (s) | 1.3 | reported | %s | %s |\n", num(m.response_2sigma_s, "%.2f").c_str(),
                num(m.response_vision_2sigma_s, "%.2f").c_str());
  md += line;
  std::snprintf(line, sizeof line, "| mean unsigned altitude error after it (m) | 0.64 | <= 0.3 | %s | %s |\n",
                num(m.steady_error_m, "%.3f").c_str(), num(m.steady_error_vision_m, "%.3f").c_str());
  md += line;
  std::snprintf(line, sizeof line, "\nReached within 1 m: %d of %d; crashed: %d; %.1f s of flight after the first pass.\n",
                m.reached, m.engagements, m.crashed, m.steady_seconds);
  md += line;

  const std::string dir = o.out, c = dir + "/fly.csv";
  std::string err;
  if (!beeline::io::write_file_atomic(c, csv.data(), csv.size(), &err)) return fail(err);
  std::string gp = "set datafile separator ','\nset terminal pngcairo size 1100,700 font 'sans,10'\nset grid\nset xlabel 'time (s)'\n";
  gp += "set output '" + dir + "/height_pitch.png'\nset multiplot layout 2,1 title 'beeline fly: engagements 0 and 1 (Fig. 13)'\n";
  gp += "set ylabel 'height (m)'\nplot '" + c + "' using ($1<2?$3:1/0):5 with lines lw 2 lc rgb 'black' title 'true height', '' using ($1<2?$3:1/0):6 with lines dt 2 lc rgb 'red' title 'vision estimate', '' using ($1<2?$3:1/0):($4*10) with filledcurves y1=0 fs transparent solid 0.15 lc rgb 'red' title 'autonomous (x10)'\n";
  gp += "set ylabel 'pitch (deg)'\nplot '" + c + "' using ($1<2?$3:1/0):10 with lines lw 2 lc rgb 'black' title 'vision pitch (to the ground)', '' using ($1<2?$3:1/0):20 with lines lc rgb 'dark-orange' title 'pitch flown on (carried to now)', '' using ($1<2?$3:1/0):8 with lines dt 2 lc rgb 'blue' title 'pitch to the horizontal (IMU)', '' using ($1<2?$3:1/0):11 with lines lc rgb 'gray50' title 'pitch command'\n";
  gp += "unset multiplot\nset output\n";
  gp += "set output '" + dir + "/roll.png'\nset title 'beeline fly: roll, engagements 0 and 1 (Fig. 14)'\nset ylabel 'roll (deg)'\n";
  gp += "plot '" + c + "' using ($1<2?$3:1/0):14 with lines lw 2 lc rgb 'black' title 'vision roll (to the ground)', '' using ($1<2?$3:1/0):12 with lines dt 2 lc rgb 'blue' title 'roll to the horizontal (IMU)', '' using ($1<2?$3:1/0):($4*10) with filledcurves y1=0 fs transparent solid 0.15 lc rgb 'red' title 'autonomous (x10)'\nset output\n";
  gp += "set terminal pngcairo size 1400,500 font 'sans,10'\nset output '" + dir + "/height_all.png'\nset title 'beeline fly: height over every engagement (Fig. 15)'\nset ylabel 'height (m)'\n";
  gp += "plot '" + c + "' using 3:6 with lines lc rgb 'black' title 'vision estimate', '' using 3:5 with lines dt 2 lc rgb 'gray40' title 'true height', '' using 3:($4*10) with lines dt 3 lc rgb 'red' title 'autonomous (x10)'\nset output\n";
  if (!beeline::io::write_file_atomic(dir + "/plots.gp", gp.data(), gp.size(), &err)) return fail(err);
  const std::string g = run_gnuplot(dir + "/plots.gp");
  md += g.empty() ? "\nPlots: height_pitch.png (Fig. 13), roll.png (Fig. 14), height_all.png (Fig. 15).\n" : "\nNo plots: " + g + ".\n";
  if (!beeline::io::write_file_atomic(dir + "/summary.md", md.data(), md.size(), &err)) return fail(err);
  std::fputs(md.c_str(), stdout);
  return 0;
}

}  // namespace beeline_cli
