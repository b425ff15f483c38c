// beeline render: synthetic raw fisheye frames of the coaxial rig and their
// ground truth (see cmd_render.cpp).
#pragma once

namespace CLI {
class App;
}

namespace beeline_cli {

// Registers the `render` subcommand on app; its options live in the
// command's own storage until run_render() is called.
void add_render(CLI::App& app);

// Runs the command with the parsed options: 0, or 2 after a one-line error.
int run_render();

}  // namespace beeline_cli
