// `beeline tables RIG.yaml -o tables.hpp`: the remap tables of both cameras
// and the fit's ray table, generated on the host (double precision) and
// written as a C++17 header of const arrays for firmware to place in flash.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "beeline/geometry/rays_generate.hpp"
#include "beeline/io/calibration.hpp"
#include "beeline/remap/generate.hpp"

namespace beeline_cli {

struct TablesOptions {
  std::string rig;
  std::string out;
  std::string name = "beeline_tables";  // the header's namespace
  std::string scale = "full";           // full | half (half the rig's cols, rows and disparities)
  int max_taps_per_axis = 0;            // 0: the generator's default (4)
};

void add_tables(CLI::App& app, TablesOptions& o);
// Writes the header (atomically); every error prints one line on stderr and
// returns 2.
int run_tables(const TablesOptions& o);

// What the header holds, from a rig (shared with the test that reads a
// written header back). `scale_half` halves cols, rows and disparities and
// takes the odd window nearest to half the rig's (at least 3).
struct TableSet {
  beeline::RemapParams remap;
  beeline::MatchParams match;
  beeline::RayParams rays;
  double baseline_m = 0;
  int raw_width = 0, raw_height = 0;
  std::vector<std::uint8_t> codes[2];
  std::vector<std::uint32_t> starts[2];
  std::vector<beeline::RemapTap> taps[2];
  std::vector<std::int32_t> r_q14;
  std::vector<std::int16_t> sin_q14, cos_q14;
};
// Returns an empty string, or the error message.
std::string make_table_set(const beeline::io::Rig& rig, bool scale_half, int max_taps_per_axis, TableSet& out);

}  // namespace beeline_cli
