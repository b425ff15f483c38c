// `beeline fit`: see cmd_fit.hpp.
#include "cli_common.hpp"
#include "cmd_fit.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays_generate.hpp"
#include "beeline/io/pfm.hpp"

namespace beeline_cli {
namespace {

using beeline_cli::exit_error;
using beeline_cli::fail;

constexpr int max_side = fit_max_side;
using Rays = FitRays;


std::string number(double v, const char* fmt = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// A machine-readable name for the JSON's "status" (the message goes to stderr).
const char* status_name(beeline::Status s) {
  using beeline::Status;
  switch (s) {
    case Status::ok: return "ok";
    case Status::too_few_points: return "too_few_points";
    case Status::degenerate_support: return "degenerate_support";
    case Status::plane_at_infinity: return "plane_at_infinity";
    case Status::non_finite: return "non_finite";
    case Status::no_solution: return "no_solution";
    default: return "error";
  }
}

}  // namespace

void add_fit(CLI::App& app, FitOptions& o) {
  CLI::App* f = app.add_subcommand(
      "fit",
      "Roll, pitch and height of the ground plane, and the collision-free cylinder, from a disparity map (PFM in the "
      "front frame, --axis y: columns azimuth, rows forward ratio; NaN where invalid). Prints one JSON object.");
  f->add_option("DISP", o.disparity, "Disparities, PFM, px")->required();
  f->add_option("--baseline-mm", o.baseline_mm, "Stereo baseline, mm")->capture_default_str();
  f->add_option("--cols", o.cols, "Remapped image columns W (azimuth); must match the PFM")->capture_default_str();
  f->add_option("--rows", o.rows, "Remapped image rows H (forward ratio); must match the PFM")->capture_default_str();
  f->add_option("--psi-min-deg", o.psi_min_deg, "Azimuth of the left edge, deg from down towards right")
      ->capture_default_str();
  f->add_option("--psi-max-deg", o.psi_max_deg, "Azimuth of the right edge, deg")->capture_default_str();
  f->add_option("--r-max", o.r_max, "Forward viewing factor r_max, 0 < r_max < 8")->capture_default_str();
  f->add_flag("--ransac", o.ransac, "Robust fit: RANSAC in disparity space, then closed-form refits on the inliers");
  f->add_option("--seed", o.seed, "RANSAC seed")->capture_default_str();
}

int run_fit(const FitOptions& o) {
  using beeline::Status;
  using beeline::to_string;
  if (!std::isfinite(o.baseline_mm) || !(o.baseline_mm > 0.0) || o.baseline_mm > 1e6)
    return fail("--baseline-mm: " + std::string(to_string(Status::bad_parameter)) + " (above 0 mm, finite)");
  if (o.cols < 1 || o.cols > max_side) return fail("--cols " + std::to_string(o.cols) + ": must be 1 to 4096");
  if (o.rows < 1 || o.rows > max_side) return fail("--rows " + std::to_string(o.rows) + ": must be 1 to 4096");

  auto rays = std::make_unique<Rays>();  // 48 kB: on the heap in the desktop CLI
  beeline::RayParams rp;
  rp.width = o.cols;
  rp.height = o.rows;
  rp.psi_min_deg = o.psi_min_deg;
  rp.psi_max_deg = o.psi_max_deg;
  rp.r_max = o.r_max;
  if (Status s = beeline::generate_ray_table(rp, *rays); s != Status::ok)
    return fail("--psi-min-deg/--psi-max-deg/--r-max: " + std::string(to_string(s)) +
                " (-180 <= psi min < psi max <= 180, 0 < r max < 8)");
  beeline::Ranging<double> rng;
  if (Status s = beeline::make_ranging(o.baseline_mm / 1000.0, o.rows, o.r_max, rng); s != Status::ok)
    return fail("ranging: " + std::string(to_string(s)));

  const beeline::io::PfmImage pfm = beeline::io::read_pfm(o.disparity);
  if (!pfm.ok()) return fail(pfm.error);
  if (pfm.width != o.cols || pfm.height != o.rows)
    return fail(o.disparity + " is " + std::to_string(pfm.width) + "x" + std::to_string(pfm.height) + ", --cols/--rows " +
                std::to_string(o.cols) + "x" + std::to_string(o.rows) + ": " + to_string(Status::size_mismatch));
  std::vector<beeline::disparity_q4> disp(pfm.pixels.size());
  const beeline::ImageView<beeline::disparity_q4> dv(disp.data(), pfm.width, pfm.height);
  if (Status s = beeline::quantize_disparities({pfm.pixels.data(), pfm.width, pfm.height}, dv); s != Status::ok)
    return fail(o.disparity + ": " + to_string(s) + (s == Status::too_large ? " (disparities of 2048 px or more)" : ""));
  const beeline::ImageView<const beeline::disparity_q4> map = dv;
  const Status st = fit_and_print(map, *rays, rng, o.ransac, o.seed);
  if (st != Status::ok) return fail("fit " + o.disparity + ": " + to_string(st));
  return 0;
}

beeline::Status fit_and_print(beeline::ImageView<const beeline::disparity_q4> map, const FitRays& rays,
                              const beeline::Ranging<double>& rng, bool ransac, unsigned long long seed) {
  using beeline::Status;
  long valid = 0;
  for (int k = 0; k < map.height; ++k)
    for (int c = 0; c < map.width; ++c) valid += map(c, k) >= 0 ? 1 : 0;

  beeline::PlaneEstimate<double> est;
  long inliers = 0;
  Status st = Status::ok;
  if (ransac) {
    beeline::RansacParams p;
    p.seed = seed;
    beeline::RansacResult<double> r;
    st = beeline::fit_plane_ransac(map, rays, rng.k_m_px, p, r);
    est = r.plane;
    inliers = r.inliers;
  } else {
    st = beeline::fit_plane_guarded(map, rays, rng.k_m_px, beeline::PlaneFitParams{}, est);
    inliers = est.points;  // the closed form uses every valid pixel the censoring guard keeps
  }
  beeline::Clearance<double> cyl;
  const Status cs = beeline::cylinder_clearance(map, rng, cyl);
  const bool ok = st == Status::ok;
  constexpr double deg = 180.0 / 3.14159265358979323846;
  std::printf(
      "{\"roll_deg\": %s, \"pitch_deg\": %s, \"height_m\": %s, \"residual_px\": %s, \"points\": %ld, "
      "\"inliers\": %ld, \"cylinder_radius_m\": %s, \"cylinder_support\": %d, \"method\": \"%s\", \"k_m_px\": %s, "
      "\"status\": \"%s\"}\n",
      ok ? number(est.roll_rad * deg).c_str() : "null", ok ? number(est.pitch_rad * deg).c_str() : "null",
      ok ? number(est.height_m).c_str() : "null", ok ? number(est.residual_px).c_str() : "null", valid,
      ok ? inliers : 0L, cs == Status::ok && cyl.valid ? number(cyl.radius_m).c_str() : "null",
      beeline::clearance_default_support, ransac ? "ransac" : "closed_form", number(rng.k_m_px).c_str(),
      status_name(st));
  return st;
}

}  // namespace beeline_cli
