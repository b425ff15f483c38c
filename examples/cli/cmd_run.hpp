// `beeline run FRONT REAR --rig RIG.yaml`: the pipeline on one pair of raw
// fisheye frames, real or rendered (remap with the rig's tables, Scharr,
// bidirectional SAD), then the fit of `beeline fit`, printing the same JSON.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace beeline_cli {

struct RunOptions {
  std::string front;
  std::string rear;
  std::string rig;
  std::string disparity_out;  // optional PFM of the disparities (the fit's convention, NaN invalid)
  std::string remapped_out;   // optional PNG: the remapped front | rear frames side by side
  bool ransac = false;
  unsigned long long seed = 1;
  int texture = -1;  // SAD texture threshold; -1: the rig's matcher default
};

void add_run(CLI::App& app, RunOptions& o);
// Prints the JSON object on stdout; every error prints one line on stderr
// and returns 2.
int run_run(const RunOptions& o);

}  // namespace beeline_cli
