// Writes the disparity maps of the `beeline fit` tests as PFM (front frame,
// --axis y: W = 200 columns of azimuth, H = 288 rows; NaN where invalid):
//   plane_pfm plane OUT ROLL_DEG PITCH_DEG HEIGHT_M SEED   a ground plane, 0.25 px noise
//   plane_pfm obstacle OUT ROLL_DEG PITCH_DEG HEIGHT_M SEED   the same with a 30 % obstacle block
//   plane_pfm nan|zeros|inf|small OUT                       the bad inputs
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "beeline/io/pfm.hpp"
#include "plane_synth.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: plane_pfm MODE OUT [ROLL PITCH HEIGHT SEED]\n");
    return 2;
  }
  const std::string mode = argv[1], out = argv[2];
  synth::Config cfg;
  const int W = cfg.rays.width, H = cfg.rays.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> px(static_cast<std::size_t>(W * H), nan);
  int w = W, h = H;
  if (mode == "plane" || mode == "obstacle") {
    if (argc != 7) return 2;
    const synth::Pose pose{std::atof(argv[3]) * synth::deg, std::atof(argv[4]) * synth::deg, std::atof(argv[5])};
    std::mt19937 gen(static_cast<unsigned>(std::atoi(argv[6])));
    std::vector<beeline::disparity_q4> q4;
    synth::render(cfg, pose, gen, q4);
    if (mode == "obstacle") synth::add_obstacle(cfg, gen, 0.30, 3.0, q4);
    for (std::size_t i = 0; i < q4.size(); ++i)
      if (q4[i] >= 0) px[i] = static_cast<float>(q4[i]) / 16.0f;
  } else if (mode == "zeros") {
    for (std::size_t i = 0; i < px.size(); i += 2) px[i] = 0.0f;
  } else if (mode == "inf") {
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = 3.0f;
    px[1234] = std::numeric_limits<float>::infinity();
  } else if (mode == "small") {
    w = h = 10;
    px.assign(100, 1.0f);
  } else if (mode != "nan") {
    return 2;
  }
  std::string error;
  if (!beeline::io::write_pfm(out, w, h, px.data(), &error)) {
    std::fprintf(stderr, "plane_pfm: %s\n", error.c_str());
    return 2;
  }
  return 0;
}
