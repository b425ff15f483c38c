// beeline-flight end to end: rendered frame pairs (sim/render.hpp) replayed
// with --replay through the pipeline, the controller and the servos, against
// a fake sysfs PWM tree; the assertions are on the pulse widths written
// (--pwm-trace records every sysfs write) and on the CSV log.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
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

class FlightReplay : public beeline_test::ScratchDirTest {
 protected:
  void write_pgm(const fs::path& p, const std::vector<std::uint8_t>& px) {
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "P5\n%d %d\n255\n", raw_w, raw_h);
    std::fwrite(px.data(), 1, px.size(), f);
    std::fclose(f);
  }

  // Renders the terrain at `roll_deg` into frames/pose_<name>_{front,rear}.pgm.
  void render(const std::string& name, double roll_deg) {
    namespace sim = beeline::sim;
    static const sim::RenderRig rig = sim::default_rig(raw_w, raw_h, 0.2);
    static const sim::StereoRenderer renderer(rig, 1);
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
    std::vector<std::uint8_t> front, rear;
    ASSERT_TRUE(renderer.render(scene, pose, ro, front, rear));
    poses_[name + "_front"] = front;
    poses_[name + "_rear"] = rear;
  }

  void frame(const fs::path& dir, int index, const std::string& pose) {
    char b[32];
    std::snprintf(b, sizeof b, "front_%04d.pgm", index);
    write_pgm(dir / b, poses_[pose + "_front"]);
    std::snprintf(b, sizeof b, "rear_%04d.pgm", index);
    write_pgm(dir / b, poses_[pose + "_rear"]);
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
    const std::string cmd = std::string("'") + BEELINE_FLIGHT_EXE + "' " + args + " 2> '" + err + "'";
    FlightRun r;
    const int s = std::system(cmd.c_str());
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    r.err = slurp(err);
    return r;
  }

  std::map<std::string, std::vector<std::uint8_t>> poses_;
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

}  // namespace
