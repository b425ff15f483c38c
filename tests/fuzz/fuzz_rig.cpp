// The Kalibr camchain reader and the rig file (a camchain plus a `beeline`
// section) on arbitrary text. A rig that reads must pass check_rig, and
// format_rig -> parse_rig must give the same rig back, whose text is the same.
#include <cstddef>
#include <cstdint>
#include <string>

#include "calib_checks.hpp"

namespace bio = beeline::io;

namespace {

bool same_camera(const bio::CameraCalibration& a, const bio::CameraCalibration& b) {
  if (a.width != b.width || a.height != b.height) return false;
  if (a.model.fu != b.model.fu || a.model.fv != b.model.fv || a.model.u0 != b.model.u0 || a.model.v0 != b.model.v0)
    return false;
  for (int i = 0; i < 5; ++i)
    if (a.model.k[i] != b.model.k[i]) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  beeline_fuzz::check_stereo_result(bio::parse_kalibr_camchain(text));

  const bio::RigResult r = bio::parse_rig(text);
  if (!r.ok()) {
    beeline_fuzz::check_error_line(r.error);
    return 0;
  }
  BEELINE_FUZZ_CHECK(bio::check_rig(r.rig).empty());
  const std::string formatted = bio::format_rig(r.rig);
  const bio::RigResult back = bio::parse_rig(formatted);
  if (!back.ok()) {
    std::fprintf(stderr, "re-read failed: %s\n--- formatted:\n%s\n", back.error.c_str(), formatted.c_str());
    beeline_fuzz::fail("format_rig output does not read back");
  }
  const bio::Rig& a = r.rig;
  const bio::Rig& b = back.rig;
  BEELINE_FUZZ_CHECK(same_camera(a.cam0, b.cam0) && same_camera(a.cam1, b.cam1));
  BEELINE_FUZZ_CHECK(a.R_cam1_cam0 == b.R_cam1_cam0 && a.t_cam1_cam0 == b.t_cam1_cam0);
  BEELINE_FUZZ_CHECK(a.R_body_cam0 == b.R_body_cam0);
  BEELINE_FUZZ_CHECK(a.remap.width == b.remap.width && a.remap.height == b.remap.height);
  BEELINE_FUZZ_CHECK(a.remap.psi_min_deg == b.remap.psi_min_deg && a.remap.psi_max_deg == b.remap.psi_max_deg);
  BEELINE_FUZZ_CHECK(a.remap.r_max == b.remap.r_max);
  BEELINE_FUZZ_CHECK(a.match.window == b.match.window && a.match.num_disparities == b.match.num_disparities);
  if (bio::format_rig(b) != formatted) {
    std::fprintf(stderr, "--- first:\n%s\n--- second:\n%s\n", formatted.c_str(), bio::format_rig(b).c_str());
    beeline_fuzz::fail("format_rig is not a fixed point");
  }
  return 0;
}
