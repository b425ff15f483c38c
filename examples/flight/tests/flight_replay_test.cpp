// beeline-flight end to end: rendered frame pairs (sim/render.hpp) replayed
// with --replay through the pipeline, the controller and the servos, against
// a fake sysfs PWM tree; the assertions are on the pulse widths written
// (--pwm-trace records every sysfs write) and on the CSV log. Also each
// fault of the frames and the IMU, replayed (the logged reason, the hold,
// the failsafe, the recovery), and the application killed mid-run (the log
// keeps every step it finished).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;

#ifndef BEELINE_FLIGHT_LAUNCHER
#define BEELINE_FLIGHT_LAUNCHER ""
#endif

// What starts the application before its path: nothing on the host; in a
// cross build the emulator and its options (words separated by spaces).
std::vector<std::string> launcher() {
  std::vector<std::string> words;
  std::istringstream in(BEELINE_FLIGHT_LAUNCHER);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}
constexpr double deg = 3.14159265358979323846 / 180.0;
constexpr int raw_w = 640, raw_h = 480;

struct FlightRun {
  int status = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Grey {
  int w = 0, h = 0;
  std::vector<std::uint8_t> px;
};

// Sensor noise of +-1 grey level, different for every frame index (a real
// camera never delivers the same bytes twice; bit-identical frames are what
// the frozen-camera check looks for).
Grey with_noise(const Grey& g, long index) {
  Grey o = g;
  std::uint32_t x = 2654435761u * static_cast<std::uint32_t>(index + 1);
  for (auto& p : o.px) {
    x = x * 1664525u + 1013904223u;
    const int v = static_cast<int>(p) + static_cast<int>((x >> 24) % 3) - 1;
    p = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
  }
  return o;
}

class FlightReplay : public beeline_test::ScratchDirTest {
 protected:
  void write_pgm(const fs::path& p, const Grey& g) {
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "P5\n%d %d\n255\n", g.w, g.h);
    std::fwrite(g.px.data(), 1, g.px.size(), f);
    std::fclose(f);
  }

  // Renders the terrain at `roll_deg` into poses_[name + "_front" / "_rear"],
  // at w x h, the rear camera's gain times gain_rear.
  void render(const std::string& name, double roll_deg, int w = raw_w, int h = raw_h, double gain_rear = 1.0) {
    namespace sim = beeline::sim;
    const sim::RenderRig rig = sim::default_rig(w, h, 0.2);
    const sim::StereoRenderer renderer(rig, 1);
    sim::TerrainParams tp;
    tp.seed = 3;
    tp.max_range_m = 300.0;
    sim::TerrainScene scene(tp);
    sim::RenderPose pose;
    pose.height_m = 10.0;
    pose.roll_rad = roll_deg * deg;
    pose.pitch_rad = 2.0 * deg;
    sim::RenderOptions ro;
    ro.threads = 2;
    ro.gain_rear = gain_rear;
    Grey front{w, h, {}}, rear{w, h, {}};
    ASSERT_TRUE(renderer.render(scene, pose, ro, front.px, rear.px));
    poses_[name + "_front"] = front;
    poses_[name + "_rear"] = rear;
  }

  // One camera's file of frame `index`.
  void image(const fs::path& dir, const char* side, long index, const Grey& g) {
    char b[32];
    std::snprintf(b, sizeof b, "%s_%04ld.pgm", side, index);
    write_pgm(dir / b, g);
  }

  // The pair of frame `index`: a rendered pose with its own sensor noise.
  void frame(const fs::path& dir, long index, const std::string& pose) {
    image(dir, "front", index, with_noise(poses_.at(pose + "_front"), 2 * index));
    image(dir, "rear", index, with_noise(poses_.at(pose + "_rear"), 2 * index + 1));
  }

  fs::path make_pwm_tree() {
    const fs::path root = dir_ / "pwm";
    const fs::path chip = root / "pwmchip0";
    fs::create_directories(chip);
    write_raw("pwm/pwmchip0/npwm", "2\n");
    write_raw("pwm/pwmchip0/export", "");
    write_raw("pwm/pwmchip0/unexport", "");
    for (const char* ch : {"pwm0", "pwm1"}) {
      fs::create_directories(chip / ch);
      for (const char* f : {"period", "duty_cycle", "enable"}) write_raw(("pwm/pwmchip0/" + std::string(ch) + "/" + f).c_str(), "0\n");
      write_raw(("pwm/pwmchip0/" + std::string(ch) + "/polarity").c_str(), "normal\n");
    }
    return root;
  }

  FlightRun flight(const std::string& args) {
    const std::string err = (dir_ / "stderr.txt").string();
    std::string cmd;
    for (const std::string& w : launcher()) cmd += "'" + w + "' ";
    cmd += std::string("'") + BEELINE_FLIGHT_EXE + "' " + args + " 2> '" + err + "'";
    FlightRun r;
    const int s = std::system(cmd.c_str());
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    r.err = slurp(err);
    return r;
  }

  std::map<std::string, Grey> poses_;
};

struct Write {
  double t;
  std::string file;  // relative to pwmchip0: "pwm0/duty_cycle"
  std::string value;
};

std::vector<Write> read_trace(const fs::path& p, const std::string& root) {
  std::vector<Write> w;
  std::ifstream f(p);
  double t;
  std::string path, value;
  while (f >> t >> path >> value) {
    const std::string prefix = root + "/pwmchip0/";
    EXPECT_EQ(path.compare(0, prefix.size(), prefix), 0) << path;
    w.push_back({t, path.substr(prefix.size()), value});
  }
  return w;
}

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::vector<std::map<std::string, std::string>> rows;
  std::ifstream f(p);
  std::string line, cell;
  std::getline(f, line);
  std::vector<std::string> head;
  std::istringstream hs(line);
  while (std::getline(hs, cell, ',')) head.push_back(cell);
  while (std::getline(f, line)) {
    std::map<std::string, std::string> r;
    std::istringstream ls(line);
    for (std::size_t i = 0; i < head.size() && std::getline(ls, cell, ','); ++i) r[head[i]] = cell;
    rows.push_back(r);
  }
  return rows;
}

TEST_F(FlightReplay, ManualAutoCameraLossAndStopThroughTheServos) {
  render("level", 0.0);
  render("right", 12.0);
  render("left", -12.0);
  const fs::path frames = dir_ / "frames";
  fs::create_directories(frames);
  // 30 Hz. 0-3 manual (sticks 0.5, -0.25), level; 4-11 auto, banked right;
  // 12-19 auto, banked left; 20-31 no frames (camera loss); 32-35 auto, level.
  // The poses are held still, so the recorded IMU rates are zero (without
  // them the app differentiates the vision estimate, and the instant 12
  // degree steps between the poses would read as 6 rad/s).
  std::string csv = "frame,t_s,mode,aileron,elevator,p_rad_s,q_rad_s\n";
  for (int i = 0; i < 36; ++i) {
    const char* mode = i < 4 ? "manual" : "auto";
    if (i < 4 || i >= 32) frame(frames, i, "level");
    else if (i < 12) frame(frames, i, "right");
    else if (i < 20) frame(frames, i, "left");
    char row[96];
    std::snprintf(row, sizeof row, "%d,%.6f,%s,0.5,-0.25,0,0\n", i, i / 30.0, mode);
    csv += row;
  }
  std::ofstream(frames / "replay.csv") << csv;
  const fs::path root = make_pwm_tree();
  const fs::path log = dir_ / "flight.csv", trace = dir_ / "trace.txt";
  const FlightRun r = flight("--replay '" + frames.string() + "' --pwm-root '" + root.string() + "' --log '" + log.string() +
                       "' --pwm-trace '" + trace.string() + "' --watchdog-s 0.25");
  ASSERT_EQ(r.status, 0) << r.err;

  const std::vector<Write> w = read_trace(trace, root.string());
  ASSERT_FALSE(w.empty());
  // Every pulse within the limits; the period before any duty cycle, per channel.
  for (const char* ch : {"pwm0", "pwm1"}) {
    bool period = false;
    for (const Write& x : w) {
      if (x.file == std::string(ch) + "/period") {
        EXPECT_EQ(x.value, "20000000");
        period = true;
      }
      if (x.file == std::string(ch) + "/duty_cycle") {
        EXPECT_TRUE(period) << ch << ": duty_cycle before period";
        const long v = std::stol(x.value);
        EXPECT_GE(v, 1000000) << ch;
        EXPECT_LE(v, 2000000) << ch;
      }
    }
    EXPECT_TRUE(period) << ch;
  }
  for (const Write& x : w) EXPECT_NE(x.file, "export") << "the channels were exported already";

  const auto rows = read_csv(log);
  ASSERT_EQ(rows.size(), 36u);
  auto us_at = [&](int i, const char* col) { return std::stod(rows[static_cast<std::size_t>(i)].at(col)); };
  // Manual: the sticks straight through (0.5 -> 1750 us, -0.25 -> 1375 us), and written as such.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rows[static_cast<std::size_t>(i)].at("mode"), "manual");
    EXPECT_DOUBLE_EQ(us_at(i, "aileron_us"), 1750.0);
    EXPECT_DOUBLE_EQ(us_at(i, "elevator_us"), 1375.0);
  }
  bool wrote_manual = false;
  for (const Write& x : w) wrote_manual = wrote_manual || (x.file == "pwm0/duty_cycle" && x.value == "1750000");
  EXPECT_TRUE(wrote_manual);
  // Engaging is bumpless: the first auto pulse stays within the controller's
  // slew limit of one frame (4 rad/s / 30 Hz over 20 degrees at 500 us) of the manual one.
  EXPECT_EQ(rows[4].at("mode"), "auto");
  EXPECT_NEAR(us_at(4, "aileron_us"), 1750.0, 200.0);
  EXPECT_NEAR(us_at(4, "elevator_us"), 1375.0, 200.0);
  // Banked right: the estimate says so and the aileron goes left (below neutral).
  for (int i = 5; i < 12; ++i) EXPECT_EQ(rows[static_cast<std::size_t>(i)].at("fit_status"), "ok") << i;
  EXPECT_GT(std::stod(rows[11].at("roll_deg")), 8.0);
  EXPECT_LT(std::stod(rows[15].at("roll_deg")), -8.0);
  EXPECT_LT(us_at(11, "aileron_us"), 1500.0) << slurp(log);
  // Banked left: the aileron moves right, well above where it was.
  EXPECT_GT(us_at(19, "aileron_us"), us_at(11, "aileron_us") + 100.0);
  // Camera loss from frame 20 (t = 0.6667 s): the watchdog (0.25 s) takes
  // both servos to neutral, then off, after the last command (frame 19, 0.6333 s).
  for (const char* ch : {"pwm0", "pwm1"}) {
    std::size_t i = 0;
    while (i < w.size() && !(w[i].t > 0.64 && w[i].file == std::string(ch) + "/duty_cycle")) ++i;
    ASSERT_LT(i + 1, w.size()) << ch << ": no failsafe";
    EXPECT_EQ(w[i].value, "1500000") << ch;
    EXPECT_GT(w[i].t, 0.6333 + 0.25) << ch;
    EXPECT_LT(w[i].t, 0.6333 + 0.25 + 0.04) << ch;
    EXPECT_EQ(w[i + 1].file, std::string(ch) + "/enable") << ch;
    EXPECT_EQ(w[i + 1].value, "0") << ch;
    // Re-armed on the first frame back (frame 32, 1.0667 s).
    std::size_t j = i + 2;
    while (j < w.size() && w[j].file != std::string(ch) + "/enable") ++j;
    ASSERT_LT(j, w.size()) << ch << ": never re-armed";
    EXPECT_EQ(w[j].value, "1");
    EXPECT_NEAR(w[j].t, 32 / 30.0, 1e-3);
  }
  EXPECT_EQ(rows[30].at("aileron_state"), "failsafe");
  EXPECT_EQ(rows[30].at("elevator_state"), "failsafe");
  EXPECT_EQ(rows[30].at("frame_ok"), "0");
  EXPECT_EQ(rows[33].at("aileron_state"), "active");
  // The end of the replay: neutral, then disabled, on both.
  for (const char* ch : {"pwm0", "pwm1"}) {
    std::vector<Write> last;
    for (const Write& x : w)
      if (x.file.rfind(std::string(ch) + "/", 0) == 0) last.push_back(x);
    ASSERT_GE(last.size(), 2u);
    EXPECT_EQ(last[last.size() - 1].file, std::string(ch) + "/enable");
    EXPECT_EQ(last[last.size() - 1].value, "0");
    EXPECT_EQ(slurp(root / "pwmchip0" / ch / "enable"), "0");
    EXPECT_EQ(slurp(root / "pwmchip0" / ch / "duty_cycle"), "1500000");
  }
  EXPECT_NE(r.err.find("24 frames"), std::string::npos) << r.err;  // 36 time steps, 12 of them without a pair
}

TEST_F(FlightReplay, BadInputsAreClearErrorsAndLeaveNoServoArmed) {
  const fs::path root = make_pwm_tree();
  FlightRun r = flight("--replay '" + (dir_ / "nowhere").string() + "' --pwm-root '" + root.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("beeline-flight: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;

  render("level", 0.0);
  const fs::path frames = dir_ / "frames";
  fs::create_directories(frames);
  frame(frames, 0, "level");
  r = flight("--replay '" + frames.string() + "' --pwm-root '" + (dir_ / "nopwm").string() + "' --log '" +
             (dir_ / "a.csv").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("PWM: aileron: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pwmchip0 not found"), std::string::npos) << r.err;

  std::ofstream(frames / "replay.csv") << "frame,t_s,mode\n0,0.0,cruise\n";
  r = flight("--replay '" + frames.string() + "' --pwm-root '" + root.string() + "' --log '" + (dir_ / "b.csv").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("replay.csv:2: mode must be manual or auto"), std::string::npos) << r.err;

  // Without cameras (this machine, CI): a clear error, and the servos are never touched.
  r = flight("--pwm-root '" + root.string() + "' --log '" + (dir_ / "c.csv").string() + "'");
  EXPECT_EQ(r.status, 2);
#if BEELINE_FLIGHT_HAS_CAMERAS
  EXPECT_NE(r.err.find("cameras: no camera found"), std::string::npos) << r.err;
#else
  EXPECT_NE(r.err.find("built without libcamera"), std::string::npos) << r.err;
#endif
  for (const char* ch : {"pwm0", "pwm1"}) EXPECT_EQ(slurp(root / "pwmchip0" / ch / "enable"), "0\n");
}

// Each fault, replayed in auto for 10 steps (0.33 s, longer than the 0.25 s
// watchdog) between stretches of good frames, at 30 Hz: the log names the
// reason (and the camera) and carries no estimate, the controller hands back
// at once, no command is written, so the servos hold their last pulse for
// 0.25 s; then the watchdog writes neutral and disables them; the first good
// step re-arms and re-engages them. A 3-step fault is held without a failsafe.
TEST_F(FlightReplay, EachFaultIsLoggedHeldThenFailsSafeAndRecovers) {
  constexpr int w = 320, h = 240;
  render("level", 0.0, w, h);
  render("bright_rear", 0.0, w, h, 1.5);
  const fs::path frames = dir_ / "frames";
  fs::create_directories(frames);
  struct Segment {
    const char* fault;  // the replay's fault, and the reason expected in the log
    const char* camera; // the fault_camera expected
    int steps;
  };
  const std::vector<Segment> segments = {
      {"black", "both", 3},  // short: held, no failsafe
      {"black", "both", 10},          {"saturated", "both", 10},     {"textureless", "both", 10},
      {"frozen", "rear", 10},         {"missing", "rear", 10},       {"timestamp_backwards", "rear", 10},
      {"gain_mismatch", "rear", 10},  {"imu_non_finite", "none", 10}, {"imu_out_of_range", "none", 10},
  };
  const Grey black{w, h, std::vector<std::uint8_t>(w * h, 0)}, white{w, h, std::vector<std::uint8_t>(w * h, 255)},
      grey{w, h, std::vector<std::uint8_t>(w * h, 128)};
  std::string csv = "frame,t_s,mode,aileron,elevator,p_rad_s,q_rad_s,front_t_s,rear_t_s\n";
  struct Expect {
    int first, last;  // steps
    Segment seg;
  };
  std::vector<Expect> expect;
  auto row = [&](int i, const char* mode, const std::string& p, const std::string& q, double rear_t) {
    char b[160];
    std::snprintf(b, sizeof b, "%d,%.6f,%s,0.3,-0.2,%s,%s,%.6f,%.6f\n", i, i / 30.0, mode, p.c_str(), q.c_str(),
                  i / 30.0, rear_t);
    csv += b;
  };
  int i = 0;
  for (; i < 10; ++i) {  // 0-3 manual, 4-9 auto
    frame(frames, i, "level");
    row(i, i < 4 ? "manual" : "auto", "0", "0", i / 30.0);
  }
  for (const Segment& sg : segments) {
    const std::string f = sg.fault;
    const int first = i;
    const Grey frozen_rear = with_noise(poses_.at("level_rear"), 2 * (first - 1) + 1);  // the good step's rear
    for (int k = 0; k < sg.steps; ++k, ++i) {
      std::string p = "0", q = "0";
      double rear_t = i / 30.0;
      if (f == "black" || f == "saturated" || f == "textureless") {
        const Grey& g = f == "black" ? black : (f == "saturated" ? white : grey);
        image(frames, "front", i, g);
        image(frames, "rear", i, g);
      } else if (f == "frozen") {
        image(frames, "front", i, with_noise(poses_.at("level_front"), 2 * i));
        image(frames, "rear", i, frozen_rear);  // the same bytes as the step before the fault
      } else if (f == "missing") {
        image(frames, "front", i, with_noise(poses_.at("level_front"), 2 * i));  // no rear file
      } else if (f == "gain_mismatch") {
        image(frames, "front", i, with_noise(poses_.at("level_front"), 2 * i));
        image(frames, "rear", i, with_noise(poses_.at("bright_rear_rear"), 2 * i + 1));
      } else {
        frame(frames, i, "level");
        if (f == "timestamp_backwards") rear_t = (first - 1) / 30.0 - 0.001 * (k + 1);
        if (f == "imu_non_finite") p = "nan";
        if (f == "imu_out_of_range") q = "50";
      }
      row(i, "auto", p, q, rear_t);
    }
    expect.push_back({first, i - 1, sg});
    for (int k = 0; k < 6; ++k, ++i) {
      frame(frames, i, "level");
      row(i, "auto", "0", "0", i / 30.0);
    }
  }
  const int steps = i;
  std::ofstream(frames / "replay.csv") << csv;
  const fs::path root = make_pwm_tree();
  const fs::path log = dir_ / "flight.csv", trace = dir_ / "trace.txt";
  const FlightRun r = flight("--replay '" + frames.string() + "' --pwm-root '" + root.string() + "' --log '" +
                             log.string() + "' --pwm-trace '" + trace.string() + "' --watchdog-s 0.25");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = read_csv(log);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(steps));
  const std::vector<Write> w_all = read_trace(trace, root.string());
  auto at = [&](int k, const char* col) { return rows[static_cast<std::size_t>(k)].at(col); };
  auto us = [&](int k, const char* col) { return std::stod(at(k, col)); };
  // The good steps in auto before the faults: tracked, with an estimate.
  for (int k = 5; k < 10; ++k) {
    EXPECT_EQ(at(k, "fault"), "none") << k;
    EXPECT_EQ(at(k, "control"), "tracking") << k;
    EXPECT_EQ(at(k, "fit_status"), "ok") << k;
    EXPECT_EQ(at(k, "imu"), "none") << k;
  }
  for (const Expect& e : expect) {
    const std::string f = e.seg.fault;
    const bool imu = f.rfind("imu_", 0) == 0;
    const int before = e.first - 1;
    SCOPED_TRACE(f + " from step " + std::to_string(e.first));
    ASSERT_EQ(at(before, "control"), "tracking");
    ASSERT_EQ(at(before, "aileron_state"), "active");
    for (int k = e.first; k <= e.last; ++k) {
      SCOPED_TRACE("step " + std::to_string(k));
      if (imu) {
        EXPECT_EQ(at(k, "imu"), f);
        EXPECT_EQ(at(k, "fault"), "none") << "the vision estimate itself is good";
      } else {
        EXPECT_EQ(at(k, "fault"), f);
        EXPECT_EQ(at(k, "fault_camera"), e.seg.camera);
        EXPECT_EQ(at(k, "roll_deg"), "nan") << "no value, not the previous one";
        EXPECT_EQ(at(k, "height_m"), "nan");
        EXPECT_EQ(at(k, "fit_status"), "skipped");
      }
      EXPECT_EQ(at(k, "control"), "handed_back");
      const double dt = (k - before) / 30.0;  // since the last command
      if (dt <= 0.25) {  // held: the pulse of the last command
        EXPECT_EQ(at(k, "aileron_state"), "active");
        EXPECT_EQ(at(k, "elevator_state"), "active");
        EXPECT_EQ(us(k, "aileron_us"), us(before, "aileron_us"));
        EXPECT_EQ(us(k, "elevator_us"), us(before, "elevator_us"));
      } else {  // the watchdog: neutral, then off
        EXPECT_EQ(at(k, "aileron_state"), "failsafe");
        EXPECT_EQ(at(k, "elevator_state"), "failsafe");
        EXPECT_EQ(us(k, "aileron_us"), 1500.0);
        EXPECT_EQ(us(k, "elevator_us"), 1500.0);
      }
    }
    // What reached the (fake) hardware: no write while held; if the fault
    // outlasted the watchdog, neutral then enable 0 at the first step past
    // 0.25 s, and enable 1 again on the first good step. (The trace's times
    // are the frame times to 0.1 ms: --pwm-trace writes %.4f.)
    const double t_before = before / 30.0, t_after = (e.last + 1) / 30.0;
    const bool failsafe = (e.last - before) / 30.0 > 0.25;
    const double t_trip = (before + 8) / 30.0;  // 8 steps = 0.267 s, the first beyond 0.25 s
    for (const char* ch : {"pwm0", "pwm1"}) {
      std::vector<Write> in_fault;
      for (const Write& x : w_all)
        if (x.t > t_before + 1e-3 && x.t < t_after - 1e-3 && x.file.rfind(std::string(ch) + "/", 0) == 0)
          in_fault.push_back(x);
      if (!failsafe) {
        EXPECT_TRUE(in_fault.empty()) << ch << ": written during a short hold";
        continue;
      }
      ASSERT_EQ(in_fault.size(), 2u) << ch;
      EXPECT_NEAR(in_fault[0].t, t_trip, 1e-3) << ch;
      EXPECT_EQ(in_fault[0].file, std::string(ch) + "/duty_cycle");
      EXPECT_EQ(in_fault[0].value, "1500000");
      EXPECT_EQ(in_fault[1].file, std::string(ch) + "/enable");
      EXPECT_EQ(in_fault[1].value, "0");
      bool rearmed = false;
      for (const Write& x : w_all)
        rearmed = rearmed || (std::fabs(x.t - t_after) < 1e-3 && x.file == std::string(ch) + "/enable" && x.value == "1");
      EXPECT_TRUE(rearmed) << ch;
    }
    // Recovered: tracking again on the first good step, bumpless from where the servos were.
    EXPECT_EQ(at(e.last + 1, "fault"), "none");
    EXPECT_EQ(at(e.last + 1, "control"), "tracking");
    EXPECT_EQ(at(e.last + 1, "aileron_state"), "active");
    const double from = failsafe ? 1500.0 : us(before, "aileron_us");
    EXPECT_NEAR(us(e.last + 1, "aileron_us"), from, 4.0 / 30.0 / (20.0 * deg) * 500.0 + 1.0) << "within one slew step";
  }
  EXPECT_NE(r.err.find("18 watchdog failsafe(s)"), std::string::npos) << r.err;  // 9 long faults, 2 servos each
}

// The application killed (SIGKILL: no handler runs, nothing is flushed at
// exit) while it replays a long flight: every line of the log is a complete,
// well-formed step, at most the last line is partial, the steps are
// consecutive from 0, they are the steps it had finished (the PWM trace,
// written before each step's log line, names the last step it reached), and
// they equal a complete run over the same steps.
TEST_F(FlightReplay, KilledMidRunTheLogHoldsEveryFinishedStep) {
  constexpr int w = 320, h = 240, distinct = 12, steps = 900, wait_rows = 24;
  render("level", 0.0, w, h);
  const fs::path frames = dir_ / "frames", ref = dir_ / "reference";
  fs::create_directories(frames);
  fs::create_directories(ref);
  for (int i = 0; i < distinct; ++i) {
    frame(frames, i, "level");
    frame(ref, i, "level");
  }
  // Manual, the aileron stick moving every step: every step writes a new
  // pulse, so the trace has one aileron line per step.
  auto replay_csv = [&](int n) {
    std::string csv = "frame,t_s,mode,aileron,elevator\n";
    for (int i = 0; i < n; ++i) {
      char b[96];
      std::snprintf(b, sizeof b, "%d,%.6f,manual,%.4f,0\n", i % distinct, i / 30.0, 0.6 * std::sin(0.37 * i));
      csv += b;
    }
    return csv;
  };
  std::ofstream(frames / "replay.csv") << replay_csv(steps);
  const fs::path root = make_pwm_tree();
  const fs::path log = dir_ / "killed.csv", trace = dir_ / "trace.txt", err = dir_ / "stderr.txt";
  std::vector<std::string> args = launcher();
  for (const std::string& a : {std::string(BEELINE_FLIGHT_EXE), std::string("--replay"), frames.string(),
                               std::string("--pwm-root"), root.string(), std::string("--log"), log.string(),
                               std::string("--pwm-trace"), trace.string()})
    args.push_back(a);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::FILE* e = std::freopen(err.string().c_str(), "w", stderr);
    (void)e;
    ::execvp(argv[0], argv.data());
    std::_Exit(127);
  }
  // Wait for the log to hold wait_rows steps (however loaded the machine), then kill.
  auto lines_in = [](const fs::path& p) {
    const std::string s = slurp(p);
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(600);
  bool exited = false;
  int status = 0;
  while (lines_in(log) < 1 + wait_rows && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(exited) << "beeline-flight ended before it was killed: " << slurp(err);
  // Then let it run 5 steps more (by its trace), so that the kill falls at
  // no particular point of the log's writing (a buffered log would now lag).
  auto last_traced_step = [&] {  // complete trace lines only: the file may be mid-write
    std::string text = slurp(trace);
    text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
    std::istringstream f(text);
    int last = -1;
    double t;
    std::string path, value;
    while (f >> t >> path >> value)
      if (path.size() >= 16 && path.compare(path.size() - 16, 16, "/pwm0/duty_cycle") == 0)
        last = static_cast<int>(std::lround(t * 30.0));
    return last;
  };
  const int target = last_traced_step() + 5;
  while (last_traced_step() < target && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_FALSE(exited) << "beeline-flight ended before it was killed: " << slurp(err);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "it finished the replay first: make it longer";

  const std::string text = slurp(log);
  std::vector<std::string> lines;
  std::size_t pos = 0;
  for (std::size_t nl; (nl = text.find('\n', pos)) != std::string::npos; pos = nl + 1)
    lines.push_back(text.substr(pos, nl - pos));
  const std::string partial = text.substr(pos);  // after the last newline: at most one partial line
  ASSERT_GE(lines.size(), static_cast<std::size_t>(1 + wait_rows));
  ASSERT_LT(lines.size(), static_cast<std::size_t>(1 + steps)) << "killed mid-run";
  auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::string c;
    std::istringstream ls(l);
    while (std::getline(ls, c, ',')) v.push_back(c);
    if (!l.empty() && l.back() == ',') v.push_back("");
    return v;
  };
  const std::vector<std::string> head = split(lines[0]);
  ASSERT_EQ(head.size(), 23u) << lines[0];
  ASSERT_EQ(head[0], "step");
  const int rows = static_cast<int>(lines.size()) - 1;
  for (int k = 0; k < rows; ++k) {
    const std::vector<std::string> v = split(lines[static_cast<std::size_t>(k + 1)]);
    ASSERT_EQ(v.size(), head.size()) << "line " << k + 2 << ": " << lines[static_cast<std::size_t>(k + 1)];
    EXPECT_EQ(v[0], std::to_string(k)) << "steps consecutive from 0";
    EXPECT_EQ(v[1], std::to_string(k % distinct));
    for (std::size_t c = 0; c < v.size(); ++c) {
      const std::string& name = head[c];
      if (name == "mode" || name == "fit_status" || name == "fault" || name == "fault_camera" || name == "imu" ||
          name == "control" || name == "aileron_state" || name == "elevator_state") {
        EXPECT_FALSE(v[c].empty()) << name;
        continue;
      }
      char* end = nullptr;
      std::strtod(v[c].c_str(), &end);
      EXPECT_TRUE(!v[c].empty() && end && *end == '\0') << "line " << k + 2 << " " << name << " = '" << v[c] << "'";
    }
  }
  // The steps it had finished: the trace's last aileron write is of step
  // rows - 1 (killed after that step's log line) or rows (killed between
  // the servo write and the log line).
  const int last_traced = last_traced_step();
  EXPECT_TRUE(last_traced == rows - 1 || last_traced == rows) << "traced " << last_traced << ", logged " << rows;
  // SIGKILL leaves the servo at its last written pulse (no handler runs; the
  // kernel keeps a PWM channel as it was): a whole value within the limits.
  // The fake tree's regular files can also be found empty, killed between
  // open(O_TRUNC) and write(), which real sysfs attributes never are.
  const std::string duty = slurp(root / "pwmchip0" / "pwm0" / "duty_cycle");
  if (!duty.empty()) {
    EXPECT_GE(std::stol(duty), 1000000) << duty;
    EXPECT_LE(std::stol(duty), 2000000) << duty;
  }

  // The same steps from a complete run (deterministic: the same frames, seeds and sticks).
  std::ofstream(ref / "replay.csv") << replay_csv(rows + 1);
  const fs::path root2 = dir_ / "pwm2";
  fs::rename(root, root2);
  const fs::path root_new = make_pwm_tree();
  const FlightRun full = flight("--replay '" + ref.string() + "' --pwm-root '" + root_new.string() + "' --log '" +
                                (dir_ / "full.csv").string() + "'");
  ASSERT_EQ(full.status, 0) << full.err;
  const std::string full_text = slurp(dir_ / "full.csv");
  std::vector<std::string> full_lines;
  pos = 0;
  for (std::size_t nl; (nl = full_text.find('\n', pos)) != std::string::npos; pos = nl + 1)
    full_lines.push_back(full_text.substr(pos, nl - pos));
  ASSERT_EQ(full_lines.size(), lines.size() + 1);
  auto without_timing = [](const std::string& l) { return l.substr(0, l.rfind(',')); };  // pipeline_ms is last
  EXPECT_EQ(full_lines[0], lines[0]);
  for (std::size_t k = 1; k < lines.size(); ++k)
    EXPECT_EQ(without_timing(lines[k]), without_timing(full_lines[k])) << "step " << k - 1;
  if (!partial.empty()) {
    const std::string next = without_timing(full_lines.back());
    const std::string cut = partial.substr(0, std::min(partial.size(), next.size()));
    EXPECT_EQ(cut, next.substr(0, cut.size())) << "the partial line is the next step's beginning";
  }
}

}  // namespace
