// The single-precision path of the geometry stage, instantiated for float:
// compiled by the rules test rules.geometry_float_path with
// -Wdouble-promotion -Wfloat-conversion -Werror (and the project's
// warnings), so that no double arithmetic hides in what firmware runs.
// (Ray-table generation, rays_generate.hpp, is start-up/offline code in double.)
// The estimate built from the fit (health/estimate.hpp) is held to the same.
#include "beeline/geometry/clearance.hpp"
#include "beeline/geometry/plane_fit.hpp"
#include "beeline/geometry/plane_fit_3d.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/ransac.hpp"
#include "beeline/geometry/rays.hpp"
#include "beeline/health/estimate.hpp"

namespace {
beeline::RayTable<200, 288> rays;
beeline::disparity_q4 disp[288][200];
beeline::Point3<float> pts[16];
beeline::Clearance<float> profile[20];
}  // namespace

int main() {
  using beeline::Status;
  const beeline::ImageView<const beeline::disparity_q4> d(&disp[0][0], 200, 288);
  beeline::Ranging<float> rng;
  int bad = 0;
  bad += beeline::make_ranging(0.2f, 288, 3.5f, rng) != Status::ok;
  beeline::PlaneEstimate<float> e;
  bad += beeline::fit_plane(d, rays, rng.k_m_px, e) != Status::ok;
  bad += beeline::fit_plane_guarded(d, rays, rng.k_m_px, beeline::PlaneFitParams{}, e) != Status::ok;
  bad += beeline::fit_plane_3d(d, rays, rng, e) != Status::ok;
  beeline::Plane3d<float> p3;
  bad += beeline::fit_plane_3d(pts, 16, p3) != Status::ok;
  beeline::RansacParams rp;
  rp.irls_iterations = 1;
  beeline::RansacResult<float> r;
  bad += beeline::fit_plane_ransac(d, rays, rng.k_m_px, rp, r) != Status::ok;
  beeline::Clearance<float> cyl;
  bad += beeline::cylinder_clearance(d, rng, cyl) != Status::ok;
  bad += beeline::clearance_profile(d, rng, 20, profile) != Status::ok;
  beeline::Balance<float> bal;
  bad += beeline::gorge_balance(d, rays, rng, bal) != Status::ok;
  float P[3];
  bad += beeline::reproject(disp[0][0], 0, 0, rays, rng, P) ? 0 : 1;
  bad += beeline::plane_objective(d, rays, e.q) > 0.0f;
  beeline::PlaneSums sums;
  bad += beeline::add_plane_point(sums, rays, 1, 2, disp[2][1]) ? 0 : 1;
  bad += beeline::solve_plane(sums, rng.k_m_px, e) != Status::ok;
  bad += static_cast<int>(rng.radial_m(16) > 1.0f) + static_cast<int>(rng.radial_mm(16));
  const beeline::FrameHealth health;
  bad += beeline::make_estimate(health, Status::ok, r, 0).valid ? 0 : 1;
  bad += beeline::make_estimate(health, Status::ok, e, 0).valid ? 0 : 1;
  return bad;
}
