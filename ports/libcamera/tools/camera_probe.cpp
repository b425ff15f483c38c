// beeline-camera-probe: opens the rig's two cameras with ports/libcamera,
// captures a few pairs and prints the timestamp skew and the drops.
//   beeline-camera-probe [--front ID|INDEX] [--rear ID|INDEX] [--width W] [--height H]
//                        [--fps F] [--frames N] [--tolerance-us T] [--list]
// Errors: one line on stderr, exit status 2 (no camera, one camera, ...).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "beeline/ports/capture.hpp"

namespace {
int fail(const std::string& m) {
  std::fprintf(stderr, "beeline-camera-probe: error: %s\n", m.c_str());
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  beeline::ports::CaptureConfig cfg;
  long frames = 30;
  bool list = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        fail(std::string(name) + " needs a value");
        std::exit(2);
      }
      return argv[++i];
    };
    char* end = nullptr;
    if (a == "--front") cfg.front = value("--front");
    else if (a == "--rear") cfg.rear = value("--rear");
    else if (a == "--width") cfg.width = static_cast<int>(std::strtol(value("--width"), &end, 10));
    else if (a == "--height") cfg.height = static_cast<int>(std::strtol(value("--height"), &end, 10));
    else if (a == "--fps") cfg.fps = std::strtod(value("--fps"), &end);
    else if (a == "--frames") frames = std::strtol(value("--frames"), &end, 10);
    else if (a == "--tolerance-us") cfg.pairing.tolerance_ns = 1000 * std::strtol(value("--tolerance-us"), &end, 10);
    else if (a == "--list") list = true;
    else return fail("unknown argument '" + a + "' (see the comment at the top of camera_probe.cpp)");
    if (end && *end) return fail(a + ": not a number");
  }
  if (list) {
    std::string err;
    const auto ids = beeline::ports::StereoCapture::list_cameras(&err);
    if (!err.empty()) return fail(err);
    for (std::size_t i = 0; i < ids.size(); ++i) std::printf("%zu: %s\n", i, ids[i].c_str());
    if (ids.empty()) std::printf("no camera\n");
    return 0;
  }
  if (frames < 1 || frames > 100000) return fail("--frames must be 1 to 100000");
  beeline::ports::StereoCapture cap;
  if (auto s = cap.open(cfg); s != beeline::ports::CaptureStatus::ok) return fail(cap.last_error());
  if (auto s = cap.start(); s != beeline::ports::CaptureStatus::ok) return fail(cap.last_error());
  std::printf("front %s, rear %s, %dx%d at %g fps\n", cap.front_id().c_str(), cap.rear_id().c_str(), cfg.width,
              cfg.height, cfg.fps);
  for (long n = 0; n < frames; ++n) {
    beeline::ports::CapturedPair p;
    if (auto s = cap.next(p, std::chrono::milliseconds(2000)); s != beeline::ports::CaptureStatus::ok) {
      cap.stop();
      return fail(cap.last_error());
    }
    std::printf("pair %ld: front seq %u rear seq %u skew %+.1f us\n", n, p.front_sequence, p.rear_sequence,
                static_cast<double>(p.skew_ns) / 1000.0);
    cap.release(p);
  }
  const auto st = cap.stats();
  std::printf("pairs %ld, dropped front %ld rear %ld, camera gaps front %ld rear %ld, skew max %.1f us rms %.1f us\n",
              st.pairs, st.dropped[0], st.dropped[1], st.missing[0], st.missing[1],
              static_cast<double>(st.skew_max_abs_ns) / 1000.0, st.skew_rms_ns / 1000.0);
  cap.stop();
  return 0;
}
