// What every successful calibration read must satisfy, for the harnesses.
#pragma once

#include <cmath>
#include <string>

#include "beeline/io/calibration.hpp"
#include "fuzz_util.hpp"

namespace beeline_fuzz {

// An error is one line (the readers' promise).
inline void check_error_line(const std::string& e) {
  BEELINE_FUZZ_CHECK(e.find('\n') == std::string::npos && e.find('\r') == std::string::npos);
}

inline void check_camera(const beeline::io::CameraCalibration& c) {
  BEELINE_FUZZ_CHECK(std::isfinite(c.model.fu) && c.model.fu > 0 && std::isfinite(c.model.fv) && c.model.fv > 0);
  BEELINE_FUZZ_CHECK(std::isfinite(c.model.u0) && std::isfinite(c.model.v0));
  BEELINE_FUZZ_CHECK(c.width >= 0 && c.height >= 0 && c.width <= 65536 && c.height <= 65536);
  // The model is usable: one projection on the axis and one off it, no crash.
  double u = 0, v = 0;
  (void)c.model.project(0.0, 0.0, 1.0, u, v);
  (void)c.model.project(0.3, -0.2, 0.9, u, v);
}

inline void check_stereo_result(const beeline::io::StereoResult& r) {
  if (!r.ok()) {
    check_error_line(r.error);
    return;
  }
  check_camera(r.stereo.cam0);
  check_camera(r.stereo.cam1);
  BEELINE_FUZZ_CHECK(r.stereo.R_cam1_cam0.allFinite() && r.stereo.t_cam1_cam0.allFinite());
  // A rig from it is either accepted or refused with one line.
  check_error_line(beeline::io::check_rig(beeline::io::make_rig(r.stereo)));
}

}  // namespace beeline_fuzz
