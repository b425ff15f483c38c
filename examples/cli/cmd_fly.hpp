// `beeline fly`: the chapter's closed-loop protocol (section 4.2) in the
// synthetic world, flown by the cascaded controller through the real pipeline.
#pragma once

#include <CLI/CLI.hpp>

namespace beeline_cli {

void add_fly(CLI::App& app);
int run_fly();

}  // namespace beeline_cli
