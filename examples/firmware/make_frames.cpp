// Test frames for the firmware: raw front and rear fisheye frames of the
// synthetic terrain (sim/render.hpp), rendered on the host for a rig file's
// cameras (e.g. examples/rigs/mcu_320x240.yaml) over a set of poses, into
// one frames file (frame_core.hpp's format).
//
//   beeline_fw_frames OUT.bin COUNT RIG.yaml
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "beeline/io/calibration.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: beeline_fw_frames OUT.bin COUNT RIG.yaml\n");
    return 2;
  }
  const int count = std::atoi(argv[2]);
  const beeline::io::RigResult rr = beeline::io::read_rig(argv[3]);
  if (!rr.ok()) {
    std::fprintf(stderr, "beeline_fw_frames: %s\n", rr.error.c_str());
    return 2;
  }
  using namespace beeline::sim;
  const beeline::io::RigRemapCameras cams = beeline::io::remap_cameras(rr.rig);
  RenderRig rig;
  rig.front = cams.front;
  rig.rear = cams.rear;
  rig.baseline_m = rr.rig.baseline();
  const int w = rig.front.raw_width, h = rig.front.raw_height;
  if (count < 0 || count > 1000 || rig.rear.raw_width != w || rig.rear.raw_height != h) {
    std::fprintf(stderr, "beeline_fw_frames: bad count, or the cameras' sizes differ\n");
    return 2;
  }
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const StereoRenderer renderer(rig, 2);
  TerrainParams tp;
  tp.seed = 7;
  const TerrainScene scene(tp);
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  std::FILE* f = std::fopen(argv[1], "wb");
  if (f == nullptr) {
    std::fprintf(stderr, "beeline_fw_frames: cannot write %s\n", argv[1]);
    return 2;
  }
  const std::uint32_t header[4] = {0x52464C42u /* "BLFR" */, static_cast<std::uint32_t>(w),
                                   static_cast<std::uint32_t>(h), static_cast<std::uint32_t>(count)};
  bool ok = std::fwrite(header, sizeof header, 1, f) == 1;
  std::vector<std::uint8_t> front, rear;
  for (int i = 0; i < count && ok; ++i) {
    RenderPose pose;
    pose.roll_rad = (-8.0 + 16.0 * std::fmod(0.37 * i, 1.0)) * deg;
    pose.pitch_rad = (-5.0 + 10.0 * std::fmod(0.61 * i + 0.2, 1.0)) * deg;
    pose.height_m = 4.0 + 8.0 * std::fmod(0.23 * i + 0.5, 1.0);
    pose.x_m = 3.0 * i;
    ro.noise_seed = 100 + static_cast<std::uint64_t>(i);
    if (!renderer.render(scene, pose, ro, front, rear)) {
      std::fprintf(stderr, "beeline_fw_frames: pose %d not possible\n", i);
      ok = false;
      break;
    }
    ok = std::fwrite(front.data(), 1, front.size(), f) == front.size() &&
         std::fwrite(rear.data(), 1, rear.size(), f) == rear.size();
  }
  if (std::fclose(f) != 0 || !ok) {
    std::fprintf(stderr, "beeline_fw_frames: failed writing %s\n", argv[1]);
    std::remove(argv[1]);
    return 2;
  }
  std::printf("beeline_fw_frames: %d pairs of %dx%d -> %s\n", count, w, h, argv[1]);
  return 0;
}
