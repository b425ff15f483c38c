// Where beeline-flight's frame pairs come from: the cameras (ports/libcamera)
// or a replay folder. See README.md beside this file for the replay format.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "beeline/core/image.hpp"
#include "beeline/io/image_io.hpp"

namespace beeline_flight {

struct FrameInput {
  long index = 0;
  double t_s = 0.0;  // replay: the file's time; live: seconds since start
  bool have_frame = false;  // false: nothing arrived for this time step (camera loss / stale)
  // A camera whose frame did not come has a null view (replay: its file is missing).
  beeline::ImageView<const std::uint8_t> front, rear;
  bool has_timestamps = false;  // the cameras' exposure timestamps below are known
  std::int64_t front_timestamp_ns = 0, rear_timestamp_ns = 0;
  double skew_us = 0.0;
  // Replay only: the pilot's inputs for this frame, when the file gives them.
  std::string mode;  // "", "manual" or "auto"
  bool has_manual = false;
  double manual_aileron = 0.0, manual_elevator = 0.0;  // normalised [-1, 1]
  bool has_rates = false;
  double p_rad_s = 0.0, q_rad_s = 0.0;  // IMU roll and pitch rates
};

enum class SourceResult { frame, no_frame, end, lost };

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills `in` (have_frame says whether a pair came). no_frame: a time step
  // without a pair (stale); lost: the cameras are gone (error() says why).
  virtual SourceResult next(FrameInput& in) = 0;
  virtual void release() {}
  virtual std::string error() const { return error_; }
  virtual std::string summary() const { return ""; }

 protected:
  std::string error_;
};

// A replay folder:
//   DIR/front_NNNN.pgm|png, DIR/rear_NNNN.pgm|png   frame pairs, N from 0 (4 digits or more)
//   DIR/replay.csv (optional): header, then one row per time step:
//     frame,t_s[,mode][,aileron,elevator][,p_rad_s,q_rad_s][,front_t_s,rear_t_s]
//   a row whose frame files are both missing is a time step without a pair
//   (camera loss); one file missing is a pair with that camera's frame
//   missing. p_rad_s, q_rad_s may be nan or inf (a recorded bad IMU sample).
//   front_t_s, rear_t_s are the cameras' exposure timestamps (default t_s),
//   which may repeat or go backwards as a faulty camera's do; t_s, the
//   application's clock, must increase. Without replay.csv the frames run
//   from 0 to the first missing pair at --fps.
class ReplaySource : public FrameSource {
 public:
  // "" on success, else the error.
  std::string open(const std::string& dir, double fps) {
    dir_ = dir;
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return dir + ": not a folder (--replay needs a folder of frame pairs)";
    const std::string csv = dir + "/replay.csv";
    std::ifstream f(csv);
    if (f) {
      std::string line;
      if (!std::getline(f, line)) return csv + ": empty";
      const std::vector<std::string> head = split(line);
      std::map<std::string, std::size_t> col;
      for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
      if (!col.count("frame")) return csv + ": the header has no 'frame' column";
      const char* known[] = {"frame", "t_s", "mode", "aileron", "elevator", "p_rad_s", "q_rad_s", "front_t_s", "rear_t_s"};
      for (const std::string& h : head) {
        bool ok = false;
        for (const char* k : known) ok = ok || h == k;
        if (!ok)
          return csv + ": unknown column '" + h +
                 "' (known: frame, t_s, mode, aileron, elevator, p_rad_s, q_rad_s, front_t_s, rear_t_s)";
      }
      if (col.count("aileron") != col.count("elevator")) return csv + ": give both aileron and elevator, or neither";
      if (col.count("p_rad_s") != col.count("q_rad_s")) return csv + ": give both p_rad_s and q_rad_s, or neither";
      if (col.count("front_t_s") != col.count("rear_t_s")) return csv + ": give both front_t_s and rear_t_s, or neither";
      long lineno = 1;
      double last_t = -1e300;
      while (std::getline(f, line)) {
        ++lineno;
        if (line.empty() || line == "\r") continue;
        const std::vector<std::string> v = split(line);
        const std::string where = csv + ":" + std::to_string(lineno) + ": ";
        if (v.size() != head.size()) return where + "expected " + std::to_string(head.size()) + " fields";
        Row r;
        if (!to_long(v[col["frame"]], r.frame) || r.frame < 0) return where + "frame must be a non-negative integer";
        r.t_s = static_cast<double>(rows_.size()) / fps;
        if (col.count("t_s") && !to_double(v[col["t_s"]], r.t_s)) return where + "t_s is not a number";
        if (!(r.t_s > last_t)) return where + "t_s must increase";
        last_t = r.t_s;
        if (col.count("mode")) {
          r.mode = v[col["mode"]];
          if (r.mode != "manual" && r.mode != "auto") return where + "mode must be manual or auto";
        }
        if (col.count("aileron")) {
          r.has_manual = true;
          if (!to_double(v[col["aileron"]], r.ail) || !to_double(v[col["elevator"]], r.elev) || r.ail < -1 ||
              r.ail > 1 || r.elev < -1 || r.elev > 1)
            return where + "aileron and elevator must be numbers in [-1, 1]";
        }
        if (col.count("p_rad_s")) {
          r.has_rates = true;
          if (!to_double(v[col["p_rad_s"]], r.p, true) || !to_double(v[col["q_rad_s"]], r.q, true))
            return where + "p_rad_s and q_rad_s must be numbers (nan and inf allowed)";
        }
        r.front_t = r.rear_t = r.t_s;
        if (col.count("front_t_s") &&
            (!to_double(v[col["front_t_s"]], r.front_t) || !to_double(v[col["rear_t_s"]], r.rear_t)))
          return where + "front_t_s and rear_t_s must be numbers";
        rows_.push_back(r);
      }
      if (rows_.empty()) return csv + ": no rows";
    } else {
      for (long i = 0;; ++i) {
        if (path("front", i).empty() || path("rear", i).empty()) break;
        Row r;
        r.frame = i;
        r.t_s = static_cast<double>(i) / fps;
        r.front_t = r.rear_t = r.t_s;
        rows_.push_back(r);
      }
      if (rows_.empty()) return dir + ": no frame pairs (front_0000.pgm|png and rear_0000.pgm|png) and no replay.csv";
    }
    return "";
  }

  SourceResult next(FrameInput& in) override {
    if (pos_ >= rows_.size()) return SourceResult::end;
    const Row& r = rows_[pos_++];
    in = FrameInput{};
    in.index = r.frame;
    in.t_s = r.t_s;
    in.mode = r.mode;
    in.has_manual = r.has_manual;
    in.manual_aileron = r.ail;
    in.manual_elevator = r.elev;
    in.has_rates = r.has_rates;
    in.p_rad_s = r.p;
    in.q_rad_s = r.q;
    const std::string fp = path("front", r.frame), rp = path("rear", r.frame);
    if (fp.empty() && rp.empty()) return SourceResult::no_frame;
    front_ = fp.empty() ? beeline::io::GreyImage{} : beeline::io::load_grey(fp);
    rear_ = rp.empty() ? beeline::io::GreyImage{} : beeline::io::load_grey(rp);
    if ((!fp.empty() && !front_.ok()) || (!rp.empty() && !rear_.ok())) {
      error_ = !fp.empty() && !front_.ok() ? front_.error : rear_.error;
      return SourceResult::lost;
    }
    if (!fp.empty() && !rp.empty() && (front_.width != rear_.width || front_.height != rear_.height)) {
      error_ = fp + " and " + rp + ": sizes differ";
      return SourceResult::lost;
    }
    in.have_frame = true;
    if (!fp.empty()) in.front = front_.view();
    if (!rp.empty()) in.rear = rear_.view();
    in.has_timestamps = true;
    in.front_timestamp_ns = std::llround(r.front_t * 1e9);
    in.rear_timestamp_ns = std::llround(r.rear_t * 1e9);
    return SourceResult::frame;
  }

  // The size of the first pair (for the default rig), or false.
  bool first_size(int& w, int& h, std::string& err) const {
    for (const Row& r : rows_) {
      const std::string fp = path("front", r.frame);
      if (fp.empty()) continue;
      const beeline::io::GreyImage g = beeline::io::load_grey(fp);
      if (!g.ok()) {
        err = g.error;
        return false;
      }
      w = g.width;
      h = g.height;
      return true;
    }
    err = dir_ + ": no frame pair to replay";
    return false;
  }

 private:
  struct Row {
    long frame = 0;
    double t_s = 0;
    double front_t = 0, rear_t = 0;  // the cameras' exposure timestamps
    std::string mode;
    bool has_manual = false, has_rates = false;
    double ail = 0, elev = 0, p = 0, q = 0;
  };
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> v;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
      v.push_back(cell);
    }
    if (!line.empty() && line.back() == ',') v.push_back("");
    return v;
  }
  // A number; nan and inf only when allow_non_finite.
  static bool to_double(const std::string& s, double& v, bool allow_non_finite = false) {
    if (s.empty()) return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && (allow_non_finite || std::isfinite(v));
  }
  static bool to_long(const std::string& s, long& v) {
    if (s.empty()) return false;
    char* end = nullptr;
    v = std::strtol(s.c_str(), &end, 10);
    return end && *end == '\0';
  }
  std::string path(const char* side, long i) const {
    char name[64];
    for (const char* ext : {"pgm", "png"}) {
      std::snprintf(name, sizeof name, "/%s_%04ld.%s", side, i, ext);
      const std::string p = dir_ + name;
      struct stat st {};
      if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return p;
    }
    return "";
  }

  std::string dir_;
  std::vector<Row> rows_;
  std::size_t pos_ = 0;
  beeline::io::GreyImage front_, rear_;
};

// The cameras (camera_source.cpp, built with ports/libcamera).
struct CameraOptions {
  std::string front = "0", rear = "1";
  int width = 640, height = 480;
  double fps = 30.0;
  double tolerance_us = 125.0;
  double stale_s = 0.25;  // a time step without a pair after this long
  double lost_s = 2.0;    // no pair for this long: the cameras are lost
};
std::unique_ptr<FrameSource> open_cameras(const CameraOptions& o, std::string& error);

}  // namespace beeline_flight
