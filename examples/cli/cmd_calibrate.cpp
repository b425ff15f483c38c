// beeline calibrate-stereo FRONT REAR --rig RIG.yaml -o OUT.yaml [options]
//
// Stereo alignment (chapter 3.2, include/beeline/io/stereo_align.hpp): from
// raw frames of a distant scene (disparity ~0), finds the 3-DOF rotation of
// the rear camera that minimises the mean absolute difference between the
// two remapped views (NLopt's BOBYQA, coarse to fine), and writes the rig
// with the refined rear correction: cam1.T_cn_cnm1's rotation part, its
// translation turned with it so that the rear camera's centre stays where it
// was (everything else is kept). One progress line per
// objective evaluation on stderr, the report on stdout; the output rig is
// written atomically, only on success. Errors: one line on stderr, status 2.
#include "cli_common.hpp"
#include "cmd_calibrate.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "beeline/io/calibration.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/io/stereo_align.hpp"

namespace beeline_cli {
namespace {

constexpr double deg = 3.14159265358979323846 / 180.0;

struct CalibrateArgs {
  std::string front, rear, rig, out;
  double bound_deg = 5.0;
  int levels = 3;
  int grid_scale = 2;
  int max_evaluations = 300;
  bool quiet = false;
};

CalibrateArgs& options() {
  static CalibrateArgs o;
  return o;
}


}  // namespace

void add_calibrate(CLI::App& app) {
  CalibrateArgs& o = options();
  CLI::App* c = app.add_subcommand(
      "calibrate-stereo",
      "Refine the rear camera's correction rotation (cam1.T_cn_cnm1's rotation) from raw frames of a distant scene: "
      "minimises the mean absolute difference of the two remapped views (BOBYQA); writes the refined rig");
  c->add_option("FRONT", o.front, "Raw front (cam0) frame of a distant scene: PNG, PGM or PPM")->required();
  c->add_option("REAR", o.rear, "Raw rear (cam1) frame, taken at the same time")->required();
  c->add_option("--rig", o.rig, "Rig file (rig.md): cameras, mounting, remap layout; its rear correction is the start")
      ->required();
  c->add_option("-o,--output", o.out, "Output rig file (may be the input: written atomically)")->required();
  c->add_option("--bound-deg", o.bound_deg, "Search bound per rotation component about the start, degrees (0..45]")
      ->capture_default_str();
  c->add_option("--levels", o.levels, "Coarse-to-fine levels (frames halved per level), 1..6")->capture_default_str();
  c->add_option("--grid-scale", o.grid_scale, "Alignment grid: the rig's remap layout times this, 1..8")
      ->capture_default_str();
  c->add_option("--max-evaluations", o.max_evaluations, "Objective evaluations per level, 10..100000")
      ->capture_default_str();
  c->add_flag("--quiet", o.quiet, "No progress lines on stderr");
}

int run_calibrate() {
  const CalibrateArgs& o = options();
  if (!(o.bound_deg > 0.0 && o.bound_deg <= 45.0)) return fail("--bound-deg: must be above 0 and at most 45");
  if (o.levels < 1 || o.levels > 6) return fail("--levels " + std::to_string(o.levels) + ": must be 1 to 6");
  if (o.grid_scale < 1 || o.grid_scale > 8)
    return fail("--grid-scale " + std::to_string(o.grid_scale) + ": must be 1 to 8");
  if (o.max_evaluations < 10 || o.max_evaluations > 100000)
    return fail("--max-evaluations " + std::to_string(o.max_evaluations) + ": must be 10 to 100000");

  beeline::io::RigResult rr = beeline::io::read_rig(o.rig);
  if (!rr.ok()) return fail(rr.error);
  beeline::io::Rig rig = rr.rig;
  const beeline::io::GreyImage front = beeline::io::load_grey(o.front);
  if (!front.ok()) return fail(front.error);
  const beeline::io::GreyImage rear = beeline::io::load_grey(o.rear);
  if (!rear.ok()) return fail(rear.error);
  if (std::string e = beeline::io::check_frame_sizes(rig, front.width, front.height, rear.width, rear.height);
      !e.empty())
    return fail(o.rig + ": " + e);

  const beeline::io::RigRemapCameras cams = beeline::io::remap_cameras(rig);
  beeline::io::StereoAlignParams ap;
  ap.layout = rig.remap;
  ap.layout.width = rig.remap.width * o.grid_scale;
  ap.layout.height = rig.remap.height * o.grid_scale;
  ap.levels = o.levels;
  ap.bound_deg = o.bound_deg;
  ap.max_evaluations = o.max_evaluations;
  const bool quiet = o.quiet;
  const beeline::io::StereoAlignResult res = beeline::io::align_stereo(
      front.view(), rear.view(), cams.front, cams.rear, ap, [quiet](const beeline::io::StereoAlignProgress& p) {
        if (quiet) return;
        std::fprintf(stderr,
                     "calibrate-stereo: level %d eval %3d: w [%+.4f %+.4f %+.4f] deg, mean |front - rear| %.3f "
                     "(best %.3f) over %zu px\n",
                     p.level, p.evaluation, p.w_deg.x(), p.w_deg.y(), p.w_deg.z(), p.cost, p.best_cost, p.pixels);
      });
  if (!res.ok()) return fail(res.error);
  if (res.at_bound)
    return fail("the correction reached --bound-deg " + std::to_string(o.bound_deg) +
                " (is the scene distant and textured, the rig right?); nothing written");

  // RemapCamera's rear R_corr is R_cam1_cam0^T (remap_cameras). The rear
  // camera only turns: its centre in cam0's frame, c = -R^T t, stays where
  // it was (on the axis), so the translation turns with it: t = -R c.
  const beeline::io::CalibVec3 centre = -(rig.R_cam1_cam0.transpose() * rig.t_cam1_cam0);
  rig.R_cam1_cam0 = res.R_corr.transpose();
  rig.t_cam1_cam0 = -(rig.R_cam1_cam0 * centre);
  if (beeline::io::WriteResult w = beeline::io::write_rig(o.out, rig); !w.ok()) return fail(w.error);
  const beeline::io::AlignVec3 total = beeline::io::rotation_log(res.R_corr) / deg;
  std::printf("beeline calibrate-stereo: mean |front - rear| %.3f -> %.3f grey levels over %zu px; correction "
              "w [%+.4f %+.4f %+.4f] deg (%.4f deg), rear R_corr now %.4f deg from the identity; %d evaluations -> %s\n",
              res.cost_before, res.cost_after, res.pixels, res.w_deg.x(), res.w_deg.y(), res.w_deg.z(),
              res.w_deg.norm(), total.norm(), res.evaluations, o.out.c_str());
  return 0;
}

}  // namespace beeline_cli
