// beeline calibrate-stereo FRONT REAR --rig RIG.yaml -o OUT.yaml: the rear
// camera's correction rotation from raw frames of a distant scene (chapter
// 3.2; see cmd_calibrate.cpp). Built only with NLopt and the rig file
// libraries (BEELINE_HAVE_CALIBRATE).
#pragma once

namespace CLI {
class App;
}

namespace beeline_cli {

// Registers the `calibrate-stereo` subcommand; its options live in the
// command's own storage until run_calibrate() is called.
void add_calibrate(CLI::App& app);

// Runs the command: 0, or 2 after a one-line error.
int run_calibrate();

}  // namespace beeline_cli
