// beeline render --scene arena|terrain -o DIR [options]
//
// Renders the raw frames of the front and rear fisheye cameras of a coaxial
// rig (include/beeline/sim/render.hpp) and writes
//   DIR/front.png, DIR/rear.png         raw frames (8-bit grey)
//   DIR/truth_range.pfm                 radial distance rho (m) per remapped pixel, NaN: no hit
//   DIR/truth_disparity.pfm             K / rho (px), NaN: no hit
//   DIR/truth.json                      pose, local ground plane, scene, cameras, rig, layout
// all or none (staged, then renamed). Errors: one line on stderr, status 2.
#include "cli_common.hpp"
#include "cmd_render.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "beeline/io/atomic_file.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/io/pfm.hpp"
#include "beeline/sim/render.hpp"
#include "beeline/sim/scene.hpp"

namespace beeline_cli {
namespace {

constexpr double deg = 3.14159265358979323846 / 180.0;
const double unset = std::numeric_limits<double>::quiet_NaN();

struct RenderArgs {
  std::string scene;
  std::string dir;
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double height_m = unset;    // arena 0.575, terrain 10
  double x_m = 0.0;
  double baseline_m = unset;  // arena 0.094, terrain 0.2
  int width = 1280;
  int height = 960;
  int supersample = 2;
  double noise = 0.0;
  std::uint64_t seed = 1;
  double blur = 0.0;
  double gain_rear = 1.0;
  std::vector<double> rear_error_deg;
  int remap_width = 0;  // 0: the scene's default layout
  int remap_height = 0;
  double r_max = unset;
  bool gorge = false;
  bool obstacle = false;
};

RenderArgs& options() {
  static RenderArgs o;
  return o;
}




std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string matrix_json(const Eigen::Matrix<double, 3, 3>& m) {
  std::string s = "[";
  for (int i = 0; i < 3; ++i) {
    s += i ? ", [" : "[";
    for (int j = 0; j < 3; ++j) s += (j ? ", " : "") + num(m(i, j));
    s += "]";
  }
  return s + "]";
}

std::string camera_json(const beeline::RemapCamera& c) {
  const auto& m = c.model;
  return "{\"model\": \"kannala_brandt\", \"width\": " + std::to_string(c.raw_width) +
         ", \"height\": " + std::to_string(c.raw_height) + ", \"fu\": " + num(m.fu) + ", \"fv\": " + num(m.fv) +
         ", \"u0\": " + num(m.u0) + ", \"v0\": " + num(m.v0) + ", \"k\": [" + num(m.k[0]) + ", " + num(m.k[1]) +
         ", " + num(m.k[2]) + ", " + num(m.k[3]) + ", " + num(m.k[4]) + "], \"R_body_cam\": " +
         matrix_json(c.R_body_cam) + ", \"R_corr\": " + matrix_json(c.R_corr) + "}";
}

std::string plane_json(const beeline::sim::LocalPlane& p) {
  if (!p.valid) return "null";
  return "{\"roll_deg\": " + num(p.roll_rad / deg) + ", \"pitch_deg\": " + num(p.pitch_rad / deg) +
         ", \"height_m\": " + num(p.height_m) + ", \"normal_body\": [" + num(p.normal_body.x) + ", " +
         num(p.normal_body.y) + ", " + num(p.normal_body.z) + "]}";
}

int check(const RenderArgs& o, bool arena) {
  if (o.scene != "arena" && o.scene != "terrain") return fail("--scene " + o.scene + ": must be arena or terrain");
  if (o.width < 64 || o.width > 8192) return fail("--width " + std::to_string(o.width) + ": must be 64 to 8192");
  if (o.height < 64 || o.height > 8192) return fail("--height " + std::to_string(o.height) + ": must be 64 to 8192");
  if (o.supersample < 1 || o.supersample > 8)
    return fail("--supersample " + std::to_string(o.supersample) + ": must be 1 to 8");
  if (!(std::fabs(o.roll_deg) < 90.0)) return fail("--roll-deg: must be within (-90, 90)");
  if (!(std::fabs(o.pitch_deg) < 90.0)) return fail("--pitch-deg: must be within (-90, 90)");
  if (!std::isnan(o.height_m)) {
    if (arena && !(o.height_m > 0.0 && o.height_m < 1.15))
      return fail("--height-m: must be inside the arena, 0 to 1.15 m above the floor");
    if (!arena && !(o.height_m > 0.0 && o.height_m <= 10000.0)) return fail("--height-m: must be above 0 and at most 10000");
  }
  if (!std::isfinite(o.x_m)) return fail("--x-m: must be finite");
  if (arena && !(std::fabs(o.x_m) < 1.6)) return fail("--x-m: must be inside the arena, within (-1.6, 1.6) m");
  if (!std::isnan(o.baseline_m) && !(o.baseline_m > 0.0 && o.baseline_m <= 10.0))
    return fail("--baseline-m: must be above 0 and at most 10");
  if (!(o.noise >= 0.0 && o.noise <= 100.0)) return fail("--noise: must be 0 to 100 grey levels");
  if (!(o.blur >= 0.0 && o.blur <= 20.0)) return fail("--blur: must be 0 to 20 px");
  if (!(o.gain_rear > 0.0 && o.gain_rear <= 10.0)) return fail("--gain-rear: must be above 0 and at most 10");
  for (double a : o.rear_error_deg)
    if (!(std::fabs(a) <= 10.0)) return fail("--rear-error-deg: each angle must be within [-10, 10] degrees");
  if (o.remap_width != 0 && (o.remap_width < 16 || o.remap_width > 4096))
    return fail("--remap-width " + std::to_string(o.remap_width) + ": must be 16 to 4096");
  if (o.remap_height != 0 && (o.remap_height < 16 || o.remap_height > 4096))
    return fail("--remap-height " + std::to_string(o.remap_height) + ": must be 16 to 4096");
  if (!std::isnan(o.r_max) && !(o.r_max > 0.0 && o.r_max <= 100.0)) return fail("--r-max: must be above 0 and at most 100");
  if (arena && (o.gorge || o.obstacle)) return fail("--gorge and --obstacle apply to --scene terrain only");
  return 0;
}

}  // namespace

void add_render(CLI::App& app) {
  RenderArgs& o = options();
  CLI::App* r = app.add_subcommand(
      "render",
      "Render raw fisheye frames of a coaxial rig in a synthetic scene, with ground truth: DIR/front.png, "
      "DIR/rear.png, DIR/truth_range.pfm, DIR/truth_disparity.pfm (remapped layout, NaN: no hit), DIR/truth.json");
  r->add_option("--scene", o.scene, "arena (the chapter's range-test box) or terrain (textured hills)")->required();
  r->add_option("-o,--output", o.dir, "Output folder (created if missing)")->required();
  r->add_option("--roll-deg", o.roll_deg, "Roll, degrees")->capture_default_str();
  r->add_option("--pitch-deg", o.pitch_deg, "Pitch, degrees")->capture_default_str();
  r->add_option("--height-m", o.height_m,
                "Height of the front nodal point above the ground below (arena: the floor; default 0.575 m, the axis "
                "at mid-height; terrain: 10 m)");
  r->add_option("--x-m", o.x_m, "Position along the track (arena: from the centre), m")->capture_default_str();
  r->add_option("--width", o.width, "Raw frame width, px")->capture_default_str();
  r->add_option("--height", o.height, "Raw frame height, px")->capture_default_str();
  r->add_option("--supersample", o.supersample, "N x N rays per raw pixel, 1 to 8")->capture_default_str();
  r->add_option("--noise", o.noise, "Gaussian sensor noise, grey levels (sigma)")->capture_default_str();
  r->add_option("--seed", o.seed, "Scene and noise seed, 0 to 2^64 - 1")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  r->add_option("--baseline-m", o.baseline_m, "Stereo baseline, m (default: arena 0.094, terrain 0.2)");
  r->add_option("--blur", o.blur, "Gaussian blur of the raw frames, sigma in px")->capture_default_str();
  r->add_option("--gain-rear", o.gain_rear, "Gain of the rear camera relative to the front")->capture_default_str();
  r->add_option("--rear-error-deg", o.rear_error_deg,
                "Rear camera calibration error: rotation about its own x, y, z axes, degrees (3 values)")
      ->expected(3);
  r->add_option("--remap-width", o.remap_width, "Truth layout columns (default 200)");
  r->add_option("--remap-height", o.remap_height, "Truth layout rows (default: arena 96, terrain 288)");
  r->add_option("--r-max", o.r_max, "Truth layout forward ratio r_max (default: arena 1.2, terrain 3.5)");
  r->add_flag("--gorge", o.gorge, "Terrain: add gorge walls at y = +-12 m");
  r->add_flag("--obstacle", o.obstacle, "Terrain: add a cylindrical obstacle 20 m ahead");
}

int run_render() {
  using namespace beeline::sim;
  const RenderArgs& o = options();
  const bool arena = o.scene == "arena";
  if (int rc = check(o, arena)) return rc;

  // The scene's defaults: the arena's system parameters are those of the
  // end-to-end test (tests/render_test.cpp), the terrain's Table 1.
  const double baseline = std::isnan(o.baseline_m) ? (arena ? 0.094 : 0.2) : o.baseline_m;
  beeline::RemapParams layout;
  layout.width = o.remap_width ? o.remap_width : 200;
  layout.height = o.remap_height ? o.remap_height : (arena ? 96 : 288);
  layout.r_max = std::isnan(o.r_max) ? (arena ? 1.2 : 3.5) : o.r_max;

  RenderPose pose;
  pose.roll_rad = o.roll_deg * deg;
  pose.pitch_rad = o.pitch_deg * deg;
  pose.height_m = std::isnan(o.height_m) ? (arena ? 0.575 : 10.0) : o.height_m;
  pose.x_m = o.x_m;

  std::unique_ptr<Scene> scene;
  std::string scene_json;
  if (arena) {
    ArenaParams ap;
    ap.seed = o.seed;
    scene = std::make_unique<ArenaScene>(ap);
    scene_json = "{\"name\": \"arena\", \"length_m\": " + num(ap.length_m) + ", \"width_m\": " + num(ap.width_m) +
                 ", \"height_m\": " + num(ap.height_m) + ", \"circle_diameter_m\": [" + num(ap.min_diameter_m) +
                 ", " + num(ap.max_diameter_m) + "], \"white\": " + num(ap.white) + ", \"black\": " + num(ap.black) +
                 ", \"seed\": " + std::to_string(o.seed) + "}";
  } else {
    TerrainParams tp;
    tp.seed = o.seed;
    tp.gorge = o.gorge;
    tp.obstacle = o.obstacle;
    scene = std::make_unique<TerrainScene>(tp);
    scene_json = "{\"name\": \"terrain\", \"hill_amplitude_m\": " + num(tp.hill_amplitude_m) +
                 ", \"hill_wavelength_m\": " + num(tp.hill_wavelength_m) + ", \"ridge_height_m\": " +
                 num(tp.ridge_height_m) + ", \"ridge_x_m\": " + num(tp.ridge_x_m) + ", \"ridge_width_m\": " +
                 num(tp.ridge_width_m) + ", \"gorge\": " + (tp.gorge ? "true" : "false") +
                 ", \"gorge_half_width_m\": " + num(tp.gorge_half_width_m) + ", \"obstacle\": " +
                 (tp.obstacle ? "true" : "false") + ", \"obstacle_xy_m\": [" + num(tp.obstacle_x_m) + ", " +
                 num(tp.obstacle_y_m) + "], \"obstacle_radius_m\": " + num(tp.obstacle_radius_m) +
                 ", \"obstacle_height_m\": " + num(tp.obstacle_height_m) + ", \"texture_scale_m\": " +
                 num(tp.texture_scale_m) + ", \"max_range_m\": " + num(tp.max_range_m) +
                 ", \"seed\": " + std::to_string(o.seed) + "}";
  }
  Vec3 origin;
  if (!scene->origin(pose, origin)) return fail("pose: the rig is not inside the free space of the scene");

  RenderRig rig = default_rig(o.width, o.height, baseline);
  if (o.rear_error_deg.size() == 3)
    rig.rear.R_corr = small_rotation(o.rear_error_deg[0] * deg, o.rear_error_deg[1] * deg, o.rear_error_deg[2] * deg);
  beeline::sim::RenderOptions ro;
  ro.gain_rear = o.gain_rear;
  ro.blur_sigma_px = o.blur;
  ro.noise_sigma = o.noise;
  ro.noise_seed = o.seed;

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const StereoRenderer renderer(rig, o.supersample);
  const auto t1 = clock::now();
  std::vector<std::uint8_t> front, rear;
  if (!renderer.render(*scene, pose, ro, front, rear)) return fail("render: the pose is not possible in the scene");
  const auto t2 = clock::now();
  TruthMaps truth;
  if (!render_truth(*scene, pose, layout, baseline, truth)) return fail("truth: bad layout or pose");
  std::size_t hits = 0;
  for (float v : truth.range) hits += std::isfinite(v) ? 1u : 0u;

  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  if (ec) return fail(o.dir + ": cannot create the folder: " + ec.message());
  const std::string base = o.dir + "/";
  std::vector<Output> outputs;
  outputs.push_back({base + "front.png", beeline::io::encode_png_grey({front.data(), o.width, o.height})});
  outputs.push_back({base + "rear.png", beeline::io::encode_png_grey({rear.data(), o.width, o.height})});
  for (const Output& out : outputs)
    if (out.bytes.empty()) return fail(out.path + ": cannot encode PNG");
  outputs.push_back({base + "truth_range.pfm", beeline::io::encode_pfm({truth.range.data(), layout.width, layout.height})});
  outputs.push_back(
      {base + "truth_disparity.pfm", beeline::io::encode_pfm({truth.disparity.data(), layout.width, layout.height})});

  const std::string json =
      "{\n  \"scene\": " + scene_json + ",\n  \"pose\": {\"roll_deg\": " + num(o.roll_deg) +
      ", \"pitch_deg\": " + num(o.pitch_deg) + ", \"height_m\": " + num(pose.height_m) + ", \"x_m\": " + num(pose.x_m) +
      ", \"y_m\": " + num(pose.y_m) + ", \"origin_world_m\": [" + num(origin.x) + ", " + num(origin.y) + ", " +
      num(origin.z) + "]},\n" +
      "  \"frames\": \"world z down; body-to-world R = R_y(pitch) R_x(roll); body x forward, y right, z down\",\n" +
      "  \"local_plane\": {\"definition\": \"scene: the ground plane under the pose (arena floor; terrain tangent "
      "plane vertically below the aircraft); fit: the exact disparity-space least-squares plane of the true "
      "disparities of the remapped pixels that see the ground\", \"scene\": " +
      plane_json(truth.scene_plane) + ", \"fit\": " + plane_json(truth.fit_plane) +
      ", \"ground_pixels\": " + std::to_string(truth.ground_pixels) + "},\n" +
      "  \"rig\": {\"baseline_m\": " + num(baseline) + ", \"K_m_px\": " + num(truth.k_m_px) +
      ", \"rear_nodal_point_body_m\": [" + num(-baseline) + ", 0, 0]},\n" +
      "  \"cameras\": {\"front\": " + camera_json(rig.front) + ",\n              \"rear\": " + camera_json(rig.rear) +
      "},\n" + "  \"remap\": {\"width\": " + std::to_string(layout.width) + ", \"height\": " +
      std::to_string(layout.height) + ", \"psi_min_deg\": " + num(layout.psi_min_deg) + ", \"psi_max_deg\": " +
      num(layout.psi_max_deg) + ", \"r_max\": " + num(layout.r_max) + "},\n" +
      "  \"render\": {\"supersample\": " + std::to_string(o.supersample) + ", \"noise_sigma\": " + num(o.noise) +
      ", \"blur_sigma_px\": " + num(o.blur) + ", \"gain_front\": 1, \"gain_rear\": " + num(o.gain_rear) +
      ", \"seed\": " + std::to_string(o.seed) + "},\n" +
      "  \"truth\": {\"range\": \"truth_range.pfm\", \"disparity\": \"truth_disparity.pfm\", \"pixels_hit\": " +
      std::to_string(hits) + "}\n}\n";
  outputs.push_back({base + "truth.json", std::vector<std::uint8_t>(json.begin(), json.end())});
  if (int rc = write_outputs(outputs)) return rc;

  using ms = std::chrono::duration<double, std::milli>;
  std::printf("beeline render: %s, %dx%d x 2, supersample %d, roll %g pitch %g deg, height %g m: rays %.0f ms, "
              "frames %.0f ms; truth %dx%d, K %.4g m px, %zu px hit -> %s\n",
              o.scene.c_str(), o.width, o.height, o.supersample, o.roll_deg, o.pitch_deg, pose.height_m,
              ms(t1 - t0).count(), ms(t2 - t1).count(), layout.width, layout.height, truth.k_m_px, hits, o.dir.c_str());
  return 0;
}

}  // namespace beeline_cli
