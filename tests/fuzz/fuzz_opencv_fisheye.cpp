// The OpenCV cv::fisheye FileStorage reader (YAML, or XML when the text
// starts with '<') on arbitrary text, with the default keys and with a
// stereo file's K1/D1.
#include <cstddef>
#include <cstdint>
#include <string>

#include "calib_checks.hpp"

namespace {

void check(const beeline::io::CameraResult& r) {
  if (!r.ok()) {
    beeline_fuzz::check_error_line(r.error);
    return;
  }
  beeline_fuzz::check_camera(r.camera);
  // A nominal pair of it is either accepted or refused with one line.
  beeline_fuzz::check_error_line(beeline::io::check_rig(beeline::io::make_rig(r.camera, r.camera, 0.2)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check(beeline::io::parse_opencv_fisheye(text));
  check(beeline::io::parse_opencv_fisheye(text, {"K1", "D1"}));
  return 0;
}
