// Checks the rear correction of a rig file against a known rotation:
//   beeline_rig_rotation_check RIG.yaml AX AY AZ TOL
// with the rear camera's true mounting error small_rotation(AX, AY, AZ)
// (degrees, as `beeline render --rear-error-deg`); passes if the rig's
// R_corr = R_cam1_cam0^T is within TOL degrees of it.
#include <cstdio>
#include <cstdlib>

#include "beeline/io/calibration.hpp"
#include "beeline/io/stereo_align.hpp"
#include "beeline/sim/render.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s RIG.yaml AX AY AZ TOL (degrees)\n", argv[0]);
    return 2;
  }
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const beeline::io::RigResult r = beeline::io::read_rig(argv[1]);
  if (!r.ok()) {
    std::fprintf(stderr, "%s\n", r.error.c_str());
    return 2;
  }
  const double ax = std::atof(argv[2]), ay = std::atof(argv[3]), az = std::atof(argv[4]), tol = std::atof(argv[5]);
  const auto truth = beeline::sim::small_rotation(ax * deg, ay * deg, az * deg);
  const double err = beeline::io::rotation_angle_between(r.rig.R_cam1_cam0.transpose(), truth) / deg;
  std::printf("rear correction error %.4f deg (tolerance %g)\n", err, tol);
  return err < tol ? 0 : 1;
}
