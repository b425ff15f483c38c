// `beeline demo -o DIR`: the synthetic coaxial world flown in closed loop by
// the flight controller (run-in, terrain following at 10 m over hills and a
// ridge, an S-shaped banked turn, a gorge; --scripted: a scripted path) at
// the camera rate, with the embedded pipeline (remap, Scharr, SAD, RANSAC
// plane fit, cylinder clearance, gorge balance) run on every rendered frame,
// its estimate the controller's input. Writes DIR/demo.csv (estimate and truth per frame),
// DIR/attitude_height.png and DIR/clearance.png (gnuplot, estimate against
// truth over time, as the chapter's Fig. 10 and 15), DIR/disparity_overlay.png
// (one remapped frame with its disparities, as Fig. 8), DIR/summary.md (also
// printed on stdout) and DIR/plots.gp (the gnuplot script).
#pragma once

#include <CLI/CLI.hpp>

namespace beeline_cli {

// Registers the subcommand; its options live in the command's own storage.
void add_demo(CLI::App& app);
// Every error prints one line on stderr and returns 2.
int run_demo();

}  // namespace beeline_cli
