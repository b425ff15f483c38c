// `beeline fit DISP.pfm`: roll, pitch, height and the collision-free cylinder
// from a disparity map (the --axis y convention: columns are azimuth, rows
// the forward ratio, front row k matching rear row k + d), as one JSON object.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/geometry/ranging.hpp"
#include "beeline/geometry/rays.hpp"

namespace beeline_cli {

struct FitOptions {
  std::string disparity;
  double baseline_mm = 200.0;  // chapter Table 1
  int cols = 200;
  int rows = 288;
  double psi_min_deg = -100.0;
  double psi_max_deg = 100.0;
  double r_max = 3.5;
  bool ransac = false;
  unsigned long long seed = 1;
};

void add_fit(CLI::App& app, FitOptions& o);
// Prints the JSON object on stdout; every error prints one line on stderr
// and returns 2 (a fit that fails on a readable map also prints its JSON,
// with its status and null numbers, before the error line).
int run_fit(const FitOptions& o);

constexpr int fit_max_side = 4096;  // the ray table's capacity (the fits' proven bounds)
using FitRays = beeline::RayTable<fit_max_side, fit_max_side>;

// The fit and the JSON object of `beeline fit` on a disparity map in the fit
// convention (shared with `beeline run`): guarded closed form, or RANSAC with
// the seed; the cylinder. Prints the JSON (null numbers if the fit fails) and
// returns the fit's status.
beeline::Status fit_and_print(beeline::ImageView<const beeline::disparity_q4> map, const FitRays& rays,
                              const beeline::Ranging<double>& rng, bool ransac, unsigned long long seed);

}  // namespace beeline_cli
