// `beeline run`: see cmd_run.hpp. The stages are the embedded ones, called
// one by one at the rig's sizes (Pipeline<> fixes its sizes in the type; a
// rig file may choose others): remap with tables generated from the rig,
// scharr_u8 along the rows' forward axis, SadMatcher with the rig's window
// and disparities, then fit_and_print (cmd_fit.hpp).
#include "cli_common.hpp"
#include "cmd_fit.hpp"
#include "cmd_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/io/calibration.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/io/matching_frame.hpp"
#include "beeline/io/pfm.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"
#include "beeline/stereo/sad.hpp"

namespace beeline_cli {
namespace {

using Matcher = beeline::SadMatcher<fit_max_side, 64>;

// One camera's table, in vectors (the CLI's sizes are the rig file's).
struct Table {
  std::vector<std::uint8_t> codes;
  std::vector<std::uint32_t> starts;
  std::vector<beeline::RemapTap> taps;
  beeline::RemapTableView view;
};

beeline::Status make_table(const beeline::RemapCamera& cam, const beeline::RemapParams& p, Table& t) {
  std::size_t n = 0;
  if (beeline::Status s = beeline::remap_table_tap_count(cam, p, n); s != beeline::Status::ok) return s;
  t.codes.assign(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height), 0);
  t.starts.assign(static_cast<std::size_t>(p.height) + 1, 0);
  t.taps.assign(n, beeline::RemapTap{});
  return beeline::generate_remap_table(
      cam, p, {t.codes.data(), t.codes.size(), t.starts.data(), t.starts.size(), t.taps.data(), t.taps.size()}, t.view);
}

}  // namespace

void add_run(CLI::App& app, RunOptions& o) {
  CLI::App* r = app.add_subcommand(
      "run",
      "The pipeline on one pair of raw fisheye frames (PGM, PPM or PNG; colour is converted to grey): remap with "
      "the rig's tables, Scharr, bidirectional SAD, then the ground-plane fit and the cylinder. Prints the JSON "
      "object of `beeline fit`.");
  r->add_option("FRONT", o.front, "Front camera's raw frame (cam0)")->required();
  r->add_option("REAR", o.rear, "Rear camera's raw frame (cam1)")->required();
  r->add_option("--rig", o.rig, "Rig file (a Kalibr camchain plus a beeline section)")->required();
  r->add_option("--disparity", o.disparity_out, "Also write the disparities, PFM (beeline fit's input)");
  r->add_option("--remapped", o.remapped_out, "Also write the remapped front | rear frames, PNG");
  r->add_flag("--ransac", o.ransac, "Robust fit: RANSAC in disparity space, then closed-form refits on the inliers");
  r->add_option("--seed", o.seed, "RANSAC seed")->capture_default_str();
  r->add_option("--texture", o.texture, "SAD texture threshold, 0 (off) to 100000; default: the rig's (off)");
}

int run_run(const RunOptions& o) {
  using beeline::Status;
  using beeline::to_string;
  if (o.texture < -1 || o.texture > 100000) return fail("--texture " + std::to_string(o.texture) + ": must be 0 to 100000");
  const beeline::io::RigResult rr = beeline::io::read_rig(o.rig);
  if (!rr.ok()) return fail(rr.error);
  const beeline::io::Rig& rig = rr.rig;
  const beeline::io::GreyImage front = beeline::io::load_grey(o.front);
  if (!front.ok()) return fail(front.error);
  const beeline::io::GreyImage rear = beeline::io::load_grey(o.rear);
  if (!rear.ok()) return fail(rear.error);
  if (std::string e = beeline::io::check_frame_sizes(rig, front.width, front.height, rear.width, rear.height); !e.empty())
    return fail(o.rig + ": " + e);
  const beeline::RemapParams& rp = rig.remap;
  const int w = rp.width, h = rp.height;
  if (w > fit_max_side || h > fit_max_side)
    return fail(o.rig + ": beeline.remap: " + std::to_string(w) + "x" + std::to_string(h) + " is above " +
                std::to_string(fit_max_side) + " px a side");

  // Tables, remap, Scharr.
  const beeline::io::RigRemapCameras cams = beeline::io::remap_cameras(rig);
  Table tf, tr;
  if (Status s = make_table(cams.front, rp, tf); s != Status::ok) return fail(o.rig + ": front remap table: " + to_string(s));
  if (Status s = make_table(cams.rear, rp, tr); s != Status::ok) return fail(o.rig + ": rear remap table: " + to_string(s));
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint8_t> remapped(2 * n), grad(2 * n);
  const beeline::ImageView<std::uint8_t> mf(remapped.data(), w, h), mr(remapped.data() + n, w, h);
  const beeline::ImageView<std::uint8_t> gf(grad.data(), w, h), gr(grad.data() + n, w, h);
  if (Status s = beeline::remap(tf.view, front.view(), mf); s != Status::ok) return fail("remap " + o.front + ": " + to_string(s));
  if (Status s = beeline::remap(tr.view, rear.view(), mr); s != Status::ok) return fail("remap " + o.rear + ": " + to_string(s));
  if (Status s = beeline::scharr_u8(beeline::ImageView<const std::uint8_t>(mf), gf, beeline::Axis::y); s != Status::ok)
    return fail("scharr: " + std::string(to_string(s)));
  if (Status s = beeline::scharr_u8(beeline::ImageView<const std::uint8_t>(mr), gr, beeline::Axis::y); s != Status::ok)
    return fail("scharr: " + std::string(to_string(s)));

  // Bidirectional SAD with the rig's window and disparities.
  beeline::MatchParams mp = rig.match;
  if (o.texture >= 0) mp.texture_threshold = o.texture;
  auto matcher = std::make_unique<Matcher>();
  if (Status s = matcher->configure(mp, w, h); s != Status::ok)
    return fail(o.rig + ": beeline.matcher (window " + std::to_string(mp.window) + ", disparities " +
                std::to_string(mp.num_disparities) + " at " + std::to_string(w) + "x" + std::to_string(h) + "): " + to_string(s));
  std::vector<beeline::disparity_q4> disp(n);
  const beeline::ImageView<beeline::disparity_q4> dv(disp.data(), w, h);
  if (Status s = matcher->match(beeline::ImageView<const std::uint8_t>(gf), beeline::ImageView<const std::uint8_t>(gr), dv);
      s != Status::ok)
    return fail("match: " + std::string(to_string(s)));

  // The optional outputs, all or none, before the JSON.
  std::vector<Output> outputs;
  if (!o.disparity_out.empty()) {
    const std::vector<float> px = beeline::io::to_image_frame(dv, beeline::Axis::y, w, h);
    outputs.push_back({o.disparity_out, beeline::io::encode_pfm({px.data(), w, h})});
  }
  if (!o.remapped_out.empty()) {
    std::vector<std::uint8_t> side(2 * n);
    for (int k = 0; k < h; ++k) {
      std::copy(mf.row(k), mf.row(k) + w, side.data() + static_cast<std::size_t>(k) * 2 * w);
      std::copy(mr.row(k), mr.row(k) + w, side.data() + static_cast<std::size_t>(k) * 2 * w + w);
    }
    outputs.push_back({o.remapped_out, beeline::io::encode_png_grey({side.data(), 2 * w, h})});
    if (outputs.back().bytes.empty()) return fail(o.remapped_out + ": cannot encode PNG");
  }
  if (int e = write_outputs(outputs); e != 0) return e;

  // The fit, as `beeline fit` on the same map.
  auto rays = std::make_unique<FitRays>();
  beeline::RayParams rayp;
  rayp.width = w;
  rayp.height = h;
  rayp.psi_min_deg = rp.psi_min_deg;
  rayp.psi_max_deg = rp.psi_max_deg;
  rayp.r_max = rp.r_max;
  if (Status s = beeline::generate_ray_table(rayp, *rays); s != Status::ok) return fail(o.rig + ": rays: " + to_string(s));
  beeline::Ranging<double> rng;
  if (Status s = beeline::make_ranging(rig.baseline(), h, rp.r_max, rng); s != Status::ok)
    return fail(o.rig + ": ranging (baseline " + std::to_string(rig.baseline()) + " m): " + to_string(s));
  const Status st = fit_and_print(beeline::ImageView<const beeline::disparity_q4>(dv), *rays, rng, o.ransac, o.seed);
  if (st != Status::ok) return fail("fit: " + std::string(to_string(st)));
  return 0;
}

}  // namespace beeline_cli
